"""herd: robotic herding with planned routes (docs/python.md).

Scenarios (``Scenario``), missions (``run``, ``plan``, ``simulate``), the step interface (``Simulator``), maps
(``World``), Monte-Carlo batches (``batch``; ``herd.dask.batch`` on a dask.distributed cluster) and sizing
(``formation``). Units: metres, seconds, radians; positions are (..., dim) float64 arrays.
"""
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import errors
from .errors import EnvironmentError, Error, InputError, MapError  # noqa: A004
from ._herd import Result, Scenario, Simulator, World, formation, plan, round6, run, simulate, trial_seed
from ._herd import _batch
from ._table import columns as _columns

__version__ = "0.2.0"
__all__ = ["Scenario", "Result", "Simulator", "World", "BatchResult", "run", "plan", "simulate", "batch",
           "formation", "round6", "trial_seed", "Error", "InputError", "MapError", "EnvironmentError"]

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

    def success_rate(self, by: Optional[str] = None) -> Dict[Any, float]:
        """Share of trials with status reached_goal (and no failure), overall (key None) or per value of `by`."""
        groups: Dict[Any, List[bool]] = {}
        for row in self.rows:
            k = None if by is None else _hashable(row["parameters"].get(by))
            groups.setdefault(k, []).append(row.get("status") == "reached_goal" and "failure" not in row)
        return {k: sum(v) / len(v) for k, v in groups.items()}

    def __len__(self) -> int:
        return len(self.rows)

    def __repr__(self) -> str:
        return f"BatchResult(trials={len(self.rows)}, sweep_keys={self.sweep_keys})"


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
    KeyboardInterrupt. With a dask.distributed `client`, `shards` shards (default: 2 per worker) run on the
    cluster (herd.dask.batch)."""
    if client is not None:
        from . import dask as _dask
        return _dask.batch(scenario, trials, sweep, client=client, shards=shards, trajectory=trajectory)
    header, lines, report, axes = _batch(scenario, trials, _sweeps(sweep), jobs, tuple(shard), trajectory, False)
    return BatchResult(header, _order(lines, axes), report)
