"""Figures for notebooks (matplotlib, imported on first use): a run's route and trajectories, a batch chart."""
from typing import Any, Optional


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # matplotlib is optional
        raise ImportError("herd.plot needs matplotlib (Debian: python3-matplotlib)") from e
    return plt


def run(result, ax: Optional[Any] = None, world: Optional[Any] = None, sheep: int = 50):
    """Top view (x, y) of a Result: the planned route, up to `sheep` sheep paths, the herder paths and the
    offset point; obstacles of `world` (a herd.World) as a clearance contour. Returns the axes."""
    plt = _pyplot()
    import numpy as np
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6))
    if world is not None:
        lo, hi = world.bounds
        xs, ys = np.linspace(lo[0], hi[0], 200), np.linspace(lo[1], hi[1], 200)
        gx, gy = np.meshgrid(xs, ys)
        pts = np.column_stack([gx.ravel(), gy.ravel()] + ([np.zeros(gx.size)] if world.dimension == 3 else []))
        c = world.clearance(pts).reshape(gx.shape)
        ax.contourf(gx, gy, c, levels=[-1e9, 0.0], colors=["0.6"])
    route = np.asarray(result.plan.get("waypoints", []), dtype=float)
    if route.size:
        ax.plot(route[:, 0], route[:, 1], "k--", lw=1, label="route")
    herd, herders = result.herd, result.herders
    for i in range(min(sheep, herd.shape[1])):
        ax.plot(herd[:, i, 0], herd[:, i, 1], color="tab:green", lw=0.5, alpha=0.5)
    for j in range(herders.shape[1]):
        ax.plot(herders[:, j, 0], herders[:, j, 1], color="tab:blue", lw=0.8)
    op = result.offset_point
    if len(op):
        ax.plot(op[:, 0], op[:, 1], color="tab:red", lw=1, label="offset point")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{result.scenario.get('name', '')}: {result.status}")
    ax.legend(loc="best", fontsize="small")
    return ax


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
