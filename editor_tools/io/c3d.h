// C3D motion-capture files (c3d.org, "The C3D File Format User Guide"): the 3D points, read into
// a Take and written from one. Analog data, events, force plates and every other group are
// skipped (their bytes are stepped over by their real size).
//
// Usage:
//   romface::tools::Take take;
//   romface::tools::TakeError error;
//   romface::tools::C3dReadOptions options;
//   options.subject = "Matt";                  // several subjects in one file: keep one
//   if (!romface::tools::load_c3d("take.c3d", take, error, options)) {
//     std::fprintf(stderr, "%s\n", error.to_string().c_str());  // take.c3d: no 3D points ...
//   }
//
// What the reader accepts:
//   - the header and the parameter section wherever the header's pointers put them (word 1: the
//     parameter block; word 9 / POINT:DATA_START: the data block), with the parameter section's
//     processor byte: 84 Intel (little-endian IEEE), 85 DEC (little-endian integers, VAX-F
//     floats), 86 MIPS/SGI (big-endian IEEE). The header is read in the same encoding.
//   - int16 (POINT:SCALE > 0: coordinate = value x scale) and float storage (POINT:SCALE < 0);
//     per frame, points x (X, Y, Z, residual word), then the frame's analog samples (skipped).
//   - labels from POINT:LABELS, LABELS2, LABELS3, ... (more than 255 points), trailing spaces and
//     NULs trimmed; an empty label becomes "Point<N>" (N 1-based) and a repeated one "<label>_2",
//     "<label>_3", ... (a warning each); POINT:DESCRIPTIONS kept in Take::marker_descriptions.
//   - subject prefixes ("Matt:C7"): with one subject the prefix is stripped; with several the
//     labels keep their prefixes (a warning lists the subjects) unless C3dReadOptions::subject
//     picks one, whose points alone are kept, prefix stripped. SUBJECTS:LABEL_PREFIXES is used
//     when present, else the text before the first ':' of the labels.
//   - POINT:UNITS mm, cm, m (padded with spaces or NULs); missing: mm, with a warning.
//   - missing samples: a negative residual word, NaN coordinates, and (unless
//     C3dReadOptions::origin_is_missing is false) exactly (0, 0, 0) with a valid residual, which
//     py-c3d and others write for a marker that was not seen (a counted warning says so).
//   - the frame count from TRIAL:ACTUAL_START_FIELD/END_FIELD (32-bit), else POINT:FRAMES read
//     as unsigned, else the header's first/last frame; header and parameters that disagree
//     (frames, rate, scale, data start, point count) are warned about and the value that fits
//     the file is used; a data section shorter than declared is read as far as whole frames go
//     (warned); broken parameter sections are walked as far as they make sense: an offset that
//     is byte-swapped, negative or points past the data start ends the section or falls back to
//     the record's own length, parameters may run past the declared blocks up to the data
//     start, and parameters of an undeclared group are ignored. Nothing is read out of bounds.
//   - times are (frame number - 1) / rate, frame numbers from the header's first frame, so a
//     C3D frame and the TRC row written from it carry the same Frame# and Time.
//   - coordinates beyond a float's range (int16 x a huge POINT:SCALE) are missing, like NaN.
//   - subjects and labels by the thousand in O(n log n); lists in messages stop after 8.
// What it rejects, with the file and the culprit (and the byte offset where one applies): an
// empty file, a file that is not C3D (no 0x50 key), a pointer outside the file, a file with no
// 3D points (analog-only or rotation-only files), no whole frame of data, a rate that puts a
// frame's time beyond +-kMaxTimeSeconds (take.h), a label with a NUL
// byte before its end (NUL padding is fine; "POINT:LABELS2 entry 45 (point 300) is ...: a NUL
// byte inside a label (byte N)"), a subject that is not in the file.
//
// Threading: every function is reentrant; nothing is global.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "take.h"

namespace romface::tools {

struct C3dReadOptions {
  // Keep only this subject's points (its prefix stripped from their labels). Empty: every point
  // (see the header comment for prefixes).
  std::string subject;
  // Exactly (0, 0, 0) with a valid residual is a missing sample.
  bool origin_is_missing = true;
};

// What the file said about itself, beyond the Take (for inspect, tests and messages).
struct C3dInfo {
  enum class Processor { intel, dec, mips };
  Processor processor = Processor::intel;
  bool float_storage = false;
  double point_scale = 0.0;         // POINT:SCALE (or the header's), sign as stored
  std::size_t parameter_block = 0;  // 1-based 512-byte block numbers
  std::size_t data_block = 0;
  std::size_t points_per_frame = 0;  // in the data (before --subject)
  std::size_t analog_words_per_frame = 0;
  long first_frame = 0;               // header word 4 (or TRIAL:ACTUAL_START_FIELD)
  std::size_t declared_frames = 0;    // what the file declares
  std::vector<std::string> subjects;  // subject names (or prefixes without ':'), in file order
  std::size_t origin_samples = 0;     // point-frames at exactly (0, 0, 0) with a valid residual
};

// True when `data` starts like a C3D file: byte 1 is the 0x50 key and byte 0 a parameter block
// number >= 2. (A TRC starts with "PathFileType", a .take with "RFTAKE".)
bool looks_like_c3d(const void* data, std::size_t size);

// Parse a whole C3D file held in memory. file_name is used only in messages. take is replaced;
// the capacity of its position array is reused. On failure returns false and fills error.
bool parse_c3d(const void* data, std::size_t size, std::string_view file_name, Take& take,
               TakeError& error, const C3dReadOptions& options = {}, C3dInfo* info = nullptr);

// Read and parse a file: the header and parameters are read first, then the data section in
// chunks straight into the positions (the file is never held whole), so loading costs the
// positions plus about one chunk. The result equals parse_c3d's on the whole file.
bool load_c3d(const std::string& path, Take& take, TakeError& error,
              const C3dReadOptions& options = {}, C3dInfo* info = nullptr);

// One pass over a file without keeping its positions: like load_c3d, but each chunk of decoded
// frames (frames [first, first + count), count x markers x 3 doubles, NaN = missing) goes to
// `visit` and is then dropped; `take` gets everything but positions (left empty). For statistics
// over takes of any length (inspect) in about 2 MB of memory. A visitor returning false stops
// the read (returns false).
using C3dFrameVisitor =
    std::function<bool(std::size_t first, std::size_t count, const double* positions)>;
bool scan_c3d(const std::string& path, Take& take, TakeError& error, const C3dFrameVisitor& visit,
              const C3dReadOptions& options = {}, C3dInfo* info = nullptr);

// Writing (c3d_write.cpp): what a C3D reader needs for the 3D points, nothing else.
//   - Intel: the parameter section's processor byte is 84, every number little-endian IEEE.
//   - the header block (words 1-12: parameter block 2 + the 0x50 key, points, 0 analog words,
//     first and last frame (both at most 65535), 0 interpolation gap, the scale, the data block,
//     0 analog samples, the rate; no label/range section (word 148 = 0) and no events (words
//     150-151 = 0)), the parameter section from block 2, the data from the block after it, its
//     last block padded with zeros.
//   - float storage: POINT:SCALE (and the header's scale) is negative, -(largest |stored float| /
//     32000): the scale integer storage would need, as the C3D user guide asks for float files
//     (-1 for a take whose samples are all missing or 0). Coordinates are written as they are, the
//     take's doubles rounded to the nearest float, so reading the file back and writing it again
//     gives the same bytes (double -> float -> double -> float is stable).
//   - per frame, per point X, Y, Z and the residual word as floats: residual 0 (a valid,
//     processed point, no camera mask) for a present sample; -1 with X = Y = Z = 0 for a missing
//     one (any NaN coordinate in the take). Note that the reader takes a present sample at
//     exactly (0, 0, 0) for missing unless told otherwise (C3dReadOptions::origin_is_missing).
//   - POINT: USED, FRAMES (the count when it is at most 65535, else 65535), DATA_START, SCALE,
//     RATE (float), UNITS ("mm", "cm" or "m" from Take::units), LABELS and DESCRIPTIONS (char
//     arrays [width, count], padded with spaces; DESCRIPTIONS from Take::marker_descriptions when
//     it has one per marker, else empty). Past 255 points the next ones go to LABELS2 /
//     DESCRIPTIONS2, LABELS3 / DESCRIPTIONS3, ...; a parameter record is at most 32767 bytes, so
//     with labels longer than 128 bytes fewer than 255 go in each.
//   - ANALOG: USED 0, RATE = the point rate. MANUFACTURER: COMPANY "romface", SOFTWARE
//     "romface", VERSION (romface_version(), "0.1.0").
//   - TRIAL: ACTUAL_START_FIELD and ACTUAL_END_FIELD (two int16 words each: low word, high word),
//     only when the last frame number is past 65535 (the header and POINT:FRAMES cannot hold it).
//   - the first frame: C3dWriteOptions::first_frame, else the take's first frame number, else 1
//     (frame numbers below 1, e.g. a TRC counting from 0, start the file at 1). The frames are
//     numbered on from it and C3D keeps no times: a reader gives (frame number - 1) / rate.
// The writer refuses (false, with the culprit in `error`): a take without markers or frames, a
// rate that is not a positive float, more than 65,535 markers, a name or description longer than
// 255 bytes, a coordinate beyond the float range, a last frame number past 2^31 - 1, parameters
// (labels) that need more than 255 blocks of 512 bytes.
struct C3dWriteOptions {
  long first_frame = 0;  // <= 0: the take's first frame number (1 when it has none)
};

// Streams the file's bytes to `sink` in pieces (the header, the parameters, then the data at most
// 256 KiB at a time: a long take is never held twice); a sink returning false stops the write
// ("write failed"). The take is checked before the first byte goes out. False with `error`
// filled (empty on success) on a take that cannot be written or a sink failure; the bytes the
// sink got by then are to be thrown away.
bool write_c3d(const Take& take, const std::function<bool(const void*, std::size_t)>& sink,
               std::string& error, const C3dWriteOptions& options = {});

// What a C3D written from `take` cannot keep, one message each (the first case of each kind):
// frame numbers below 1 or not consecutive, times that are not (frame number - 1) / rate (C3D
// keeps no times; the message names the line and frame), samples at exactly (0, 0, 0) (read back
// as missing), marker names with a ':' (read back as a subject prefix). Every C3D output of the
// tools prints them as warnings.
std::vector<std::string> c3d_write_losses(const Take& take, const C3dWriteOptions& options = {});

// The whole file in memory (convenience for tests and small takes); `out` is empty on failure.
bool format_c3d(const Take& take, std::string& out, std::string& error,
                const C3dWriteOptions& options = {});

// Write atomically (take.h's write_file_atomically: a temporary beside path renamed over it;
// removed on failure). On failure returns false
// and fills error (file = path; the message names the temp file and the OS reason on an I/O
// failure).
bool save_c3d(const std::string& path, const Take& take, TakeError& error,
              const C3dWriteOptions& options = {});

}  // namespace romface::tools
