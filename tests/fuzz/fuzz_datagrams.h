// What the fuzz targets of the live receivers (fuzz_stream, fuzz_natnet) share: reading an
// input's bytes as a sequence of datagrams, [uint16 length in host order][length bytes] ...,
// the last one cut short where the input ends.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace romface::fuzz {

// Calls visit(datagram, length) for each datagram of data[at, size), in order: `datagram` is an
// exact-size heap copy (so AddressSanitizer sees a read past its end; the callee may change it)
// and `length` the prefix as written, which may claim more than the input holds. Returns the
// number of datagrams.
template <typename Visit>
std::size_t for_each_datagram(const std::uint8_t* data, std::size_t size, std::size_t at,
                              Visit&& visit) {
  std::size_t count = 0;
  while (at + 2 <= size) {
    std::uint16_t length = 0;
    std::memcpy(&length, data + at, 2);
    at += 2;
    const std::size_t n = length <= size - at ? length : size - at;
    std::vector<std::uint8_t> datagram(data + at, data + at + n);
    visit(datagram, length);
    ++count;
    at += n;
  }
  return count;
}

}  // namespace romface::fuzz
