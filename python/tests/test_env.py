"""herd.Env and herd.VectorEnv against Gymnasium's documented env-checker rules, and Simulator state snapshots.

The checker rules followed (gymnasium.utils.env_checker.check_env): reset returns (obs, info dict), obs is in
observation_space (shape, dtype, bounds); step returns (obs, float reward, bool terminated, bool truncated, info
dict); reset(seed=s) is deterministic (two envs, or the same env twice, give equal observations) and a different
seed gives different ones; the action space's sample() is in the action space; render/close exist."""
import os
import pickle
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import herd
from conftest import ROOT, SCENARIOS

FIG5 = str(SCENARIOS / "fig5.json")
DEPOT = str(SCENARIOS / "depot-crossing.json")


def fig5(**values):
    s = herd.Scenario.from_file(FIG5)
    return s.with_values(values) if values else s


def rollout(env, seed, actions):
    obs, info = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, r, te, tr, info = env.step(a)
        out.append((obs, r, te, tr))
        if te or tr:
            break
    return out


# --- the Gymnasium contract -------------------------------------------------------------------------------------


def test_reset_and_step_return_the_documented_types_and_spaces_contain_them():
    env = herd.Env(fig5())
    assert isinstance(env.action_space, herd.Box) and env.action_space.shape == (4, 2)
    assert isinstance(env.observation_space, herd.Box) and env.observation_space.dtype == np.float64
    obs, info = env.reset(seed=1)
    assert isinstance(info, dict) and isinstance(obs, np.ndarray)
    assert obs.shape == env.observation_space.shape and obs.dtype == env.observation_space.dtype
    assert env.observation_space.contains(obs) and obs in env.observation_space
    env.action_space.seed(0)
    for _ in range(20):
        a = env.action_space.sample()
        assert env.action_space.contains(a)
        out = env.step(a)
        assert len(out) == 5
        obs, reward, terminated, truncated, info = out
        assert env.observation_space.contains(obs)
        assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
        assert isinstance(info, dict) and info["status"] == "running"
    assert not env.action_space.contains(np.zeros((4, 3))) and not env.action_space.contains(np.full((4, 2), 99.0))
    assert not env.observation_space.contains(np.zeros(3))
    env.close()


def test_spaces_sample_and_contain():
    b = herd.Box(-1.0, 2.0, (3, 2), seed=4)
    x = b.sample()
    assert x.shape == (3, 2) and x.dtype == np.float64 and b.contains(x) and np.all((x >= -1) & (x <= 2))
    assert np.array_equal(herd.Box(-1.0, 2.0, (3, 2), seed=4).sample(), x)  # seeded
    inf = herd.Box(-np.inf, np.inf, (5,), seed=1)
    assert inf.contains(inf.sample()) and not inf.contains(np.array([np.nan] * 5))
    d = herd.Discrete(3, seed=2)
    assert all(d.contains(d.sample()) for _ in range(20)) and not d.contains(3) and not d.contains(1.0)


def test_seeding_reproduces_and_different_seeds_differ():
    acts = [np.random.default_rng(9).uniform(-2, 2, (4, 2)) for _ in range(30)]
    a = rollout(herd.Env(fig5()), 7, acts)
    b = rollout(herd.Env(fig5()), 7, acts)
    env = herd.Env(fig5())
    c = rollout(env, 7, acts)
    c2 = rollout(env, 7, acts)  # the same env reset again with the seed
    for x in (b, c, c2):
        assert np.array_equal(a[0], x[0])
        for (o1, r1, *_), (o2, r2, *_) in zip(a[1:], x[1:]):
            assert np.array_equal(o1, o2) and r1 == r2
    d = rollout(herd.Env(fig5()), 8, acts[:1])
    assert not np.array_equal(a[0], d[0])  # fig5's herd is drawn from the seed
    # Resets without a seed continue the seeded generator: the same sequence after the same seed.
    e1, e2 = herd.Env(fig5()), herd.Env(fig5())
    e1.reset(seed=3)
    e2.reset(seed=3)
    for _ in range(3):
        o1, i1 = e1.reset()
        o2, i2 = e2.reset()
        assert np.array_equal(o1, o2) and i1["episode_seed"] == i2["episode_seed"] != 3


def test_the_episode_is_the_scenario_run_at_that_seed():
    # With action None (the built-in strategy) the episode is herd.run of the scenario at the episode's seed.
    env = herd.Env(fig5())
    env.reset(seed=11)
    while True:
        *_, te, tr, info = env.step(None)
        if te or tr:
            break
    r = env.sim.result()
    ref = herd.run(fig5(**{"simulation.seed": 11}))
    assert r.to_json() == ref.to_json()
    assert info["status"] == "reached_goal" and te and not tr


def test_terminated_on_goal_or_collision_truncated_on_the_time_limit():
    env = herd.Env(fig5(**{"simulation.duration": 0.5}))
    env.reset(seed=1)
    for _ in range(10):
        obs, r, te, tr, info = env.step(np.zeros((4, 2)))
        if te or tr:
            break
    assert tr and not te and info["status"] == "timeout"
    with pytest.raises(herd.InputError) as e:
        env.step(np.zeros((4, 2)))
    assert e.value.key == "step"
    # A commanded herder driven into the room's wall: a collision, terminated, with the contact penalty.
    s = herd.Scenario.from_file(str(SCENARIOS / "fig6b.json"))
    env = herd.Env(s, contact_penalty=10.0, progress_weight=0.0)
    env.reset()
    cmd = np.zeros((s.herder_count, 2))
    cmd[0] = [-2.0, 0.0]
    while True:
        obs, r, te, tr, info = env.step(cmd)
        if te or tr:
            break
    assert te and not tr and info["status"] == "collision" and r <= -10.0


def test_actions_are_clipped_to_the_box_and_the_vehicle():
    env = herd.Env(fig5(**{"herders.max_speed": 1.0}), steps_per_action=1)
    assert np.all(env.action_space.high == 1.0)
    env.reset(seed=2)
    before = env.sim.state["herders"]
    env.step(np.full((4, 2), 50.0))
    moved = env.sim.state["herders"] - before
    assert np.allclose(np.linalg.norm(moved, axis=1), env.sim.dt * 1.0, rtol=0, atol=1e-12)  # |v| <= max_speed
    env = herd.Env(fig5(), action="normalized", steps_per_action=1, max_speed=3.0)
    assert np.all(env.action_space.high == 1.0) and env.max_speed == 3.0
    env.reset(seed=2)
    before = env.sim.state["herders"]
    env.step(np.tile([0.5, -2.0], (4, 1)))  # -2 clipped to -1, times 3 m/s
    assert np.allclose(env.sim.state["herders"] - before, np.tile([1.5, -3.0], (4, 1)) * env.sim.dt, atol=1e-12)
    with pytest.raises(herd.InputError) as e:
        env.step(np.zeros((3, 2)))
    assert e.value.key == "action"


def test_default_reward_is_route_progress_goal_bonus_and_contacts():
    env = herd.Env(fig5(), goal_bonus=100.0)
    env.reset(seed=3)
    total, last = 0.0, None
    prev = env.sim.state["offset_point"]
    goal = np.array(fig5().goal["position"])
    while True:
        obs, r, te, tr, info = env.step(None)
        now = env.sim.state["offset_point"]
        expected = np.linalg.norm(prev - goal) - np.linalg.norm(now - goal)  # free space: the route is the goal
        if te and info["status"] == "reached_goal":
            expected += 100.0
        assert r == pytest.approx(expected - 10.0 * info["new_contacts"], abs=1e-12)
        prev = now
        if te or tr:
            break
    assert info["status"] == "reached_goal"
    seen = []
    env = herd.Env(fig5(), reward=lambda info: seen.append(info) or -1.0)
    env.reset(seed=3)
    assert env.step(None)[1] == -1.0 and {"state", "prev_state", "action", "progress"} <= set(seen[0])


def test_observation_is_configurable_and_laid_out():
    s = herd.Scenario.from_file(DEPOT)
    env = herd.Env(s, observation=["herd_mean", "herders", "goal", "clearance", "clearance_gradient", "time"])
    obs, _ = env.reset(seed=1)
    lay = env.observation_layout
    st = env.sim.state
    assert np.array_equal(obs[lay["herd_mean"]], st["herd"].mean(axis=0))
    assert np.array_equal(obs[lay["herders"]], st["herders"].ravel())
    assert np.array_equal(obs[lay["goal"]], np.array(s.goal["position"]))
    w = herd.World.load(s.map_file)
    pts = np.vstack([st["herders"], st["herd"].mean(axis=0)])
    assert np.allclose(obs[lay["clearance"]], w.clearance(pts), atol=1e-12)
    assert np.allclose(obs[lay["clearance_gradient"]], w.clearance_gradient(pts).ravel(), atol=1e-12)
    assert obs[lay["time"]][0] == 0.0
    d = herd.Env(fig5(), observation="dict")
    o, _ = d.reset(seed=1)
    assert set(o) == set(d.observation_space) and all(d.observation_space[k].contains(o[k]) for k in o)
    with pytest.raises(herd.InputError) as e:
        herd.Env(fig5(), observation=["nope"])
    assert e.value.key == "observation"
    with pytest.raises(herd.InputError):
        herd.Env(fig5(), observation=["clearance"])  # no map


def test_reset_reuses_the_planned_route():
    env = herd.Env(herd.Scenario.from_file(DEPOT))
    t0 = time.perf_counter()
    env.reset(seed=1)
    first = time.perf_counter() - t0
    route = env.sim.route
    times = []
    for seed in range(2, 8):
        t0 = time.perf_counter()
        env.reset(seed=seed)
        times.append(time.perf_counter() - t0)
        assert np.array_equal(env.sim.route, route)
    assert min(times) < first / 3, (first, times)
    assert len(env._plans) == 1


def test_render_and_close():
    env = herd.Env(fig5(), render_mode="ansi")
    env.reset(seed=1)
    assert "t = 0.00 s running" in env.render()
    assert herd.Env(fig5()).render() is None
    pytest.importorskip("matplotlib")
    env = herd.Env(fig5(), render_mode="rgb_array")
    env.reset(seed=1)
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    env.close()


# --- VectorEnv ----------------------------------------------------------------------------------------------------


def test_vector_env_equals_separate_envs_bit_for_bit_through_autoresets():
    s = fig5(**{"simulation.duration": 1.5})  # episodes of 15 actions: several auto-resets
    n, steps = 5, 40
    rng = np.random.default_rng(0)
    actions = rng.uniform(-3, 3, (steps, n, 4, 2))
    v = herd.VectorEnv(s, n, seeds=[10, 11, 12, 13, 14])
    obs, info = v.reset()
    assert obs.shape == (n, v.single_observation_space.shape[0]) and v.observation_space.contains(obs)
    envs = [herd.Env(s) for _ in range(n)]
    single = [e.reset(seed=10 + i)[0] for i, e in enumerate(envs)]
    assert np.array_equal(obs, np.stack(single))
    pending = [False] * n
    resets = 0
    for k in range(steps):
        o, r, te, tr, inf = v.step(actions[k])
        for i, e in enumerate(envs):
            if pending[i]:  # next-step auto-reset: this step resets env i, its action ignored
                oi, ii = e.reset()
                ri, tei, tri = 0.0, False, False
                pending[i] = False
                resets += 1
            else:
                oi, ri, tei, tri, ii = e.step(actions[k, i])
                pending[i] = tei or tri
            assert np.array_equal(o[i], oi) and r[i] == ri and te[i] == tei and tr[i] == tri, (k, i)
            assert inf["status"][i] == ii["status"] and inf["episode_seed"][i] == ii["episode_seed"]
    assert resets >= n


def test_vector_env_with_the_builtin_strategy_and_threads_gives_the_runs():
    s = fig5()
    v = herd.VectorEnv(s, 3, seeds=[1, 2, 3], threads=2, steps_per_action=500)
    v.reset()
    done = np.zeros(3, bool)
    while not done.all():
        _, _, te, tr, _ = v.step(None)
        done |= te | tr
    for i, e in enumerate(v.envs):
        if e._ended:
            assert e.sim.result().to_json() == herd.run(s.with_values({"simulation.seed": i + 1})).to_json()


def test_vector_env_releases_the_gil_and_stops_on_ctrl_c():
    s = fig5(**{"simulation.duration": 1e6, "simulation.stop_at_goal": False, "simulation.record_trajectory": False})
    v = herd.VectorEnv(s, 2, steps_per_action=400000, threads=2)
    v.reset()
    count = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1
            time.sleep(0.001)

    t = threading.Thread(target=spin)
    t.start()
    time.sleep(0.05)
    c0 = count[0]
    t0 = time.perf_counter()
    v.step(None)  # 2 x 400,000 steps: several hundred milliseconds
    took = time.perf_counter() - t0
    c1 = count[0]
    stop.set()
    t.join()
    assert took > 0.1 and c1 - c0 > 0.25 * took / 0.001 * 0.2, (took, c1 - c0)
    v = herd.VectorEnv(s, 2, steps_per_action=10 ** 8, threads=2)
    v.reset()
    threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT)).start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        v.step(None)
    assert time.monotonic() - t0 < 5.0


# --- Simulator state --------------------------------------------------------------------------------------------


def test_get_state_set_state_and_clone_replay_bit_for_bit():
    s = herd.Scenario.from_file(DEPOT)
    rng = np.random.default_rng(5)
    sim = herd.Simulator(s)
    for _ in range(30):
        sim.step(int(rng.integers(1, 20)), herder_command=rng.uniform(-0.3, 0.3, (4, 2)))
    sim.step(50)
    snap = sim.get_state()
    copy_ = sim.clone()
    restored = herd.Simulator(s)
    restored.set_state(pickle.loads(pickle.dumps(snap)))
    for other in (copy_, restored):
        assert other.steps == sim.steps
        for k in ("herd", "herders", "offset_point", "target", "herder_velocity"):
            assert np.array_equal(other.state[k], sim.state[k]), k
    cmds = [rng.uniform(-0.3, 0.3, (4, 2)) for _ in range(10)]
    for x in (sim, copy_, restored):
        for c in cmds:
            x.step(7, herder_command=c)
        while not x.done:
            x.step(5000)
    assert copy_.result().to_json() == sim.result().to_json() == restored.result().to_json()
    with pytest.raises(herd.InputError) as e:
        herd.Simulator(fig5()).set_state(snap)
    assert e.value.key == "state"


def test_every_object_pickles_or_refuses_cleanly_at_every_protocol(tmp_path):
    # In a child process: an abort (pybind11 issue 3745) would kill it rather than this test run.
    script = tmp_path / "p.py"
    script.write_text(f"""
import pickle, sys, numpy as np
import herd
s = herd.Scenario.from_file({FIG5!r})
sim = herd.Simulator(s)
sim.step(3)
env = herd.Env(s)
env.reset(seed=1)
objs = {{"scenario": s, "result": herd.run(s), "world": herd.World.load({str(ROOT / 'data' / 'maps' / 'room.yaml')!r}),
        "grid_world": herd.World.from_grid(np.eye(4, dtype=int), 0.5, [1.0, 2.0]), "simulator": sim,
        "state": sim.get_state(), "env": env, "box": env.action_space}}
for name, o in objs.items():
    for p in range(pickle.HIGHEST_PROTOCOL + 1):
        try:
            back = pickle.loads(pickle.dumps(o, p))
            print(name, p, "ok")
        except TypeError as e:
            print(name, p, "refused", str(e).splitlines()[0])
""")
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(herd.__file__))))
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert len(lines) == 8 * (pickle.HIGHEST_PROTOCOL + 1)
    for line in lines:
        name, _, verdict = line.split(" ", 2)
        if name in ("simulator", "env"):
            assert verdict.startswith("refused") and "get_state" in verdict, line
        else:
            assert verdict == "ok", line


def test_vector_reset_seeds_and_time_penalty():
    s = fig5()
    v = herd.VectorEnv(s, 3)
    o, info = v.reset(seed=[5, 5, 6])
    assert np.array_equal(o[0], o[1]) and not np.array_equal(o[0], o[2]) and list(info["episode_seed"]) == [5, 5, 6]
    o2, info = v.reset(seed=5)
    assert list(info["episode_seed"]) == [5, 6, 7] and np.array_equal(o2[0], o[0])
    with pytest.raises(herd.InputError) as e:
        v.reset(seed=[1, 2])
    assert e.value.key == "seed"
    a, b = herd.Env(s), herd.Env(s, time_penalty=2.0)
    a.reset(seed=1)
    b.reset(seed=1)
    ra, rb = a.step(None)[1], b.step(None)[1]
    assert rb == pytest.approx(ra - 2.0 * 10 * 0.01, abs=1e-12)


def test_the_training_example_learns():
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / "train_cem.py"), "4"], cwd=ROOT,
                         capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(herd.__file__))))
    assert out.returncode == 0, out.stderr
    rows = [l.split() for l in out.stdout.splitlines()[1:]]
    means = [float(r[1]) for r in rows]
    assert len(means) == 4 and means[-1] > means[0]


def test_gymnasium_wrapper_with_a_stand_in_module(monkeypatch):
    # gymnasium is not installed here: a stand-in module with its two names checks the plumbing.
    import types
    gym = types.ModuleType("gymnasium")

    class GymBox:
        def __init__(self, low, high, shape, dtype):
            self.low, self.high, self.shape, self.dtype = low, high, shape, dtype

    class GymEnv:
        pass

    gym.Env = GymEnv
    gym.spaces = types.SimpleNamespace(Box=GymBox, Dict=dict)
    monkeypatch.setitem(sys.modules, "gymnasium", gym)
    import herd.env
    env = herd.env.gymnasium_env(fig5(), steps_per_action=5)
    assert isinstance(env, GymEnv) and isinstance(env, herd.Env) and isinstance(env.action_space, GymBox)
    assert env.action_space.shape == (4, 2) and env.observation_space.shape == (23,)
    obs, info = env.reset(seed=1)
    ref, _ = herd.Env(fig5(), steps_per_action=5).reset(seed=1)
    assert np.array_equal(obs, ref) and len(env.step(np.zeros((4, 2)))) == 5


def test_an_envs_simulator_keeps_no_log():
    # An Env sends a new command every action: its Simulator keeps no record of them (no unbounded growth), so it
    # refuses get_state/clone with a clean error.
    env = herd.Env(fig5())
    env.reset(seed=1)
    for _ in range(5):
        env.step(env.action_space.sample())
    for call in (env.sim.get_state, env.sim.clone):
        with pytest.raises(herd.InputError) as e:
            call()
        assert e.value.key == "state"


def test_vector_env_on_the_thread_pool_equals_separate_envs():
    # 64 envs x 10 steps per call: enough work for the pool's second thread (256 steps per extra thread).
    s = fig5()
    n, steps = 64, 12
    actions = np.random.default_rng(1).uniform(-2, 2, (steps, n, 4, 2))
    v = herd.VectorEnv(s, n, threads=2)
    o, _ = v.reset(seed=100)
    envs = [herd.Env(s) for _ in range(n)]
    assert np.array_equal(o, np.stack([e.reset(seed=100 + i)[0] for i, e in enumerate(envs)]))
    for k in range(steps):
        o, r, te, tr, _ = v.step(actions[k])
        for i, e in enumerate(envs):
            oi, ri, tei, tri, _ = e.step(actions[k, i])
            assert np.array_equal(o[i], oi) and r[i] == ri and te[i] == tei and tr[i] == tri


def test_the_thread_pool_works_in_a_forked_child():
    # A child forked after the pool started has no pool threads: it must start its own, not wait forever.
    s = fig5()
    v = herd.VectorEnv(s, 64, threads=2)
    v.reset(seed=0)
    v.step(np.zeros((64, 4, 2)))  # the pool has started (64 x 10 steps: two threads)
    pid = os.fork()
    if pid == 0:  # the child: step again (pool work), exit 0 when it returns
        try:
            v.step(np.zeros((64, 4, 2)))
            os._exit(0)
        except BaseException:
            os._exit(1)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        time.sleep(0.05)
    else:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        pytest.fail("the forked child hung in VectorEnv.step")
    assert os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0
