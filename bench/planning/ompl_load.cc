// What the first route of a process pays to load OMPL: wall time [ms] of the first ompl_backend() call (dlopen of
// libherd_ompl.so and libompl with Debian's BIND_NOW relocations). One load per process, so the script below runs
// it many times:  for i in $(seq 20); do build/bench/planning/ompl_load; done | sort -n | sed -n 10p
#include <chrono>
#include <cstdio>

#include "planning/internal/ompl_backend.h"

int main() {
  const auto t0 = std::chrono::steady_clock::now();
  const auto& backend = herd::planning::internal::ompl_backend();
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%.3f %zu\n", ms, backend.planners().size());
  return 0;
}
