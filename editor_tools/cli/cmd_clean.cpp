// `romface clean TAKE.trc -o OUT.trc [cleaning flags]`: gap fill, low-pass, head stabilisation
// and jaw removal (the last two through the runtime), with per-step statistics. `--profile`
// cleans exactly as a profile was built (its cleaning block and reference positions);
// `--take-out` also writes the runtime's baked-take format.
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
#include "profile_cleaning.h"
#include "trc_output.h"
#include "romface/romface.h"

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
};

struct TakeDeleter {
  void operator()(romface_take* take) const { romface_take_destroy(take); }
};

// The runtime's baked-take format, flagged cleaned. Frees the take's doubles first (the floats
// are the only copy left), so a long take never exists three times over.
void write_baked_take(const std::string& path, tools::Take& take,
                      const std::vector<std::string>& inputs) {
  refuse_to_overwrite_inputs(path, inputs);
  std::vector<float> markers(take.positions.size());
  for (std::size_t i = 0; i < markers.size(); ++i) markers[i] = static_cast<float>(take.positions[i]);
  tools::BigVector<double>().swap(take.positions);
  std::vector<const char*> names;
  for (const std::string& name : take.marker_names) names.push_back(name.c_str());
  bool increasing = true;
  for (std::size_t f = 0; f < take.times.size(); ++f)
    increasing = increasing && std::isfinite(take.times[f]) && (f == 0 || take.times[f] >= take.times[f - 1]);
  romface_take_desc desc{};
  desc.marker_count = names.size();
  desc.marker_names = names.data();
  desc.frame_count = take.frame_count();
  desc.rate_hz = take.data_rate_hz;
  desc.times = increasing ? take.times.data() : nullptr;
  desc.markers = markers.data();
  desc.units = tools::unit_name(take.units);
  desc.flags = ROMFACE_TAKE_CLEANED;
  romface_take* created = nullptr;
  romface_error error{};
  if (romface_take_create(&desc, &created, &error) != ROMFACE_OK)
    throw DataError{path + ": " + error.message};
  std::unique_ptr<romface_take, TakeDeleter> baked(created);
  std::vector<float>().swap(markers);
  if (romface_take_save_file(baked.get(), path.c_str(), &error) != ROMFACE_OK)
    throw DataError{path + ": " + error.message};
}

int run_clean(CleanOptions& o) {
  keep_heap_for_batch_work();
  if (o.out_path.empty() && o.take_out_path.empty())
    throw UsageError{"nothing to write: give -o OUT.trc and/or --take-out OUT.take"};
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
      throw UsageError{"--profile brings its own cleaning settings: give either --profile or "
                       "cleaning flags, not both"};
    profile = load_profile(o.profile_path);
    const auto cleaning = profile.json.find("cleaning");
    std::string error;
    if (cleaning != profile.json.end() && !cleaning->is_null() &&
        !tools::cleaning_from_json(*cleaning, settings, error))
      throw DataError{o.profile_path + ": " + error};
  } else {
    settings = cleaning_settings(o.flags);
  }

  tools::Parallel& pool = worker_pool();
  tools::Take take = load_take(o.take_path);
  timing_lap("parse");
  for (const std::string& warning : take.warnings) std::fprintf(stderr, "warning: %s\n", warning.c_str());
  tools::CleanReport report;
  std::string error;
  {
    Progress progress("cleaning " + o.take_path, take.frame_count());
    const tools::ProgressFn on_progress = [&progress](std::size_t done, std::size_t) {
      progress.update(done);
    };
    if (!tools::clean_take(take, settings, o.profile_path.empty() ? nullptr : &profile.json,
                           report, error, on_progress, &pool))
      throw DataError{o.take_path + ": " + error};
  }
  timing_lap("clean");
  if (!o.out_path.empty()) write_trc_atomic(o.out_path, take, o.decimals, inputs);
  timing_lap("write");
  if (o.json) {
    std::fputs(clean_report_json(take, settings, report).c_str(), stdout);
  } else {
    std::printf("%s: %zu frames, %zu markers, %g Hz, %s\n", o.take_path.c_str(), take.frame_count(),
                take.marker_count(), take.data_rate_hz, tools::unit_name(take.units));
    if (!o.profile_path.empty()) std::printf("  settings and references of %s\n", o.profile_path.c_str());
    print_clean_report(stdout, take, settings, report);
  }
  if (!o.take_out_path.empty()) write_baked_take(o.take_out_path, take, inputs);
  if (!o.json) {
    if (!o.out_path.empty()) std::printf("wrote %s\n", o.out_path.c_str());
    if (!o.take_out_path.empty()) std::printf("wrote %s\n", o.take_out_path.c_str());
  }
  return kExitOk;
}

const Registration registration(20, [](CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "clean", "Clean a take: gap fill, low-pass, head stabilisation, jaw removal (in this "
               "order), and print what each step did");
  sub->footer(
      "Examples:\n"
      "  romface clean take.trc -o take.clean.trc --max-gap 10 --cutoff 10 "
      "--stable-preset facerobot --jaw-preset facerobot\n"
      "  romface clean take.trc -o take.clean.trc --profile actor.profile.json "
      "--take-out take.take");
  auto o = std::make_shared<CleanOptions>();
  sub->add_option("take", o->take_path, "The take (TRC)")->required()->type_name("TAKE.trc");
  sub->add_option("-o,--output", o->out_path, "Write the cleaned take (TRC)")->type_name("OUT.trc");
  sub->add_option("--take-out", o->take_out_path,
                  "Also write the cleaned take in the runtime's baked-take format (flagged "
                  "cleaned)")
      ->type_name("OUT.take");
  sub->add_option("--profile", o->profile_path,
                  "Clean exactly as this profile was built: its cleaning block and reference "
                  "positions (no cleaning flags then)")
      ->type_name("PROFILE.json");
  sub->add_option("--decimals", o->decimals, "Decimals of the written positions (default 6)")
      ->check(CLI::Range(0, 12));
  sub->add_flag("--json", o->json, "Print the statistics as one JSON object");
  add_cleaning_flags(*sub, o->flags);
  add_rest_flags(*sub, o->flags);
  return Command{sub, [o] { return run_clean(*o); }};
});

}  // namespace
}  // namespace romface::cli
