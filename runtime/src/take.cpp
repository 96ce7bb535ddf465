// Baked takes: the binary .take format (docs/take-format.md), its loader, writer and sampler.
// A take lives in ONE allocation: the struct, the name pointers and characters, the times, the
// marker data. Files are checked whole (structure, checksum, then meaning) before a take exists.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <limits>
#include <new>
#include <string>
#include <string_view>
#include <unordered_map>

#include "common.h"
#include "little_endian.h"

#if defined(_WIN32)
#include <fcntl.h>
#include <io.h>
#include <process.h>
#include <sys/stat.h>
#include <windows.h>
#else
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#endif

struct romface_take {
  romface::Allocator allocator;
  size_t memory_size;
  size_t marker_count;
  size_t frame_count;
  double rate_hz;
  uint32_t flags;
  char units[4];             // "mm", "cm" or "m"
  const char* const* names;  // marker_count names
  const double* times;       // frame_count seconds, non-decreasing
  const float* markers;      // frame_count * marker_count * 3, frame-major
};

namespace romface {
namespace {

// ---- format constants (docs/take-format.md) -------------------------------------------------

constexpr uint8_t kMagic[8] = {'R', 'F', 'T', 'A', 'K', 'E', 0, 0};
constexpr uint32_t kVersion = 1;
constexpr size_t kHeaderSize = 24;  // magic, version, header_size, flags, reserved
constexpr size_t kChunkHeaderSize = 8;
constexpr size_t kChunkAlignment = 8;
constexpr size_t kInfoSize = 32;  // rate_hz, frame_count, marker_count, take flags, units[8]
constexpr size_t kUnitsField = 8;
constexpr size_t kEndSize = 4;  // CRC-32
constexpr uint32_t kKnownTakeFlags = ROMFACE_TAKE_CLEANED;

constexpr uint32_t make_tag(const char (&text)[5]) {
  return static_cast<uint32_t>(static_cast<uint8_t>(text[0])) |
         static_cast<uint32_t>(static_cast<uint8_t>(text[1])) << 8 |
         static_cast<uint32_t>(static_cast<uint8_t>(text[2])) << 16 |
         static_cast<uint32_t>(static_cast<uint8_t>(text[3])) << 24;
}
constexpr uint32_t kTagInfo = make_tag("INFO");
constexpr uint32_t kTagName = make_tag("NAME");
constexpr uint32_t kTagTime = make_tag("TIME");
constexpr uint32_t kTagData = make_tag("DATA");
constexpr uint32_t kTagEnd = make_tag("END ");

// ---- CRC-32: romface_crc32 (crc32.cpp) ---------------------------------------------------------

// Running CRC state (not yet finalised): start at 0xFFFFFFFF, finish with ~state.
uint32_t crc32_update(uint32_t state, const uint8_t* bytes, size_t size) {
  return ~romface_crc32(~state, bytes, size);
}

// ---- little-endian decoding -------------------------------------------------------------------

uint32_t read_u32(const uint8_t* p) { return little_endian::load_u32(p); }
uint64_t read_u64(const uint8_t* p) { return little_endian::load_u64(p); }
float read_f32(const uint8_t* p) { return little_endian::load_f32(p); }
double read_f64(const uint8_t* p) { return little_endian::load_f64(p); }

size_t padded(size_t size) { return (size + kChunkAlignment - 1) & ~(kChunkAlignment - 1); }

// A tag as text for messages: printable ASCII as is, anything else as \xNN.
std::string tag_text(uint32_t tag) {
  std::string text;
  for (int i = 0; i < 4; ++i) {
    const unsigned char c = static_cast<unsigned char>(tag >> (8 * i));
    if (c >= 0x20 && c < 0x7F) {
      text += static_cast<char>(c);
    } else {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02X", c);
      text += escaped;
    }
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();  // "END " -> "END"
  return text;
}

std::string at_offset(size_t offset) { return "offset " + std::to_string(offset); }

// a * b, false on overflow of size_t.
bool mul_size(size_t a, size_t b, size_t& out) {
  if (a != 0 && b > std::numeric_limits<size_t>::max() / a) return false;
  out = a * b;
  return true;
}

// ---- the one-block take -----------------------------------------------------------------------

// What a take needs to be packed, whatever its origin (a desc or a validated file).
struct TakePlan {
  size_t marker_count = 0;
  size_t frame_count = 0;
  double rate_hz = 0.0;
  uint32_t flags = 0;
  const char* units = "mm";
  size_t name_bytes = 0;   // sum of (strlen + 1) over the names
  size_t value_count = 0;  // frame_count * marker_count * 3
};

// Allocates and fills a take. `fill(names, chars, times, markers)` copies the payload in.
template <typename Fill>
romface_result pack_take(const Allocator& allocator, const TakePlan& plan, Fill&& fill,
                         romface_take** out_take, romface_error* error, const std::string& source) {
  // The layout's sums must not wrap (only reachable where size_t is 32 bits).
  size_t total = sizeof(romface_take) + 5 * 16;
  const size_t parts[][2] = {{plan.marker_count, sizeof(const char*)},
                             {plan.name_bytes, 1},
                             {plan.frame_count, sizeof(double)},
                             {plan.value_count, sizeof(float)}};
  for (const auto& part : parts) {
    size_t bytes = 0;
    if (!mul_size(part[0], part[1], bytes) || bytes > SIZE_MAX - total)
      return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, source, "", 0, 0,
                  "a take of %zu frames x %zu markers does not fit in the address space",
                  plan.frame_count, plan.marker_count);
    total += bytes;
  }
  Layout layout;
  const size_t at_take = layout.add<romface_take>(1);
  const size_t at_names = layout.add<const char*>(plan.marker_count);
  const size_t at_chars = layout.add<char>(plan.name_bytes);
  const size_t at_times = layout.add<double>(plan.frame_count);
  const size_t at_markers = layout.add<float>(plan.value_count);
  void* block = allocator.alloc(layout.size(), 16);
  if (!block)
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, source, "", 0, 0,
                "cannot allocate %zu bytes for a take of %zu frames x %zu markers", layout.size(),
                plan.frame_count, plan.marker_count);
  uint8_t* base = static_cast<uint8_t*>(block);
  romface_take* take = new (base + at_take) romface_take();
  const char** names = static_cast<const char**>(static_cast<void*>(base + at_names));
  char* chars = reinterpret_cast<char*>(base + at_chars);
  double* times = static_cast<double*>(static_cast<void*>(base + at_times));
  float* markers = static_cast<float*>(static_cast<void*>(base + at_markers));
  take->allocator = allocator;
  take->memory_size = layout.size();
  take->marker_count = plan.marker_count;
  take->frame_count = plan.frame_count;
  take->rate_hz = plan.rate_hz;
  take->flags = plan.flags;
  std::memset(take->units, 0, sizeof take->units);
  std::memcpy(take->units, plan.units, std::strlen(plan.units));
  take->names = names;
  take->times = times;
  take->markers = markers;
  fill(names, chars, times, markers);
  *out_take = take;
  succeed(error);
  return ROMFACE_OK;
}

// Checks that chunk payloads stay within the format's u32 sizes.
bool fits_format(const TakePlan& plan) {
  size_t time_bytes = 0, data_bytes = 0;
  return plan.name_bytes <= UINT32_MAX && mul_size(plan.frame_count, 8, time_bytes) &&
         time_bytes <= UINT32_MAX && mul_size(plan.value_count, 4, data_bytes) &&
         data_bytes <= UINT32_MAX;
}

// ---- loading ----------------------------------------------------------------------------------

struct Chunk {
  size_t offset = 0;  // of the chunk header
  size_t size = 0;    // payload bytes
  const uint8_t* payload = nullptr;
  bool found = false;
  size_t duplicate_offset = 0;  // offset of a second chunk with this tag, 0 if none
};

// A take file's checks in the format's order (docs/take-format.md), each step returning
// ROMFACE_OK or the failure it filled in, then the one allocation: every check comes before it,
// and decoding cannot fail.
class TakeLoader {
 public:
  TakeLoader(const uint8_t* file, size_t file_size, const std::string& source_name,
             romface_error* error_out)
      : bytes(file), size(file_size), source(source_name), error(error_out) {}

  romface_result load(const Allocator& allocator, romface_take** out_take) {
    for (romface_result (TakeLoader::*step)() :
         {&TakeLoader::check_header, &TakeLoader::walk_chunks, &TakeLoader::check_checksum,
          &TakeLoader::check_info, &TakeLoader::check_sizes, &TakeLoader::check_names,
          &TakeLoader::check_times})
      if (const romface_result r = (this->*step)(); r != ROMFACE_OK) return r;
    return decode(allocator, out_take);
  }

 private:
  // Step 1.
  romface_result check_header() {
    // 1. Header: magic first (a prefix of the right magic that ends early is a truncation).
    const size_t magic_available = std::min(size, sizeof kMagic);
    if (std::memcmp(bytes, kMagic, magic_available) != 0) {
      std::string seen;
      for (size_t i = 0; i < magic_available; ++i) {
        char hex[4];
        std::snprintf(hex, sizeof hex, "%02X", bytes[i]);
        seen += (i ? " " : "") + std::string(hex);
      }
      return fail(error, ROMFACE_ERROR_WRONG_FORMAT, source, at_offset(0), 0, 0,
                  "not a romface take: starts with bytes %s, expected \"RFTAKE\\0\\0\" "
                  "(52 46 54 41 4B 45 00 00)",
                  seen.c_str());
    }
    if (size < kHeaderSize)
      return fail(error, ROMFACE_ERROR_TRUNCATED, source, at_offset(size), 0, 0,
                  "file ends after %zu bytes, inside the %zu-byte header", size, kHeaderSize);
    const uint32_t version = read_u32(bytes + 8);
    if (version != kVersion)
      return fail(error, ROMFACE_ERROR_UNSUPPORTED_VERSION, source, at_offset(8), 0, 0,
                  "take format version %u is not supported (this library reads version %u)",
                  version, kVersion);
    header_size = read_u32(bytes + 12);
    if (header_size < kHeaderSize || header_size % kChunkAlignment != 0)
      return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source, at_offset(12), 0, 0,
                  "header size %u is invalid (at least %zu, a multiple of %zu)", header_size,
                  kHeaderSize, kChunkAlignment);
    const uint32_t header_flags = read_u32(bytes + 16);
    if (header_flags != 0)
      return fail(error, ROMFACE_ERROR_UNSUPPORTED_VERSION, source, at_offset(16), 0, 0,
                  "header flags 0x%08X name features this reader does not know (version 1 "
                  "defines none)",
                  header_flags);
    if (header_size > size)
      return fail(error, ROMFACE_ERROR_TRUNCATED, source, at_offset(size), 0, 0,
                  "file ends after %zu bytes, inside the %u-byte header", size, header_size);
    return ROMFACE_OK;
  }

  // Step 2.
  romface_result walk_chunks() {
    // 2. Structure: walk the chunks to END, checking only that each one fits in the file.
    size_t position = header_size;
    for (;;) {
      const size_t remaining = size - position;
      if (remaining < kChunkHeaderSize) {
        if (remaining == 0)
          return fail(error, ROMFACE_ERROR_TRUNCATED, source, at_offset(position), 0, 0,
                      "file ends without an END chunk");
        return fail(error, ROMFACE_ERROR_TRUNCATED, source, at_offset(position), 0, 0,
                    "file ends inside a chunk header (%zu of %zu bytes)", remaining,
                    kChunkHeaderSize);
      }
      const uint32_t tag = read_u32(bytes + position);
      const size_t payload_size = read_u32(bytes + position + 4);
      const size_t room = remaining - kChunkHeaderSize;
      if (payload_size > room || padded(payload_size) > room)
        return fail(error, ROMFACE_ERROR_TRUNCATED, source, at_offset(position), 0, 0,
                    "chunk %s declares %zu payload bytes (%zu with padding) but only %zu remain "
                    "(file truncated?)",
                    tag_text(tag).c_str(), payload_size, padded(payload_size), room);
      if (tag == kTagEnd) {
        if (payload_size != kEndSize)
          return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source, at_offset(position), 0, 0,
                      "chunk END holds %zu bytes, expected %zu (a CRC-32)", payload_size, kEndSize);
        end_offset = position;
        // The checksum cannot cover its own padding: it must be zero instead.
        const uint8_t* end_padding = bytes + position + kChunkHeaderSize + kEndSize;
        for (size_t i = 0; i < padded(kEndSize) - kEndSize; ++i)
          if (end_padding[i] != 0)
            return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source,
                        at_offset(position + kChunkHeaderSize + kEndSize + i), 0, 0,
                        "padding byte of chunk END is 0x%02X, must be 0", end_padding[i]);
        const size_t after = position + kChunkHeaderSize + padded(payload_size);
        if (after != size)
          return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source, at_offset(after), 0, 0,
                      "%zu bytes follow the END chunk", size - after);
        break;
      }
      Chunk* known = tag == kTagInfo   ? &info
                     : tag == kTagName ? &names
                     : tag == kTagTime ? &times
                     : tag == kTagData ? &data
                                       : nullptr;  // unknown chunks are skipped
      if (known) {
        if (known->found) {
          if (known->duplicate_offset == 0) known->duplicate_offset = position;
        } else {
          known->found = true;
          known->offset = position;
          known->size = payload_size;
          known->payload = bytes + position + kChunkHeaderSize;
        }
      }
      position += kChunkHeaderSize + padded(payload_size);
    }
    return ROMFACE_OK;
  }

  // Step 3.
  romface_result check_checksum() {
    // 3. Checksum over every byte before the CRC field.
    const size_t crc_offset = end_offset + kChunkHeaderSize;
    const uint32_t stored = read_u32(bytes + crc_offset);
    const uint32_t computed = ~crc32_update(0xFFFFFFFFu, bytes, crc_offset);
    if (stored != computed)
      return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source, at_offset(crc_offset), 0, 0,
                  "checksum mismatch: END stores CRC-32 0x%08X, bytes 0..%zu give 0x%08X", stored,
                  crc_offset - 1, computed);
    return ROMFACE_OK;
  }

  // Step 4: required chunks, INFO.
  romface_result check_info() {
    // 4. Meaning: required chunks once each, sizes consistent with counts, values valid.
    const struct {
      const Chunk* chunk;
      const char* tag;
    } required[] = {{&info, "INFO"}, {&names, "NAME"}, {&times, "TIME"}, {&data, "DATA"}};
    for (const auto& r : required) {
      if (!r.chunk->found)
        return fail(error, ROMFACE_ERROR_MISSING_FIELD, source, at_offset(end_offset), 0, 0,
                    "required chunk %s is missing (END reached without one)", r.tag);
      if (r.chunk->duplicate_offset != 0)
        return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source, at_offset(r.chunk->duplicate_offset),
                    0, 0, "second chunk %s (the first is at offset %zu)", r.tag, r.chunk->offset);
    }

    if (info.size < kInfoSize)
      return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source, at_offset(info.offset), 0, 0,
                  "chunk INFO holds %zu bytes, needs at least %zu", info.size, kInfoSize);
    const size_t info_at = info.offset + kChunkHeaderSize;
    plan.rate_hz = read_f64(info.payload);
    frame_count = read_u64(info.payload + 8);
    marker_count = read_u32(info.payload + 16);
    plan.flags = read_u32(info.payload + 20);
    const uint8_t* units = info.payload + 24;
    if (!std::isfinite(plan.rate_hz))
      return fail(error, ROMFACE_ERROR_NOT_FINITE, source, at_offset(info_at), 0, 0,
                  "INFO rate_hz is %g, must be finite and > 0", plan.rate_hz);
    if (!(plan.rate_hz > 0.0))
      return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, at_offset(info_at), 0, 0,
                  "INFO rate_hz is %g, must be > 0", plan.rate_hz);
    if (frame_count == 0)
      return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, at_offset(info_at + 8), 0, 0,
                  "INFO frame_count is 0, a take holds at least one frame");
    if (marker_count == 0)
      return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, at_offset(info_at + 16), 0, 0,
                  "INFO marker_count is 0, a take holds at least one marker");
    if ((plan.flags & ~kKnownTakeFlags) != 0)
      return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, at_offset(info_at + 20), 0, 0,
                  "INFO take flags 0x%08X hold unknown bits 0x%08X", plan.flags,
                  plan.flags & ~kKnownTakeFlags);
    const void* units_end = std::memchr(units, 0, kUnitsField);
    const std::string units_text(reinterpret_cast<const char*>(units),
                                 units_end ? static_cast<const uint8_t*>(units_end) - units
                                           : static_cast<std::ptrdiff_t>(kUnitsField));
    if (!units_end || metres_per_unit(units_text.c_str()) == 0.0)
      return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, at_offset(info_at + 24), 0, 0,
                  "INFO units \"%s\" must be \"mm\", \"cm\" or \"m\" (NUL-padded to 8 bytes)",
                  units_text.c_str());
    plan.units = units_text == "mm" ? "mm" : units_text == "cm" ? "cm" : "m";
    return ROMFACE_OK;
  }

  // Step 4: chunk sizes.
  romface_result check_sizes() {
    // Counts against sizes, in 64 bits first (size_t may be 32 bits).
    const uint64_t chunk_limit = UINT32_MAX;
    if (frame_count > chunk_limit / 8)
      return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source, at_offset(times.offset), 0, 0,
                  "chunk TIME holds %zu bytes, %llu frames need more than a chunk can hold",
                  times.size, static_cast<unsigned long long>(frame_count));
    if (frame_count * 8 != times.size)
      return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source, at_offset(times.offset), 0, 0,
                  "chunk TIME holds %zu bytes, %llu frames need %llu", times.size,
                  static_cast<unsigned long long>(frame_count),
                  static_cast<unsigned long long>(frame_count * 8));
    plan.frame_count = static_cast<size_t>(frame_count);
    plan.marker_count = marker_count;
    const uint64_t per_frame = static_cast<uint64_t>(marker_count) * 12u;
    if (frame_count > chunk_limit / per_frame)
      return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source, at_offset(data.offset), 0, 0,
                  "chunk DATA holds %zu bytes, %llu frames x %u markers need more than a chunk "
                  "can hold",
                  data.size, static_cast<unsigned long long>(frame_count), marker_count);
    const uint64_t data_bytes = frame_count * per_frame;
    if (data_bytes != data.size)
      return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source, at_offset(data.offset), 0, 0,
                  "chunk DATA holds %zu bytes, %llu frames x %u markers need %llu", data.size,
                  static_cast<unsigned long long>(frame_count), marker_count,
                  static_cast<unsigned long long>(data_bytes));
    plan.value_count = static_cast<size_t>(data_bytes / 4);
    return ROMFACE_OK;
  }

  // Step 4: names.
  romface_result check_names() {
    // Names: exactly marker_count NUL-terminated, non-empty, unique strings.
    const size_t names_at = names.offset + kChunkHeaderSize;
    if (names.size < static_cast<size_t>(marker_count) * 2)
      return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source, at_offset(names.offset), 0, 0,
                  "chunk NAME holds %zu bytes, too few for %u names of at least one character",
                  names.size, marker_count);
    std::unordered_map<std::string_view, size_t> seen_names;
    seen_names.reserve(marker_count);
    size_t cursor = 0;
    for (size_t i = 0; i < marker_count; ++i) {
      const char* start = reinterpret_cast<const char*>(names.payload + cursor);
      const void* nul = std::memchr(start, 0, names.size - cursor);
      if (!nul)
        return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source, at_offset(names_at + cursor), 0, 0,
                    "chunk NAME ends inside name %zu (no NUL terminator); INFO says %u markers", i,
                    marker_count);
      const std::string_view name(start,
                                  static_cast<size_t>(static_cast<const char*>(nul) - start));
      if (name.empty())
        return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, at_offset(names_at + cursor), 0, 0,
                    "NAME[%zu] is empty", i);
      const auto inserted = seen_names.emplace(name, i);
      if (!inserted.second)
        return fail(error, ROMFACE_ERROR_DUPLICATE_NAME, source, at_offset(names_at + cursor), 0, 0,
                    "NAME[%zu] \"%s\" duplicates NAME[%zu]", i, std::string(name).c_str(),
                    inserted.first->second);
      cursor += name.size() + 1;
    }
    if (cursor != names.size)
      return fail(error, ROMFACE_ERROR_CORRUPT_DATA, source, at_offset(names_at + cursor), 0, 0,
                  "chunk NAME holds %zu bytes after its %u names", names.size - cursor,
                  marker_count);
    plan.name_bytes = names.size;
    return ROMFACE_OK;
  }

  // Step 4: times.
  romface_result check_times() {
    // Times: finite, non-decreasing.
    const size_t times_at = times.offset + kChunkHeaderSize;
    double previous = 0.0;
    for (size_t i = 0; i < plan.frame_count; ++i) {
      const double t = read_f64(times.payload + 8 * i);
      if (!std::isfinite(t))
        return fail(error, ROMFACE_ERROR_NOT_FINITE, source, at_offset(times_at + 8 * i), 0, 0,
                    "TIME[%zu] is %g, times must be finite", i, t);
      if (i > 0 && t < previous)
        return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, at_offset(times_at + 8 * i), 0, 0,
                    "TIME[%zu] = %.9g s is before TIME[%zu] = %.9g s (times must not decrease)", i,
                    t, i - 1, previous);
      previous = t;
    }
    return ROMFACE_OK;
  }

  // Step 5.
  romface_result decode(const Allocator& allocator, romface_take** out_take) {
    // 5. Everything checked: one allocation, decode.
    return pack_take(
        allocator, plan,
        [this](const char** name_ptrs, char* chars, double* time_values, float* marker_values) {
          std::memcpy(chars, names.payload, names.size);
          size_t at = 0;
          for (size_t i = 0; i < plan.marker_count; ++i) {
            name_ptrs[i] = chars + at;
            at += std::strlen(chars + at) + 1;
          }
          for (size_t i = 0; i < plan.frame_count; ++i)
            time_values[i] = read_f64(times.payload + 8 * i);
          for (size_t i = 0; i < plan.value_count; ++i)
            marker_values[i] = read_f32(data.payload + 4 * i);
        },
        out_take, error, source);
  }

  const uint8_t* bytes;
  size_t size;
  const std::string& source;
  romface_error* error;
  uint32_t header_size = 0;
  Chunk info, names, times, data;
  size_t end_offset = 0;
  TakePlan plan;
  uint64_t frame_count = 0;
  uint32_t marker_count = 0;
};

romface_result load_take(const uint8_t* bytes, size_t size, const Allocator& allocator,
                         const std::string& source, romface_take** out_take, romface_error* error) {
  return TakeLoader(bytes, size, source, error).load(allocator, out_take);
}

// ---- writing ----------------------------------------------------------------------------------

// Streams the encoded file through a fixed staging buffer into `flush`, computing the CRC.
class Writer {
 public:
  using Flush = bool (*)(void* context, const uint8_t* bytes, size_t size);
  Writer(Flush flush, void* context) : flush_(flush), context_(context) {}

  void bytes(const void* data, size_t size) {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    while (size > 0 && ok_) {
      const size_t n = std::min(size, sizeof buffer_ - used_);
      std::memcpy(buffer_ + used_, p, n);
      used_ += n;
      p += n;
      size -= n;
      if (used_ == sizeof buffer_) drain();
    }
  }
  void u32(uint32_t v) {
    const uint8_t b[4] = {static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8),
                          static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 24)};
    bytes(b, 4);
  }
  void u64(uint64_t v) {
    u32(static_cast<uint32_t>(v));
    u32(static_cast<uint32_t>(v >> 32));
  }
  void f32(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    u32(bits);
  }
  void f64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    u64(bits);
  }
  void zeros(size_t count) {
    static const uint8_t kZeros[kChunkAlignment] = {};
    bytes(kZeros, count);
  }
  void chunk_header(uint32_t tag, size_t payload_size) {
    u32(tag);
    u32(static_cast<uint32_t>(payload_size));
  }
  void pad(size_t payload_size) { zeros(padded(payload_size) - payload_size); }
  // The CRC of everything written so far (the END payload).
  uint32_t crc() {
    drain();
    return ~crc_;
  }
  bool finish() {
    drain();
    return ok_;
  }

 private:
  void drain() {
    if (used_ == 0 || !ok_) return;
    crc_ = crc32_update(crc_, buffer_, used_);
    ok_ = flush_(context_, buffer_, used_);
    used_ = 0;
  }
  Flush flush_;
  void* context_;
  uint8_t buffer_[16384];
  size_t used_ = 0;
  uint32_t crc_ = 0xFFFFFFFFu;
  bool ok_ = true;
};

size_t names_bytes(const romface_take& take) {
  size_t total = 0;
  for (size_t i = 0; i < take.marker_count; ++i) total += std::strlen(take.names[i]) + 1;
  return total;
}

size_t encoded_size(const romface_take& take) {
  const size_t value_count = take.frame_count * take.marker_count * 3;
  return kHeaderSize + kChunkHeaderSize + padded(kInfoSize) + kChunkHeaderSize +
         padded(names_bytes(take)) + kChunkHeaderSize + padded(take.frame_count * 8) +
         kChunkHeaderSize + padded(value_count * 4) + kChunkHeaderSize + padded(kEndSize);
}

// Writes the whole file; false if a flush failed.
bool encode(const romface_take& take, Writer& w) {
  w.bytes(kMagic, sizeof kMagic);
  w.u32(kVersion);
  w.u32(static_cast<uint32_t>(kHeaderSize));
  w.u32(0);  // header flags
  w.u32(0);  // reserved

  w.chunk_header(kTagInfo, kInfoSize);
  w.f64(take.rate_hz);
  w.u64(take.frame_count);
  w.u32(static_cast<uint32_t>(take.marker_count));
  w.u32(take.flags);
  char units[kUnitsField] = {};
  std::memcpy(units, take.units, std::strlen(take.units));
  w.bytes(units, sizeof units);
  w.pad(kInfoSize);

  const size_t name_size = names_bytes(take);
  w.chunk_header(kTagName, name_size);
  for (size_t i = 0; i < take.marker_count; ++i)
    w.bytes(take.names[i], std::strlen(take.names[i]) + 1);
  w.pad(name_size);

  w.chunk_header(kTagTime, take.frame_count * 8);
  for (size_t i = 0; i < take.frame_count; ++i) w.f64(take.times[i]);
  w.pad(take.frame_count * 8);

  const size_t value_count = take.frame_count * take.marker_count * 3;
  w.chunk_header(kTagData, value_count * 4);
  for (size_t i = 0; i < value_count; ++i) w.f32(take.markers[i]);
  w.pad(value_count * 4);

  w.chunk_header(kTagEnd, kEndSize);
  w.u32(w.crc());
  w.pad(kEndSize);
  return w.finish();
}

struct MemoryTarget {
  uint8_t* at;
};
bool flush_to_memory(void* context, const uint8_t* bytes, size_t size) {
  MemoryTarget* target = static_cast<MemoryTarget*>(context);
  std::memcpy(target->at, bytes, size);
  target->at += size;
  return true;
}

// ---- atomic file save -------------------------------------------------------------------------

struct FileTarget {
  int fd;
  int saved_errno;
};

#if defined(_WIN32)
int os_open_exclusive(const char* path) {
  return _open(path, _O_WRONLY | _O_CREAT | _O_EXCL | _O_BINARY, _S_IREAD | _S_IWRITE);
}
long long os_write(int fd, const uint8_t* bytes, size_t size) {
  const unsigned int n = static_cast<unsigned int>(std::min<size_t>(size, 1u << 30));
  return _write(fd, bytes, n);
}
int os_sync(int fd) { return _commit(fd); }
int os_close(int fd) { return _close(fd); }
long os_pid() { return static_cast<long>(_getpid()); }
bool os_replace(const char* from, const char* to) {
  if (MoveFileExA(from, to, MOVEFILE_REPLACE_EXISTING | MOVEFILE_WRITE_THROUGH)) return true;
  errno = EACCES;
  return false;
}
void os_sync_directory(const std::string&) {}
#else
int os_open_exclusive(const char* path) {
  int fd;
  do fd = ::open(path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  while (fd < 0 && errno == EINTR);
  return fd;
}
long long os_write(int fd, const uint8_t* bytes, size_t size) {
  return static_cast<long long>(::write(fd, bytes, size));
}
int os_sync(int fd) { return ::fsync(fd); }
int os_close(int fd) { return ::close(fd); }
long os_pid() { return static_cast<long>(::getpid()); }
bool os_replace(const char* from, const char* to) { return std::rename(from, to) == 0; }
// Makes the rename itself durable; best effort (some file systems refuse fsync on folders).
void os_sync_directory(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "."
                             : slash == 0               ? "/"
                                                        : path.substr(0, slash);
  const int fd = ::open(folder.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  (void)::close(fd);
}
#endif

bool flush_to_file(void* context, const uint8_t* bytes, size_t size) {
  FileTarget* target = static_cast<FileTarget*>(context);
  while (size > 0) {
    const long long n = os_write(target->fd, bytes, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      target->saved_errno = n < 0 ? errno : EIO;
      return false;
    }
    bytes += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

// Unique per process and per call, so concurrent saves (even of one path) never share a file.
std::atomic<unsigned long> g_temp_counter{0};

romface_result save_take_file(const romface_take& take, const char* path, romface_error* error) {
  const std::string source = path;
  std::string temp;
  int fd = -1;
  for (int attempt = 0; attempt < 16 && fd < 0; ++attempt) {
    temp = source + ".tmp." + std::to_string(os_pid()) + "." + std::to_string(g_temp_counter++);
    fd = os_open_exclusive(temp.c_str());
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    const int why = errno;
    return fail(error, ROMFACE_ERROR_IO, source, "", 0, 0,
                "cannot create temporary file \"%s\": %s", temp.c_str(), std::strerror(why));
  }
  FileTarget target{fd, 0};
  Writer writer(flush_to_file, &target);
  const char* step = nullptr;
  int why = 0;
  if (!encode(take, writer)) {
    step = "cannot write";
    why = target.saved_errno;
  } else if (os_sync(fd) != 0) {
    step = "cannot flush";
    why = errno;
  }
  if (os_close(fd) != 0 && !step) {
    step = "cannot close";
    why = errno;
  }
  if (!step && !os_replace(temp.c_str(), path)) {
    step = "cannot rename over the target";
    why = errno;
  }
  if (step) {
    std::remove(temp.c_str());
    return fail(error, ROMFACE_ERROR_IO, source, "", 0, 0, "%s (temporary file \"%s\"): %s", step,
                temp.c_str(), std::strerror(why));
  }
  os_sync_directory(source);
  succeed(error);
  return ROMFACE_OK;
}

// ---- creation from a desc ---------------------------------------------------------------------

const char* const kDescSource = "take desc";

// The desc's counts, rate, units and flags.
romface_result check_take_desc(const romface_take_desc& desc, const std::string& source,
                               romface_error* error) {
  if (desc.marker_count == 0)
    return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, "marker_count", 0, 0,
                "marker_count is 0, a take holds at least one marker");
  if (desc.frame_count == 0)
    return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, "frame_count", 0, 0,
                "frame_count is 0, a take holds at least one frame");
  if (!desc.marker_names)
    return fail(error, ROMFACE_ERROR_INVALID_ARGUMENT, source, "marker_names", 0, 0,
                "marker_names is NULL");
  if (!desc.markers)
    return fail(error, ROMFACE_ERROR_INVALID_ARGUMENT, source, "markers", 0, 0, "markers is NULL");
  if (desc.marker_count > UINT32_MAX)
    return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, "marker_count", 0, 0,
                "marker_count %zu exceeds the format's limit of %u", desc.marker_count, UINT32_MAX);
  if (!std::isfinite(desc.rate_hz))
    return fail(error, ROMFACE_ERROR_NOT_FINITE, source, "rate_hz", 0, 0,
                "rate_hz is %g, must be finite and > 0", desc.rate_hz);
  if (!(desc.rate_hz > 0.0))
    return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, "rate_hz", 0, 0,
                "rate_hz is %g, must be > 0", desc.rate_hz);
  const char* units = desc.units ? desc.units : "mm";
  if (metres_per_unit(units) == 0.0)
    return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, "units", 0, 0,
                "units \"%s\" must be \"mm\", \"cm\" or \"m\"%s", units,
                did_you_mean(units, {"mm", "cm", "m"}).c_str());
  if ((desc.flags & ~kKnownTakeFlags) != 0)
    return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, "flags", 0, 0,
                "flags 0x%08X hold unknown bits 0x%08X", desc.flags, desc.flags & ~kKnownTakeFlags);
  return ROMFACE_OK;
}

// Names: non-NULL, non-empty, unique; then the payload's size against the format's limits.
romface_result check_take_names(const romface_take_desc& desc, const std::string& source,
                                TakePlan& plan, romface_error* error) {
  std::unordered_map<std::string_view, size_t> seen_names;
  seen_names.reserve(desc.marker_count);
  for (size_t i = 0; i < desc.marker_count; ++i) {
    const std::string path = "marker_names[" + std::to_string(i) + "]";
    const char* name = desc.marker_names[i];
    if (!name)
      return fail(error, ROMFACE_ERROR_INVALID_ARGUMENT, source, path, 0, 0, "name is NULL");
    if (!*name)
      return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, path, 0, 0, "name is empty");
    const auto inserted = seen_names.emplace(name, i);
    if (!inserted.second)
      return fail(error, ROMFACE_ERROR_DUPLICATE_NAME, source, path, 0, 0,
                  "\"%s\" duplicates marker_names[%zu]", name, inserted.first->second);
    plan.name_bytes += std::strlen(name) + 1;
  }
  if (!mul_size(desc.frame_count, desc.marker_count, plan.value_count) ||
      !mul_size(plan.value_count, 3, plan.value_count) || !fits_format(plan))
    return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, "frame_count", 0, 0,
                "%zu frames x %zu markers exceed the format's 4 GiB chunk limit", desc.frame_count,
                desc.marker_count);
  return ROMFACE_OK;
}

// Times (when given): finite, non-decreasing. Without them, frame / rate_hz must be finite (a
// denormal rate would make the last frames' times infinite).
romface_result check_take_times(const romface_take_desc& desc, const std::string& source,
                                romface_error* error) {
  if (!desc.times) {
    const double last = static_cast<double>(desc.frame_count - 1) / desc.rate_hz;
    if (!std::isfinite(last))
      return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, "rate_hz", 0, 0,
                  "rate_hz %g is too small: frame %zu's time (frame / rate_hz) is not finite",
                  desc.rate_hz, desc.frame_count - 1);
  }
  if (desc.times) {
    for (size_t i = 0; i < desc.frame_count; ++i) {
      const std::string path = "times[" + std::to_string(i) + "]";
      if (!std::isfinite(desc.times[i]))
        return fail(error, ROMFACE_ERROR_NOT_FINITE, source, path, 0, 0,
                    "time is %g, times must be finite", desc.times[i]);
      if (i > 0 && desc.times[i] < desc.times[i - 1])
        return fail(error, ROMFACE_ERROR_INVALID_VALUE, source, path, 0, 0,
                    "%.9g s is before times[%zu] = %.9g s (times must not decrease)", desc.times[i],
                    i - 1, desc.times[i - 1]);
    }
  }
  return ROMFACE_OK;
}

// Every check, then the one allocation.
romface_result create_take(const romface_take_desc& desc, romface_take** out_take,
                           romface_error* error) {
  const std::string source = kDescSource;
  if (const romface_result r = check_take_desc(desc, source, error); r != ROMFACE_OK) return r;
  const char* units = desc.units ? desc.units : "mm";
  TakePlan plan;
  plan.marker_count = desc.marker_count;
  plan.frame_count = desc.frame_count;
  plan.rate_hz = desc.rate_hz;
  plan.flags = desc.flags;
  plan.units = std::strcmp(units, "mm") == 0 ? "mm" : std::strcmp(units, "cm") == 0 ? "cm" : "m";
  if (const romface_result r = check_take_names(desc, source, plan, error); r != ROMFACE_OK)
    return r;
  if (const romface_result r = check_take_times(desc, source, error); r != ROMFACE_OK) return r;
  return pack_take(
      resolve_allocator(&desc.allocator), plan,
      [&](const char** names, char* chars, double* times, float* markers) {
        size_t at = 0;
        for (size_t i = 0; i < plan.marker_count; ++i) {
          const size_t n = std::strlen(desc.marker_names[i]) + 1;
          std::memcpy(chars + at, desc.marker_names[i], n);
          names[i] = chars + at;
          at += n;
        }
        for (size_t i = 0; i < plan.frame_count; ++i)
          times[i] = desc.times ? desc.times[i] : static_cast<double>(i) / plan.rate_hz;
        std::memcpy(markers, desc.markers, plan.value_count * sizeof(float));
      },
      out_take, error, source);
}

// ---- sampling ---------------------------------------------------------------------------------

// The frames around `time` (clamped): `exact` if the time falls on frame `lower`, else the
// result lies between `lower` and `lower + 1` at `weight` in (0, 1).
struct SamplePoint {
  size_t lower;
  bool exact;
  double weight;
};

SamplePoint locate(const romface_take& take, double time) {
  const double* begin = take.times;
  const double* end = take.times + take.frame_count;
  time = std::min(std::max(time, begin[0]), end[-1]);
  // Last frame at or before `time` (of frames with equal times, the last one).
  const size_t lower = static_cast<size_t>(std::upper_bound(begin, end, time) - begin) - 1;
  if (take.times[lower] == time) return {lower, true, 0.0};
  const double t0 = take.times[lower], t1 = take.times[lower + 1];  // t0 < time < t1
  return {lower, false, (time - t0) / (t1 - t0)};
}

bool present(const float* xyz) {
  return std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2]);
}

void sample_marker(const romface_take& take, const SamplePoint& at, size_t marker, float* out) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float* a = take.markers + (at.lower * take.marker_count + marker) * 3;
  if (!present(a)) {
    out[0] = out[1] = out[2] = nan;
    return;
  }
  if (at.exact) {
    std::memcpy(out, a, 3 * sizeof(float));
    return;
  }
  const float* b = a + take.marker_count * 3;
  if (!present(b)) {
    out[0] = out[1] = out[2] = nan;
    return;
  }
  for (int k = 0; k < 3; ++k)
    out[k] =
        static_cast<float>(static_cast<double>(a[k]) +
                           (static_cast<double>(b[k]) - static_cast<double>(a[k])) * at.weight);
}

}  // namespace
}  // namespace romface

// ---- public API ---------------------------------------------------------------------------------

using romface::fail;

extern "C" {

romface_result romface_take_create(const romface_take_desc* desc, romface_take** out_take,
                                   romface_error* error) {
  if (out_take) *out_take = nullptr;
  if (!desc || !out_take)
    return fail(error, ROMFACE_ERROR_INVALID_ARGUMENT, romface::kDescSource, "", 0, 0, "%s is NULL",
                !desc ? "desc" : "out_take");
  try {
    return romface::create_take(*desc, out_take, error);
  } catch (const std::bad_alloc&) {
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, romface::kDescSource, "", 0, 0,
                "out of memory while checking the take desc");
  } catch (...) {
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, romface::kDescSource, "", 0, 0,
                "unexpected internal failure while checking the take desc");
  }
}

romface_result romface_take_load_memory(const void* data, size_t size,
                                        const romface_load_desc* desc, romface_take** out_take,
                                        romface_error* error) {
  const std::string source = desc && desc->source_name ? desc->source_name : "<memory>";
  if (out_take) *out_take = nullptr;
  if (!out_take || (!data && size > 0))
    return fail(error, ROMFACE_ERROR_INVALID_ARGUMENT, source, "", 0, 0, "%s is NULL",
                !out_take ? "out_take" : "data");
  try {
    static const uint8_t kEmpty = 0;
    const uint8_t* bytes = data ? static_cast<const uint8_t*>(data) : &kEmpty;
    return romface::load_take(bytes, size,
                              romface::resolve_allocator(desc ? &desc->allocator : nullptr), source,
                              out_take, error);
  } catch (const std::bad_alloc&) {
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, source, "", 0, 0,
                "out of memory while checking the take");
  } catch (...) {
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, source, "", 0, 0,
                "unexpected internal failure while checking the take");
  }
}

romface_result romface_take_load_file(const char* path, const romface_load_desc* desc,
                                      romface_take** out_take, romface_error* error) {
  if (out_take) *out_take = nullptr;
  if (!path || !out_take)
    return fail(error, ROMFACE_ERROR_INVALID_ARGUMENT, "", "", 0, 0, "%s is NULL",
                !path ? "path" : "out_take");
  try {
    std::string contents, why;
    if (!romface::read_file(path, contents, why))
      return fail(error, ROMFACE_ERROR_IO, path, "", 0, 0, "cannot read the take: %s", why.c_str());
    romface_load_desc file_desc = desc ? *desc : romface_load_desc{};
    const std::string name = romface::source_name_for_path(path);
    file_desc.source_name = name.c_str();
    return romface_take_load_memory(contents.data(), contents.size(), &file_desc, out_take, error);
  } catch (const std::bad_alloc&) {
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, path, "", 0, 0,
                "out of memory while reading the take");
  } catch (...) {
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, path, "", 0, 0,
                "unexpected internal failure while reading the take");
  }
}

romface_result romface_take_save_file(const romface_take* take, const char* path,
                                      romface_error* error) {
  if (!take || !path)
    return fail(error, ROMFACE_ERROR_INVALID_ARGUMENT, path ? path : "", "", 0, 0, "%s is NULL",
                !take ? "take" : "path");
  try {
    return romface::save_take_file(*take, path, error);
  } catch (const std::bad_alloc&) {
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, path, "", 0, 0,
                "out of memory while saving the take");
  } catch (...) {
    return fail(error, ROMFACE_ERROR_IO, path, "", 0, 0,
                "unexpected internal failure while saving the take");
  }
}

romface_result romface_take_save_memory(const romface_take* take, void* buffer, size_t buffer_size,
                                        size_t* out_size) {
  if (!take || (!buffer && !out_size)) return ROMFACE_ERROR_INVALID_ARGUMENT;
  const size_t needed = romface::encoded_size(*take);
  if (out_size) *out_size = needed;
  if (!buffer) return ROMFACE_OK;
  if (buffer_size < needed) return ROMFACE_ERROR_BUFFER_TOO_SMALL;
  romface::MemoryTarget target{static_cast<uint8_t*>(buffer)};
  romface::Writer writer(romface::flush_to_memory, &target);
  romface::encode(*take, writer);
  return ROMFACE_OK;
}

void romface_take_destroy(romface_take* take) {
  if (!take) return;
  const romface::Allocator allocator = take->allocator;
  take->~romface_take();
  allocator.free(take);
}

size_t romface_take_marker_count(const romface_take* take) { return take ? take->marker_count : 0; }

const char* romface_take_marker_name(const romface_take* take, size_t index) {
  return take && index < take->marker_count ? take->names[index] : nullptr;
}

int32_t romface_take_marker_index(const romface_take* take, const char* name) {
  if (!take || !name) return -1;
  for (size_t i = 0; i < take->marker_count && i <= INT32_MAX; ++i)
    if (std::strcmp(take->names[i], name) == 0) return static_cast<int32_t>(i);
  return -1;
}

size_t romface_take_frame_count(const romface_take* take) { return take ? take->frame_count : 0; }

double romface_take_rate_hz(const romface_take* take) { return take ? take->rate_hz : 0.0; }

double romface_take_frame_time(const romface_take* take, size_t frame) {
  if (!take || frame >= take->frame_count) return std::numeric_limits<double>::quiet_NaN();
  return take->times[frame];
}

double romface_take_duration(const romface_take* take) {
  return take ? take->times[take->frame_count - 1] - take->times[0] : 0.0;
}

const char* romface_take_units(const romface_take* take) { return take ? take->units : nullptr; }

uint32_t romface_take_flags(const romface_take* take) { return take ? take->flags : 0; }

const float* romface_take_frame_markers(const romface_take* take, size_t frame) {
  if (!take || frame >= take->frame_count) return nullptr;
  return take->markers + frame * take->marker_count * 3;
}

romface_result romface_take_sample(const romface_take* take, double time, float* out_markers,
                                   size_t out_marker_count) {
  if (!take || !out_markers) return ROMFACE_ERROR_INVALID_ARGUMENT;
  if (out_marker_count < take->marker_count) return ROMFACE_ERROR_BUFFER_TOO_SMALL;
  if (std::isnan(time)) return ROMFACE_ERROR_NOT_FINITE;
  const romface::SamplePoint at = romface::locate(*take, time);
  for (size_t m = 0; m < take->marker_count; ++m)
    romface::sample_marker(*take, at, m, out_markers + 3 * m);
  return ROMFACE_OK;
}

romface_result romface_take_sample_remapped(const romface_take* take, double time,
                                            const int32_t* remap, float* out_markers,
                                            size_t out_marker_count) {
  if (!take || (out_marker_count > 0 && (!remap || !out_markers)))
    return ROMFACE_ERROR_INVALID_ARGUMENT;
  for (size_t i = 0; i < out_marker_count; ++i)
    if (remap[i] >= 0 && static_cast<size_t>(remap[i]) >= take->marker_count)
      return ROMFACE_ERROR_INVALID_ARGUMENT;
  if (std::isnan(time)) return ROMFACE_ERROR_NOT_FINITE;
  const romface::SamplePoint at = romface::locate(*take, time);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < out_marker_count; ++i) {
    float* out = out_markers + 3 * i;
    if (remap[i] < 0) out[0] = out[1] = out[2] = nan;
    else romface::sample_marker(*take, at, static_cast<size_t>(remap[i]), out);
  }
  return ROMFACE_OK;
}

size_t romface_take_bind_rig(const romface_take* take, const romface_rig* rig, int32_t* remap) {
  if (!rig || !remap) return 0;
  const size_t count = romface_rig_marker_count(rig);
  size_t found = 0;
  for (size_t i = 0; i < count; ++i) {
    remap[i] = romface_take_marker_index(take, romface_rig_marker_name(rig, i));
    if (remap[i] >= 0) ++found;
  }
  return found;
}

}  // extern "C"
