// The cleaning flags `clean` and `profile` share (and `bake` may reuse): gap fill, low-pass,
// head stabilisation, jaw removal, the rest choice; their resolution into tools::CleanSettings;
// and the per-step report both commands print.
//
//   CleaningFlags flags;
//   add_cleaning_flags(*sub, flags);
//   add_rest_flags(*sub, flags);
//   ...parse...
//   tools::CleanSettings settings = cleaning_settings(flags);   // UsageError on bad syntax
#pragma once

#include <CLI/CLI.hpp>

#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include "clean.h"
#include "errors.h"
#include "trc.h"

namespace romface::cli {

// The offline stages (editor_tools/pipeline) by their names: cli/ is their callers.
using namespace romface::pipeline;

struct CleaningFlags {
  std::size_t max_gap = 0;
  double cutoff_hz = 0.0;  // with neither --cutoff nor --no-filter: the default low-pass
  bool no_filter = false;
  int order = 4;
  std::string filter = "adaptive";
  std::vector<std::string> stable;
  std::string stable_preset;
  std::vector<std::string> jaw;
  std::vector<std::string> lower_lip;
  std::string jaw_preset;
  std::string jaw_method = "rigid";
  std::size_t rest_frame = 0;
  std::string rest_range;
  // The options, to tell whether any was given.
  std::vector<CLI::Option*> options;
  CLI::Option* cutoff_option = nullptr;
  CLI::Option* no_filter_option = nullptr;
  CLI::Option* order_option = nullptr;
  CLI::Option* filter_option = nullptr;
  CLI::Option* rest_frame_option = nullptr;
  CLI::Option* rest_range_option = nullptr;
};

// --max-gap, --cutoff, --no-filter, --order, --filter, --stable, --stable-preset, --jaw,
// --lower-lip, --jaw-preset, --jaw-method, in a "Cleaning" group.
void add_cleaning_flags(CLI::App& app, CleaningFlags& flags);
// --rest-frame N | --rest-range A:B (0-based frames of the (first) take).
void add_rest_flags(CLI::App& app, CleaningFlags& flags);

// True if any cleaning or rest flag was given on the command line.
bool any_cleaning_flag_given(const CleaningFlags& flags);

// The settings the flags describe. Without --cutoff and --no-filter, the default low-pass
// (CleanSettings::default_filter: 10 Hz order 4 adaptive at 40 Hz and above, none below; --order
// and --filter shape it); --cutoff 0 and --no-filter: none. Throws UsageError for a malformed
// --rest-range, --jaw without --lower-lip, --order or --filter with no low-pass, and the like;
// marker names are checked against a take later.
tools::CleanSettings cleaning_settings(const CleaningFlags& flags);

// Prints what cleaning did, one line per step, to `out`:
//   gap fill (cubic spline, max 10 frames): 12 gaps filled (61 samples), 2 left (14 samples)
//   stabilisation (8 markers): 5747 frames, 0 failed; residual RMS median 0.212, max 0.451 mm
void print_clean_report(std::FILE* out, const tools::Take& take,
                        const tools::CleanSettings& settings, const tools::CleanReport& report);

// For batch commands that allocate and free per-axis scratch thousands of times: keep freed heap
// memory instead of trimming it back to the OS (glibc trims the top of the heap past 128 KiB,
// and every re-grow costs page faults, which dominate on a VM). No-op outside glibc.
void keep_heap_for_batch_work();

// The report as JSON (for --json): the same figures as print_clean_report.
std::string clean_report_json(const tools::Take& take, const tools::CleanSettings& settings,
                              const tools::CleanReport& report);

}  // namespace romface::cli
