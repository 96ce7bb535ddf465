// The TRC output of `clean -o`, `profile --clean-out`, `convert` and `record`: tools::write_trc
// into an OutputSet (output_set.h), on the worker pool.
#include "trc_output.h"

#include <string>

#include "cli_io.h"

namespace romface::pipeline {

void write_trc_output(OutputSet& outputs, const std::string& path, const tools::Take& take,
                      int decimals) {
  tools::TrcWriteOptions options;
  options.decimals = decimals;
  outputs.write(path, [&](const tools::ByteSink& sink, std::string&) {
    return tools::write_trc(take, options, sink, &worker_pool());
  });
}

}  // namespace romface::pipeline
