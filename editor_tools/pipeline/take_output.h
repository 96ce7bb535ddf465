// Writing a take from the command-line tool in the format the output's name asks for, as one of
// a command's outputs (output_set.h): TRC (trc_output.h: the bytes of tools::format_trc), C3D
// (tools::write_c3d streamed) or the runtime's baked .take (romface_take_save_memory).
#pragma once

#include <string>
#include <vector>

#include "output_set.h"
#include "take.h"

namespace romface::pipeline {

// The format `path` asks for by its extension (.trc, .c3d, .take, any letter case). Throws
// UsageError "<option> <path>: unknown take format: the name must end in .trc, .c3d or .take".
tools::TakeFormat output_take_format(const std::string& path, const std::string& option);

// Writes `take` as C3D (c3d.h) to `path` in `outputs`, the frames converted a chunk at a time (a
// long take is not held twice). Throws DataError "<path>: <why>" for a take C3D cannot hold or
// a write failure (output_set.h: the temporary is removed, no output touched).
void write_c3d_output(OutputSet& outputs, const std::string& path, const tools::Take& take);

// Writes `take` in the runtime's baked-take format (romface_take_save_memory), flagged
// ROMFACE_TAKE_CLEANED when `cleaned`. With `release`, the take's doubles are freed once
// converted to floats (a long take never exists three times over; the take has no positions
// after). Errors as above.
void write_baked_take(OutputSet& outputs, const std::string& path, tools::Take& take, bool cleaned,
                      bool release);

// Writes `take` as `format`: TRC with `decimals` fixed decimals, C3D, or .take (`cleaned` sets
// its flag). Errors as above.
void write_take_output(OutputSet& outputs, const std::string& path, const tools::Take& take,
                       tools::TakeFormat format, int decimals, bool cleaned);

}  // namespace romface::pipeline
