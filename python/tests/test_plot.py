"""herd.plot draws what it is given (matplotlib, Agg)."""
import pytest

import herd
from conftest import ROOT, SCENARIOS

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import herd.plot  # noqa: E402


def test_run_figure_has_the_route_and_every_path():
    s = herd.Scenario.from_file(str(SCENARIOS / "fig6b.json"))
    r = herd.run(s)
    ax = herd.plot.run(r, world=herd.World.load(s.map_file))
    # route, sheep, herders, offset point, start and goal markers
    assert len(ax.lines) == 1 + r.herd.shape[1] + r.herders.shape[1] + 1 + 2
    assert ax.lines[0].get_xydata().tolist() == r.plan["waypoints"]


def test_batch_chart_has_one_bar_per_level():
    s = herd.Scenario.from_file(str(ROOT / "data" / "experiments" / "fig5.json"))
    b = herd.batch(s, 2, {"herders.count": [3, 4, 6]}, jobs=2)
    ax = herd.plot.batch(b, "herders.count")
    heights = [p.get_height() for p in ax.patches]
    assert heights == [100.0 * v for v in b.success_rate("herders.count").values()] and len(heights) == 3


def test_3d_worlds_are_cut_at_the_herds_altitude():
    # columns3d: the herd flies at z = 10 m; at z = 0 the whole background is obstacle (the ground).
    s = herd.Scenario.from_file(str(SCENARIOS / "columns3d.json"))
    r = herd.run(s)
    w = herd.World.load(s.map_file)
    z = herd.plot.slice_altitude(r)
    assert z == pytest.approx(float(__import__("numpy").median(r.herd[..., 2])))
    assert abs(z) > 1.0
    ax = herd.plot.run(r, world=w)
    assert f"z = {z:.2f} m" in ax.get_title()
    # The contour at that altitude has free space: its filled (obstacle) region is not the whole plot.
    import numpy as np
    lo, hi = w.bounds
    gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 50), np.linspace(lo[1], hi[1], 50))
    free = w.clearance(np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, z)])) > 0
    assert free.mean() > 0.3
    ax2 = herd.plot.run(r, world=w, z=float(hi[2]) + 100.0)
    assert "z = " in ax2.get_title()
    # start and goal markers
    labels = [l.get_label() for l in ax.lines]
    assert "start" in labels and "goal" in labels
    goal = [l for l in ax.lines if l.get_label() == "goal"][0].get_xydata()[0]
    assert np.allclose(goal, s.goal["position"][:2])


def test_results_show_inline_in_notebooks():
    r = herd.run(herd.Scenario.from_file(str(SCENARIOS / "fig6b.json")))
    html = r._repr_html_()
    assert html.count("<svg") == 1 and html.count("<polyline") == 1 + r.herders.shape[1] + 1  # route, herders, herd
    assert "reached_goal" in html and "<title>goal</title>" in html and "<title>start</title>" in html
