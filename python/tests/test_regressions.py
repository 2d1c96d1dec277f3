"""Issue 23's bugs, one regression test each (each failed before its fix)."""
import copy
import json
import math
import pickle
import time

import numpy as np
import pytest

import herd
from conftest import ROOT, SCENARIOS

FIG5 = str(SCENARIOS / "fig5.json")
DEPOT = str(SCENARIOS / "depot-crossing.json")


# --- pickling -------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("protocol", range(0, pickle.HIGHEST_PROTOCOL + 1))
def test_scenarios_and_results_pickle_at_every_protocol(protocol):
    s = herd.Scenario.from_file(FIG5).with_values({"simulation.seed": 9})
    s2 = pickle.loads(pickle.dumps(s, protocol))
    assert s2.to_dict() == s.to_dict() and s2.file == s.file and s2.seed == 9
    r = herd.run(s)
    r2 = pickle.loads(pickle.dumps(r, protocol))
    assert r2.to_json() == r.to_json() and r2.status == r.status


def test_reduce_copy_and_deepcopy_do_not_abort():
    s = herd.Scenario.from_file(FIG5)
    fn, args = s.__reduce__()
    assert fn(*args).to_dict() == s.to_dict()
    assert s.__reduce_ex__(0)[0] is fn and s.__reduce_ex__(1)[0] is fn
    assert copy.copy(s).to_dict() == s.to_dict() and copy.deepcopy(s).to_dict() == s.to_dict()
    r = herd.run(s)
    fn, args = r.__reduce__()
    assert fn(*args).to_json() == r.to_json()
    assert copy.deepcopy(r).to_json() == r.to_json()


@pytest.mark.parametrize("protocol", range(0, pickle.HIGHEST_PROTOCOL + 1))
def test_unpicklable_objects_raise_a_clean_error(protocol):
    s = herd.Scenario.from_file(FIG5)
    sim = herd.Simulator(s)
    for obj in (sim,):
        with pytest.raises(TypeError):
            pickle.dumps(obj, protocol)
    # Worlds loaded from a file pickle as (path, unknown).
    w = herd.World.load(str(ROOT / "data" / "maps" / "room.yaml"), unknown="free")
    w2 = pickle.loads(pickle.dumps(w, protocol))
    assert w2.path == w.path and w2.unknown == "free" and w2.clearance([1.0, 1.0]) == w.clearance([1.0, 1.0])


def diverged_result():
    """A fig5 run whose herders are commanded at 1.7e308 m/s until their positions overflow to inf (diverged)."""
    sim = herd.Simulator(herd.Scenario.from_file(FIG5))
    while not sim.done:
        sim.step(1, herder_command=np.full((4, 2), 1.7e308))
    return sim.result()


def test_a_diverged_result_with_inf_positions_unpickles():
    r = diverged_result()
    assert r.status == "diverged"
    assert not np.all(np.isfinite(r.herders))  # the blown-up state is in the trajectory
    for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
        r2 = pickle.loads(pickle.dumps(r, protocol))
        assert r2.status == "diverged" and r2.outcome == r.outcome
        assert np.array_equal(r2.t, herd.round6(r.t))
        a, b = r2.herders, herd.round6(r.herders)
        assert a.shape == b.shape and np.array_equal(np.isfinite(a), np.isfinite(b))
        assert np.array_equal(a[np.isfinite(a)], b[np.isfinite(b)])


# --- scenarios --------------------------------------------------------------------------------------------------


def test_resolved_dict_keeps_the_time_limit_sized_to_the_route():
    s = herd.Scenario.from_file(DEPOT)  # no simulation.duration: herd run sizes it to the route
    d = s.to_dict(resolved=True)
    assert "duration" not in d["simulation"]
    s2 = herd.Scenario.from_dict(d, file=DEPOT)
    assert herd.Simulator(s2).duration == herd.Simulator(s).duration
    a, b = herd.run(s2), herd.run(s)
    assert a.status == b.status == "reached_goal" and a.outcome["time_to_goal"] == b.outcome["time_to_goal"]
    assert a.scenario["simulation"]["duration"] == b.scenario["simulation"]["duration"] != 300.0
    # A given duration stays given.
    s3 = s.with_values({"simulation.duration": 42.0})
    assert s3.to_dict(resolved=True)["simulation"]["duration"] == 42.0


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf"), np.float64("nan"), np.float32("inf")])
def test_non_finite_values_name_their_key(bad):
    s = herd.Scenario.from_file(FIG5)
    with pytest.raises(herd.InputError) as e:
        s.with_values({"herd.noise.motion": bad})
    assert e.value.key == "herd.noise.motion" and "finite" in e.value.rule
    d = s.to_dict()
    d["controller"]["gain"] = bad
    with pytest.raises(herd.InputError) as e:
        herd.Scenario.from_dict(d)
    assert e.value.key == "controller.gain" and "finite" in e.value.rule
    d = s.to_dict()
    d["goal"]["position"] = [0.0, bad]
    with pytest.raises(herd.InputError) as e:
        herd.Scenario.from_dict(d)
    assert e.value.key == "goal.position[1]"
    with pytest.raises(herd.InputError) as e:
        herd.batch(s, 1, {"controller.gain": [0.1, bad]})
    assert "controller.gain" in str(e.value) and "finite" in str(e.value)


def test_numpy_integers_and_arrays_are_accepted():
    s = herd.Scenario.from_file(FIG5)
    a = s.with_values({"herders.count": np.int64(5), "simulation.seed": np.int32(7), "herd.noise.motion": np.float32(0.5),
                       "simulation.stop_at_goal": np.bool_(True), "goal.position": np.array([1.0, 2.0])})
    b = s.with_values({"herders.count": 5, "simulation.seed": 7, "herd.noise.motion": 0.5,
                       "simulation.stop_at_goal": True, "goal.position": [1.0, 2.0]})
    assert a.to_dict() == b.to_dict()
    d = s.to_dict()
    d["herders"]["count"] = np.int64(3)
    assert herd.Scenario.from_dict(d).herder_count == 3
    short = s.with_values({"simulation.duration": 1.0})
    x = herd.batch(short, 1, {"herders.count": np.arange(3, 5)}, jobs=1)
    y = herd.batch(short, 1, {"herders.count": [3, 4]}, jobs=1)
    assert x.rows == y.rows and len(x) == 2


def test_2d_points_must_have_two_columns():
    w = herd.World.load(str(ROOT / "data" / "maps" / "room.yaml"))
    assert w.clearance(np.zeros((4, 2))).shape == (4,)
    for bad in (np.zeros((4, 3)), np.zeros(3), np.zeros((2, 2, 2))):
        with pytest.raises(herd.InputError) as e:
            w.clearance(bad)
        assert e.value.key == "points" and "(N, 2)" in e.value.rule
    sim = herd.Simulator(herd.Scenario.from_file(FIG5))
    with pytest.raises(herd.InputError) as e:
        sim.step(1, herder_command=np.zeros((4, 3)))
    assert e.value.key == "herder_command"


# --- runs and worlds --------------------------------------------------------------------------------------------


def test_run_refuses_a_world_of_another_map_or_rule():
    s = herd.Scenario.from_file(DEPOT)
    good = herd.World.load(s.map_file)
    assert herd.run(s, good).to_json() == herd.run(s).to_json()
    other = herd.World.load(str(ROOT / "data" / "maps" / "room.yaml"))
    with pytest.raises(herd.InputError) as e:
        herd.run(s, other)
    assert e.value.key == "world" and "room.yaml" in e.value.rule
    free = herd.World.load(s.map_file, unknown="free")
    with pytest.raises(herd.InputError) as e:
        herd.Simulator(s, free)
    assert e.value.key == "world" and "unknown" in e.value.rule
    with pytest.raises(herd.InputError) as e:
        herd.run(herd.Scenario.from_file(FIG5), good)  # free space
    assert e.value.key == "world"


# --- the step interface -----------------------------------------------------------------------------------------


def test_external_commands_honour_max_speed():
    s = herd.Scenario.from_file(FIG5).with_values({"herders.max_speed": 1.0})
    sim = herd.Simulator(s)
    before = sim.state["herders"]
    cmd = np.zeros((4, 2))
    cmd[:, 0] = 50.0  # 50 m/s east
    cmd[1] = [0.3, -0.4]  # 0.5 m/s: within the limit
    sim.step(3, herder_command=cmd)
    moved = sim.state["herders"] - before
    speed = np.linalg.norm(moved, axis=1) / (3 * sim.dt)
    assert np.allclose(speed[[0, 2, 3]], 1.0, rtol=0, atol=1e-9)
    assert np.allclose(moved[0], [3 * sim.dt * 1.0, 0.0], atol=1e-12)
    assert np.allclose(moved[1], 3 * sim.dt * cmd[1], atol=1e-12)


def test_external_commands_go_through_the_vehicle_model():
    # A double integrator with a_max = 2 m/s^2 starting at rest: after one step of dt its speed is a_max dt.
    s = herd.Scenario.from_file(FIG5).with_values(
        {"herders.vehicle": "double_integrator", "herders.max_acceleration": 2.0, "herders.max_speed": 3.0})
    sim = herd.Simulator(s)
    before = sim.state["herders"]
    sim.step(1, herder_command=np.tile([10.0, 0.0], (4, 1)))
    moved = sim.state["herders"] - before
    assert np.allclose(moved[:, 0], 2.0 * sim.dt * sim.dt, rtol=0, atol=1e-12) and np.allclose(moved[:, 1], 0.0)
    # Perfect tracking: a commanded herder is not put on its slot first; it moves by the clipped command.
    s = herd.Scenario.from_file(FIG5).with_values({"herders.perfect_tracking": True, "herders.max_speed": 2.0})
    sim = herd.Simulator(s)
    sim.step(1)
    before = sim.state["herders"]
    sim.step(1, herder_command=np.tile([0.0, 5.0], (4, 1)))
    assert np.allclose(sim.state["herders"] - before, np.tile([0.0, 2.0 * sim.dt], (4, 1)), rtol=0, atol=1e-12)


def test_result_before_the_end_is_cancelled_not_timeout():
    sim = herd.Simulator(herd.Scenario.from_file(FIG5))
    sim.step(3)
    r = sim.result()
    assert r.status == "cancelled" and sim.status == "cancelled"
    assert "t = 0.03 s" in r.outcome["reason"] and "100.00" in r.outcome["reason"]
    assert r.failure["reason"] == "cancelled" and r.outcome["simulated_time"] == pytest.approx(0.03)
    # A run stepped to its end keeps its status.
    sim = herd.Simulator(herd.Scenario.from_file(FIG5))
    while not sim.done:
        sim.step(1000)
    assert sim.result().status == "reached_goal"


def test_step_after_the_end_raises():
    sim = herd.Simulator(herd.Scenario.from_file(FIG5))
    while not sim.done:
        sim.step(1000)
    with pytest.raises(herd.InputError) as e:
        sim.step(1)
    assert e.value.key == "step" and "reached_goal" in e.value.rule
    sim2 = herd.Simulator(herd.Scenario.from_file(FIG5))
    sim2.step(2)
    sim2.result()
    with pytest.raises(herd.InputError):
        sim2.step(1)


def test_stopped_status_is_documented():
    doc = herd.Simulator.status.__doc__
    assert "stopped" in doc and "start_blocked" in doc and "cancelled" in doc
    assert "`stopped`" in (ROOT / "docs" / "python.md").read_text()


def test_outcome_is_built_once():
    s = herd.Scenario.from_file(FIG5).with_values({"simulation.stop_at_goal": False, "simulation.duration": 2000.0,
                                                   "simulation.sample_interval": 0.01})
    r = herd.run(s)
    t0 = time.perf_counter()
    first = r.outcome
    t_first = time.perf_counter() - t0
    t0 = time.perf_counter()
    for _ in range(20):
        again = r.outcome
    t_again = (time.perf_counter() - t0) / 20
    assert again == first and again is not first  # a new dict each time
    assert t_again < 0.2 * t_first, (t_first, t_again)
    again["status"] = "changed"
    assert r.outcome["status"] == first["status"]


# --- batches ----------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def sweep_batch():
    s = herd.Scenario.from_file(str(ROOT / "data" / "experiments" / "fig5.json")).with_values(
        {"simulation.duration": 30.0})
    return herd.batch(s, 3, {"herders.count": [3, 4], "controller.gain": [0.1, 0.2]}, jobs=2)


def test_success_rate_refuses_keys_that_were_not_swept_and_takes_lists(sweep_batch):
    b = sweep_batch
    with pytest.raises(herd.InputError) as e:
        b.success_rate("no.such.key")
    assert e.value.key == "by" and "no.such.key" in e.value.rule
    rates = b.success_rate(["herders.count", "controller.gain"])
    assert set(rates) == {(3, 0.1), (3, 0.2), (4, 0.1), (4, 0.2)}
    c = b.columns
    for (m, g), rate in rates.items():
        sel = (c["herders.count"] == m) & (c["controller.gain"] == g)
        assert rate == np.mean(c["status"][sel] == "reached_goal")
    with pytest.raises(herd.InputError):
        b.success_rate(["herders.count", "nope"])


def test_map_batch_columns_flatten_nested_objects():
    s = herd.Scenario.from_file(DEPOT).with_values({"simulation.duration": 5.0})
    b = herd.batch(s, 2, jobs=2)
    nested = [k for k, v in b.rows[0].items() if isinstance(v, dict) and k != "parameters"]
    assert nested, b.rows[0].keys()
    c = b.columns
    for k in nested:
        assert k not in c
        for sub, v in b.rows[0][k].items():
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                col = c[f"{k}.{sub}"]
                assert col.dtype.kind in "fi" and col[0] == v
    for col in c.values():
        assert not any(isinstance(x, str) and x.startswith("{") for x in col.tolist())


def test_dask_shard_and_jobs_are_used(sweep_batch):
    pytest.importorskip("distributed")
    from distributed import Client, LocalCluster
    s = herd.Scenario.from_file(str(ROOT / "data" / "experiments" / "fig5.json")).with_values(
        {"simulation.duration": 30.0})
    sweep = {"herders.count": [3, 4], "controller.gain": [0.1, 0.2]}
    local = herd.batch(s, 3, sweep, jobs=1, shard=(1, 3))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False) as cluster, Client(cluster) as client:
        b = herd.batch(s, 3, sweep, client=client, shard=(1, 3), jobs=2, shards=2)
        assert b.rows == local.rows and len(b) == 4
        assert b.report["jobs"] == 2 and b.report["shard"] == (1, 3)
        with pytest.raises(herd.InputError) as e:
            herd.batch(s, 3, sweep, client=client, shard=(3, 3))
        assert e.value.key == "shard"
    with pytest.raises(herd.InputError) as e:
        herd.batch(s, 3, sweep, shards=2)  # shards without a client
    assert e.value.key == "shards"


# --- docs -------------------------------------------------------------------------------------------------------


def test_doc_fixes():
    batch_md = (ROOT / "docs" / "batch.md").read_text()
    assert "a batch of a map scenario is exit 2" not in batch_md
    snippet = batch_md[batch_md.index("from distributed import Client, LocalCluster"):]
    assert 'if __name__ == "__main__":' in snippet.split("```")[0]
    sweep = (ROOT / "examples" / "python" / "noise_sweep.py").read_text()
    doc = sweep.split('"""')[1]
    levels = sweep[sweep.index("levels = ["):].split("\n")[0]
    assert "four" in doc and "three" not in doc and len(json.loads(levels.split("=")[1].split("#")[0])) == 4
