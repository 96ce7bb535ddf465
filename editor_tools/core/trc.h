// TRC (Track Row Column) motion-capture files: reading and writing.
//
// Usage:
//   romface::tools::Take take;
//   romface::tools::TrcError error;
//   if (!romface::tools::load_trc("take.trc", take, error)) {
//     std::fprintf(stderr, "%s\n", error.to_string().c_str());  // take.trc:57:112: field ...
//   }
//   double chin_y = take.position(frame, *take.find_marker("Chin"))[1];  // NaN when missing
//
// What the reader accepts (the variants found in the wild, e.g. OpenSim's test files):
//   - the 5-line header: "PathFileType ...", the key row (DataRate CameraRate NumFrames ...), its
//     value row, the marker-name row ("Frame#  Time  M1 <tab><tab> M2 ..."), the X1/Y1/Z1 row.
//     Key and value rows may be separated by tabs, doubled tabs or spaces. Marker names are the
//     non-empty fields after Frame# and Time, wherever they sit (a misaligned row is fine).
//   - blank (whitespace-only) lines anywhere after the header are skipped.
//   - data fields: Frame# (integer), Time, then X Y Z per marker, tab separated, each optionally
//     space padded. Empty fields and NaN in any letter case are missing samples. E-notation is
//     fine. A short row leaves its trailing markers missing; extra fields must be empty.
//   - LF or CRLF line endings; trailing tabs; a missing final newline.
//   - NumFrames/NumMarkers that disagree with the rows/names present: the rows and names win and
//     a warning is recorded in Take::warnings.
//   - Units mm, cm or m (any letter case). Positions are kept in the file's units.
// What it rejects, with file, line and 1-based column (byte offset in the line) of the culprit:
//   empty files, a missing or malformed header, non-numeric or infinite fields, rows with extra
//   non-empty fields, and a file that ends in the middle of a row (an unterminated last row with
//   fewer fields than a full row). Frame numbers are not checked for order.
//
// Threading: every function is reentrant; nothing is global.
#pragma once

#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "big_alloc.h"

namespace romface::tools {

class Parallel;

enum class LengthUnit { millimetres, centimetres, metres };

// Millimetres per one unit (1, 10 or 1000).
double millimetres_per_unit(LengthUnit unit);
// "mm", "cm" or "m".
const char* unit_name(LengthUnit unit);

// One motion-capture take. Positions are frames x markers x 3 (X, Y, Z), in the file's units,
// NaN where the sample is missing.
struct Take {
  std::vector<std::string> marker_names;
  double data_rate_hz = 0.0;     // DataRate (frames per second)
  double camera_rate_hz = 0.0;   // CameraRate; equals data_rate_hz when the file has none
  LengthUnit units = LengthUnit::millimetres;
  std::string units_text = "mm";  // as written in the file
  std::string source_name;        // the 4th field of the PathFileType row (may be empty)
  double orig_data_rate_hz = 0.0;
  long orig_data_start_frame = 1;
  long orig_num_frames = 0;
  long header_num_frames = 0;     // NumFrames as written (may disagree with frame_count())
  long header_num_markers = 0;    // NumMarkers as written (may disagree with marker_count())
  std::vector<long> frame_numbers;  // Frame# column, one per row
  std::vector<double> times;        // Time column in seconds, one per row
  BigVector<double> positions;      // frame_count() * marker_count() * 3 (huge pages; see big_alloc.h)
  std::vector<std::string> warnings;  // "file:line: ..." for tolerated oddities

  std::size_t frame_count() const { return frame_numbers.size(); }
  std::size_t marker_count() const { return marker_names.size(); }
  // Pointer to the 3 coordinates of marker m in frame f (no bounds check beyond an assert).
  double* position(std::size_t frame, std::size_t marker);
  const double* position(std::size_t frame, std::size_t marker) const;
  // True when all three coordinates are present.
  bool present(std::size_t frame, std::size_t marker) const;
  std::optional<std::size_t> find_marker(std::string_view name) const;
  // Resize the position array for the current frame and marker counts (new samples are NaN).
  void resize(std::size_t frames, std::size_t markers);
};

// A data error: where it is and what is wrong. line/column are 1-based; 0 means "not known"
// (e.g. an I/O error). column counts bytes from the start of the line.
struct TrcError {
  std::string file;
  std::size_t line = 0;
  std::size_t column = 0;
  std::string message;

  // "file:line:column: message" (parts that are unknown are left out).
  std::string to_string() const;
};

// Parse a whole TRC file held in memory. file_name is used only in messages. take is replaced;
// the capacity of its position/frame/time arrays is reused, so parsing many files into one Take
// allocates only when a file is larger than any before. On failure returns false, fills error
// and leaves take in an unspecified (but valid) state. With a Parallel pool, big stretches of
// rows are cut at newlines and parsed on its threads; the take, warnings and the error reported
// (the first in the file) are the same as without.
bool parse_trc(std::string_view text, std::string_view file_name, Take& take, TrcError& error,
               Parallel* parallel = nullptr);

// Read and parse a file. The file is streamed in 1 MiB chunks (never held whole as text), so
// loading costs the positions (frames x markers x 3 doubles) plus about one chunk; the result,
// warnings and errors (with their line numbers) equal parse_trc's on the whole text.
bool load_trc(const std::string& path, Take& take, TrcError& error, Parallel* parallel = nullptr);

struct TrcWriteOptions {
  int decimals = 6;              // fixed decimals for positions; < 0: shortest round-trip form
  bool missing_as_nan = false;   // write missing samples as "NaN" instead of empty fields
};

// Format a take as TRC text (LF line endings, the standard 5-line header, a blank line, rows).
// Times are written in their shortest round-trip form.
std::string format_trc(const Take& take, const TrcWriteOptions& options = {});

// Write atomically: the text goes to "path.tmp" which is then renamed over path, so a reader
// never sees a half-written file. On failure returns false and fills error (the temp is removed).
bool save_trc(const std::string& path, const Take& take, TrcError& error,
              const TrcWriteOptions& options = {});

}  // namespace romface::tools
