"""Figures for notebooks (matplotlib, imported on first use): a run's route and trajectories, a batch chart."""
from typing import Any, Optional


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # matplotlib is optional
        raise ImportError("herd.plot needs matplotlib (Debian: python3-matplotlib)") from e
    return plt


def run(result, ax: Optional[Any] = None, world: Optional[Any] = None, sheep: int = 50, z: Optional[float] = None):
    """Top view (x, y) of a Result: the planned route, up to `sheep` sheep paths, the herder paths, the offset
    point and start/goal markers; obstacles of `world` (a herd.World) as a clearance contour. A 3-D world is cut
    at altitude `z` [m] (default: the herd's median altitude over the run, where it flies; the scenario's start
    when nothing was recorded). Returns the axes."""
    plt = _pyplot()
    import numpy as np
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6))
    herd, herders = result.herd, result.herders
    if world is not None:
        lo, hi = world.bounds
        xs, ys = np.linspace(lo[0], hi[0], 200), np.linspace(lo[1], hi[1], 200)
        gx, gy = np.meshgrid(xs, ys)
        cols = [gx.ravel(), gy.ravel()]
        if world.dimension == 3:
            if z is None:
                z = slice_altitude(result)
            cols.append(np.full(gx.size, float(z)))
        c = world.clearance(np.column_stack(cols)).reshape(gx.shape)
        ax.contourf(gx, gy, c, levels=[-1e9, 0.0], colors=["0.6"])
    route = np.asarray(result.plan.get("waypoints", []), dtype=float)
    if route.size:
        ax.plot(route[:, 0], route[:, 1], "k--", lw=1, label="route")
    for i in range(min(sheep, herd.shape[1])):
        ax.plot(herd[:, i, 0], herd[:, i, 1], color="tab:green", lw=0.5, alpha=0.5)
    for j in range(herders.shape[1]):
        ax.plot(herders[:, j, 0], herders[:, j, 1], color="tab:blue", lw=0.8)
    op = result.offset_point
    if len(op):
        ax.plot(op[:, 0], op[:, 1], color="tab:red", lw=1, label="offset point")
    start, goal = _start_goal(result)
    if start is not None:
        ax.plot([start[0]], [start[1]], "o", color="tab:green", ms=7, mec="k", label="start")
    if goal is not None:
        ax.plot([goal[0]], [goal[1]], "*", color="gold", ms=12, mec="k", label="goal")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    title = f"{result.scenario.get('name', '')}: {result.status}"
    if world is not None and world.dimension == 3:
        title += f" (z = {float(z):.2f} m)"
    ax.set_title(title)
    ax.legend(loc="best", fontsize="small")
    return ax


def slice_altitude(result) -> float:
    """The altitude [m] herd.plot.run cuts a 3-D world at: the median of the recorded sheep altitudes, else the
    herd's start (its mean), else 0."""
    import numpy as np
    herd = result.herd
    if herd.size and herd.shape[-1] == 3:
        return float(np.median(herd[..., 2]))
    start, _ = _start_goal(result)
    return float(start[2]) if start is not None and len(start) == 3 else 0.0


def _start_goal(result):
    """The herd's start (mean of the first recorded sample, else the scenario's positions) and the goal."""
    import numpy as np
    sc = result.scenario
    goal = sc.get("goal", {}).get("position")
    goal = None if goal is None else np.asarray(goal, dtype=float)
    herd = result.herd
    if herd.size:
        return herd[0].mean(axis=0), goal
    pos = sc.get("herd", {}).get("positions")
    start = np.asarray(pos, dtype=float).mean(axis=0) if pos else None
    return start, goal


def batch(result, by: str, ax: Optional[Any] = None):
    """Success rate per value of the swept key `by` of a herd.BatchResult, as a bar chart. Returns the axes."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3.5))
    rates = result.success_rate(by)
    labels = [str(k) for k in rates]
    ax.bar(labels, [100.0 * v for v in rates.values()], color="tab:blue")
    ax.set_xlabel(by)
    ax.set_ylabel("success [%]")
    ax.set_ylim(0, 100)
    return ax
