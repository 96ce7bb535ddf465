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
//   - LF or CRLF line endings; trailing tabs; a missing final newline. The text is UTF-8 (or
//     ASCII); UTF-16 (Windows "Unicode" text) is refused as such (utf16_refusal).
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
//   - the time axis (docs/formats.md "The time axis of a take"), kept as written, one warning per
//     kind at the first such row with their count: repeated times (a row's time equal to the
//     previous row's: usable, baked takes allow equal times, but the gap fill and the low-pass
//     refuse them, clean.h), breaks in the Frame# sequence (gaps, repeats, going back) and uneven
//     steps (a step more than 10% plus the Time column's rounding away from the column's regular
//     step: jitter, or missing rows; the cleaning treats rows as evenly spaced).
//   Warnings are "file:line: message", in this order: the header's, NumFrames, NumMarkers, extra
//   fields, Frame# breaks, repeated times, uneven steps, the rate.
// What it rejects, with file, line and 1-based column (byte offset in the line) of the culprit:
//   empty files; a missing or malformed header, or one cut short ("file ends in the header ...;
//   is it truncated?"); a header count (NumFrames, NumMarkers, OrigNumFrames) that is not a whole
//   number from 0 to 2147483647, an OrigDataStartFrame that is not one from -2147483648; a file
//   that names no markers (NumMarkers 0: nothing could be matched to a profile); a marker name
//   with a NUL byte (column: the NUL); more than kTrcMaxMarkers names, more than kTrcMaxRows rows
//   or kTrcMaxSamples marker-frames (line: the first row too many, after the rows before it are
//   checked, so an earlier error still wins); non-numeric fields, and
//   numbers beyond a 32-bit float's range (+-3.4e38: takes become floats in .take, C3D and glTF)
//   (past the named markers too); a time beyond +-kMaxTimeSeconds (2^32 s, take.h); a time less
//   than the previous row's (the runtime needs non-decreasing times); a file that ends in the
//   middle of a row (an unterminated last row with fewer fields than a full row).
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

// The reader's limits, which bound the memory a file can make it take (a short row "1\t0" costs
// 24 bytes per named marker: 240 KB with 10,000 names). No real capture comes near them: a face
// has ~100 markers, and 100,000,000 marker-frames (2.4 GB of positions) are 2.3 hours of 100
// markers at 120 Hz. TrcReadOptions can lower them (tests do).
inline constexpr std::size_t kTrcMaxMarkers = 10000;
inline constexpr std::size_t kTrcMaxRows = 10000000;
inline constexpr std::size_t kTrcMaxSamples = 100000000;  // rows x markers

struct TrcReadOptions {
  // When the Time column's steps disagree with DataRate (a warning names both): use the header's
  // DataRate (default) or the rate the Time column implies.
  RateSource rate_from = RateSource::header;
  // With a Parallel pool: the fewest bytes of rows a thread is given (a window of rows is cut
  // into at most bytes / min_piece_bytes pieces). Results never depend on it; tests and the
  // fuzzer set it to 1 so that even a tiny file is cut between threads.
  std::size_t min_piece_bytes = std::size_t{96} << 10;
  // load_trc reads a file smaller than this whole, then parses it as parse_trc does a text in
  // memory (the fastest path: one window cut between the threads); a bigger file is read and
  // parsed in 1 MiB chunks, so its text is never held whole. Results never depend on it; tests
  // set 0 to stream even a small file.
  std::size_t whole_file_bytes = std::size_t{8} << 20;
  // The limits (kTrcMaxMarkers ...); a file past one is refused at the first name or row too
  // many. Tests lower them to reach them with small files.
  std::size_t max_markers = kTrcMaxMarkers;
  std::size_t max_rows = kTrcMaxRows;
  std::size_t max_samples = kTrcMaxSamples;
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

// When `data` starts as UTF-16 text (a byte-order mark FF FE or FE FF, or printable ASCII
// alternating with zero bytes, as Windows tools write "Unicode" text), the refusal to give:
// "a TRC file in UTF-16 little-endian text (byte-order mark FF FE): ... save it as UTF-8" when
// its first characters are "PathFileType", else "UTF-16 ... text, not a take: ...". nullopt for
// anything else (UTF-8, ASCII, binary). The readers read TRC as UTF-8 only; parse_trc, load_trc
// and load_take give this message for such a file.
std::optional<std::string> utf16_refusal(const void* data, std::size_t size);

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
