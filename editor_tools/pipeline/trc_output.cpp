// The TRC output of `clean -o`, `profile --clean-out`, `convert` and `record`: tools::write_trc
// through write_file_atomic (cli_io.h), on the worker pool.
#include "trc_output.h"

#include <string>
#include <vector>

#include "cli_io.h"

namespace romface::pipeline {

void write_trc_atomic(const std::string& path, const tools::Take& take, int decimals,
                      const std::vector<std::string>& inputs) {
  refuse_to_overwrite_inputs(path, inputs);
  tools::TrcWriteOptions options;
  options.decimals = decimals;
  write_file_atomic(path, [&](const tools::ByteSink& sink, std::string&) {
    return tools::write_trc(take, options, sink, &worker_pool());
  });
}

}  // namespace romface::pipeline
