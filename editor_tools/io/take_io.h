// One take I/O for every command: open a take whatever wrote it, save it in the format the
// output's name asks for.
//
// Usage:
//   romface::tools::Take take;
//   romface::tools::TakeError error;
//   romface::tools::TakeReadOptions options;   // --rate-from, --subject
//   if (!romface::tools::load_take(path, take, error, options)) { ... error.to_string() ... }
//   romface::tools::save_take("out.c3d", take, error);   // by extension: .trc, .c3d, .take
//
// The reader is picked by content, never by extension: C3D by its header's 0x50 key, the
// runtime's .take by its "RFTAKE" magic, TRC by its first line ("PathFileType"); anything else is
// refused naming what the file starts with (UTF-16 text is named as such: utf16_refusal, trc.h).
//
// Threading: every function is reentrant; nothing is global.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include <romface/romface.h>

#include <memory>

#include "c3d.h"
#include "take.h"
#include "trc.h"

namespace romface::tools {

class Parallel;

struct TakeReadOptions {
  // TRC: the rate from the header's DataRate or from the Time column (trc.h).
  RateSource rate_from = RateSource::header;
  // C3D: keep one subject's points (c3d.h).
  std::string subject;
  // C3D: exactly (0, 0, 0) with a valid residual is missing (c3d.h).
  bool origin_is_missing = true;
};

// The format of a file from its first bytes; nullopt when it is none of them.
std::optional<TakeFormat> detect_take_format(const void* data, std::size_t size);

// The format an output path asks for by its extension (.trc, .c3d, .take; any letter case);
// nullopt for any other.
std::optional<TakeFormat> take_format_for_path(std::string_view path);

// The most a stream that is not a regular file (a pipe) may hold: load_take reads one whole.
constexpr std::size_t kTakeStreamMaxBytes = std::size_t{2} << 30;

// Opens `path`, detects its format and reads it with that format's reader. take.format says
// which. On failure returns false and fills error (file, line/column or byte offset, culprit).
// A subject given for a file that is not C3D is ignored. A path that is no regular file (a pipe,
// `<(gunzip -c take.trc.gz)`, /dev/stdin) is read whole first (at most kTakeStreamMaxBytes),
// then parsed in memory: the same take, warnings and errors as from a file.
bool load_take(const std::string& path, Take& take, TakeError& error,
               const TakeReadOptions& options = {}, Parallel* parallel = nullptr);

struct TakeWriteOptions {
  int trc_decimals = 6;  // TRC positions' fixed decimals (trc.h)
  bool cleaned = false;  // .take: set ROMFACE_TAKE_CLEANED (the solver then skips stabilisation)
};

// Writes `take` atomically in the format of the path's extension (take_format_for_path). The
// .take is the runtime's baked-take format (romface_take_save_file). False with error filled on
// an unknown extension or a write failure.
bool save_take(const std::string& path, const Take& take, TakeError& error,
               const TakeWriteOptions& options = {});

// The runtime's baked take made from `take`: positions as floats, the take's times when they are
// finite and non-decreasing (else frame / rate, and `times_replaced`, when given, says so and
// why: times_from_zero's text; else it is cleared), ROMFACE_TAKE_CLEANED when `cleaned`.
// `release` (the take's own positions, or NULL) is freed as soon as the floats exist, so a long
// take is never held three times. NULL with `error` set (the runtime's message) when it is
// refused.
struct BakedTakeDeleter {
  void operator()(romface_take* take) const { romface_take_destroy(take); }
};
using BakedTake = std::unique_ptr<romface_take, BakedTakeDeleter>;
BakedTake make_baked_take(const Take& take, bool cleaned, std::string& error,
                          BigVector<double>* release = nullptr,
                          std::string* times_replaced = nullptr);

}  // namespace romface::tools
