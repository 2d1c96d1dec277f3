// Per-sheep work split over threads with a fixed partition: every item is computed by the same code whatever
// the thread count, so results do not depend on it (docs/large-herds.md).
#pragma once

#include <cstddef>
#include <functional>
#include <memory>

namespace herd::control {

//! Worker threads kept alive across calls, started on first use. Each Workspace owns one (one per simulation:
//! concurrent simulations never share workers); one pool serves one calling thread at a time.
class ThreadPool {
 public:
  ThreadPool();
  ~ThreadPool();
  ThreadPool(ThreadPool&&) noexcept;
  ThreadPool& operator=(ThreadPool&&) noexcept;
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;
  //! Workers started so far.
  std::size_t workers() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
  friend void parallel_for(ThreadPool&, std::size_t, int, const std::function<void(std::size_t, std::size_t)>&);
};

//! Between polls k = 0, 1, ... of a thread spinning on a flag: the core is told it spins (a pause, no system call:
//! a yield costs about a microsecond on a virtual machine), and every 64th poll yields, so that a thread waiting on
//! a busy machine still lets the others run.
void spin_pause(int k);
//! Threads for a herd of n: `requested` when > 0, else all cores for n >= kParallelHerd and 1 below.
int resolve_threads(int requested, std::size_t n);
//! Calls fn(begin, end) on `threads` contiguous chunks of [0, n) (chunk 0 on the calling thread) and waits.
//! Chunk c > 0 runs on worker c of `pool` (started on first use, kept alive across calls).
void parallel_for(ThreadPool& pool, std::size_t n, int threads,
                  const std::function<void(std::size_t, std::size_t)>& fn);
//! The chunks parallel_for makes of n items on `threads` threads (1 .. n, at least 1).
std::size_t chunk_count(std::size_t n, int threads);
//! The chunk of parallel_for(n, threads) that starts at `begin` (0 .. chunk_count - 1): per-chunk buffers.
std::size_t chunk_index(std::size_t begin, std::size_t n, int threads);

}  // namespace herd::control
