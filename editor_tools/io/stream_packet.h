// Live marker streaming: the packets (byte-exact format in docs/stream.md). Encoding and decoding
// only, no sockets (stream_receiver.h has those).
//
// Usage (sender):
//   std::vector<uint8_t> packet;
//   std::string error;
//   if (!stream::encode_names(session, names, 60.0, "mm", packet, &error)) ...  // once a second
//   stream::encode_frame(session, frame_number, timestamp, xyz, names.size(), 0, packet);
// Usage (receiver):
//   stream::Packet p;
//   stream::DecodeStatus s = stream::decode_packet(datagram, size, p);
//   if (s == stream::DecodeStatus::ok && p.type == stream::PacketType::frame)
//     p.frame.copy_markers(out);  // marker_count * 3 floats
//
// Decoding never allocates and never reads outside [data, data + size): views point into the
// datagram, which must outlive them. Encoding into a caller buffer never allocates; the
// std::vector overloads reuse the vector's capacity. Every function is reentrant.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace romface::tools::stream {

// "RFST": every packet starts with these 4 bytes.
inline constexpr uint8_t kMagic[4] = {0x52, 0x46, 0x53, 0x54};
inline constexpr uint16_t kVersion = 1;
inline constexpr std::size_t kHeaderSize = 16;      // magic, version, type, session, packet_size
inline constexpr std::size_t kCrcSize = 4;          // CRC-32 trailer
inline constexpr std::size_t kNamesFixedSize = 40;  // header + count, names_size, rate, units
inline constexpr std::size_t kFrameFixedSize = 40;  // header + count, flags, number, timestamp
// Largest packet: the IPv4 UDP payload limit. Frames of up to kMtuMarkerCount markers fit in
// kMtuPacketSize bytes (one Ethernet datagram, no IP fragmentation).
inline constexpr std::size_t kMaxPacketSize = 65507;
inline constexpr std::size_t kMtuPacketSize = 1400;
inline constexpr std::size_t kMaxMarkers = 4096;
inline constexpr std::size_t kMaxNameLength = 255;  // bytes, NUL excluded
// The highest nominal rate a NAMES packet may give (no capture runs near 1 MHz; the rate becomes
// a take's, a C3D's float, periods and counts).
inline constexpr double kMaxRateHz = 1e6;

// FRAME flags. Bit 0 mirrors ROMFACE_FRAME_CLEANED; every other bit must be 0.
inline constexpr uint32_t kFrameCleaned = 1u << 0;

enum class PacketType : uint16_t { names = 1, frame = 2 };

enum class DecodeStatus {
  ok,
  not_stream,   // fewer than 4 bytes, or the magic does not match (not one of our packets)
  truncated,    // shorter than its header or than the packet_size its header gives
  bad_version,  // version other than kVersion
  bad_type,     // unknown packet type
  bad_size,     // packet_size field impossible, or the datagram is longer than packet_size
  bad_crc,      // the CRC-32 trailer does not match
  bad_count,    // marker count 0, above kMaxMarkers, or disagreeing with packet_size
  bad_names,    // name block not exactly marker_count non-empty NUL-terminated names (<= 255)
  bad_units,    // units field without a terminating NUL
  bad_flags,    // a reserved flag bit set
  bad_value,    // timestamp not finite, rate not finite or outside [0, kMaxRateHz]
};

// Short English text for a status ("bad CRC-32"). Never NULL.
const char* decode_status_text(DecodeStatus status);

// Receiver counters are per class of failure: truncated, bad_crc, or malformed (everything else).
enum class FailureClass { none, truncated, bad_crc, malformed };
FailureClass failure_class(DecodeStatus status);

struct NamesView {
  uint32_t session = 0;
  uint32_t marker_count = 0;
  double rate_hz = 0.0;         // nominal FRAME rate of the stream (Hz), 0 if unknown
  char units[8] = {};           // "mm", "cm", "m" or "" (NUL-terminated)
  const char* names = nullptr;  // marker_count NUL-terminated names back to back
  std::size_t names_size = 0;   // bytes of that block

  // The names, in stream order. Returns bad_names (and leaves `out` with what was split) if two
  // names are equal. `out` keeps its capacity between calls.
  DecodeStatus split_names(std::vector<std::string_view>& out) const;
};

struct FrameView {
  uint32_t session = 0;
  uint32_t marker_count = 0;
  uint32_t flags = 0;
  uint64_t frame_number = 0;
  double timestamp = 0.0;        // capture time, seconds
  const uint8_t* xyz = nullptr;  // marker_count * 3 little-endian f32

  // Coordinate `i` (0 <= i < marker_count * 3), bits as sent (NaN = occluded).
  float coordinate(std::size_t i) const;
  // Writes marker_count * 3 floats.
  void copy_markers(float* out) const;
};

struct Packet {
  PacketType type = PacketType::names;
  NamesView names;  // valid when type == names
  FrameView frame;  // valid when type == frame
};

// Decode and check one datagram: header, size, CRC, then the body. Checks in this order: magic,
// header length, version, packet_size, datagram length, CRC, type, body. On failure `out` is
// unspecified. Name uniqueness is left to NamesView::split_names (it needs scratch memory).
DecodeStatus decode_packet(const void* data, std::size_t size, Packet& out);

// CRC-32 (zlib, IEEE 802.3: reflected 0xEDB88320, init and final xor 0xFFFFFFFF).
uint32_t crc32(const void* data, std::size_t size);

// Byte sizes of packets; 0 when the count is 0 or above kMaxMarkers.
std::size_t frame_packet_size(std::size_t marker_count);
// 0 when the names cannot be encoded (see encode_names).
std::size_t names_packet_size(const std::vector<std::string>& names);

// NAMES packet into `out` (capacity bytes). Returns the bytes written, or 0 with `error` (may be
// NULL) naming the culprit: no names, more than kMaxMarkers, an empty, over-long, duplicate or
// NUL-containing name, units longer than 7 bytes, a rate that is not within 0 to kMaxRateHz, a
// packet above kMaxPacketSize, or a buffer too small.
std::size_t encode_names(uint32_t session, const std::vector<std::string>& names, double rate_hz,
                         std::string_view units, uint8_t* out, std::size_t capacity,
                         std::string* error = nullptr);
bool encode_names(uint32_t session, const std::vector<std::string>& names, double rate_hz,
                  std::string_view units, std::vector<uint8_t>& out, std::string* error = nullptr);

// FRAME packet: `xyz` holds marker_count * 3 floats (NaN = occluded). Returns the bytes written,
// or 0 if marker_count is 0 or above kMaxMarkers or capacity is too small. Values are written as
// they are (the timestamp too; receivers reject a non-finite one).
std::size_t encode_frame(uint32_t session, uint64_t frame_number, double timestamp,
                         const float* xyz, std::size_t marker_count, uint32_t flags, uint8_t* out,
                         std::size_t capacity);
bool encode_frame(uint32_t session, uint64_t frame_number, double timestamp, const float* xyz,
                  std::size_t marker_count, uint32_t flags, std::vector<uint8_t>& out);

// Recomputes the CRC trailer of a packet held in `packet` (tests use it to forge packets that
// are well-formed apart from one field). `size` >= kHeaderSize + kCrcSize.
void reseal(uint8_t* packet, std::size_t size);

}  // namespace romface::tools::stream
