"""The C++ core of herd.Env and herd.VectorEnv (herd._herd._EnvCore) against the Python definition in herd/env.py
(_batch_observation, _batch_advance, _remaining), bit for bit; and Env.reset's re-seeded copies of a cached
route's scenario (Scenario._with_seed) against the scenario parsed again with that seed."""
import numpy as np
import pytest

import herd
import herd.env
from conftest import SCENARIOS

FIG5 = str(SCENARIOS / "fig5.json")
DEPOT = str(SCENARIOS / "depot-crossing.json")
ALL = [f for f in herd.env.FEATURES if not f.startswith("clearance")]


def python_path(x):
    """x on the Python path (the definition), the C++ core switched off."""
    x._use_core = False
    return x


def assert_same(a, b, where):
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            assert_same(a[k], b[k], (where, k))
    elif isinstance(a, tuple):
        assert len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b)):
            assert type(x) is type(y), (where, k, type(x), type(y))
            assert_same(x, y, (where, k))
    else:
        assert np.array_equal(np.asarray(a), np.asarray(b)), (where, a, b)


def rollouts(make, seeds, steps, scale, rng_seed):
    """Env(core) and Env(Python) stepped with the same random actions through their episodes: every output equal."""
    core, slow = make(), python_path(make())
    rng = np.random.default_rng(rng_seed)
    for seed in seeds:
        for e in (core, slow):
            out = e.reset(seed=seed)
            e._first = out
        assert core._on_core and not slow._on_core
        assert_same(core._first, slow._first, ("reset", seed))
        for k in range(steps):
            a = rng.uniform(-scale, scale, core.action_space.shape)
            x, y = core.step(a), slow.step(a)
            assert_same(x, y, (seed, k))
            assert type(x[1]) is float and type(x[2]) is bool and x[4].keys() == y[4].keys()
            if x[2] or x[3]:
                break


def test_env_core_equals_the_python_definition_in_free_space():
    s = herd.Scenario.from_file(FIG5).with_values({"simulation.duration": 2.0})
    rollouts(lambda: herd.Env(s, observation=ALL, steps_per_action=3, time_penalty=0.5, contact_penalty=2),
             [1, 2], 80, 8.0, 0)  # actions beyond the box (clipped), a time limit (truncated)
    rollouts(lambda: herd.Env(s, observation="dict", action="normalized", max_speed=2.0), [3], 25, 1.5, 1)
    rollouts(lambda: herd.Env(s, steps_per_action=1), [4], 30, 0.0, 2)  # zero actions
    s3 = herd.Scenario.from_file(str(SCENARIOS / "fig7.json")).with_values({"simulation.duration": 1.0})
    rollouts(lambda: herd.Env(s3, observation=ALL), [5], 20, 3.0, 3)  # 3-D, 10 herders


def test_env_core_equals_the_python_definition_along_a_planned_route():
    s = herd.Scenario.from_file(DEPOT)
    rollouts(lambda: herd.Env(s, observation=ALL, steps_per_action=20), [1, 2], 30, 0.5, 4)
    # The built-in strategy to the goal (the goal bonus) on the core: herd.run at the episode's seed.
    env = herd.Env(herd.Scenario.from_file(FIG5), steps_per_action=50)
    slow = python_path(herd.Env(herd.Scenario.from_file(FIG5), steps_per_action=50))
    env.reset(seed=11)
    slow.reset(seed=11)
    while True:
        x, y = env.step(None), slow.step(None)
        assert_same(x, y, "strategy")
        if x[2] or x[3]:
            break
    assert x[4]["status"] == "reached_goal" and x[1] > 50.0


def test_vector_env_core_equals_the_python_definition_through_autoresets():
    s = herd.Scenario.from_file(FIG5).with_values({"simulation.duration": 0.6})
    n, steps = 6, 30
    rng = np.random.default_rng(7)
    acts = rng.uniform(-4, 4, (steps, n, 4, 2))
    v = herd.VectorEnv(s, n, threads=2, observation=ALL, steps_per_action=2)
    w = python_path(herd.VectorEnv(s, n, threads=2, observation=ALL, steps_per_action=2))
    assert_same(v.reset(seed=3), w.reset(seed=3), "reset")
    assert v._on_core and not w._on_core
    ended = 0
    for k in range(steps):
        x, y = v.step(acts[k]), w.step(acts[k])
        assert_same(x, y, k)
        ended += int(np.sum(x[2] | x[3]))
    assert ended >= n
    with pytest.raises(herd.InputError) as e:
        v.step(np.full((n, 4, 2), np.nan))
    assert e.value.key == "actions"
    with pytest.raises(herd.InputError) as e:
        v.step(np.zeros((n, 3, 2)))
    assert e.value.key == "actions"


def test_route_remaining_equals_the_python_definition():
    rng = np.random.default_rng(3)
    for k in (1, 2, 3, 9, 17, 130, 300):  # numpy's pairwise sums: blocks of 8, of 128, halves
        for dim in (2, 3):
            route = np.cumsum(rng.normal(size=(k, dim)), axis=0)
            if k > 3:
                route[2] = route[1]  # a segment of length 0
            pts = np.vstack([rng.normal(scale=5.0, size=(40, dim)), route[: min(k, 5)]])
            got = herd._herd._route_remaining(route, pts)
            want = np.array([herd.env._remaining(p, route) for p in pts])
            assert np.array_equal(got, want), (k, dim)


def test_seed_invariance_of_the_parse():
    assert herd.Scenario.from_file(DEPOT)._seed_invariant()
    assert not herd.Scenario.from_file(FIG5)._seed_invariant()  # the herd is drawn from a box
    moving = herd.Scenario.from_file(str(SCENARIOS / "depot-vehicle-crossing.json"))
    assert moving._seed_invariant()
    assert not moving.with_values({"moving_random.time_shift": 2.0})._seed_invariant()
    s = herd.Scenario.from_file(DEPOT).with_values({"waypoints": [[10.0, 8.0], [20.0, 9.0]]})
    for seed in (0, 5, 2 ** 53 - 1):
        a, b = s._with_seed(seed), s.with_values({"simulation.seed": seed})
        assert a.seed == seed and a.to_dict() == b.to_dict() and a.to_dict(resolved=True) == b.to_dict(resolved=True)


@pytest.mark.parametrize("values", [{}, {"moving_random.time_shift": 2.0}])
def test_reset_with_a_cached_route_equals_a_fresh_env_of_that_route(values):
    base = "depot-crossing.json" if not values else "depot-vehicle-crossing.json"
    s = herd.Scenario.from_file(str(SCENARIOS / base)).with_values(values) if values else \
        herd.Scenario.from_file(str(SCENARIOS / base))
    env = herd.Env(s)
    env.reset(seed=1)  # plans
    route = env.sim.route[:-1].tolist()
    rng = np.random.default_rng(2)
    for seed in (2, 3, 4, 2 ** 40):  # 2: the template parsed; then copies at their seed (depot-crossing)
        obs, info = env.reset(seed=seed)
        fresh = herd.Env(s.with_values({"waypoints": route}))
        o2, i2 = fresh.reset(seed=seed)
        assert np.array_equal(obs, o2) and info == i2, seed
        assert np.array_equal(env.sim.state["herders"], fresh.sim.state["herders"])
        for _ in range(5):
            a = rng.uniform(-0.3, 0.3, (4, 2))
            assert_same(env.step(a), fresh.step(a), seed)
        assert env.sim.result().to_json() == fresh.sim.result().to_json()
    assert len(env._plans) == 1 and len(env._templates) == 1
    assert list(env._templates.values())[0][1] is (not values)  # moving_random: parsed again every episode


def test_reset_with_a_cached_route_runs_as_herd_run_at_that_seed():
    s = herd.Scenario.from_file(DEPOT)
    env = herd.Env(s, steps_per_action=500)
    env.reset(seed=1)
    route = env.sim.route[:-1].tolist()
    env.reset(seed=2)
    env.reset(seed=9)  # a copy of the template at seed 9
    while True:
        *_, te, tr, _ = env.step(None)
        if te or tr:
            break
    ref = herd.run(s.with_values({"simulation.seed": 9, "waypoints": route}))
    assert env.sim.result().to_json() == ref.to_json()


def test_an_episodes_goal_override_does_not_outlive_the_episode():
    env = herd.Env(herd.Scenario.from_file(FIG5))
    goal = env.observation_layout["goal"]
    obs, _ = env.reset(seed=1, options={"values": {"goal.position": [1.0, 2.0]}})
    assert np.array_equal(obs[goal], [1.0, 2.0])
    obs, _ = env.reset(seed=2)  # the scenario's goal again (it kept the override before)
    assert np.array_equal(obs[goal], [0.0, 0.0])


def test_reward_settings_changed_after_construction_apply_from_the_next_reset():
    s = herd.Scenario.from_file(FIG5)
    core, slow = herd.Env(s), python_path(herd.Env(s))
    for e in (core, slow):
        e.reset(seed=1)
        e.time_penalty, e.contact_penalty = 3.0, 1.0
        e.reset(seed=2)
    a = np.ones((4, 2))
    x, y = core.step(a), slow.step(a)
    assert_same(x, y, "changed")
    assert x[1] < 0  # -3 per second
