// Writing a take from the command-line tool in the format the output's name asks for: TRC
// (trc_output.h: the bytes of tools::format_trc), C3D (tools::write_c3d streamed into an
// write_file_atomic) or the runtime's baked .take (romface_take_save_memory's bytes through
// write_file_atomic). Every output is fsync'ed only with sync_outputs() (--sync).
#pragma once

#include <string>
#include <vector>

#include "take.h"

namespace romface::pipeline {

// The format `path` asks for by its extension (.trc, .c3d, .take, any letter case). Throws
// UsageError "<option> <path>: unknown take format: the name must end in .trc, .c3d or .take".
tools::TakeFormat output_take_format(const std::string& path, const std::string& option);

// Writes `take` as C3D (c3d.h) through write_file_atomic, the frames converted a chunk at a time (a
// long take is not held twice). Throws UsageError if `path` is one of `inputs`, DataError
// "<path>: <why>" for a take C3D cannot hold or a write failure; the temporary file is removed.
void write_c3d_atomic(const std::string& path, const tools::Take& take,
                      const std::vector<std::string>& inputs);

// Writes `take` in the runtime's baked-take format, flagged ROMFACE_TAKE_CLEANED when `cleaned`.
// With `release`, the take's doubles are freed once converted to floats (the floats are then
// the only copy: a long take never exists three times over; the take has no positions after).
void write_baked_take(const std::string& path, tools::Take& take, bool cleaned, bool release,
                      const std::vector<std::string>& inputs);

// Writes `take` as `format`: TRC with `decimals` fixed decimals, C3D, or .take (`cleaned` sets
// its flag). Errors as above.
void write_take_atomic(const std::string& path, const tools::Take& take, tools::TakeFormat format,
                       int decimals, bool cleaned, const std::vector<std::string>& inputs);

}  // namespace romface::pipeline
