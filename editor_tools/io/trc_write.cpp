// TRC writer: the standard 5-line header, a blank line, tab-separated rows. Written to a temp file
// and renamed so an interrupted `clean` never leaves a half-written take behind.
#include "trc.h"

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace romface::tools {

namespace {

void append_double(std::string& out, double value, int decimals) {
  char buffer[64];
  std::to_chars_result r{};
  if (decimals < 0) {
    r = std::to_chars(buffer, buffer + sizeof buffer, value);
  } else {
    r = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  }
  if (r.ec != std::errc()) {  // |value| too large for fixed in 64 chars: fall back to shortest
    r = std::to_chars(buffer, buffer + sizeof buffer, value);
  }
  out.append(buffer, static_cast<std::size_t>(r.ptr - buffer));
}

void append_time(std::string& out, double value) {
  char buffer[64];
  std::to_chars_result r = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed);
  if (r.ec != std::errc()) r = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, static_cast<std::size_t>(r.ptr - buffer));
}

}  // namespace

std::string format_trc(const Take& take, const TrcWriteOptions& options) {
  const std::size_t frames = take.frame_count();
  const std::size_t markers = take.marker_count();
  std::string out;
  out.reserve(256 + markers * 32 + frames * (16 + markers * 3 * 14));

  out += "PathFileType\t4\t(X/Y/Z)\t";
  out += take.source_name;
  out += "\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame"
         "\tOrigNumFrames\n";
  append_double(out, take.data_rate_hz, -1);
  out += '\t';
  append_double(out, take.camera_rate_hz > 0.0 ? take.camera_rate_hz : take.data_rate_hz, -1);
  out += '\t';
  out += std::to_string(frames);
  out += '\t';
  out += std::to_string(markers);
  out += '\t';
  out += unit_name(take.units);
  out += '\t';
  append_double(out, take.orig_data_rate_hz > 0.0 ? take.orig_data_rate_hz : take.data_rate_hz, -1);
  out += '\t';
  out += std::to_string(take.orig_data_start_frame);
  out += '\t';
  out += std::to_string(take.orig_num_frames > 0 ? take.orig_num_frames : static_cast<long>(frames));
  out += "\nFrame#\tTime";
  for (const std::string& name : take.marker_names) {
    out += '\t';
    out += name;
    out += "\t\t";
  }
  out += "\n\t";
  for (std::size_t m = 1; m <= markers; ++m) {
    const std::string index = std::to_string(m);
    out += "\tX" + index + "\tY" + index + "\tZ" + index;
  }
  out += "\n\n";
  for (std::size_t f = 0; f < frames; ++f) {
    out += std::to_string(take.frame_numbers[f]);
    out += '\t';
    append_time(out, take.times[f]);
    const double* row = take.positions.data() + f * markers * 3;
    for (std::size_t c = 0; c < markers * 3; ++c) {
      out += '\t';
      if (std::isnan(row[c])) {
        if (options.missing_as_nan) out += "NaN";
      } else {
        append_double(out, row[c], options.decimals);
      }
    }
    out += '\n';
  }
  return out;
}

bool save_trc(const std::string& path, const Take& take, TakeError& error,
              const TrcWriteOptions& options) {
  const std::string text = format_trc(take, options);
  return write_file_atomically(
      path, [&text](const ByteSink& sink, std::string&) { return sink(text.data(), text.size()); }, error);
}

}  // namespace romface::tools
