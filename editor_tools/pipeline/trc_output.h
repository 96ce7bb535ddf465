// Writing a cleaned take as TRC from the command-line tool.
#pragma once

#include <string>
#include <vector>

#include "trc.h"

namespace romface::pipeline {

// Writes `take` with tools::write_trc (positions with `decimals` fixed decimals) into an
// write_file_atomic (cli_io.h), rows formatted on the worker pool (the bytes do not depend on the
// thread count). Throws UsageError if `path` is one of `inputs`, DataError on a write failure.
void write_trc_atomic(const std::string& path, const tools::Take& take, int decimals,
                      const std::vector<std::string>& inputs);

}  // namespace romface::pipeline
