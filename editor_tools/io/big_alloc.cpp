#include "big_alloc.h"

#include <cstdint>
#include <cstdlib>

#if defined(__linux__)
#include <sys/mman.h>
#define ROMFACE_BIG_MMAP 1
#endif

namespace romface::tools {

namespace {

#if ROMFACE_BIG_MMAP
constexpr std::size_t kHuge = std::size_t{2} << 20;

std::size_t round_up(std::size_t bytes) { return (bytes + kHuge - 1) & ~(kHuge - 1); }
#endif

}  // namespace

void* big_allocate(std::size_t bytes) {
  if (bytes == 0) bytes = 1;
#if ROMFACE_BIG_MMAP
  if (bytes >= kBigBlockBytes) {
    if (bytes > static_cast<std::size_t>(-1) - 2 * kHuge) throw std::bad_alloc();
    // Over-map by one huge page, then trim to a 2 MiB aligned run of whole huge pages.
    const std::size_t size = round_up(bytes);
    void* raw =
        mmap(nullptr, size + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) throw std::bad_alloc();
    const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(raw);
    const std::uintptr_t aligned = (start + kHuge - 1) & ~(std::uintptr_t{kHuge} - 1);
    if (aligned > start) munmap(raw, aligned - start);
    const std::uintptr_t tail = start + size + kHuge - (aligned + size);
    if (tail > 0) munmap(reinterpret_cast<void*>(aligned + size), tail);
    void* block = reinterpret_cast<void*>(aligned);
#if defined(MADV_HUGEPAGE)
    madvise(block, size, MADV_HUGEPAGE);  // advice only: ordinary pages if refused
#endif
    return block;
  }
#endif
  void* block = std::malloc(bytes);
  if (!block) throw std::bad_alloc();
  return block;
}

void big_free(void* block, std::size_t bytes) {
  if (!block) return;
  if (bytes == 0) bytes = 1;
#if ROMFACE_BIG_MMAP
  if (bytes >= kBigBlockBytes) {
    munmap(block, round_up(bytes));
    return;
  }
#endif
  std::free(block);
}

}  // namespace romface::tools
