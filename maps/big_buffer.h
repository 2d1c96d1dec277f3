// Large zero-filled arrays for grid-sized data (distance fields, search state), mapped so that the kernel can back
// them with transparent huge pages: touching one costs one page fault per 2 MB instead of one per 4 KB. On the
// virtual machines herd is measured on a page fault costs tens of microseconds, so a grid's first touch otherwise
// dominates loading and planning. Internal to herd (not installed); used by maps/ and planning/.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <new>
#include <type_traits>
#include <utility>

namespace herd::maps {

namespace detail {

//! Mappings released by BigBuffers, kept for reuse (up to 128 MB): memory the process has touched once is
//! cheap to touch again, a fresh mapping is not. Thread-safe.
class MappingPool {
 public:
  static MappingPool& instance() {
    static MappingPool* pool = new MappingPool();  // never destroyed: buffers may be released during exit
    return *pool;
  }
  //! A kept mapping of at least `length` bytes (the smallest), or {nullptr, 0}.
  std::pair<void*, std::size_t> take(std::size_t length) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::size_t best = kSlots;
    for (std::size_t i = 0; i < kSlots; ++i)
      if (slots_[i].first != nullptr && slots_[i].second >= length &&
          (best == kSlots || slots_[i].second < slots_[best].second))
        best = i;
    if (best == kSlots) return {nullptr, 0};
    const auto m = slots_[best];
    slots_[best] = {nullptr, 0};
    kept_ -= m.second;
    return m;
  }
  //! Keeps the mapping if there is room, else unmaps it.
  void give(void* map, std::size_t length) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (kept_ + length <= kMaxKept) {
        for (auto& s : slots_)
          if (s.first == nullptr) {
            s = {map, length};
            kept_ += length;
            return;
          }
      }
    }
    munmap(map, length);
  }

 private:
  static constexpr std::size_t kSlots = 8;
  static constexpr std::size_t kMaxKept = std::size_t{128} << 20;
  std::mutex mutex_;
  std::pair<void*, std::size_t> slots_[kSlots]{};
  std::size_t kept_{0};
};

}  // namespace detail

//! n elements of T, all bits zero until written (T must accept that: integers, floats, plain structs). Pages are
//! mapped on first touch, so parts never reached cost nothing.
template <typename T>
class BigBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "BigBuffer holds plain data");

 public:
  BigBuffer() = default;
  explicit BigBuffer(std::size_t n) { allocate(n); }
  ~BigBuffer() { release(); }
  BigBuffer(BigBuffer&& o) noexcept { swap(o); }
  BigBuffer& operator=(BigBuffer&& o) noexcept {
    if (this != &o) {
      release();
      swap(o);
    }
    return *this;
  }
  BigBuffer(const BigBuffer&) = delete;
  BigBuffer& operator=(const BigBuffer&) = delete;

  //! Replaces the contents by n zeroed elements.
  void allocate(std::size_t n) {
    release();
    if (n == 0) return;
    constexpr std::size_t kHuge = std::size_t{2} << 20;
    const std::size_t bytes = n * sizeof(T);
    // Small arrays gain nothing from huge pages; large ones are placed on a 2 MB boundary inside a slightly
    // larger mapping so that every 2 MB stretch of them can be one huge page.
    const bool huge = bytes >= kHuge / 2;
    const std::size_t rounded = (bytes + kHuge - 1) & ~(kHuge - 1);
    const std::size_t length = huge ? rounded + kHuge : bytes;
    auto [p, kept] = detail::MappingPool::instance().take(length);
    const bool reused = p != nullptr;
    if (!reused) {
      p = mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (p == MAP_FAILED) throw std::bad_alloc();
      kept = length;
    }
    map_ = p;
    length_ = kept;
    auto addr = reinterpret_cast<std::uintptr_t>(p);
    if (huge) {
      addr = (addr + kHuge - 1) & ~(kHuge - 1);
#ifdef MADV_HUGEPAGE
      madvise(reinterpret_cast<void*>(addr), rounded, MADV_HUGEPAGE);
#endif
    }
    data_ = reinterpret_cast<T*>(addr);
    size_ = n;
    if (reused) std::memset(static_cast<void*>(data_), 0, bytes);
  }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  void release() {
    if (map_ != nullptr) detail::MappingPool::instance().give(map_, length_);
    map_ = nullptr;
    length_ = 0;
    data_ = nullptr;
    size_ = 0;
  }
  void swap(BigBuffer& o) noexcept {
    std::swap(map_, o.map_);
    std::swap(length_, o.length_);
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
  }

  void* map_{nullptr};
  std::size_t length_{0};
  T* data_{nullptr};
  std::size_t size_{0};
};

}  // namespace herd::maps
