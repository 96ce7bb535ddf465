// Output helpers every subcommand shares: atomic file writes that never clobber an input, and a
// progress bar on stderr when it is a terminal.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace romface::cli {

// Writes `bytes` to `path` through a temporary file in the same folder, then renames it over
// `path`: a failure never leaves a half-written file. Throws DataError naming the path and the
// OS reason. Throws UsageError if `path` is one of `inputs` (an input is never overwritten).
void write_file_atomic(const std::string& path, const std::string& bytes,
                       const std::vector<std::string>& inputs = {});

// Throws UsageError if `output` names the same file as any of `inputs`.
void refuse_to_overwrite_inputs(const std::string& output, const std::vector<std::string>& inputs);

// A one-line progress bar on stderr, shown only when stderr is a terminal.
class Progress {
 public:
  Progress(const std::string& label, size_t total);
  ~Progress();
  void update(size_t done);
  void finish();

 private:
  std::string label_;
  size_t total_;
  size_t shown_ = size_t(-1);
  bool enabled_;
  bool finished_ = false;
};

// Stage timings for benchmarks and the curious: with ROMFACE_TIMINGS=1 in the environment, every
// lap("stage") prints "romface timing: stage 7.81 ms (total 12.40 ms)" to stderr, measured from
// the previous lap (the first from the start of main). Costs one getenv otherwise.
void timing_lap(const char* stage);

}  // namespace romface::cli
