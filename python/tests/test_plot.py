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
    assert len(ax.lines) == 1 + r.herd.shape[1] + r.herders.shape[1] + 1  # route, sheep, herders, offset point
    assert ax.lines[0].get_xydata().tolist() == r.plan["waypoints"]


def test_batch_chart_has_one_bar_per_level():
    s = herd.Scenario.from_file(str(ROOT / "data" / "experiments" / "fig5.json"))
    b = herd.batch(s, 2, {"herders.count": [3, 4, 6]}, jobs=2)
    ax = herd.plot.batch(b, "herders.count")
    heights = [p.get_height() for p in ax.patches]
    assert heights == [100.0 * v for v in b.success_rate("herders.count").values()] and len(heights) == 3
