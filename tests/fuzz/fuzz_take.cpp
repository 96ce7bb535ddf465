// libFuzzer entry for the .take loader (docs/take-format.md). Every input is loaded as is, and
// again with its CRC patched so that mutations get past the checksum to the checks behind it.
// A take that loads must sample without faults and survive save -> load -> save unchanged.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "romface/romface.h"

namespace {

uint32_t crc32(const uint8_t* p, size_t n) {
  static uint32_t table[256];
  if (table[1] == 0)
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      table[i] = c;
    }
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

void check(bool ok) {
  if (!ok) std::abort();
}

void exercise(const romface_take* take) {
  const size_t markers = romface_take_marker_count(take);
  const size_t frames = romface_take_frame_count(take);
  check(markers > 0 && frames > 0);
  for (size_t m = 0; m < markers; ++m) {
    const char* name = romface_take_marker_name(take, m);
    check(name && *name && romface_take_marker_index(take, name) == static_cast<int32_t>(m));
  }
  std::vector<float> out(markers * 3);
  const double first = romface_take_frame_time(take, 0);
  const double last = romface_take_frame_time(take, frames - 1);
  const double times[] = {-1e300, first, 0.5 * first + 0.5 * last, last, 1e300,
                          romface_take_frame_time(take, frames / 2)};
  for (double t : times) check(romface_take_sample(take, t, out.data(), markers) == ROMFACE_OK);
  std::vector<int32_t> remap(markers + 1);
  for (size_t i = 0; i < remap.size(); ++i)
    remap[i] = static_cast<int32_t>(markers - 1 - (i % markers)) - (i == markers ? 1 : 0);
  std::vector<float> remapped(remap.size() * 3);
  check(romface_take_sample_remapped(take, first, remap.data(), remapped.data(), remap.size()) ==
        ROMFACE_OK);

  // save -> load -> save is a fixed point.
  size_t size = 0;
  check(romface_take_save_memory(take, nullptr, 0, &size) == ROMFACE_OK);
  std::vector<uint8_t> saved(size);
  check(romface_take_save_memory(take, saved.data(), size, &size) == ROMFACE_OK);
  romface_take* again = nullptr;
  romface_error error;
  check(romface_take_load_memory(saved.data(), saved.size(), nullptr, &again, &error) ==
        ROMFACE_OK);
  std::vector<uint8_t> resaved(size);
  check(romface_take_save_memory(again, resaved.data(), size, &size) == ROMFACE_OK);
  check(resaved == saved);
  romface_take_destroy(again);
}

void load(const uint8_t* data, size_t size) {
  romface_take* take = nullptr;
  romface_error error;
  const romface_result result = romface_take_load_memory(data, size, nullptr, &take, &error);
  check((result == ROMFACE_OK) == (take != nullptr));
  check(result == error.code);
  check(std::memchr(error.message, 0, sizeof error.message) != nullptr);
  if (take) exercise(take);
  romface_take_destroy(take);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  load(data, size);
  // With a valid checksum: the END chunk is the last 16 bytes; its CRC covers all before it.
  if (size >= 40 && size % 8 == 0 && std::memcmp(data + size - 16, "END ", 4) == 0) {
    std::vector<uint8_t> patched(data, data + size);
    const uint32_t crc = crc32(patched.data(), size - 8);
    for (int i = 0; i < 4; ++i) patched[size - 8 + i] = static_cast<uint8_t>(crc >> (8 * i));
    load(patched.data(), patched.size());
  }
  return 0;
}
