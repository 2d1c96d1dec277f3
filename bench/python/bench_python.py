"""Overhead of the Python package (docs/python.md): herd.run against the same run_mission call in C++
(bench/python/run_mission_timer, built as build/bench/python/run_mission_timer), and sim.step(1) per call.
Usage: PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_python.py [BUILD_DIR] [N]"""
import statistics
import subprocess
import sys
import time

import herd

SCENARIOS = ["data/scenarios/fig6b.json", "data/scenarios/depot-crossing.json", "data/scenarios/fig5.json"]


def median_run(scenario, n):
    herd.run(scenario)  # warm the world cache
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        r = herd.run(scenario)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), r


def step_cost(scenario, steps):
    sim = herd.Simulator(scenario)
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step(1)
    per_call = (time.perf_counter() - t0) / steps
    sim = herd.Simulator(scenario)
    t0 = time.perf_counter()
    sim.step(steps)
    return per_call, (time.perf_counter() - t0) / steps


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 9
    print("| scenario | C++ run_mission | herd.run | overhead |")
    print("|---|---:|---:|---:|")
    for path in SCENARIOS:
        s = herd.Scenario.from_file(path)
        # Interleave: C++ process, then Python, twice; keep the smaller median of each.
        cxx, py = [], []
        for _ in range(2):
            out = subprocess.run([f"{build}/bench/python/run_mission_timer", path, str(n)], check=True,
                                 capture_output=True, text=True).stdout.split()
            cxx.append(float(out[0]))
            py.append(median_run(s, n)[0])
        c, p = min(cxx), min(py)
        print(f"| {s.name} | {1e3 * c:.2f} ms | {1e3 * p:.2f} ms | {100 * (p - c) / c:+.1f} % |")
    per_call, in_loop = step_cost(herd.Scenario.from_file("data/scenarios/fig5.json"), 4000)
    print(f"\nsim.step(1) per call (fig5, m = 4, n = 1): {1e6 * per_call:.2f} us; "
          f"inside one sim.step(4000): {1e6 * in_loop:.2f} us per step")


if __name__ == "__main__":
    main()
