// `romface clean TAKE -o OUT [cleaning flags]`: gap fill, low-pass, head stabilisation and jaw
// removal (the last two through the runtime), with per-step statistics. The take is a TRC, C3D
// or .take (told apart by content); OUT is written as its extension says (.trc, .c3d, .take).
// `--profile` cleans exactly as a profile was built (its cleaning block and reference
// positions); `--take-out` also writes the runtime's baked-take format.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "cleaning_flags.h"
#include "cli_io.h"
#include "command.h"
#include "number_flags.h"
#include "output_set.h"
#include "profile_cleaning.h"
#include "romface/romface.h"
#include "take_flags.h"
#include "take_output.h"

namespace romface::cli {
namespace {

struct CleanOptions {
  std::string take_path;
  std::string out_path;
  std::string take_out_path;
  std::string profile_path;
  int decimals = 6;
  bool json = false;
  CleaningFlags flags;
  TakeReadFlags reading;
};

int run_clean(CleanOptions& o) {
  keep_heap_for_batch_work();
  if (o.out_path.empty() && o.take_out_path.empty())
    throw UsageError{
        "nothing to write: give -o OUT.trc|OUT.c3d|OUT.take and/or --take-out OUT.take"};
  const tools::TakeFormat out_format =
      o.out_path.empty() ? tools::TakeFormat::trc : output_take_format(o.out_path, "-o");
  std::vector<std::string> inputs{o.take_path};
  if (!o.profile_path.empty()) inputs.push_back(o.profile_path);
  if (!o.out_path.empty()) refuse_to_overwrite_inputs(o.out_path, inputs);
  if (!o.take_out_path.empty()) refuse_to_overwrite_inputs(o.take_out_path, inputs);
  if (!o.out_path.empty() && o.out_path == o.take_out_path)
    throw UsageError{"-o and --take-out name the same file " + o.out_path};

  tools::CleanSettings settings;
  LoadedProfile profile;
  if (!o.profile_path.empty()) {
    if (any_cleaning_flag_given(o.flags))
      throw UsageError{
          "--profile brings its own cleaning settings: give either --profile or "
          "cleaning flags, not both"};
    profile = load_profile(o.profile_path);
    settings = cleaning_of(profile);
  } else {
    settings = cleaning_settings(o.flags);
  }

  OutputSet outputs(inputs);  // both outputs checked now, renamed together at the end
  if (!o.out_path.empty()) outputs.add(o.out_path);
  if (!o.take_out_path.empty()) outputs.add(o.take_out_path);
  tools::Parallel& pool = worker_pool();
  tools::Take take = read_take(o.take_path, o.reading);
  timing_lap("parse");
  tools::CleanReport report;
  std::string error;
  {
    Progress progress("cleaning " + o.take_path, take.frame_count());
    const tools::ProgressFn on_progress = [&progress](std::size_t done, std::size_t) {
      progress.update(done);
    };
    if (!tools::clean_take(take, settings, o.profile_path.empty() ? nullptr : &profile.json, report,
                           error, on_progress, &pool))
      throw DataError{o.take_path + ": " + error};
  }
  timing_lap("clean");
  if (!o.out_path.empty())
    write_take_output(outputs, o.out_path, take, out_format, o.decimals, true);
  timing_lap("write");
  if (o.json) {
    std::fputs(clean_report_json(take, settings, report).c_str(), stdout);
  } else {
    std::printf("%s: %zu frames, %zu markers, %g Hz, %s\n", o.take_path.c_str(), take.frame_count(),
                take.marker_count(), take.data_rate_hz, tools::unit_name(take.units));
    if (!o.profile_path.empty())
      std::printf("  settings and references of %s\n", o.profile_path.c_str());
    print_clean_report(stdout, take, settings, report);
  }
  if (!o.take_out_path.empty()) write_baked_take(outputs, o.take_out_path, take, true, true);
  outputs.commit();
  if (!o.json) {
    if (!o.out_path.empty()) std::printf("wrote %s\n", o.out_path.c_str());
    if (!o.take_out_path.empty()) std::printf("wrote %s\n", o.take_out_path.c_str());
  }
  return kExitOk;
}

const Registration registration(20, "clean", [](CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "clean",
      "Clean a take (TRC or C3D): gap fill, low-pass, head stabilisation, jaw removal "
      "(in this order), and print what each step did");
  sub->footer(
      "Without --cutoff the take gets the default low-pass: 10 Hz, order 4, adaptive, at 40 Hz "
      "and above, none below (--cutoff 0 or --no-filter: none).\n"
      "Examples:\n"
      "  romface clean take.trc -o take.clean.trc --max-gap 10 "
      "--stable-preset facerobot --jaw-preset facerobot\n"
      "  romface clean take.c3d -o take.clean.c3d --profile actor.profile.json "
      "--take-out take.take");
  auto o = std::make_shared<CleanOptions>();
  sub->add_option("take", o->take_path, "The take (TRC or C3D; or .take)")
      ->required()
      ->type_name("TAKE");
  sub->add_option("-o,--output", o->out_path,
                  "Write the cleaned take: TRC or C3D (or .take, flagged cleaned) by the extension")
      ->type_name("OUT.trc|OUT.c3d|OUT.take");
  sub->add_option("--take-out", o->take_out_path,
                  "Also write the cleaned take in the runtime's baked-take format (flagged "
                  "cleaned)")
      ->type_name("OUT.take");
  sub->add_option("--profile", o->profile_path,
                  "Clean exactly as this profile was built: its cleaning block and reference "
                  "positions (no cleaning flags then)")
      ->type_name("PROFILE.json");
  whole_number(sub->add_option("--decimals", o->decimals,
                               "Decimals of the written TRC positions (default 6)"),
               0, kMaxDecimals);
  sub->add_flag("--json", o->json, "Print the statistics as one JSON object");
  add_cleaning_flags(*sub, o->flags);
  add_rest_flags(*sub, o->flags);
  add_take_read_flags(*sub, o->reading);
  return Command{sub, [o] { return run_clean(*o); }};
});

}  // namespace
}  // namespace romface::cli
