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
// What the reader accepts (the variants found in the wild: OpenSim's test files, Motion Analysis,
// FiLMBOX, Pose2Sim, OpenCap, caliscope and pyomeca exports; tests/tools/trc_real_files.cpp reads
// 36 of them):
//   - the 5-line header: "PathFileType ...", the key row (DataRate CameraRate NumFrames ...), its
//     value row, the marker-name row ("Frame#  Time  M1 <tab><tab> M2 ..."), the X1/Y1/Z1 row.
//     Key and value rows may be separated by tabs, doubled tabs or spaces. Marker names are the
//     non-empty fields after Frame# and Time, wherever they sit (a misaligned row is fine).
//   - comma-separated files ("CSV TRC": the first line starts "PathFileType,"): every line is then
//     read with commas instead of tabs, the padding commas of the header lines are ignored and a
//     line of commas only is blank.
//   - blank (whitespace-only) lines anywhere after the header are skipped.
//   - data fields: Frame# (integer), Time, then X Y Z per marker, tab separated, each optionally
//     space padded. Empty fields and NaN in any letter case are missing samples. E-notation is
//     fine. A short row leaves its trailing markers missing.
//   - rows longer than the name row (Motion Analysis writes markers it has no name for): the
//     named markers are read, the extra fields must be numbers or empty and are not kept; one
//     warning gives the first such row, their count and the most extra fields.
//   - LF or CRLF line endings; trailing tabs; a missing final newline.
//   - NumFrames/NumMarkers that disagree with the rows/names present: the rows and names win and
//     a warning is recorded in Take::warnings.
//   - Units mm, cm or m (any letter case). Positions are kept in the file's units.
//   - a Time column whose steps disagree with DataRate (by more than 1% plus what the Time
//     column's rounding explains): a warning names both rates and the one used. The Time
//     column's rate is 1 / the mean of the steps within 50% of the median step (robust to
//     repeated times, gaps and a stray last row). TrcReadOptions::rate_from chooses the rate:
//     DataRate (RateSource::header, the default) or the Time column's (RateSource::time: then
//     Take::data_rate_hz is the Time column's rate). Take::times is the column as written either
//     way; when the two agree, data_rate_hz is DataRate either way.
//   - repeated times (a row's time equal to the previous row's: usable, baked takes allow equal
//     times) and breaks in the Frame# sequence (gaps, repeats, going back): kept as written, one
//     warning per kind at the first such row with their count.
//   Warnings are "file:line: message", in this order: the header's, NumFrames, NumMarkers, extra
//   fields, Frame# breaks, repeated times, the rate.
// What it rejects, with file, line and 1-based column (byte offset in the line) of the culprit:
//   empty files; a missing or malformed header, or one cut short ("file ends in the header ...;
//   is it truncated?"); a file that names no markers (NumMarkers 0: nothing could be matched to
//   a profile); non-numeric or infinite fields (past the named markers too); a time less than
//   the previous row's (the runtime needs non-decreasing times); a file that ends in the middle
//   of a row (an unterminated last row with fewer fields than a full row).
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
  // With a Parallel pool: the fewest bytes of rows a thread is given (a window of rows is cut
  // into at most bytes / min_piece_bytes pieces). Results never depend on it; tests and the
  // fuzzer set it to 1 so that even a tiny file is cut between threads.
  std::size_t min_piece_bytes = std::size_t{96} << 10;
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
  int decimals = 6;             // fixed decimals for positions; < 0: shortest round-trip form
  bool missing_as_nan = false;  // write missing samples as "NaN" instead of empty fields
};

// Writes `take` as TRC to `sink` (LF line endings, the standard 5-line header, a blank line,
// rows; times in their shortest round-trip fixed form). Rows are formatted a few hundred at a
// time, on `parallel`'s threads when given, and handed to `sink` in order: the bytes do not
// depend on the thread count and a long take is never held whole as text. False as soon as
// `sink` returns false. The one TRC writer: format_trc, save_trc and the CLI's outputs use it.
bool write_trc(const Take& take, const TrcWriteOptions& options, const ByteSink& sink,
               Parallel* parallel = nullptr);

// The bytes write_trc writes, as one string.
std::string format_trc(const Take& take, const TrcWriteOptions& options = {});

// Write atomically: the text (write_trc's, streamed) goes to a temporary file beside path (take.h's
// write_file_atomically) which is then renamed over path, so a reader
// never sees a half-written file. On failure returns false and fills error (the temp is removed).
bool save_trc(const std::string& path, const Take& take, TakeError& error,
              const TrcWriteOptions& options = {});

}  // namespace romface::tools
