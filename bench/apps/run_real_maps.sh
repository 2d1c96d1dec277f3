#!/usr/bin/env bash
# Wall time of `herd run` on each real-map scenario, split into load, plan and simulate (median of N runs).
# Usage: bench/apps/run_real_maps.sh [N] (default 5). Needs a Release build in build/ (or HERD_BUILD_DIR).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
herd="${HERD_BUILD_DIR:-$root/build}/apps/herd"
n="${1:-5}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
printf '| scenario | load [s] | plan [s] | simulate [s] | total [s] | simulated [s] |\n|---|---|---|---|---|---|\n'
for s in depot-crossing warehouse-aisles smoothers-crossing geb079-corridor fig6b fig9; do
  for i in $(seq 1 "$n"); do
    "$herd" run "$root/data/scenarios/$s.json" -o "$tmp/$s.$i.json" 2>/dev/null || true
  done
  python3 - "$tmp" "$s" "$n" <<'PY'
import json, statistics, sys
tmp, s, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
rs = [json.load(open(f"{tmp}/{s}.{i}.json")) for i in range(1, n + 1)]
med = lambda k: statistics.median(r["timing"].get(k, 0.0) for r in rs)
tot = statistics.median(sum(r["timing"].values()) for r in rs)
print(f"| {s} | {med('load'):.3f} | {med('plan'):.3f} | {med('simulate'):.3f} | {tot:.3f} | {rs[0]['simulation']['simulated_time']:.0f} |")
PY
done
