// Output helpers every subcommand shares: atomic file writes that never clobber an input, and a
// progress bar on stderr when it is a terminal.
#pragma once

#include <cstddef>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "parallel.h"
#include "take.h"

namespace romface::pipeline {

// An output file written through tools::write_file_atomically (io/take.h: a temporary beside
// PATH, "PATH.tmp.PID.N", renamed over it; removed on failure): readers see the old file or the
// whole new one, never a part. `produce` streams the bytes into the sink. Errors throw DataError:
// "PATH: cannot write: REASON" for the OS's, "PATH: WHY" when produce returns false with `why`.
// With sync_outputs() the data is fsync'ed before the rename (durable across a power loss, at a
// cost of several ms per file); without, the rename is still atomic, and ext4/xfs order a
// replacing rename after its data.
using ProduceBytes = std::function<bool(const tools::ByteSink& sink, std::string& why)>;
void write_file_atomic(const std::string& path, const ProduceBytes& produce);

// Writes `bytes` to `path` as above. Throws UsageError if `path` is one of `inputs`
// (an input is never overwritten).
void write_file_atomic(const std::string& path, const std::string& bytes,
                       const std::vector<std::string>& inputs = {});

// The global --threads option (0: one per hardware thread) and the process's worker pool,
// started on first use (start it early: its threads come up while the caller reads input).
void set_thread_count(unsigned threads);
tools::Parallel& worker_pool();

// The global --sync flag: fsync outputs before renaming them into place.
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
