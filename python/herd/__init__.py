"""herd: robotic herding with planned routes (docs/python.md).

Scenarios (``Scenario``), missions (``run``, ``plan``, ``simulate``), the step interface (``Simulator``),
Gymnasium-style environments (``Env``, ``VectorEnv``), maps (``World``), Monte-Carlo batches (``batch``;
``herd.dask.batch`` on a dask.distributed cluster) and sizing (``formation``). Units: metres, seconds, radians; positions are (..., dim) float64 arrays.
"""
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import errors
from .errors import EnvironmentError, Error, InputError, InternalError, MapError  # noqa: A004
from ._herd import Result, Scenario, Simulator, World, formation, plan, round6, run, simulate, trial_seed
from ._herd import _batch, _summarize
from ._table import columns as _columns
from ._table import flatten as _flatten

from .env import Box, Discrete, Env, VectorEnv  # noqa: E402

__version__ = "0.3.0"
__all__ = ["Scenario", "Result", "Simulator", "World", "BatchResult", "Env", "VectorEnv", "Box", "Discrete", "run",
           "plan", "simulate", "batch",
           "formation", "round6", "trial_seed", "Error", "InputError", "MapError", "EnvironmentError",
           "InternalError"]

Sweep = Union[Dict[str, Sequence[Any]], Sequence[str], None]


@dataclass
class BatchResult:
    """A batch's trial lines (docs/batch.md) in task order (sweep combination, first axis slowest, then trial),
    and the same as columns of numpy arrays."""

    header: Dict[str, Any]
    rows: List[Dict[str, Any]]
    report: Dict[str, Any] = field(default_factory=dict)

    @property
    def sweep_keys(self) -> List[str]:
        return list(self.header.get("sweep_keys", []))

    @property
    def columns(self) -> Dict[str, np.ndarray]:
        """One array per scalar field (status, final_offset_distance, ...) and per swept key."""
        return _columns(self.rows, self.sweep_keys)

    def success_rate(self, by: Union[str, Sequence[str], None] = None) -> Dict[Any, float]:
        """Share of trials with status reached_goal (and no failure), overall (key None), per value of the swept
        key `by`, or per tuple of values of a list of swept keys. A key that was not swept raises
        herd.InputError (key `by`)."""
        keys = self._by(by)
        groups: Dict[Any, List[bool]] = {}
        for row in self.rows:
            if by is None:
                k = None
            elif isinstance(by, str):
                k = _hashable(row["parameters"].get(by))
            else:
                k = tuple(_hashable(row["parameters"].get(key)) for key in keys)
            groups.setdefault(k, []).append(row.get("status") == "reached_goal" and "failure" not in row)
        return {k: sum(v) / len(v) for k, v in groups.items()}

    def summarize(self, by: Union[str, Sequence[str], None] = None, success: str = "held") -> List[Dict[str, Any]]:
        """`herd summarize` of these rows (the same C++ code: Wilson 95 % intervals, quantiles): one flat dict
        per group (the group's key values, n, successes, success_rate, wilson95_lo, wilson95_hi (the CSV's
        columns), held, reached, status.STATUS counts, time_to_goal.median and the other quantiles), grouped by the swept keys `by` (default: every swept key). `success`: held, reached, within:D."""
        keys = self._by(by)
        summary = _summarize(self.rows, [] if by is None else keys, str(success))
        out = []
        for g in summary["groups"]:
            row = {}
            params = g.get("parameters", {})
            for k in summary.get("by", []):
                row[k] = params.get(k)
            rest = {k: v for k, v in g.items() if k != "parameters"}
            for k, v in list(rest.items()):
                if isinstance(v, list) and len(v) == 2:  # an interval, as herd summarize's CSV: KEY_lo, KEY_hi
                    rest[f"{k}_lo"], rest[f"{k}_hi"] = rest.pop(k)
            row.update(_flatten(rest, skip=()))
            out.append(row)
        return out

    def to_pandas(self, summary: bool = False, by: Union[str, Sequence[str], None] = None):
        """The columns (or, summary=True, the summarize(by) table) as a pandas DataFrame (needs pandas: Debian
        python3-pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pandas is optional
            raise ImportError("BatchResult.to_pandas needs pandas (Debian: python3-pandas)") from e
        if summary:
            return pd.DataFrame(self.summarize(by))
        return pd.DataFrame(self.columns)

    def _by(self, by: Union[str, Sequence[str], None]) -> List[str]:
        if by is None:
            return []
        keys = [by] if isinstance(by, str) else list(by)
        swept = self.sweep_keys
        for k in keys:
            if not isinstance(k, str):
                raise TypeError(f"by: expected a swept key (str) or a list of them, got {type(k).__name__}")
            if k not in swept:
                raise _input_error("by", f"'{k}' is not a swept key of this batch (swept: {swept})")
        return keys

    def __len__(self) -> int:
        return len(self.rows)

    def __repr__(self) -> str:
        return f"BatchResult(trials={len(self.rows)}, sweep_keys={self.sweep_keys})"


def _input_error(key: str, rule: str, file: str = "") -> InputError:
    """A herd.InputError as the C++ side raises it (file, key, rule)."""
    text = (f"{file}: " if file else "") + f"key '{key}': {rule}"
    err = InputError(text)
    err.file, err.key, err.rule = file, key, rule
    return err


def _hashable(v: Any) -> Any:
    return tuple(v) if isinstance(v, list) else v


def _sweeps(sweep: Sweep) -> list:
    if sweep is None:
        return []
    if isinstance(sweep, dict):
        return [(k, list(v)) for k, v in sweep.items()]
    if isinstance(sweep, str):
        return [sweep]
    return list(sweep)


def _order(rows: List[Dict[str, Any]], axes: list) -> List[Dict[str, Any]]:
    """Rows in task order: sweep combination (first axis slowest), then trial; `axes` are (key, values)."""

    def key(row):
        return tuple(values.index(row["parameters"][name]) for name, values in axes) + (row["trial"],)

    return sorted(rows, key=key)


def batch(scenario: Scenario, trials: int, sweep: Sweep = None, *, jobs: int = 0,
          shard: Tuple[int, int] = (0, 1), trajectory: bool = False, client: Any = None,
          shards: Optional[int] = None) -> BatchResult:
    """Monte-Carlo trials of `scenario` over the cartesian product of `sweep` (``{"herd.noise.motion": [1.866,
    3.732]}`` or ``["herd.noise.motion=1.866,3.732"]``): the lines of ``herd batch`` with the same numbers.
    Runs on the library's own `jobs` threads (0: one per hardware thread) with the GIL released; Ctrl-C raises
    KeyboardInterrupt. With a dask.distributed `client`, `shards` shards (default: 2 per worker) of `jobs`
    threads each (0: 1) run on the cluster, `shard` still selecting shard I of N (herd.dask.batch)."""
    if client is not None:
        from . import dask as _dask
        return _dask.batch(scenario, trials, sweep, client=client, shards=shards, trajectory=trajectory,
                           jobs=1 if jobs == 0 else jobs, shard=shard)
    if shards is not None:
        raise _input_error("shards", "needs a dask client (client=...); locally use shard=(I, N)")
    header, lines, report, axes = _batch(scenario, trials, _sweeps(sweep), jobs, tuple(shard), trajectory, False)
    return BatchResult(header, _order(lines, axes), report)


def _result_svg(r: Result, size: int = 360) -> str:
    """A small SVG top view of a Result (route, herd centre path, herder paths, start and goal), numpy only."""
    from html import escape
    herd_xy = r.herd[..., :2]
    herders_xy = r.herders[..., :2]
    route = np.asarray(r.plan.get("waypoints", []), dtype=float).reshape(-1, r.herd.shape[-1] if r.herd.size else 2)
    goal = np.asarray(r.scenario.get("goal", {}).get("position", [0.0, 0.0]), dtype=float)[:2]
    pts = [goal[None]]
    if herd_xy.size:
        pts.append(herd_xy.reshape(-1, 2))
    if herders_xy.size:
        pts.append(herders_xy.reshape(-1, 2))
    if route.size:
        pts.append(route[:, :2])
    p = np.vstack(pts)
    p = p[np.all(np.isfinite(p), axis=1)]
    lo, hi = (p.min(axis=0), p.max(axis=0)) if len(p) else (np.zeros(2), np.ones(2))
    span = float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-9)) * 1.1
    c = (lo + hi) / 2

    def xy(a):
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        a = a[np.all(np.isfinite(a), axis=1)]
        x = (a[:, 0] - c[0]) / span * size + size / 2
        y = size / 2 - (a[:, 1] - c[1]) / span * size
        return " ".join(f"{u:.1f},{v:.1f}" for u, v in zip(x, y))

    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}" '
             f'style="background:#fff;border:1px solid #ccc">']
    if route.size:
        parts.append(f'<polyline points="{xy(route[:, :2])}" fill="none" stroke="#000" stroke-dasharray="4 3"/>')
    for j in range(herders_xy.shape[1] if herders_xy.ndim == 3 else 0):
        parts.append(f'<polyline points="{xy(herders_xy[:, j])}" fill="none" stroke="#1f77b4" stroke-width="1"/>')
    if herd_xy.size:
        parts.append(f'<polyline points="{xy(herd_xy.mean(axis=1))}" fill="none" stroke="#2ca02c" stroke-width="2"/>')
        s0 = xy(herd_xy[0].mean(axis=0))
        if s0:
            x0, y0 = s0.split(",")
            parts.append(f'<circle cx="{x0}" cy="{y0}" r="4" fill="#2ca02c"><title>start</title></circle>')
    g = xy(goal)
    if g:
        gx, gy = g.split(",")
        parts.append(f'<circle cx="{gx}" cy="{gy}" r="5" fill="gold" stroke="#000"><title>goal</title></circle>')
    parts.append("</svg>")
    return (f"<div><b>{escape(repr(r))}</b><br/>" + "".join(parts) + "</div>")


Result._repr_html_ = _result_svg
