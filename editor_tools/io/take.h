// A motion-capture take as the editor tools hold it, whatever file it came from (TRC, C3D or the
// runtime's .take), and the error every take reader and writer reports.
//
// Positions are kept in the file's units (Take::units); readers never rescale. Missing samples
// are NaN. take_io.h opens and saves a take by its content / the output's extension; trc.h and
// c3d.h are the per-format readers and writers underneath.
//
// Threading: plain data; every function is reentrant.
#pragma once

#include <cmath>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <system_error>
#include <string_view>
#include <utility>
#include <vector>

#include "big_alloc.h"

namespace romface::tools {

enum class LengthUnit { millimetres, centimetres, metres };

// Millimetres per one unit (1, 10 or 1000).
double millimetres_per_unit(LengthUnit unit);
// Metres per one unit (0.001, 0.01 or 1).
double metres_per_unit(LengthUnit unit);
// Metres per one unit of a units text (parse_unit's spellings: a stream's or a .take's units);
// nullopt when the text names no unit (callers then keep the profile's units: no scaling).
std::optional<double> metres_per_unit(std::string_view units);
// "mm", "cm" or "m".
const char* unit_name(LengthUnit unit);
// "mm", "cm", "m" in any letter case, with surrounding spaces and NULs ignored (C3D pads them);
// "millimeters"/"millimetres" etc. too. nullopt for anything else.
std::optional<LengthUnit> parse_unit(std::string_view text);

// The file format a take was read from or is written to.
enum class TakeFormat { trc, c3d, baked };
// "TRC", "C3D" or ".take".
const char* format_name(TakeFormat format);

// Every reader's times lie within +-kMaxTimeSeconds (2^32 s, 136 years: Unix times fit, and any
// difference of two fits a 64-bit count of nanoseconds, as replaying at the take's clock needs).
inline constexpr double kMaxTimeSeconds = 4294967296.0;
// Every reader's frame rates are at most kMaxRateHz (a megahertz: optical capture runs at up to a
// few kilohertz; a rate like 1e300 Hz would make the low-pass filter's coefficients meaningless).
inline constexpr double kMaxRateHz = 1e6;

// Where a take's frame rate comes from when the file gives it twice (TRC: the header's DataRate
// and the Time column).
enum class RateSource { header, time };

// One motion-capture take. Positions are frames x markers x 3 (X, Y, Z), in the file's units,
// NaN where the sample is missing.
struct Take {
  std::vector<std::string> marker_names;
  // One per marker when the file has them (C3D POINT:DESCRIPTIONS), else empty.
  std::vector<std::string> marker_descriptions;
  double data_rate_hz = 0.0;    // DataRate (frames per second)
  double camera_rate_hz = 0.0;  // CameraRate; equals data_rate_hz when the file has none
  LengthUnit units = LengthUnit::millimetres;
  std::string units_text = "mm";        // as written in the file
  std::string source_name;              // TRC: the 4th field of the PathFileType row (may be empty)
  TakeFormat format = TakeFormat::trc;  // what it was read from
  // The capture system and software that wrote the file, when it says (C3D MANUFACTURER:
  // "COMPANY, SOFTWARE VERSION"); empty otherwise.
  std::string system;
  double orig_data_rate_hz = 0.0;
  long orig_data_start_frame = 1;
  long orig_num_frames = 0;
  long header_num_frames = 0;       // NumFrames as written (may disagree with frame_count())
  long header_num_markers = 0;      // NumMarkers as written (may disagree with marker_count())
  std::vector<long> frame_numbers;  // Frame# column (C3D: first frame + index), one per frame
  // Seconds, one per frame, as the file wrote them (C3D: (frame number - 1) / rate). Every reader
  // refuses times that are not finite or that decrease; equal times (a row repeated) are read.
  std::vector<double> times;
  // TRC: where the frames sit in the file, for messages: (frame, line) pairs, at the first frame
  // and wherever the lines jump (blank lines), so frame f is on line_of_frame(f). Empty for the
  // formats without lines.
  std::vector<std::pair<std::size_t, std::size_t>> frame_lines;
  BigVector<double> positions;  // frame_count() * marker_count() * 3 (huge pages; see big_alloc.h)
  std::vector<std::string> warnings;  // "file:line: ..." (C3D: "file: ...") for tolerated oddities

  std::size_t frame_count() const { return frame_numbers.size(); }
  std::size_t marker_count() const { return marker_names.size(); }
  // Pointer to the 3 coordinates of marker m in frame f (no bounds check beyond an assert).
  double* position(std::size_t frame, std::size_t marker);
  const double* position(std::size_t frame, std::size_t marker) const;
  // True when all three coordinates are present.
  bool present(std::size_t frame, std::size_t marker) const;
  std::optional<std::size_t> find_marker(std::string_view name) const;
  // The line of frame f in the file (frame_lines), 0 when not known.
  std::size_t line_of_frame(std::size_t frame) const;
  // Frame f for messages: "line 8, frame 3" (frames 1-based; the line when known).
  std::string frame_place(std::size_t frame) const;
  // Resize the position array for the current frame and marker counts (new samples are NaN).
  void resize(std::size_t frames, std::size_t markers);
};

// The take's times from 0 (each minus the first) when they are finite and do not decrease (with
// `strictly_as_floats`: increase strictly once rounded to float, as glTF key times must), else
// frame / rate_hz. The one rule the viewer's playback and bake's key times share. When the times
// are replaced, `replaced` (may be NULL) says so and why, for a warning ("frame / 60 Hz, not the
// take's times: line 8, frame 3: time 1 s does not increase on the previous frame's as a float
// (glTF key times must increase)"); else it is cleared.
std::vector<double> times_from_zero(const Take& take, double rate_hz, bool strictly_as_floats,
                                    std::string* replaced = nullptr);

// What a take's times must do from frame to frame: not go back (a .take's, the viewer's
// playback), increase (the gap fill and the low-pass), increase once rounded to float (glTF key
// times).
enum class TimeRule { non_decreasing, increasing, increasing_as_floats };

// The first frame whose time breaks `rule` against the previous frame's, or is not finite (or is
// missing: times.size() != frame_count()); nullopt when none does. `where` (may be NULL) gets
// "line 8, frame 3: time 1 s" (the line when known; frames 1-based).
std::optional<std::size_t> first_time_breaking(const Take& take, TimeRule rule,
                                               std::string* where = nullptr);

// The gap fill and the low-pass treat frames as evenly spaced at data_rate_hz: a take whose time
// stands still (or goes back) cannot be cleaned so. False with `error` ("line 8, frame 3: time 1
// s does not increase on the previous frame's (1 s): ...") at the first such frame.
bool check_times_increase(const Take& take, std::string& error);

// Rescales a take's positions to `to` (units and units_text follow; NaN stays NaN).
void convert_units(Take& take, LengthUnit to);

// A data error: where it is and what is wrong. line/column are 1-based; 0 means "not known"
// (e.g. an I/O error, or a binary file, whose messages give the byte offset instead). column
// counts bytes from the start of the line.
struct TakeError {
  std::string file;
  std::size_t line = 0;
  std::size_t column = 0;
  std::string message;

  // "file:line:column: message" (parts that are unknown are left out).
  std::string to_string() const;
};

// Bytes handed to a writer's sink; false stops the write.
using ByteSink = std::function<bool(const void* bytes, std::size_t size)>;

// The temp-file-then-rename writer of one file (save_trc, save_c3d; the `romface` commands write
// theirs together through write_temp_file below and pipeline/output_set.h, which renames them
// all at the end). Writes `path` atomically: `produce` streams the file's bytes into the sink
// it is given, which writes them to a temporary file beside `path` ("path.tmp.<pid>.<n>",
// unique per process and call), renamed over `path` once everything is written (fsync'ed first
// when options.sync) and closed; readers see the old file or the whole new one. On any failure,
// or an exception out of `produce`, the temporary is removed.
struct AtomicWriteOptions {
  bool sync = false;  // fsync the data before the rename (durable across a power loss)
};
struct AtomicWriteFailure {
  enum class Step { none, create, write, produce, rename };
  Step step = Step::none;    // none: written
  std::error_code os_error;  // create / write / rename: the OS reason
  std::string temp;          // the temporary file's name
  std::string why;           // produce: its own reason (it returned false with `why` set)
  explicit operator bool() const { return step != Step::none; }
};
AtomicWriteFailure write_file_atomically(
    const std::string& path,
    const std::function<bool(const ByteSink& sink, std::string& why)>& produce,
    const AtomicWriteOptions& options);

// The first half of write_file_atomically, for writers that rename several files together
// (pipeline/output_set.h): writes the temporary "path.tmp.<pid>.<n>" (failure.temp) whole,
// closed (fsync'ed first when options.sync), and keeps it; `path` is not touched. On failure
// (step create, write or produce) the temporary is removed.
AtomicWriteFailure write_temp_file(
    const std::string& path,
    const std::function<bool(const ByteSink& sink, std::string& why)>& produce,
    const AtomicWriteOptions& options);

// Whether `file_name` (a name in a folder, no slash) is a temporary of write_temp_file for the
// file named `output_name` in the same folder: exactly output_name + ".tmp.<pid>.<n>" (decimal
// digits); `pid` receives its writer's process id.
bool is_temp_file_of(const std::string& file_name, const std::string& output_name, long& pid);

// write_file_atomically with the failure as a TakeError (file = path): "cannot create TEMP:
// reason", "cannot write TEMP: reason", "cannot rename TEMP to PATH: reason", or produce's `why`.
bool write_file_atomically(
    const std::string& path,
    const std::function<bool(const ByteSink& sink, std::string& why)>& produce, TakeError& error);

}  // namespace romface::tools
