// Stream packet encoding and decoding (docs/stream.md). Explicit little-endian byte access, so
// the code is the same on every host and never reads unaligned words.
#include "stream_packet.h"

#include "romface/romface.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "little_endian.h"

namespace romface::tools::stream {
namespace {

// Field offsets shared by both packet types (docs/stream.md, "Header").
constexpr std::size_t kOffsetVersion = 4;
constexpr std::size_t kOffsetType = 6;
constexpr std::size_t kOffsetSession = 8;
constexpr std::size_t kOffsetPacketSize = 12;
constexpr std::size_t kOffsetCount = 16;

using little_endian::load_f32;
using little_endian::load_f64;
using little_endian::load_u16;
using little_endian::load_u32;
using little_endian::load_u64;
using little_endian::store_f32;
using little_endian::store_f64;
using little_endian::store_u16;
using little_endian::store_u32;
using little_endian::store_u64;

void store_header(uint8_t* p, PacketType type, uint32_t session, std::size_t packet_size) {
  std::memcpy(p, kMagic, 4);
  store_u16(p + kOffsetVersion, kVersion);
  store_u16(p + kOffsetType, uint16_t(type));
  store_u32(p + kOffsetSession, session);
  store_u32(p + kOffsetPacketSize, uint32_t(packet_size));
}

void set_error(std::string* error, std::string message) {
  if (error) *error = std::move(message);
}

DecodeStatus decode_names(const uint8_t* p, std::size_t size, NamesView& out) {
  if (size < kNamesFixedSize + kCrcSize) return DecodeStatus::bad_size;
  out.session = load_u32(p + kOffsetSession);
  out.marker_count = load_u32(p + kOffsetCount);
  const uint32_t names_size = load_u32(p + 20);
  out.rate_hz = load_f64(p + 24);
  std::memcpy(out.units, p + 32, 8);
  if (out.marker_count == 0 || out.marker_count > kMaxMarkers) return DecodeStatus::bad_count;
  if (std::size_t(names_size) != size - kNamesFixedSize - kCrcSize) return DecodeStatus::bad_size;
  if (std::memchr(out.units, 0, 8) == nullptr) return DecodeStatus::bad_units;
  if (!(out.rate_hz >= 0.0 && out.rate_hz <= kMaxRateHz)) return DecodeStatus::bad_value;
  out.names = reinterpret_cast<const char*>(p + kNamesFixedSize);
  out.names_size = names_size;
  // Exactly marker_count non-empty names, each NUL-terminated, filling the block.
  std::size_t at = 0;
  for (uint32_t m = 0; m < out.marker_count; ++m) {
    const void* nul = at < names_size ? std::memchr(out.names + at, 0, names_size - at) : nullptr;
    if (!nul) return DecodeStatus::bad_names;
    const std::size_t length = std::size_t(static_cast<const char*>(nul) - (out.names + at));
    if (length == 0 || length > kMaxNameLength) return DecodeStatus::bad_names;
    at += length + 1;
  }
  if (at != names_size) return DecodeStatus::bad_names;
  return DecodeStatus::ok;
}

DecodeStatus decode_frame(const uint8_t* p, std::size_t size, FrameView& out) {
  if (size < kFrameFixedSize + kCrcSize) return DecodeStatus::bad_size;
  out.session = load_u32(p + kOffsetSession);
  out.marker_count = load_u32(p + kOffsetCount);
  out.flags = load_u32(p + 20);
  out.frame_number = load_u64(p + 24);
  out.timestamp = load_f64(p + 32);
  out.xyz = p + kFrameFixedSize;
  if (out.marker_count == 0 || out.marker_count > kMaxMarkers) return DecodeStatus::bad_count;
  if (frame_packet_size(out.marker_count) != size) return DecodeStatus::bad_count;
  if ((out.flags & ~kFrameCleaned) != 0) return DecodeStatus::bad_flags;
  if (!std::isfinite(out.timestamp)) return DecodeStatus::bad_value;
  return DecodeStatus::ok;
}

}  // namespace

const char* decode_status_text(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::ok:
      return "ok";
    case DecodeStatus::not_stream:
      return "not a romface stream packet (bad magic)";
    case DecodeStatus::truncated:
      return "packet truncated";
    case DecodeStatus::bad_version:
      return "unsupported stream version";
    case DecodeStatus::bad_type:
      return "unknown packet type";
    case DecodeStatus::bad_size:
      return "packet size field does not match the datagram";
    case DecodeStatus::bad_crc:
      return "bad CRC-32";
    case DecodeStatus::bad_count:
      return "bad marker count";
    case DecodeStatus::bad_names:
      return "bad marker names";
    case DecodeStatus::bad_units:
      return "bad units field";
    case DecodeStatus::bad_flags:
      return "reserved flag bits set";
    case DecodeStatus::bad_value:
      return "non-finite timestamp, or a rate that is not 0 to 1000000 Hz";
  }
  return "unknown status";
}

FailureClass failure_class(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::ok:
      return FailureClass::none;
    case DecodeStatus::truncated:
      return FailureClass::truncated;
    case DecodeStatus::bad_crc:
      return FailureClass::bad_crc;
    default:
      return FailureClass::malformed;
  }
}

uint32_t crc32(const void* data, std::size_t size) { return romface_crc32(0, data, size); }

DecodeStatus decode_packet(const void* data, std::size_t size, Packet& out) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  if (size < 4 || std::memcmp(p, kMagic, 4) != 0) return DecodeStatus::not_stream;
  if (size < kHeaderSize) return DecodeStatus::truncated;
  if (load_u16(p + kOffsetVersion) != kVersion) return DecodeStatus::bad_version;
  const uint32_t packet_size = load_u32(p + kOffsetPacketSize);
  if (packet_size < kHeaderSize + kCrcSize || packet_size > kMaxPacketSize)
    return DecodeStatus::bad_size;
  if (size < packet_size) return DecodeStatus::truncated;
  if (size > packet_size) return DecodeStatus::bad_size;
  if (crc32(p, size - kCrcSize) != load_u32(p + size - kCrcSize)) return DecodeStatus::bad_crc;
  const uint16_t type = load_u16(p + kOffsetType);
  if (type == uint16_t(PacketType::names)) {
    out.type = PacketType::names;
    return decode_names(p, size, out.names);
  }
  if (type == uint16_t(PacketType::frame)) {
    out.type = PacketType::frame;
    return decode_frame(p, size, out.frame);
  }
  return DecodeStatus::bad_type;
}

DecodeStatus NamesView::split_names(std::vector<std::string_view>& out) const {
  out.clear();
  std::size_t at = 0;
  for (uint32_t m = 0; m < marker_count && at < names_size; ++m) {
    const std::string_view name(names + at);
    out.push_back(name);
    at += name.size() + 1;
  }
  // Duplicates: sort a copy of the views (no string copies).
  std::vector<std::string_view> sorted(out);
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    return DecodeStatus::bad_names;
  return DecodeStatus::ok;
}

float FrameView::coordinate(std::size_t i) const { return load_f32(xyz + 4 * i); }

void FrameView::copy_markers(float* out) const {
  const std::size_t n = std::size_t(marker_count) * 3;
  for (std::size_t i = 0; i < n; ++i) out[i] = load_f32(xyz + 4 * i);
}

std::size_t frame_packet_size(std::size_t marker_count) {
  if (marker_count == 0 || marker_count > kMaxMarkers) return 0;
  return kFrameFixedSize + marker_count * 12 + kCrcSize;
}

std::size_t names_packet_size(const std::vector<std::string>& names) {
  if (names.empty() || names.size() > kMaxMarkers) return 0;
  std::size_t size = kNamesFixedSize + kCrcSize;
  for (const std::string& name : names) size += name.size() + 1;
  return size <= kMaxPacketSize ? size : 0;
}

std::size_t encode_names(uint32_t session, const std::vector<std::string>& names, double rate_hz,
                         std::string_view units, uint8_t* out, std::size_t capacity,
                         std::string* error) {
  if (names.empty()) return set_error(error, "no marker names"), 0;
  if (names.size() > kMaxMarkers)
    return set_error(error, std::to_string(names.size()) + " markers; a stream carries at most " +
                                std::to_string(kMaxMarkers)),
           0;
  for (std::size_t m = 0; m < names.size(); ++m) {
    const std::string& name = names[m];
    if (name.empty()) return set_error(error, "marker " + std::to_string(m) + " has no name"), 0;
    if (name.size() > kMaxNameLength)
      return set_error(error, "marker name \"" + name.substr(0, 40) + "...\" is longer than " +
                                  std::to_string(kMaxNameLength) + " bytes"),
             0;
    if (name.find('\0') != std::string::npos)
      return set_error(error, "marker " + std::to_string(m) + "'s name contains a NUL byte"), 0;
  }
  std::vector<std::string_view> sorted(names.begin(), names.end());
  std::sort(sorted.begin(), sorted.end());
  const auto dup = std::adjacent_find(sorted.begin(), sorted.end());
  if (dup != sorted.end())
    return set_error(error, "marker name \"" + std::string(*dup) + "\" appears twice"), 0;
  if (units.size() > 7 || units.find('\0') != std::string_view::npos)
    return set_error(error, "units \"" + std::string(units) + "\" are longer than 7 bytes"), 0;
  if (!(rate_hz >= 0.0 && rate_hz <= kMaxRateHz))
    return set_error(error, "rate " + std::to_string(rate_hz) + " Hz is not within 0 to 1000000"),
           0;
  const std::size_t size = names_packet_size(names);
  if (size == 0)
    return set_error(error, "the marker names do not fit in one " + std::to_string(kMaxPacketSize) +
                                "-byte packet"),
           0;
  if (capacity < size)
    return set_error(error, "buffer of " + std::to_string(capacity) +
                                " bytes is smaller than the " + std::to_string(size) +
                                "-byte packet"),
           0;
  store_header(out, PacketType::names, session, size);
  store_u32(out + kOffsetCount, uint32_t(names.size()));
  store_u32(out + 20, uint32_t(size - kNamesFixedSize - kCrcSize));
  store_f64(out + 24, rate_hz);
  std::memset(out + 32, 0, 8);
  std::memcpy(out + 32, units.data(), units.size());
  uint8_t* at = out + kNamesFixedSize;
  for (const std::string& name : names) {
    std::memcpy(at, name.data(), name.size());
    at[name.size()] = 0;
    at += name.size() + 1;
  }
  reseal(out, size);
  return size;
}

bool encode_names(uint32_t session, const std::vector<std::string>& names, double rate_hz,
                  std::string_view units, std::vector<uint8_t>& out, std::string* error) {
  out.resize(std::max<std::size_t>(names_packet_size(names), kNamesFixedSize + kCrcSize));
  const std::size_t size =
      encode_names(session, names, rate_hz, units, out.data(), out.size(), error);
  out.resize(size);
  return size != 0;
}

std::size_t encode_frame(uint32_t session, uint64_t frame_number, double timestamp,
                         const float* xyz, std::size_t marker_count, uint32_t flags, uint8_t* out,
                         std::size_t capacity) {
  const std::size_t size = frame_packet_size(marker_count);
  if (size == 0 || capacity < size) return 0;
  store_header(out, PacketType::frame, session, size);
  store_u32(out + kOffsetCount, uint32_t(marker_count));
  store_u32(out + 20, flags);
  store_u64(out + 24, frame_number);
  store_f64(out + 32, timestamp);
  uint8_t* at = out + kFrameFixedSize;
  for (std::size_t i = 0; i < marker_count * 3; ++i, at += 4) store_f32(at, xyz[i]);
  reseal(out, size);
  return size;
}

bool encode_frame(uint32_t session, uint64_t frame_number, double timestamp, const float* xyz,
                  std::size_t marker_count, uint32_t flags, std::vector<uint8_t>& out) {
  out.resize(frame_packet_size(marker_count));
  const std::size_t size = encode_frame(session, frame_number, timestamp, xyz, marker_count, flags,
                                        out.data(), out.size());
  out.resize(size);
  return size != 0;
}

void reseal(uint8_t* packet, std::size_t size) {
  store_u32(packet + size - kCrcSize, crc32(packet, size - kCrcSize));
}

}  // namespace romface::tools::stream
