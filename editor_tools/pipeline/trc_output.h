// Writing a cleaned take as TRC from the command-line tool.
#pragma once

#include <string>

#include "output_set.h"
#include "trc.h"

namespace romface::pipeline {

// Writes `take` with tools::write_trc (positions with `decimals` fixed decimals) to `path` in
// `outputs` (output_set.h), rows formatted on the worker pool (the bytes do not depend on the
// thread count). Throws DataError on a write failure.
void write_trc_output(OutputSet& outputs, const std::string& path, const tools::Take& take,
                      int decimals);

}  // namespace romface::pipeline
