#include "herd/control/parallel.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "herd/control/params.h"

namespace herd::control {

// How long a worker, and the caller waiting for the workers, poll before they sleep on the condition variable:
// waking a sleeping thread costs tens of microseconds (more on a virtual machine), the gaps between one step's
// parallel calls are shorter than this, and a pool left idle longer costs no CPU.
constexpr auto kSpin = std::chrono::microseconds(200);

void spin_pause(int k) {
  if ((k & 63) == 63) {
    std::this_thread::yield();
  } else {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#else
    std::this_thread::yield();
#endif
  }
}

// Polls ready() until it holds or kSpin has passed; whether it held. Between polls spin_pause; every 64th poll
// also reads the clock.
template <class Ready>
bool spin_until(Ready ready) {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  for (int k = 0;; ++k) {
    if (ready()) return true;
    if ((k & 63) == 63 && std::chrono::steady_clock::now() >= until) return false;
    spin_pause(k);
  }
}

//! A call publishes a job and a generation number; worker w runs chunk w + 1 of it, the caller chunk 0. Workers poll
//! for the next generation for kSpin before they sleep; the caller polls for their end likewise.
class ThreadPool::Impl {
 public:
  ~Impl() {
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
      pending_.store(t - 1, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    std::exception_ptr error;
    try {
      fn(0, n / t);
    } catch (...) {  // the workers still use fn: wait for them before passing it on
      error = std::current_exception();
    }
    if (!spin_until([this] { return pending_.load(std::memory_order_acquire) == 0; })) {
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [this] { return pending_.load(std::memory_order_acquire) == 0; });
    }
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
    for (;;) {
      spin_until([&] { return generation_.load(std::memory_order_acquire) != seen; });
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_.load(std::memory_order_relaxed) != seen; });
      if (stop_) return;
      seen = generation_.load(std::memory_order_relaxed);
      const std::size_t c = w + 1, n = n_, t = chunks_;
      if (c >= t) continue;  // this call needs fewer threads than the pool has
      const auto* fn = fn_;
      lock.unlock();
      (*fn)(c * n / t, (c + 1) * n / t);
      if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
        std::lock_guard<std::mutex> done(mutex_);  // the caller tests pending_ under the lock before it sleeps
        done_.notify_one();
      }
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> workers_;
  const std::function<void(std::size_t, std::size_t)>* fn_{nullptr};  // guarded by mutex_
  std::size_t n_{0}, chunks_{1};                                        // guarded by mutex_
  std::atomic<std::size_t> pending_{0}, generation_{0};
  bool stop_{false};  // guarded by mutex_

 public:
  std::size_t workers() const { return workers_.size(); }
};

ThreadPool::ThreadPool() = default;
ThreadPool::~ThreadPool() = default;
ThreadPool::ThreadPool(ThreadPool&&) noexcept = default;
ThreadPool& ThreadPool::operator=(ThreadPool&&) noexcept = default;
std::size_t ThreadPool::workers() const { return impl_ ? impl_->workers() : 0; }

int resolve_threads(int requested, std::size_t n) {
  if (requested > 0) return requested;
  if (n < kParallelHerd) return 1;
  return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, static_cast<unsigned>(kMaxThreads)));
}

std::size_t chunk_count(std::size_t n, int threads) {
  return std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), n));
}

std::size_t chunk_index(std::size_t begin, std::size_t n, int threads) {
  // Chunk c starts at floor(c n / t) with t <= n, so c = ceil(begin t / n).
  const std::size_t t = chunk_count(n, threads);
  return n == 0 ? 0 : (begin * t + n - 1) / n;
}

void parallel_for(ThreadPool& pool, std::size_t n, int threads,
                  const std::function<void(std::size_t, std::size_t)>& fn) {
  const std::size_t t = chunk_count(n, threads);
  if (t == 1) {
    fn(0, n);
    return;
  }
  if (!pool.impl_) pool.impl_ = std::make_unique<ThreadPool::Impl>();  // started on first use
  pool.impl_->run(n, t, fn);
}

}  // namespace herd::control
