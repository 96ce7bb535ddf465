// One take I/O: the reader picked by content, the writer by the output's extension.
#include "take_io.h"

#include <romface/romface.h>

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

namespace romface::tools {

namespace {

constexpr char kTakeMagic[8] = {'R', 'F', 'T', 'A', 'K', 'E', 0, 0};

char lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

bool ends_with_nocase(std::string_view text, std::string_view suffix) {
  if (text.size() < suffix.size()) return false;
  text.remove_prefix(text.size() - suffix.size());
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (lower(text[i]) != suffix[i]) return false;
  return true;
}

// What a file that is no take starts with, for the message: printable bytes, others escaped.
std::string describe_start(const unsigned char* data, std::size_t size) {
  std::string out;
  for (std::size_t i = 0; i < size && i < 16; ++i) {
    const unsigned char c = data[i];
    if (c >= 0x20 && c < 0x7f && c != '"' && c != '\\') {
      out += static_cast<char>(c);
    } else {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\x%02x", c);
      out += buffer;
    }
  }
  return out;
}

bool take_from_baked(romface_take* loaded, Take& take, TakeError& error);

// A .take from a file, or (data != NULL) from its bytes in memory, named `path` in messages.
bool load_baked(const std::string& path, Take& take, TakeError& error,
                const std::string* data = nullptr) {
  romface_take* loaded = nullptr;
  romface_error runtime_error{};
  romface_load_desc desc{};
  desc.source_name = path.c_str();
  const romface_result result =
      data ? romface_take_load_memory(data->data(), data->size(), &desc, &loaded, &runtime_error)
           : romface_take_load_file(path.c_str(), nullptr, &loaded, &runtime_error);
  if (result != ROMFACE_OK) {
    error.message = runtime_error.message;
    // The runtime's messages already name the file; keep them as they are.
    error.file.clear();
    return false;
  }
  return take_from_baked(loaded, take, error);
}

// The tools' Take of a loaded .take (which it releases).
bool take_from_baked(romface_take* loaded, Take& take, TakeError& error) {
  const BakedTake baked(loaded);
  const std::size_t markers = romface_take_marker_count(loaded);
  const std::size_t frames = romface_take_frame_count(loaded);
  take = Take{};
  take.format = TakeFormat::baked;
  take.marker_names.resize(markers);
  for (std::size_t m = 0; m < markers; ++m)
    take.marker_names[m] = romface_take_marker_name(loaded, m);
  take.data_rate_hz = romface_take_rate_hz(loaded);
  take.camera_rate_hz = take.data_rate_hz;
  take.orig_data_rate_hz = take.data_rate_hz;
  take.units_text = romface_take_units(loaded);
  take.units = parse_unit(take.units_text).value_or(LengthUnit::millimetres);
  take.header_num_frames = static_cast<long>(frames);
  take.header_num_markers = static_cast<long>(markers);
  take.orig_num_frames = static_cast<long>(frames);
  take.resize(frames, markers);
  for (std::size_t f = 0; f < frames; ++f) {
    take.frame_numbers[f] = static_cast<long>(f) + 1;
    take.times[f] = romface_take_frame_time(loaded, f);
    if (!(std::fabs(take.times[f]) < kMaxTimeSeconds)) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "TIME[%zu] is %g s, beyond +-2^32 s (the take readers' limit for times)", f,
                    take.times[f]);
      error.message = text;
      return false;
    }
    const float* row = romface_take_frame_markers(loaded, f);
    double* out = take.positions.data() + f * markers * 3;
    for (std::size_t i = 0; i < markers * 3; ++i) out[i] = static_cast<double>(row[i]);
  }
  return true;
}

bool save_baked(const std::string& path, const Take& take, TakeError& error, bool cleaned) {
  const BakedTake baked = make_baked_take(take, cleaned, error.message);
  if (!baked) return false;
  romface_error runtime_error{};
  if (romface_take_save_file(baked.get(), path.c_str(), &runtime_error) != ROMFACE_OK) {
    error.message = runtime_error.message;
    error.file.clear();
    return false;
  }
  return true;
}

}  // namespace

BakedTake make_baked_take(const Take& take, bool cleaned, std::string& error,
                          BigVector<double>* release, std::string* times_replaced) {
  // The times first (before `release`): the take's own when they do not go back.
  std::string replaced;
  times_from_zero(take, take.data_rate_hz, false, &replaced);
  if (times_replaced) *times_replaced = replaced;
  const bool keep_times = replaced.empty();
  // Positions within a float's range (every reader's are): beyond it, missing rather than an
  // undefined conversion.
  const double most = static_cast<double>(std::numeric_limits<float>::max());
  std::vector<float> markers(take.positions.size());
  for (std::size_t i = 0; i < markers.size(); ++i)
    markers[i] = std::fabs(take.positions[i]) <= most ? static_cast<float>(take.positions[i])
                                                      : std::numeric_limits<float>::quiet_NaN();
  if (release) BigVector<double>().swap(*release);
  std::vector<const char*> names;
  names.reserve(take.marker_names.size());
  for (const std::string& name : take.marker_names) names.push_back(name.c_str());
  romface_take_desc desc{};
  desc.marker_count = names.size();
  desc.marker_names = names.data();
  desc.frame_count = take.frame_count();
  desc.rate_hz = take.data_rate_hz;
  desc.times = keep_times ? take.times.data() : nullptr;
  desc.markers = markers.data();
  desc.units = unit_name(take.units);
  desc.flags = cleaned ? static_cast<uint32_t>(ROMFACE_TAKE_CLEANED) : 0u;
  romface_take* created = nullptr;
  romface_error runtime_error{};
  if (romface_take_create(&desc, &created, &runtime_error) != ROMFACE_OK) {
    error = runtime_error.message;
    return nullptr;
  }
  return BakedTake(created);
}

std::optional<TakeFormat> detect_take_format(const void* data, std::size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  if (size >= sizeof kTakeMagic && std::memcmp(bytes, kTakeMagic, sizeof kTakeMagic) == 0)
    return TakeFormat::baked;
  if (looks_like_c3d(data, size)) return TakeFormat::c3d;
  // TRC: "PathFileType" after an optional UTF-8 byte-order mark and spaces.
  std::size_t i = 0;
  if (size >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF) i = 3;
  while (i < size && (bytes[i] == ' ' || bytes[i] == '\t')) ++i;
  static constexpr char kTrc[] = "pathfiletype";
  std::size_t k = 0;
  while (k < sizeof kTrc - 1 && i + k < size && lower(static_cast<char>(bytes[i + k])) == kTrc[k])
    ++k;
  if (k == sizeof kTrc - 1) return TakeFormat::trc;
  return std::nullopt;
}

std::optional<TakeFormat> take_format_for_path(std::string_view path) {
  if (ends_with_nocase(path, ".trc")) return TakeFormat::trc;
  if (ends_with_nocase(path, ".c3d")) return TakeFormat::c3d;
  if (ends_with_nocase(path, ".take")) return TakeFormat::baked;
  return std::nullopt;
}

namespace {

// A stream that is not a regular file (a pipe, `<(gunzip -c take.trc.gz)`, /dev/stdin) read
// whole into `data`: its first bytes, once read to tell the format, cannot be read again.
bool read_stream(std::FILE* file, std::string& data, TakeError& error) {
  char buffer[1 << 16];
  for (;;) {
    const std::size_t got = std::fread(buffer, 1, sizeof buffer, file);
    if (data.size() + got > kTakeStreamMaxBytes) {
      error.message = "more than " + std::to_string(kTakeStreamMaxBytes >> 20) +
                      " MiB from a stream (not a regular file): the readers' limit there; save it "
                      "to a file";
      return false;
    }
    data.append(buffer, got);
    if (got < sizeof buffer) break;
  }
  if (std::ferror(file)) {
    error.message = std::string("read error: ") + std::strerror(errno);
    return false;
  }
  return true;
}

// The first bytes of `path` (or, when it is no regular file, all of it into `stream`).
bool read_head(const std::string& path, unsigned char* head, std::size_t size, std::size_t& got,
               std::string& stream, bool& streamed, TakeError& error) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) {
    error.message = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  struct stat st {};
  streamed = ::fstat(fileno(file), &st) == 0 && !S_ISREG(st.st_mode);
  bool ok = true;
  if (streamed) {
    ok = read_stream(file, stream, error);
    got = std::min(size, stream.size());
    std::memcpy(head, stream.data(), got);
  } else {
    got = std::fread(head, 1, size, file);
    if (std::ferror(file) != 0) {
      error.message = std::string("read error: ") + std::strerror(errno);
      ok = false;
    }
  }
  std::fclose(file);
  return ok;
}

// A take read whole from a stream: parsed from memory by its reader.
bool parse_stream(const std::string& path, const std::string& data, TakeFormat format, Take& take,
                  TakeError& error, const TakeReadOptions& options, Parallel* parallel) {
  switch (format) {
    case TakeFormat::trc: {
      TrcReadOptions trc;
      trc.rate_from = options.rate_from;
      return parse_trc(data, path, take, error, parallel, trc);
    }
    case TakeFormat::c3d: {
      C3dReadOptions c3d;
      c3d.subject = options.subject;
      c3d.origin_is_missing = options.origin_is_missing;
      return parse_c3d(data.data(), data.size(), path, take, error, c3d);
    }
    case TakeFormat::baked:
      return load_baked(path, take, error, &data);
  }
  return false;
}

}  // namespace

bool load_take(const std::string& path, Take& take, TakeError& error,
               const TakeReadOptions& options, Parallel* parallel) {
  error = TakeError{};
  error.file = path;
  unsigned char head[512];
  std::size_t got = 0;
  std::string stream;
  bool streamed = false;
  if (!read_head(path, head, sizeof head, got, stream, streamed, error)) return false;
  if (got == 0) {
    error.message = "empty file (0 bytes): not a take";
    return false;
  }
  const std::optional<TakeFormat> format = detect_take_format(head, got);
  if (!format) {
    if (std::optional<std::string> utf16 = utf16_refusal(head, got)) {
      error.message = std::move(*utf16);
      return false;
    }
    error.message =
        "not a take: neither C3D (no 0x50 key in byte 2), TRC (no \"PathFileType\" "
        "first line) nor .take (no RFTAKE magic); it starts with \"" +
        describe_start(head, got) + "\"";
    return false;
  }
  bool ok = false;
  if (streamed) {
    ok = parse_stream(path, stream, *format, take, error, options, parallel);
    if (ok) take.format = *format;
    return ok;
  }
  switch (*format) {
    case TakeFormat::trc: {
      TrcReadOptions trc;
      trc.rate_from = options.rate_from;
      ok = load_trc(path, take, error, parallel, trc);
      break;
    }
    case TakeFormat::c3d: {
      C3dReadOptions c3d;
      c3d.subject = options.subject;
      c3d.origin_is_missing = options.origin_is_missing;
      ok = load_c3d(path, take, error, c3d);
      break;
    }
    case TakeFormat::baked:
      ok = load_baked(path, take, error);
      break;
  }
  if (ok) take.format = *format;
  return ok;
}

bool save_take(const std::string& path, const Take& take, TakeError& error,
               const TakeWriteOptions& options) {
  error = TakeError{};
  error.file = path;
  const std::optional<TakeFormat> format = take_format_for_path(path);
  if (!format) {
    error.message = "unknown take format: the output's name must end in .trc, .c3d or .take";
    return false;
  }
  switch (*format) {
    case TakeFormat::trc: {
      TrcWriteOptions trc;
      trc.decimals = options.trc_decimals;
      return save_trc(path, take, error, trc);
    }
    case TakeFormat::c3d:
      return save_c3d(path, take, error);
    case TakeFormat::baked:
      return save_baked(path, take, error, options.cleaned);
  }
  return false;
}

}  // namespace romface::tools
