#include "herd/control/parallel.h"

#include <algorithm>
#include <thread>
#include <vector>

#include "herd/control/params.h"

namespace herd::control {

int resolve_threads(int requested, std::size_t n) {
  if (requested > 0) return requested;
  if (n < kParallelHerd) return 1;
  return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, static_cast<unsigned>(kMaxThreads)));
}

void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t, std::size_t)>& fn) {
  const std::size_t t = std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(threads), n));
  if (t == 1) {
    fn(0, n);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(t - 1);
  for (std::size_t c = 1; c < t; ++c) pool.emplace_back([&fn, c, n, t] { fn(c * n / t, (c + 1) * n / t); });
  fn(0, n / t);
  for (auto& th : pool) th.join();
}

}  // namespace herd::control
