// Helpers every subcommand shares: the --threads and --sync options, the input check of every
// output (output_set.h writes them), a progress bar on stderr when it is a terminal, timings.
#pragma once

#include <cstddef>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "parallel.h"
#include "take.h"

namespace romface::pipeline {

// The bytes of an output file: `produce` streams them into the sink (false with `why` set stops
// the write). Outputs are written through an OutputSet (output_set.h: a command's outputs are
// renamed into place together).
using ProduceBytes = std::function<bool(const tools::ByteSink& sink, std::string& why)>;

// The global --threads option (0: one per hardware thread) and the process's worker pool,
// started on first use (start it early: its threads come up while the caller reads input).
void set_thread_count(unsigned threads);
tools::Parallel& worker_pool();

// The global --sync flag: fsync outputs before renaming them into place (durable across a power
// loss, at a cost of several ms per file); without, the renames are still atomic, and ext4/xfs
// order a replacing rename after its data.
void set_sync_outputs(bool sync);
bool sync_outputs();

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

}  // namespace romface::pipeline
