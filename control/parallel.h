// Per-sheep work split over threads with a fixed partition: every item is computed by the same code whatever
// the thread count, so results do not depend on it (docs/large-herds.md).
#pragma once

#include <cstddef>
#include <functional>

namespace herd::control {

//! Threads for a herd of n: `requested` when > 0, else all cores for n >= kParallelHerd and 1 below.
int resolve_threads(int requested, std::size_t n);
//! Calls fn(begin, end) on `threads` contiguous chunks of [0, n) (chunk 0 on the calling thread) and waits.
//! Chunk c > 0 runs on worker c of the calling thread's pool, started on first use and kept alive across calls.
void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t, std::size_t)>& fn);

}  // namespace herd::control
