#include "big_alloc.h"

#include <cstdint>
#include <cstdlib>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#define ROMFACE_BIG_MMAP 1
#endif
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace romface::tools {

namespace {

#if ROMFACE_BIG_MMAP
constexpr std::size_t kHuge = std::size_t{2} << 20;

std::size_t round_up(std::size_t bytes) { return (bytes + kHuge - 1) & ~(kHuge - 1); }
#endif

}  // namespace

#if ROMFACE_BIG_MMAP && defined(__GLIBC__)
// The linker's, in an executable; weak, so a shared object linking this (the Python module) gets
// null for them and populate_tool_image does nothing.
extern "C" {
extern const char __executable_start[] __attribute__((weak));  // the first byte of the image
extern char __data_start[] __attribute__((weak));              // the first byte of .data
extern char end[] __attribute__((weak));                       // one past .bss
}
#endif

void populate_tool_image() {
#if ROMFACE_BIG_MMAP && defined(__GLIBC__) && defined(MADV_POPULATE_READ) && \
    defined(MADV_POPULATE_WRITE)
  if (!__executable_start || !__data_start || !end) return;  // not an executable's image
  const std::uintptr_t page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const std::uintptr_t image = reinterpret_cast<std::uintptr_t>(__executable_start) & ~(page - 1);
  const std::uintptr_t data = reinterpret_cast<std::uintptr_t>(__data_start) & ~(page - 1);
  const std::uintptr_t stop = (reinterpret_cast<std::uintptr_t>(end) + page - 1) & ~(page - 1);
  if (data > image) madvise(reinterpret_cast<void*>(image), data - image, MADV_POPULATE_READ);
  if (stop > data) madvise(reinterpret_cast<void*>(data), stop - data, MADV_POPULATE_WRITE);
#endif
}

void tune_tool_heap() {
#if ROMFACE_BIG_MMAP && defined(__GLIBC__) && defined(MADV_HUGEPAGE)
  constexpr int kPad = 64 << 20;
  mallopt(M_ARENA_MAX, 1);
  mallopt(M_MMAP_THRESHOLD, kPad);  // fixed: no dynamic threshold, big blocks use BigAllocator
  mallopt(M_TRIM_THRESHOLD, 2 * kPad);
  mallopt(M_TOP_PAD, kPad);
  // Move the break to a 2 MiB boundary first (malloc supports a foreign sbrk: the old top
  // becomes a free chunk), so that the pad malloc adds next starts on a huge page.
  const std::uintptr_t before = reinterpret_cast<std::uintptr_t>(sbrk(0));
  if (before == std::uintptr_t(-1)) return;
  const std::uintptr_t start = (before + kHuge - 1) & ~(std::uintptr_t{kHuge} - 1);
  if (start > before && sbrk(static_cast<intptr_t>(start - before)) == reinterpret_cast<void*>(-1))
    return;
  // A first chunk of 2 MiB less malloc's 16-byte header grows the heap by itself plus the pad
  // and is kept, never touched: its header and the top chunk's size field written now land in
  // the first huge page, which is thus lost to 4 KiB pages; the advice then covers the rest
  // before any of it is touched. (Advice only: a malloc laid out otherwise just gets fewer
  // huge pages.)
  static void* volatile first_chunk = nullptr;  // volatile: not optimised away
  first_chunk = std::malloc(kHuge - 24);
  const std::uintptr_t after = reinterpret_cast<std::uintptr_t>(sbrk(0));
  const std::uintptr_t stop = after & ~(std::uintptr_t{kHuge} - 1);
  if (first_chunk && after != std::uintptr_t(-1) && stop > start + kHuge)
    madvise(reinterpret_cast<void*>(start + kHuge), stop - start - kHuge, MADV_HUGEPAGE);
#endif
}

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
