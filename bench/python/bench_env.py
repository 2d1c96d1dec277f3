"""herd.VectorEnv throughput against the same steps in a C++ loop, and Env.reset on a map scenario (docs/python.md,
"Environments"). fig5 (1 sheep, 4 herders) without a goal stop or a recorded trajectory, so that no episode ends.

- C++ loop: one Simulator stepped by sim.step(K) (the loop of control::Simulation, no Python per step), per step.
- VectorEnv.step: num_envs environments, steps_per_action S, zero velocity commands; environment steps per second
  (num_envs x calls / time), simulation steps per second (x S), and its cost against the C++ loop's for the same
  simulation steps.
- the same missions stepped in C++: herd._herd._step_many over the VectorEnv's num_envs simulators, the same
  commands and threads, no observations or rewards (each mission's memory cold in the cache when its turn comes,
  unlike the one mission of the C++ loop): what VectorEnv.step costs over the steps themselves.
Usage: PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_env.py [SECONDS_PER_CASE]"""
import statistics
import sys
import time

import numpy as np

import herd

budget = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
s = herd.Scenario.from_file("data/scenarios/fig5.json").with_values(
    {"simulation.duration": 1e7, "simulation.stop_at_goal": False, "simulation.record_trajectory": False,
     "simulation.divergence_distance": 1e12})


def timed(fn, min_time, windows=5):
    """(wall, cpu) per call of fn: the medians over `windows` windows of about min_time / windows seconds each
    (the machine is shared: a median resists a busy moment)."""
    fn()
    walls, cpus = [], []
    for _ in range(windows):
        n, t0, c0 = 0, time.perf_counter(), time.process_time()
        while time.perf_counter() - t0 < min_time / windows or n == 0:
            fn()
            n += 1
        walls.append((time.perf_counter() - t0) / n)
        cpus.append((time.process_time() - c0) / n)
    return statistics.median(walls), statistics.median(cpus)


sim = herd.Simulator(s)
cpp_wall, cpp_cpu = timed(lambda: sim.step(20000), budget)
cpp_wall, cpp_cpu = cpp_wall / 20000, cpp_cpu / 20000
print(f"C++ loop (sim.step(20000), one mission): {1e6 * cpp_wall:.3f} us wall, {1e6 * cpp_cpu:.3f} us CPU per step "
      f"({1 / cpp_wall:.3g} steps/s)")
print()
print("| num_envs | steps_per_action | env steps/s | sim steps/s | wall per sim step | vs C++ loop (wall / CPU) "
      "| vs the same missions in C++ (wall) |")
print("|---:|---:|---:|---:|---:|---:|---:|")
for spa in (1, 10):
    for n in (1, 16, 256):
        v = herd.VectorEnv(s, n, threads=2, steps_per_action=spa)
        v.reset(seed=0)
        a = np.zeros(v.action_space.shape)
        wall, cpu = timed(lambda: v.step(a), budget)
        sims = [e.sim for e in v.envs]
        same, _ = timed(lambda: herd._herd._step_many(sims, a, spa, 2), budget / 2)
        per_sim_step = wall / (n * spa)
        print(f"| {n} | {spa} | {n / wall:.3g} | {n * spa / wall:.3g} | {1e6 * per_sim_step:.3f} us | "
              f"{per_sim_step / cpp_wall:.2f}x / {cpu / (n * spa) / cpp_cpu:.2f}x | {wall / same:.2f}x |")
        v.close()

print()
d = herd.Scenario.from_file("data/scenarios/depot-crossing.json")
env = herd.Env(d)
t0 = time.perf_counter()
env.reset(seed=0)
first = time.perf_counter() - t0
times = []
for k in range(1, 201):
    t0 = time.perf_counter()
    env.reset(seed=k)
    times.append(time.perf_counter() - t0)
print(f"Env.reset on depot-crossing: first (plans) {1e3 * first:.2f} ms; later (cached route) median "
      f"{1e3 * statistics.median(times):.3f} ms, fastest {1e3 * min(times):.3f} ms")
f = herd.Env(herd.Scenario.from_file("data/scenarios/fig5.json"))
f.reset(seed=0)
times = []
for k in range(1, 201):
    t0 = time.perf_counter()
    f.reset(seed=k)
    times.append(time.perf_counter() - t0)
print(f"Env.reset on fig5 (free space): median {1e3 * statistics.median(times):.3f} ms, fastest {1e3 * min(times):.3f} ms")
