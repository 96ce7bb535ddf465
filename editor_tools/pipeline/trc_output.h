// Writing a cleaned take as TRC from the command-line tool.
#pragma once

#include <string>
#include <vector>

#include "trc.h"

namespace romface::cli {

// Writes `take` as TRC exactly as tools::format_trc formats it (positions with `decimals` fixed
// decimals), as an AtomicFile: rows formatted on the worker pool into buffers sized once, written
// in order (the bytes do not depend on the thread count); no full text copy of a long take.
// Throws UsageError if `path` is one of `inputs`, DataError on a write failure.
void write_trc_atomic(const std::string& path, const tools::Take& take, int decimals,
                      const std::vector<std::string>& inputs);

}  // namespace romface::cli
