#!/usr/bin/env bash
# Whole-process time of `herd plan` against the hand-wired OMPL + FCL planner (hand_wired_planner.cc) on the same
# queries: both print their route to stdout, runs interleaved in one go, seeds 1..N, medians of wall-clock and
# CPU (user + system) time, and the route length each returns.
# Usage: bench/baseline/compare.sh [N] (default 7). Needs a Release build in build/ (or HERD_BUILD_DIR) including
# bench/ (hand_wired_planner). Prints a Markdown table.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${HERD_BUILD_DIR:-$root/build}"
exec python3 - "$root" "$build" "${1:-7}" <<'PY'
import json, os, resource, statistics, subprocess, sys, tempfile, time

root, build, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
herd = os.path.join(build, "apps", "herd")
base = os.path.join(build, "bench", "baseline", "hand_wired_planner")
# name, scenario, baseline map, start, goal, footprint (the scenario's footprint_radius)
queries = [
    ("depot", "depot-crossing", "depot.yaml", (4, 8), (27.5, 9.1), 0.95),
    ("warehouse", "warehouse-aisles", "warehouse.yaml", (-12.4, -10), (2, -10), 1.56),
]

def run(cmd):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL).stdout
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return out, 1000 * wall, 1000 * cpu

tmp = tempfile.mkdtemp()
print("| query | herd plan: wall / CPU [ms] | baseline: wall / CPU [ms] | speed-up wall / CPU "
      "| herd length [m] | baseline length [m] |")
print("|---|---|---|---|---|---|")
for name, scenario, mapfile, s, g, f in queries:
    rows = {"herd": [], "base": []}
    for seed in range(1, n + 1):
        sc = json.load(open(os.path.join(root, "data", "scenarios", scenario + ".json")))
        sc["map"]["file"] = os.path.join(root, "data", "maps", mapfile)
        sc["simulation"]["seed"] = seed
        path = os.path.join(tmp, f"{name}.{seed}.json")
        json.dump(sc, open(path, "w"))
        out, wall, cpu = run([herd, "plan", path, "--no-timing"])
        plan = json.loads(out)["plan"]
        assert plan["status"] == "exact", plan
        rows["herd"].append((wall, cpu, plan["length"]))
        out, wall, cpu = run([base, os.path.join(root, "data", "maps", mapfile), *map(str, s), *map(str, g), str(f),
                              str(seed)])
        rows["base"].append((wall, cpu, float(out.split()[1])))
    med = {k: [statistics.median(r[i] for r in v) for i in range(3)] for k, v in rows.items()}
    h, b = med["herd"], med["base"]
    print(f"| {name} | {h[0]:.0f} / {h[1]:.0f} | {b[0]:.0f} / {b[1]:.0f} | {b[0] / h[0]:.1f}x / {b[1] / h[1]:.1f}x "
          f"| {h[2]:.2f} | {b[2]:.2f} |")
PY
