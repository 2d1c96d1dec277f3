"""herd.run / simulate / plan / formation against the command line: the same bytes and numbers."""
import gc
import json
import pickle
import threading

import numpy as np
import pytest

import herd
from conftest import SCENARIOS, cli, cli_json

# Every shipped scenario but the large herds (minutes) and the 1.7 s geb079 map.
SHIPPED = sorted(p.stem for p in SCENARIOS.glob("*.json") if not p.stem.startswith(("large-", "geb079")))


@pytest.mark.parametrize("name", SHIPPED)
def test_run_json_is_byte_equal_to_the_cli(name):
    path = str(SCENARIOS / f"{name}.json")
    r = herd.run(herd.Scenario.from_file(path))
    assert r.to_json(timing=False).encode() == cli("run", path, "--no-timing")


def test_arrays_are_the_json_trajectory_exactly():
    path = str(SCENARIOS / "fig6b.json")
    r = herd.run(herd.Scenario.from_file(path))
    traj = json.loads(cli("run", path, "--no-timing"))["simulation"]["trajectory"]
    k, n, m = len(traj["t"]), len(traj["herd"][0]), len(traj["herders"][0])
    assert r.t.shape == (k,) and r.herd.shape == (k, n, 2) and r.herders.shape == (k, m, 2)
    assert r.offset_point.shape == (k, 2)
    for a in (r.t, r.herd, r.herders, r.offset_point):
        assert a.dtype == np.float64 and a.flags.c_contiguous and a.flags.owndata
    assert np.array_equal(herd.round6(r.t), np.array(traj["t"]))
    assert np.array_equal(herd.round6(r.herd), np.array(traj["herd"]))
    assert np.array_equal(herd.round6(r.herders), np.array(traj["herders"]))
    assert np.array_equal(herd.round6(r.offset_point), np.array(traj["offset_point"]))
    assert r.status == "reached_goal" and r.ok and r.failure is None


def test_3d_arrays_have_three_columns():
    r = herd.run(herd.Scenario.from_file(str(SCENARIOS / "columns3d.json")))
    assert r.herd.shape[2] == 3 and r.herders.shape[2] == 3 and r.offset_point.shape[1] == 3


def test_arrays_outlive_their_result():
    r = herd.run(herd.Scenario.from_file(str(SCENARIOS / "fig5.json")))
    expected = r.to_dict()["simulation"]["trajectory"]["herders"]
    herders, t = r.herders, r.t
    del r
    gc.collect()
    junk = [np.ones((len(t), 4, 2)) for _ in range(20)]  # reuse freed memory
    assert np.array_equal(herd.round6(herders), np.array(expected)) and len(junk) == 20


def test_simulate_and_plan_match_the_cli():
    free, mapped = str(SCENARIOS / "fig5.json"), str(SCENARIOS / "depot-crossing.json")
    assert herd.simulate(herd.Scenario.from_file(free)).to_json().encode() == cli("simulate", free)
    assert herd.simulate(herd.Scenario.from_file(mapped)).to_json().encode() == cli("simulate", mapped)
    p = herd.plan(herd.Scenario.from_file(mapped))
    assert p.to_json().encode() == cli("plan", mapped, "--no-timing")
    assert p.plan["status"] == "exact" and p.outcome is None and p.status == "exact"


def test_plan_failure_is_a_value():
    r = herd.run(herd.Scenario.from_file(str(SCENARIOS / "gate-too-narrow.json")))
    assert r.status == "plan_failed" and not r.ok and r.failure["stage"] == "plan"
    assert r.t.shape == (0,) and r.herd.shape[0] == 0


def test_timing_is_recorded_only_when_asked():
    s = herd.Scenario.from_file(str(SCENARIOS / "depot-crossing.json"))
    r = herd.run(s, timing=True)
    assert "timing" in r.to_dict(timing=True) and r.to_dict(timing=True)["plan"]["planning_time"] > 0
    assert r.to_json(timing=False) == herd.run(s).to_json()


def test_formation_matches_the_cli():
    for args, kw in [((2, 4, 1.0), {}), ((3, 7, 1.0), {"speed": 0.5}), ((2, 6, 2.5), {"gain": 2.0, "branch": "paper"})]:
        ours = herd.formation(*args, **kw)
        opts = ["--dim", args[0], "--herders", args[1], "--radius", args[2]]
        for k, v in kw.items():
            opts += [f"--{k}", v]
        theirs = cli_json("formation", *opts)
        assert np.array_equal(ours["offsets"], np.array(theirs["offsets"]))
        assert list(ours["speed_range"]) == theirs["speed_range"] and ours["spread"] == theirs["spread"]
        assert ours["offsets"].shape == (args[1], args[0])


def test_results_and_scenarios_pickle():
    s = herd.Scenario.from_file(str(SCENARIOS / "fig6b.json"))
    r = herd.run(s)
    assert pickle.loads(pickle.dumps(r)).to_json() == r.to_json()
    s2 = pickle.loads(pickle.dumps(s.with_values({"simulation.seed": 9})))
    assert s2.seed == 9 and s2.file == s.file and herd.run(s2).to_json() != r.to_json()


def test_a_dict_scenario_resolves_its_map_against_file():
    path = SCENARIOS / "depot-crossing.json"
    d = json.loads(path.read_text())
    assert herd.run(herd.Scenario.from_dict(d, file=str(path))).to_json() == \
        herd.run(herd.Scenario.from_file(str(path))).to_json()
    with pytest.raises(herd.MapError):
        herd.run(herd.Scenario.from_dict(d, file="elsewhere/x.json"))


def test_scenario_sections_and_overrides():
    s = herd.Scenario.from_file(str(SCENARIOS / "fig5.json"))
    assert s.simulation["dt"] == 0.01 and s.herders["count"] == 4 and s.dimension == 2
    assert s.to_dict() == json.loads((SCENARIOS / "fig5.json").read_text())
    assert len(s.to_dict(resolved=True)["herd"]["positions"]) == 1  # drawn from the box
    d = s.to_dict()
    d["herders"]["count"] = 6
    assert herd.Scenario.from_dict(d).herder_count == 6 and s.herder_count == 4
    assert s.with_values({"herders.count": 5}).herder_count == 5
    assert "fig5" in repr(s)
    with pytest.raises(AttributeError):
        s.no_such_section


def test_two_threads_give_the_sequential_results():
    names = ["fig6b", "depot-crossing", "fig5", "room-noisy"]
    scenarios = [herd.Scenario.from_file(str(SCENARIOS / f"{n}.json")) for n in names]
    sequential = [herd.run(s).to_json() for s in scenarios]
    out = [None] * len(names)

    def worker(offset):
        for i in range(offset, len(names), 2):
            out[i] = herd.run(scenarios[i]).to_json()

    threads = [threading.Thread(target=worker, args=(k,)) for k in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out == sequential
