// Allocation of big take-sized buffers (positions, I/O buffers, per-axis scratch).
//
// Every new 4 KiB page costs a page fault on first touch; on a virtual machine one fault can
// cost 5-10 us, so a 6 MB take spends more time faulting its positions in (~1,500 faults,
// ~18 ms measured) than parsing them (~8 ms). BigAllocator maps blocks of >= 1 MiB directly
// with 2 MiB alignment and asks for transparent huge pages (madvise MADV_HUGEPAGE): the same
// 6 MB then faults in with 3 faults (~0.7 ms measured). Smaller blocks come from malloc. Where
// the kernel has no huge pages (THP "never", other systems) it degrades to ordinary pages.
//
// Usage:
//   BigVector<double> positions;           // std::vector with BigAllocator
//   positions.reserve(frames * columns);   // one mapping, huge-page backed
//
// Unlike std::vector's default, resize(n) leaves new trivial elements uninitialised.
// Stateless: any two BigAllocators compare equal. Threading: reentrant (mmap/munmap/malloc).
#pragma once

#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace romface::tools {

// Raw blocks: big_allocate(bytes) never returns NULL (throws std::bad_alloc); big_free needs
// the same byte count.
void* big_allocate(std::size_t bytes);
void big_free(void* block, std::size_t bytes);

// For a short-lived tool process (the romface CLI calls it first thing in main): the heap that
// malloc carves ordinary vectors from is grown once by 64 MiB and given huge pages, and every
// thread allocates from it (glibc: one arena, a fixed 64 MiB mmap threshold, no trimming). A
// profile of a 6.4 MB take otherwise takes ~260 page faults on fresh 4 KiB heap pages, 5-20 us
// each on a virtual machine. The pad is address space: memory is only used where touched.
// No effect other than speed, and none outside glibc on Linux. Not for a library's host.
void tune_tool_heap();

// Also for the tool process, first thing: maps the executable's code and constants (and writes
// its data pages) in one call each (MADV_POPULATE_READ/WRITE, Linux >= 5.14) instead of ~80
// page faults spread over the run (a 5.9 MB static tool: one fault per 64 KiB of code touched).
// Advice only: nothing changes where the kernel refuses it.
void populate_tool_image();

// Blocks from this size up are mapped with huge pages.
constexpr std::size_t kBigBlockBytes = std::size_t{1} << 20;

template <typename T>
struct BigAllocator {
  using value_type = T;

  BigAllocator() noexcept = default;
  template <typename U>
  BigAllocator(const BigAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_alloc();
    return static_cast<T*>(big_allocate(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { big_free(p, n * sizeof(T)); }

  // resize(n) default-initialises (like new T[n]: doubles are left unset, no memset); a take's
  // arrays are written whole right after, by the thread that parses them. resize(n, value) and
  // assign() fill as usual.
  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible<U>::value) {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }

  template <typename U>
  bool operator==(const BigAllocator<U>&) const noexcept {
    return true;
  }
  template <typename U>
  bool operator!=(const BigAllocator<U>&) const noexcept {
    return false;
  }
};

template <typename T>
using BigVector = std::vector<T, BigAllocator<T>>;

}  // namespace romface::tools
