// CRC-32 (IEEE 802.3 / zlib: reflected polynomial 0xEDB88320, init and xorout ~0), slicing by 8:
// the checksum of the .take format and of the live stream's packets.
#include <array>
#include <cstdint>
#include <cstring>

#include "romface/romface.h"

namespace {

// table[0] is the classic byte-wise table, table[k] advances k more bytes.
using CrcTables = std::array<std::array<uint32_t, 256>, 8>;
constexpr CrcTables make_crc_tables() {
  CrcTables t{};
  for (uint32_t n = 0; n < 256; ++n) {
    uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][n] = c;
  }
  for (std::size_t k = 1; k < 8; ++k)
    for (std::size_t n = 0; n < 256; ++n) t[k][n] = (t[k - 1][n] >> 8) ^ t[0][t[k - 1][n] & 0xFFu];
  return t;
}
constexpr CrcTables kCrc = make_crc_tables();

uint32_t load_u32(const uint8_t* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

}  // namespace

extern "C" uint32_t romface_crc32(uint32_t crc, const void* data, size_t size) {
  if (!data) return crc;
  const uint8_t* p = static_cast<const uint8_t*>(data);
  uint32_t c = ~crc;
  for (; size >= 8; p += 8, size -= 8) {
    const uint32_t lo = load_u32(p) ^ c, hi = load_u32(p + 4);
    c = kCrc[7][lo & 0xFFu] ^ kCrc[6][(lo >> 8) & 0xFFu] ^ kCrc[5][(lo >> 16) & 0xFFu] ^
        kCrc[4][lo >> 24] ^ kCrc[3][hi & 0xFFu] ^ kCrc[2][(hi >> 8) & 0xFFu] ^
        kCrc[1][(hi >> 16) & 0xFFu] ^ kCrc[0][hi >> 24];
  }
  for (; size > 0; ++p, --size) c = kCrc[0][(c ^ *p) & 0xFFu] ^ (c >> 8);
  return ~c;
}
