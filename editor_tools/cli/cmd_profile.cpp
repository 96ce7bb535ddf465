// `romface profile TAKE [MORE ...] -o PROFILE.json [cleaning flags] [rest] [--range]`: the
// performance profile (per marker rest, min and max after cleaning) with every setting the
// runtime and `bake` need to clean frames exactly as the profile was built. Takes are TRC, C3D
// or .take (told apart by content); --clean-out writes them cleaned as --clean-format says.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cleaning_flags.h"
#include "cli_io.h"
#include "command.h"
#include "number_flags.h"
#include "output_set.h"
#include "profile_build.h"
#include "take_flags.h"
#include "take_output.h"

namespace romface::cli {
namespace {

struct ProfileOptions {
  std::vector<std::string> take_paths;
  std::string out_path;
  std::string range = "minmax";
  std::string minmax_markers = "auto";  // with a percentile: auto (eyelids), none, or a list
  std::string clean_out;                // folder for the cleaned takes (optional)
  std::string clean_format = "trc";
  CLI::Option* clean_format_option = nullptr;
  int decimals = 6;
  bool quiet = false;
  CleaningFlags flags;
  TakeReadFlags reading;
};

// --clean-out DIR: DIR/<take name>.clean.<trc|c3d|take> per take, checked before any work.
std::vector<std::string> clean_out_paths(const ProfileOptions& o) {
  std::vector<std::string> clean_paths;
  if (o.clean_out.empty() && o.clean_format_option->count() > 0)
    throw UsageError{"--clean-format needs --clean-out FOLDER"};
  if (!o.clean_out.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_directory(o.clean_out, ec))
      throw UsageError{"--clean-out " + o.clean_out + ": not a folder"};
    for (const std::string& path : o.take_paths) {
      const std::string out =
          (std::filesystem::path(o.clean_out) /
           (std::filesystem::path(path).stem().string() + ".clean." + o.clean_format))
              .string();
      if (std::find(clean_paths.begin(), clean_paths.end(), out) != clean_paths.end())
        throw UsageError{"--clean-out: two takes would both be written to " + out};
      refuse_to_overwrite_inputs(out, o.take_paths);
      if (out == o.out_path)
        throw UsageError{"--clean-out: " + out + " is also the profile's path"};
      clean_paths.push_back(out);
    }
  }
  return clean_paths;
}

// --range and --minmax-markers.
tools::RangeChoice range_choice(const ProfileOptions& o) {
  tools::RangeChoice range;
  std::string error;
  if (!tools::range_choice_from_string(o.range, range, error)) throw UsageError{"--range " + error};
  if (o.minmax_markers == "none" || o.minmax_markers == "auto") {
    range.eyelids_minmax = o.minmax_markers == "auto";
  } else {
    range.eyelids_minmax = false;
    std::string name;
    for (std::size_t i = 0; i <= o.minmax_markers.size(); ++i) {
      if (i == o.minmax_markers.size() || o.minmax_markers[i] == ',') {
        if (name.empty()) throw UsageError{"--minmax-markers: empty marker name (a stray comma?)"};
        range.minmax_markers.push_back(name);
        name.clear();
      } else {
        name += o.minmax_markers[i];
      }
    }
  }
  return range;
}

// The profile command: read and clean each take through the pipeline's ProfileBuilder, print
// what cleaning did, write the cleaned takes and the profile.
int run_profile(ProfileOptions& o) {
  keep_heap_for_batch_work();
  refuse_to_overwrite_inputs(o.out_path, o.take_paths);
  const std::vector<std::string> clean_paths = clean_out_paths(o);
  const tools::TakeFormat clean_format = o.clean_format == "c3d"    ? tools::TakeFormat::c3d
                                         : o.clean_format == "take" ? tools::TakeFormat::baked
                                                                    : tools::TakeFormat::trc;
  const tools::RangeChoice range = range_choice(o);
  const tools::CleanSettings settings = cleaning_settings(o.flags);
  ProfileBuilder builder(settings, range, &worker_pool());
  OutputSet outputs(o.take_paths);  // every output checked now, renamed together at the end
  for (const std::string& path : clean_paths) outputs.add(path);
  outputs.add(o.out_path);

  std::vector<tools::Take> takes(o.take_paths.size());
  for (std::size_t t = 0; t < takes.size(); ++t) {
    const std::string& path = o.take_paths[t];
    tools::Take& take = takes[t];
    take = read_take(path, o.reading);
    timing_lap("parse");
    std::unique_ptr<Progress> progress;
    if (builder.prepares())
      progress = std::make_unique<Progress>("cleaning " + path, take.frame_count());
    const tools::CleanReport report =
        builder.add_take(take, path, [&progress](std::size_t done, std::size_t) {
          if (progress) progress->update(done);
        });
    progress.reset();
    if (!o.quiet) {
      std::printf("%s: %zu frames, %zu markers, %g Hz, %s\n", path.c_str(), take.frame_count(),
                  take.marker_count(), take.data_rate_hz, tools::unit_name(take.units));
      print_clean_report(stdout, take, settings, report);
    }
  }

  std::vector<std::string> warnings;
  const nlohmann::ordered_json profile = builder.build(warnings);
  for (const std::string& warning : warnings)
    std::fprintf(stderr, "warning: %s\n", warning.c_str());
  // Outputs only once everything succeeded: the cleaned takes, then the profile.
  for (std::size_t t = 0; t < clean_paths.size(); ++t) {
    write_take_output(outputs, clean_paths[t], takes[t], clean_format, o.decimals, true);
    timing_lap("write cleaned take");
  }
  outputs.write(o.out_path, profile.dump(2) + "\n");
  outputs.commit();
  timing_lap("write");
  if (!o.quiet) {
    const tools::RestChoice& rest = settings.rest;
    const std::string rest_text = rest.first == rest.last ? "frame " + std::to_string(rest.first)
                                                          : "frames " + std::to_string(rest.first) +
                                                                ".." + std::to_string(rest.last);
    std::printf("profile: %zu markers, rest %s of %s, range %s\n", takes[0].marker_count(),
                rest_text.c_str(), o.take_paths[0].c_str(),
                tools::range_choice_to_string(range).c_str());
    const std::vector<std::string> minmax =
        tools::minmax_range_markers(range, takes[0].marker_names);
    if (!minmax.empty()) {
      std::string list;
      for (const std::string& name : minmax) list += (list.empty() ? "" : ", ") + name;
      std::printf("  min/max kept (blinks are extremes, not spikes): %s\n", list.c_str());
    }
    for (const std::string& path : clean_paths) std::printf("wrote %s\n", path.c_str());
    std::printf("wrote %s\n", o.out_path.c_str());
  }
  return kExitOk;
}

const Registration registration(30, "profile", [](CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "profile",
      "Build a performance profile (per marker rest, min and max after cleaning) "
      "from one or more takes");
  sub->footer(
      "With several takes, every take is stabilised to the first take's rest pose and the "
      "ranges span all of them.\n"
      "Without --cutoff the takes get the default low-pass: 10 Hz, order 4, adaptive, on takes at "
      "40 Hz and above, none below (--cutoff 0 or --no-filter: none); the profile records the "
      "low-pass used and how it was chosen.\n"
      "Example:\n"
      "  romface profile rom.trc speech.trc -o actor.profile.json --max-gap 10 "
      "--stable-preset facerobot --jaw-preset facerobot --rest-range 0:59 --range "
      "percentile:0.5");
  auto o = std::make_shared<ProfileOptions>();
  sub->add_option("takes", o->take_paths,
                  "The takes (TRC, C3D or .take); rest frames refer to the first")
      ->required()
      ->type_name("TAKE ...");
  sub->add_option("-o,--output", o->out_path, "The profile to write (JSON)")
      ->required()
      ->type_name("PROFILE.json");
  sub->add_option("--range", o->range,
                  "minmax (default): absolute extremes; percentile:P: the P and 100-P "
                  "percentiles (robust to spikes), widened to contain the rest")
      ->type_name("minmax|percentile:P");
  sub->add_option("--minmax-markers", o->minmax_markers,
                  "With --range percentile:P, markers that keep their absolute min/max: auto "
                  "(default): the eyelids (names with \"lid\", \"eye_up\", \"eye_down\"), whose "
                  "rare extreme is the blink, not a spike; none; or a comma-separated list")
      ->type_name("auto|none|A,B,...");
  sub->add_option("--clean-out", o->clean_out,
                  "Also write every take as it was cleaned for the profile, as "
                  "FOLDER/<take>.clean.trc (or .c3d, .take: --clean-format) (one pass: the takes "
                  "are parsed and cleaned once)")
      ->type_name("FOLDER");
  o->clean_format_option =
      sub->add_option("--clean-format", o->clean_format,
                      "Format of the --clean-out takes: trc (default), c3d, or take (the runtime's "
                      "baked format, flagged cleaned)")
          ->type_name("trc|c3d|take")
          ->check(CLI::IsMember({"trc", "c3d", "take"}));
  whole_number(sub->add_option("--decimals", o->decimals,
                               "Decimals of the --clean-out TRC positions (default 6)"),
               0, kMaxDecimals);
  sub->add_flag("-q,--quiet", o->quiet, "Print nothing but errors and warnings");
  add_cleaning_flags(*sub, o->flags);
  add_rest_flags(*sub, o->flags);
  add_take_read_flags(*sub, o->reading);
  return Command{sub, [o] { return run_profile(*o); }};
});

}  // namespace
}  // namespace romface::cli
