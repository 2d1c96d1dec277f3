#!/usr/bin/env bash
# Whole-process wall time of `herd run --no-timing` for two builds, interleaved (A, B, A, B, ...) so that a busy
# machine slows both alike; prints the median of N rounds per shipped planned scenario.
# Usage: bench/apps/compare_run.sh HERD_A HERD_B [N] (default 5), e.g. an older build against build/apps/herd.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
a="$1"; b="$2"; n="${3:-5}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
now() { date +%s.%N; }
median() { sort -n | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
printf '| scenario | A [s] | B [s] | B / A |\n|---|---|---|---|\n'
for s in depot-crossing warehouse-aisles smoothers-crossing geb079-corridor fig6b fig9; do
  : >"$tmp/a"; : >"$tmp/b"
  for _ in $(seq 1 "$n"); do
    t0=$(now); "$a" run "$root/data/scenarios/$s.json" -o "$tmp/ra.json" --no-timing 2>/dev/null || true
    t1=$(now); "$b" run "$root/data/scenarios/$s.json" -o "$tmp/rb.json" --no-timing 2>/dev/null || true
    t2=$(now)
    echo "$t1 - $t0" | bc >>"$tmp/a"; echo "$t2 - $t1" | bc >>"$tmp/b"
  done
  ma=$(median <"$tmp/a"); mb=$(median <"$tmp/b")
  printf '| %s | %.3f | %.3f | %.2f |\n' "$s" "$ma" "$mb" "$(echo "$mb / $ma" | bc -l)"
done
