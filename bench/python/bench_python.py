"""Overhead of the Python package (docs/python.md): herd.run against the same run_mission call in C++, made in
the same process (herd._herd._bench_run_mission) and in a C++ program (bench/python/run_mission_timer, built as
build/bench/python/run_mission_timer); and sim.step(1) per call. Wall and CPU times of N runs, interleaved R
times; the smallest of all runs is kept (the machine is shared: the minimum is the least disturbed).
Usage: PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_python.py [BUILD_DIR] [N] [R]"""
import subprocess
import sys
import time

import herd
from herd._herd import _bench_run_mission

SCENARIOS = ["data/scenarios/fig6b.json", "data/scenarios/depot-crossing.json", "data/scenarios/fig5.json"]


def fastest(scenario, n):
    """Smallest wall and process CPU time of n herd.run calls [s] (the world cached, as in the C++ timer)."""
    herd.run(scenario)
    wall, cpu = [], []
    for _ in range(n):
        t0, c0 = time.perf_counter(), time.process_time()
        herd.run(scenario)
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - t0)
    return min(wall), min(cpu)


def step_cost(scenario, steps):
    """CPU time per sim.step(1) call, and per step inside one sim.step(steps) [s]."""
    sim = herd.Simulator(scenario)
    c0 = time.process_time()
    ran = 0
    while ran < steps and not sim.done:  # step() after the end raises
        ran += sim.step(1)
    per_call = (time.process_time() - c0) / max(ran, 1)
    sim = herd.Simulator(scenario)
    c0 = time.process_time()
    sim.step(steps)
    return per_call, (time.process_time() - c0) / steps


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 15
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    print("| scenario | run_mission in C++ (program / in-process) | herd.run | overhead vs program / in-process |")
    print("|---|---:|---:|---:|")
    for path in SCENARIOS:
        s = herd.Scenario.from_file(path)
        prog, inproc, py = [], [], []
        for _ in range(rounds):
            out = subprocess.run([f"{build}/bench/python/run_mission_timer", path, str(n)], check=True,
                                 capture_output=True, text=True).stdout.split()
            prog.append((float(out[0]), float(out[1])))
            inproc.append(_bench_run_mission(s, n))
            py.append(fastest(s, n))
        best = [tuple(min(x[k] for x in v) for k in (0, 1)) for v in (prog, inproc, py)]
        (gw, gc), (iw, ic), (pw, pc) = best
        print(f"| {s.name} | {1e3 * gw:.2f} / {1e3 * iw:.2f} ms wall, {1e3 * gc:.2f} / {1e3 * ic:.2f} ms CPU | "
              f"{1e3 * pw:.2f} ms wall, {1e3 * pc:.2f} ms CPU | wall {100 * (pw - gw) / gw:+.1f} / "
              f"{100 * (pw - iw) / iw:+.1f} %, CPU {100 * (pc - gc) / gc:+.1f} / {100 * (pc - ic) / ic:+.1f} % |")
    one = herd.Scenario.from_file("data/scenarios/fig5.json").with_values({"simulation.duration": 0.01})
    fixed = min(fastest(one, 200)[0] - _bench_run_mission(one, 200)[0] for _ in range(rounds))
    print(f"\nfixed cost of herd.run over run_mission (a one-step mission, in-process, wall): {1e6 * fixed:.1f} us")
    per_call, in_loop = step_cost(herd.Scenario.from_file("data/scenarios/fig5.json"), 4000)
    print(f"sim.step(1) per call (fig5, m = 4, n = 1, CPU): {1e6 * per_call:.2f} us; "
          f"inside one sim.step(4000): {1e6 * in_loop:.2f} us per step")


if __name__ == "__main__":
    main()
