"""herd.Simulator: stepping reproduces herd.run; an external herder command is honoured; collisions still count."""
import os
import signal
import threading
import time

import numpy as np
import pytest

import herd
from conftest import SCENARIOS


def stepped(scenario, chunk, **kw):
    sim = herd.Simulator(scenario, **kw)
    while not sim.done:
        assert sim.step(chunk) >= 1
    return sim


@pytest.mark.parametrize("name,chunk", [("fig5", 1), ("fig6b", 7), ("depot-crossing", 1000), ("strombom-20", 3)])
def test_stepping_reproduces_run(name, chunk):
    s = herd.Scenario.from_file(str(SCENARIOS / f"{name}.json"))
    sim = stepped(s, chunk)
    r = herd.run(s)
    status = sim.status
    assert sim.result().to_json() == r.to_json() and status == r.status
    final = sim.state
    assert np.array_equal(final["herders"], r.herders[-1]) and final["t"] == r.t[-1]


def test_simulate_mode_is_herd_simulate():
    s = herd.Scenario.from_file(str(SCENARIOS / "depot-crossing.json"))
    assert stepped(s, 500, plan=False).result().to_json() == herd.simulate(s).to_json()


def test_state_shapes_and_copies():
    s = herd.Scenario.from_file(str(SCENARIOS / "fig6b.json"))
    sim = herd.Simulator(s)
    st = sim.state
    assert st["herd"].shape == (4, 2) and st["herders"].shape == (6, 2) and st["offset_point"].shape == (2,)
    assert st["t"] == 0.0 and sim.steps == 0 and sim.dt == 0.01
    st["herders"][:] = 99.0
    assert sim.state["herders"][0, 0] != 99.0
    assert sim.step(10) == 10 and sim.state["t"] == pytest.approx(0.1) and sim.steps == 10


def test_external_command_moves_the_herders_by_command_times_dt():
    s = herd.Scenario.from_file(str(SCENARIOS / "fig5.json"))
    sim = herd.Simulator(s)
    cmd = np.random.default_rng(3).uniform(-2, 2, size=(4, 2))  # [m/s]
    before = sim.state
    sim.step(5, herder_command=cmd)
    after = sim.state
    assert np.allclose(after["herders"] - before["herders"], 5 * sim.dt * cmd, rtol=0, atol=1e-12)
    assert not np.allclose(after["herd"], before["herd"])  # the herd model still acts on the sheep
    # Without a command the built-in controller drives again (its tracking law, not the last command).
    sim.step(1)
    assert not np.allclose(sim.state["herders"] - after["herders"], sim.dt * cmd)


def test_commanded_herder_into_a_wall_is_a_collision():
    s = herd.Scenario.from_file(str(SCENARIOS / "fig6b.json"))
    sim = herd.Simulator(s)
    m = sim.herder_count
    w = herd.World.load(s.map_file)
    cmd = np.zeros((m, 2))
    cmd[0] = [-2.0, 0.0]  # herder 0 west, towards the room's wall
    while not sim.done:
        sim.step(1, herder_command=cmd)
    r = sim.result()
    assert sim.status == "collision" and r.status == "collision"
    assert r.outcome["collisions"]["herders"] >= 1 and "herder 0" in r.outcome["reason"]
    assert w.clearance(sim.state["herders"][0]) < s.herders["body_radius"]


def test_ctrl_c_interrupts_long_calls():
    s = herd.Scenario.from_file(str(SCENARIOS / "fig5.json")).with_values(
        {"simulation.duration": 1e6, "simulation.stop_at_goal": False, "simulation.record_trajectory": False})
    batch = herd.Scenario.from_file(str(SCENARIOS.parent / "experiments" / "table1.json")).with_values(
        {"simulation.duration": 1e6})
    for call in (lambda: herd.run(s), lambda: herd.Simulator(s).step(10 ** 8), lambda: herd.batch(batch, 4, jobs=2)):
        threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT)).start()
        t0 = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            call()
        assert time.monotonic() - t0 < 5.0
