// Large zero-filled arrays for grid-sized data (distance fields, search state), mapped so that the kernel can back
// them with transparent huge pages: touching one costs one page fault per 2 MB instead of one per 4 KB. On the
// virtual machines herd is measured on a page fault costs tens of microseconds, so a grid's first touch otherwise
// dominates loading and planning. Internal to herd (not installed); used by maps/ and planning/.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>

namespace herd::maps {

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
    void* p = mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    map_ = p;
    length_ = length;
    auto addr = reinterpret_cast<std::uintptr_t>(p);
    if (huge) {
      addr = (addr + kHuge - 1) & ~(kHuge - 1);
#ifdef MADV_HUGEPAGE
      madvise(reinterpret_cast<void*>(addr), rounded, MADV_HUGEPAGE);
#endif
    }
    data_ = reinterpret_cast<T*>(addr);
    size_ = n;
  }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  void release() {
    if (map_ != nullptr) munmap(map_, length_);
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
