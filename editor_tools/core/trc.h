// TRC (Track Row Column) motion-capture files: reading and writing.
//
// Usage:
//   romface::tools::Take take;
//   romface::tools::TakeError error;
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

#include "take.h"

namespace romface::tools {

class Parallel;

struct TrcReadOptions {
  // When the Time column's steps disagree with DataRate (a warning names both): use the header's
  // DataRate (default) or the rate the Time column implies.
  RateSource rate_from = RateSource::header;
};

// Parse a whole TRC file held in memory. file_name is used only in messages. take is replaced;
// the capacity of its position/frame/time arrays is reused, so parsing many files into one Take
// allocates only when a file is larger than any before. On failure returns false, fills error
// and leaves take in an unspecified (but valid) state. With a Parallel pool, big stretches of
// rows are cut at newlines and parsed on its threads; the take, warnings and the error reported
// (the first in the file) are the same as without.
bool parse_trc(std::string_view text, std::string_view file_name, Take& take, TakeError& error,
               Parallel* parallel = nullptr, const TrcReadOptions& options = {});

// Read and parse a file. The file is streamed in 1 MiB chunks (never held whole as text), so
// loading costs the positions (frames x markers x 3 doubles) plus about one chunk; the result,
// warnings and errors (with their line numbers) equal parse_trc's on the whole text.
bool load_trc(const std::string& path, Take& take, TakeError& error, Parallel* parallel = nullptr,
              const TrcReadOptions& options = {});

struct TrcWriteOptions {
  int decimals = 6;              // fixed decimals for positions; < 0: shortest round-trip form
  bool missing_as_nan = false;   // write missing samples as "NaN" instead of empty fields
};

// Format a take as TRC text (LF line endings, the standard 5-line header, a blank line, rows).
// Times are written in their shortest round-trip form.
std::string format_trc(const Take& take, const TrcWriteOptions& options = {});

// Write atomically: the text goes to "path.tmp" which is then renamed over path, so a reader
// never sees a half-written file. On failure returns false and fills error (the temp is removed).
bool save_trc(const std::string& path, const Take& take, TakeError& error,
              const TrcWriteOptions& options = {});

}  // namespace romface::tools
