// libFuzzer target: romface's UDP stream packets (editor_tools/io/stream_packet.h, docs/stream.md)
// and the receiver's handling of a datagram sequence (stream_receiver.h). The input is read two
// ways:
//  1. as one datagram, decoded as it is and again with its CRC trailer recomputed (so mutations
//     get past the checksum to the body checks): a packet that decodes must re-encode to the
//     same bytes (names: when they split; frames: always), and its views stay inside it;
//  2. as datagrams of [uint16 length][bytes] given in turn to a StreamReceiver (with a marker
//     order set when byte 0 is odd): its counters add up, and its markers are finite or NaN.
// Seeds: stream_seeds writes NAMES, FRAME and sequences of both (see CMakeLists.txt).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_datagrams.h"
#include "stream_packet.h"
#include "stream_receiver.h"

namespace stream = romface::tools::stream;

namespace {

void check_at(bool ok, int line) {
  if (ok) return;
  std::fprintf(stderr, "fuzz_stream: check failed at line %d\n", line);
  std::abort();
}
#define check(ok) check_at((ok), __LINE__)

bool inside(const void* p, std::size_t n, const std::vector<uint8_t>& buffer) {
  const uint8_t* q = static_cast<const uint8_t*>(p);
  return q >= buffer.data() && q + n <= buffer.data() + buffer.size();
}

void check_names(const stream::NamesView& names, const std::vector<uint8_t>& datagram) {
  check(names.marker_count > 0 && names.marker_count <= stream::kMaxMarkers);
  check(inside(names.names, names.names_size, datagram));
  check(std::memchr(names.units, 0, sizeof names.units) != nullptr);
  check(std::isfinite(names.rate_hz) && names.rate_hz >= 0.0);
  std::vector<std::string_view> split;
  if (names.split_names(split) != stream::DecodeStatus::ok) return;
  check(split.size() == names.marker_count);
  std::vector<std::string> copies(split.begin(), split.end());
  std::vector<uint8_t> again;
  check(stream::encode_names(names.session, copies, names.rate_hz, names.units, again));
  // The decoder ignores what follows the units' NUL; the encoder pads with zeros.
  std::vector<uint8_t> padded(datagram);
  const std::size_t units_length = std::strlen(names.units);
  std::memset(padded.data() + 32 + units_length, 0, 8 - units_length);
  stream::reseal(padded.data(), padded.size());
  check(again == padded);
}

void check_frame(const stream::FrameView& frame, const std::vector<uint8_t>& datagram) {
  check(frame.marker_count > 0 && frame.marker_count <= stream::kMaxMarkers);
  check(inside(frame.xyz, std::size_t(frame.marker_count) * 12, datagram));
  check(std::isfinite(frame.timestamp));
  check((frame.flags & ~stream::kFrameCleaned) == 0);
  std::vector<float> xyz(std::size_t(frame.marker_count) * 3);
  frame.copy_markers(xyz.data());
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    const float c = frame.coordinate(i);
    check(std::memcmp(&c, &xyz[i], sizeof c) == 0);
  }
  std::vector<uint8_t> again;
  check(stream::encode_frame(frame.session, frame.frame_number, frame.timestamp, xyz.data(),
                             frame.marker_count, frame.flags, again));
  check(again == datagram);
}

// One datagram, in an exact-size heap copy so AddressSanitizer sees any read past its end.
void decode_one(const uint8_t* data, std::size_t size) {
  const std::vector<uint8_t> datagram(data, data + size);
  stream::Packet packet;
  const stream::DecodeStatus status =
      stream::decode_packet(datagram.data(), datagram.size(), packet);
  check(stream::decode_status_text(status) != nullptr);
  check((stream::failure_class(status) == stream::FailureClass::none) ==
        (status == stream::DecodeStatus::ok));
  if (status != stream::DecodeStatus::ok) return;
  if (packet.type == stream::PacketType::names) check_names(packet.names, datagram);
  else check_frame(packet.frame, datagram);
}

void receive_sequence(const uint8_t* data, std::size_t size) {
  romface::tools::StreamReceiver receiver;
  if (data[0] & 1) receiver.set_marker_order({"A", "B", "C", "D"});
  const auto start = romface::tools::StreamReceiver::Clock::now();
  std::size_t datagrams = 0;
  const std::size_t count = romface::fuzz::for_each_datagram(
      data, size, 1, [&](std::vector<uint8_t>& datagram, uint16_t length) {
        if (datagram.size() >= stream::kHeaderSize + stream::kCrcSize && (length & 0x8000u))
          stream::reseal(datagram.data(), datagram.size());  // past the CRC, to the body checks
        receiver.process_datagram(datagram.data(), datagram.size(),
                                  start + std::chrono::milliseconds(datagrams));
        ++datagrams;
      });
  check(count == datagrams);
  const romface::tools::StreamCounters& c = receiver.counters();
  check(c.received == datagrams);
  check(c.names + c.accepted + c.duplicates + c.reordered + c.malformed + c.truncated + c.bad_crc +
            c.wrong_session ==
        c.received);
  check(receiver.latest().markers.size() == receiver.marker_count() * 3);
  for (float v : receiver.latest().markers) check(!std::isinf(v));
  const auto later = start + std::chrono::seconds(10);
  const float* solve = receiver.markers_for_solve(later);
  check(receiver.marker_count() == 0 || solve != nullptr);
  for (std::size_t i = 0; solve && i < receiver.marker_count() * 3; ++i)
    check(std::isnan(solve[i]));
  check(!receiver.status_line(later).empty());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  decode_one(data, size);
  if (size >= stream::kHeaderSize + stream::kCrcSize) {
    std::vector<uint8_t> sealed(data, data + size);
    stream::reseal(sealed.data(), sealed.size());
    decode_one(sealed.data(), sealed.size());
  }
  if (size >= 1) receive_sequence(data, size);
  return 0;
}
