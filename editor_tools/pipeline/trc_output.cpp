// The TRC output of `clean -o`, `profile --clean-out`, `convert` and `record`: tools::write_trc
// into an AtomicFile, on the worker pool.
#include "trc_output.h"

#include <string>
#include <vector>

#include "cli_io.h"

namespace romface::cli {

void write_trc_atomic(const std::string& path, const tools::Take& take, int decimals,
                      const std::vector<std::string>& inputs) {
  refuse_to_overwrite_inputs(path, inputs);
  tools::TrcWriteOptions options;
  options.decimals = decimals;
  AtomicFile file(path);
  tools::write_trc(take, options, [&file](const void* bytes, std::size_t size) {
    file.write(bytes, size);  // throws DataError on failure (and removes the temporary file)
    return true;
  }, &worker_pool());
  file.commit();
}

}  // namespace romface::cli
