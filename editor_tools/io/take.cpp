// Take: the editor tools' in-memory take, shared by every format's reader and writer.
#include "take.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>

namespace romface::tools {

double millimetres_per_unit(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::millimetres:
      return 1.0;
    case LengthUnit::centimetres:
      return 10.0;
    case LengthUnit::metres:
      return 1000.0;
  }
  return 1.0;
}

double metres_per_unit(LengthUnit unit) { return millimetres_per_unit(unit) * 0.001; }

std::optional<double> metres_per_unit(std::string_view units) {
  const std::optional<LengthUnit> unit = parse_unit(units);
  if (!unit) return std::nullopt;
  return metres_per_unit(*unit);
}

const char* unit_name(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::millimetres:
      return "mm";
    case LengthUnit::centimetres:
      return "cm";
    case LengthUnit::metres:
      return "m";
  }
  return "mm";
}

double* Take::position(std::size_t frame, std::size_t marker) {
  assert(frame < frame_count() && marker < marker_count());
  return positions.data() + (frame * marker_count() + marker) * 3;
}

const double* Take::position(std::size_t frame, std::size_t marker) const {
  assert(frame < frame_count() && marker < marker_count());
  return positions.data() + (frame * marker_count() + marker) * 3;
}

bool Take::present(std::size_t frame, std::size_t marker) const {
  const double* p = position(frame, marker);
  return !std::isnan(p[0]) && !std::isnan(p[1]) && !std::isnan(p[2]);
}

std::optional<std::size_t> Take::find_marker(std::string_view name) const {
  for (std::size_t i = 0; i < marker_names.size(); ++i) {
    if (marker_names[i] == name) return i;
  }
  return std::nullopt;
}

std::size_t Take::line_of_frame(std::size_t frame) const {
  const auto after =
      std::upper_bound(frame_lines.begin(), frame_lines.end(), frame,
                       [](std::size_t f, const std::pair<std::size_t, std::size_t>& mark) {
                         return f < mark.first;
                       });
  if (after == frame_lines.begin() || frame >= frame_count()) return 0;
  const std::pair<std::size_t, std::size_t>& mark = *(after - 1);
  return mark.second + (frame - mark.first);
}

std::string Take::frame_place(std::size_t frame) const {
  const std::size_t line = line_of_frame(frame);
  return (line ? "line " + std::to_string(line) + ", " : std::string()) + "frame " +
         std::to_string(frame + 1);
}

void convert_units(Take& take, LengthUnit to) {
  if (take.units == to) return;
  const double scale = millimetres_per_unit(take.units) / millimetres_per_unit(to);
  for (double& v : take.positions) v *= scale;
  take.units = to;
  take.units_text = unit_name(to);
}

void Take::resize(std::size_t frames, std::size_t markers) {
  marker_names.resize(markers);
  frame_numbers.resize(frames);
  times.resize(frames);
  positions.assign(frames * markers * 3, std::numeric_limits<double>::quiet_NaN());
}

namespace {

// A time or a rate in messages: "1 s", "0.0166667 s", "60 Hz".
std::string number_with_unit(double v, const char* unit) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.6g %s", v, unit);
  return buffer;
}

// A float's range: a double beyond it has no float (the conversion would be undefined).
bool fits_float(double v) {
  return std::fabs(v) <= static_cast<double>(std::numeric_limits<float>::max());
}

}  // namespace

std::optional<std::size_t> first_time_breaking(const Take& take, TimeRule rule,
                                               std::string* where) {
  const std::size_t frames = take.frame_count();
  const std::vector<double>& t = take.times;
  std::optional<std::size_t> found;
  if (t.size() != frames) found = std::min(t.size(), frames);
  for (std::size_t f = 0; !found && f < frames; ++f) {
    const double b = t[f] - t[0];
    if (!std::isfinite(b)) {
      found = f;
    } else if (f > 0) {
      const double a = t[f - 1] - t[0];
      const bool ok = rule == TimeRule::non_decreasing ? b >= a
                      : rule == TimeRule::increasing
                          ? b > a
                          : fits_float(b) && static_cast<float>(b) > static_cast<float>(a);
      if (!ok) found = f;
    }
  }
  if (where) {
    where->clear();
    if (found) {
      const std::size_t f = *found;
      *where = take.frame_place(f);
      if (f < t.size()) *where += ": time " + number_with_unit(t[f], "s");
    }
  }
  return found;
}

std::vector<double> times_from_zero(const Take& take, double rate_hz, bool strictly_as_floats,
                                    std::string* replaced) {
  const std::size_t frames = take.frame_count();
  const TimeRule rule =
      strictly_as_floats ? TimeRule::increasing_as_floats : TimeRule::non_decreasing;
  std::string where;
  const std::optional<std::size_t> broken =
      first_time_breaking(take, rule, replaced ? &where : nullptr);
  std::vector<double> times(frames);
  for (std::size_t frame = 0; frame < frames; ++frame)
    times[frame] =
        broken ? static_cast<double>(frame) / rate_hz : take.times[frame] - take.times[0];
  if (replaced) {
    replaced->clear();
    if (broken) {
      *replaced = "frame / " + number_with_unit(rate_hz, "Hz") + ", not the take's times: " + where;
      if (*broken < take.times.size() && !std::isfinite(take.times[*broken]))
        *replaced += " is not finite";
      else if (*broken < take.times.size())
        *replaced += strictly_as_floats
                         ? " does not increase on the previous frame's as a float (glTF key "
                           "times must increase)"
                         : " is before the previous frame's";
      else *replaced += " has no time";
    }
  }
  return times;
}

bool check_times_increase(const Take& take, std::string& error) {
  std::string where;
  const std::optional<std::size_t> f = first_time_breaking(take, TimeRule::increasing, &where);
  if (!f) return true;
  error = where;
  if (*f > 0 && *f < take.times.size() && std::isfinite(take.times[*f]))
    error += " does not increase on the previous frame's (" +
             number_with_unit(take.times[*f - 1], "s") + ")";
  else error += " is not a usable time";
  error +=
      ": the gap fill and the low-pass need times that increase (they treat the frames as evenly "
      "spaced, " +
      number_with_unit(1.0 / take.data_rate_hz, "s") + " apart)";
  return false;
}

std::string TakeError::to_string() const {
  std::string out = file.empty() ? std::string("<take>") : file;
  if (line > 0) {
    out += ':';
    out += std::to_string(line);
    if (column > 0) {
      out += ':';
      out += std::to_string(column);
    }
  }
  out += ": ";
  out += message;
  return out;
}

namespace {

char lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}

}  // namespace

std::optional<LengthUnit> parse_unit(std::string_view text) {
  auto pad = [](char c) { return c == ' ' || c == '\t' || c == '\0' || c == '\r' || c == '\n'; };
  while (!text.empty() && pad(text.front())) text.remove_prefix(1);
  while (!text.empty() && pad(text.back())) text.remove_suffix(1);
  if (iequals(text, "mm") || iequals(text, "millimeters") || iequals(text, "millimetres") ||
      iequals(text, "millimeter") || iequals(text, "millimetre"))
    return LengthUnit::millimetres;
  if (iequals(text, "cm") || iequals(text, "centimeters") || iequals(text, "centimetres") ||
      iequals(text, "centimeter") || iequals(text, "centimetre"))
    return LengthUnit::centimetres;
  if (iequals(text, "m") || iequals(text, "meters") || iequals(text, "metres") ||
      iequals(text, "meter") || iequals(text, "metre"))
    return LengthUnit::metres;
  return std::nullopt;
}

const char* format_name(TakeFormat format) {
  switch (format) {
    case TakeFormat::trc:
      return "TRC";
    case TakeFormat::c3d:
      return "C3D";
    case TakeFormat::baked:
      return ".take";
  }
  return "TRC";
}

namespace {
// Closes and removes the temporary file unless released: every early return and an exception
// out of `produce` leave nothing behind.
struct TempFile {
  std::string name;
  std::FILE* file = nullptr;
  bool keep = false;
  ~TempFile() {
    if (file) std::fclose(file);
    if (!keep) std::remove(name.c_str());
  }
};
std::error_code os_error(int value) { return {value ? value : EIO, std::system_category()}; }
}  // namespace

AtomicWriteFailure write_temp_file(
    const std::string& path,
    const std::function<bool(const ByteSink& sink, std::string& why)>& produce,
    const AtomicWriteOptions& options) {
  static std::atomic<unsigned> counter{0};
  AtomicWriteFailure failure;
  failure.temp = path + ".tmp." + std::to_string(static_cast<long>(getpid())) + "." +
                 std::to_string(counter.fetch_add(1));
  const auto fail = [&failure](AtomicWriteFailure::Step step, int value) {
    failure.step = step;
    failure.os_error = os_error(value);
    return failure;
  };
  TempFile temp{failure.temp};
  temp.file = std::fopen(temp.name.c_str(), "wb");
  if (!temp.file) {
    temp.keep = true;  // nothing was created
    return fail(AtomicWriteFailure::Step::create, errno);
  }
  int write_errno = 0;
  std::FILE* file = temp.file;
  const bool produced = produce(
      [&](const void* bytes, std::size_t size) {
        if (size == 0 || std::fwrite(bytes, 1, size, file) == size) return true;
        write_errno = errno ? errno : EIO;
        return false;
      },
      failure.why);
  if (write_errno != 0) return fail(AtomicWriteFailure::Step::write, write_errno);
  if (!produced) {
    failure.step = AtomicWriteFailure::Step::produce;
    return failure;
  }
  if (std::fflush(file) != 0) return fail(AtomicWriteFailure::Step::write, errno);
  if (options.sync && fsync(fileno(file)) != 0) return fail(AtomicWriteFailure::Step::write, errno);
  temp.file = nullptr;
  if (std::fclose(file) != 0) return fail(AtomicWriteFailure::Step::write, errno);
  temp.keep = true;
  failure.why.clear();
  return failure;
}

AtomicWriteFailure write_file_atomically(
    const std::string& path,
    const std::function<bool(const ByteSink& sink, std::string& why)>& produce,
    const AtomicWriteOptions& options) {
  AtomicWriteFailure failure = write_temp_file(path, produce, options);
  if (failure) return failure;
  std::error_code ec;
  std::filesystem::rename(failure.temp, path, ec);
  if (ec) {
    std::remove(failure.temp.c_str());
    failure.step = AtomicWriteFailure::Step::rename;
    failure.os_error = ec;
  }
  return failure;
}

bool is_temp_file_of(const std::string& file_name, const std::string& output_name, long& pid) {
  const std::string stem = output_name + ".tmp.";
  if (file_name.size() <= stem.size() || file_name.compare(0, stem.size(), stem) != 0) return false;
  const std::size_t dot = file_name.find('.', stem.size());
  const auto digits = [&file_name](std::size_t from, std::size_t to) {
    if (from >= to || to - from > 18) return false;
    for (std::size_t i = from; i < to; ++i)
      if (file_name[i] < '0' || file_name[i] > '9') return false;
    return true;
  };
  if (dot == std::string::npos || !digits(stem.size(), dot) || !digits(dot + 1, file_name.size()))
    return false;
  pid = std::stol(file_name.substr(stem.size(), dot - stem.size()));
  return true;
}

bool write_file_atomically(
    const std::string& path,
    const std::function<bool(const ByteSink& sink, std::string& why)>& produce, TakeError& error) {
  error = TakeError{};
  error.file = path;
  const AtomicWriteFailure failure = write_file_atomically(path, produce, AtomicWriteOptions{});
  const std::string reason = failure.os_error.message();
  switch (failure.step) {
    case AtomicWriteFailure::Step::none:
      return true;
    case AtomicWriteFailure::Step::create:
      error.message = "cannot create " + failure.temp + ": " + reason;
      break;
    case AtomicWriteFailure::Step::write:
      error.message = "cannot write " + failure.temp + ": " + reason;
      break;
    case AtomicWriteFailure::Step::produce:
      error.message = failure.why;
      break;
    case AtomicWriteFailure::Step::rename:
      error.message = "cannot rename " + failure.temp + " to " + path + ": " + reason;
      break;
  }
  return false;
}

}  // namespace romface::tools
