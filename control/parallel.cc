#include "herd/control/parallel.h"

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "herd/control/params.h"

namespace herd::control {
namespace {

//! Workers kept alive across calls (one pool per calling thread, so concurrent simulations never share one).
//! A call publishes a job and a generation number; worker w runs chunk w + 1 of it, the caller chunk 0.
class Pool {
 public:
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& th : workers_) th.join();
  }
  void run(std::size_t n, std::size_t t, const std::function<void(std::size_t, std::size_t)>& fn) {
    grow(t - 1);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fn_ = &fn;
      n_ = n;
      chunks_ = t;
      pending_ = t - 1;
      ++generation_;
    }
    wake_.notify_all();
    std::exception_ptr error;
    try {
      fn(0, n / t);
    } catch (...) {  // the workers still use fn: wait for them before passing it on
      error = std::current_exception();
    }
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
    if (error) std::rethrow_exception(error);
  }

 private:
  void grow(std::size_t count) {
    while (workers_.size() < count) {
      const std::size_t w = workers_.size();
      workers_.emplace_back([this, w] { loop(w); });
    }
  }
  void loop(std::size_t w) {
    std::size_t seen = 0;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      const std::size_t c = w + 1, n = n_, t = chunks_;
      if (c >= t) continue;  // this call needs fewer threads than the pool has
      const auto* fn = fn_;
      lock.unlock();
      (*fn)(c * n / t, (c + 1) * n / t);
      lock.lock();
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> workers_;
  const std::function<void(std::size_t, std::size_t)>* fn_{nullptr};
  std::size_t n_{0}, chunks_{1}, pending_{0}, generation_{0};
  bool stop_{false};
};

}  // namespace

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
  thread_local Pool pool;  // started on first use, kept for the calling thread's lifetime
  pool.run(n, t, fn);
}

}  // namespace herd::control
