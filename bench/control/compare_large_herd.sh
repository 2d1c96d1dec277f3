#!/usr/bin/env bash
# Large-herd and Stroembom step costs of two builds, interleaved (A, B, A, B, ...) so that a busy machine slows
# both alike (docs/large-herds.md, issue 26): the fast path at 1,000 / 10,000 / 100,000 sheep in 2-D and 10,000 in
# 3-D on 1 and 2 threads, the exact path at 1,000, and the Stroembom tick step at N = 1,000.
# Usage: bench/control/compare_large_herd.sh BENCH_DIR_A BENCH_DIR_B [ROUNDS] (default 2); each BENCH_DIR holds
# bench_large_herd and bench_control (e.g. an older build's build/bench/control against this one's).
set -euo pipefail
a="$1"; b="$2"; rounds="${3:-2}"
herd='large_herd_step/n:(1000|10000|100000)/dim:2/exact:0|large_herd_step/n:10000/dim:3/exact:0|large_herd_step/n:1000/dim:2/exact:1/threads:1'
for r in $(seq 1 "$rounds"); do
  for side in A B; do
    dir="$a"; [ "$side" = B ] && dir="$b"
    "$dir/bench_large_herd" --benchmark_filter="$herd" --benchmark_min_time=0.5 2>/dev/null | grep '^large_herd' |
      sed "s/^/$side $r /"
    "$dir/bench_control" --benchmark_filter='StrombomTickStep/1000' --benchmark_min_time=0.5 2>/dev/null |
      grep '^BM_' | sed "s/^/$side $r /"
  done
done
