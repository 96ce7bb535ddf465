// `romface report`: a profile (and optionally a take against it) as an SVG picture for designers.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_io.h"
#include "command.h"
#include "profile_cleaning.h"
#include "output_set.h"
#include "report_input.h"
#include "svg_report.h"
#include "take_flags.h"

namespace romface::cli {
namespace {

struct ReportOptions {
  std::string profile_path;
  std::string take_path;
  std::string out_path;
  TakeReadFlags reading;
};

// The take, read and cleaned as the profile was built, as the report draws it.
ReportTake report_take(const std::string& path, const TakeReadFlags& reading,
                       const LoadedProfile& profile, const std::vector<ReportMarker>& markers) {
  tools::Take take = read_take(path, reading);
  clean_take_like_profile(take, path, profile);
  size_t lacking = 0;
  ReportTake out = report_take_of(take, path, profile, markers, lacking);
  if (lacking > 0)
    std::fprintf(stderr, "romface report: warning: %s lacks %zu of the profile's %zu markers\n",
                 path.c_str(), lacking, markers.size());
  return out;
}

int run_report(const ReportOptions& options) {
  std::vector<std::string> inputs = {options.profile_path};
  if (!options.take_path.empty()) inputs.push_back(options.take_path);
  refuse_to_overwrite_inputs(options.out_path, inputs);
  OutputSet outputs(inputs);
  outputs.add(options.out_path);
  const LoadedProfile profile = load_profile(options.profile_path);
  ReportInput input;
  input.title = report_file_name(options.profile_path);
  input.units = romface_profile_units(profile.runtime.get());
  input.rate_hz = romface_profile_rate_hz(profile.runtime.get());
  input.markers = report_markers(profile);
  ReportTake take;
  if (!options.take_path.empty()) {
    take = report_take(options.take_path, options.reading, profile, input.markers);
    input.take = &take;
  }
  outputs.write(options.out_path, render_svg_report(input));
  outputs.commit();
  std::printf("wrote %s: %zu markers%s\n", options.out_path.c_str(), input.markers.size(),
              input.take ? (", trajectories of " + take.name).c_str() : "");
  return kExitOk;
}

const Registration registration(70, "report", [](CLI::App& app) {
  auto options = std::make_shared<ReportOptions>();
  CLI::App* sub = app.add_subcommand(
      "report",
      "Draw a profile as an SVG picture: each marker's range per axis around its rest and, with a "
      "take, its cleaned trajectories over time against the profile's range, grouped by face "
      "region");
  sub->add_option("profile", options->profile_path, "Performance profile (.json)")->required();
  sub->add_option("take", options->take_path,
                  "Take to draw against the profile (TRC, C3D or .take), cleaned as the profile "
                  "was built");
  sub->add_option("-o,--output", options->out_path, "Output picture (.svg)")->required();
  add_take_read_flags(*sub, options->reading);
  return Command{sub, [options] { return run_report(*options); }};
});

}  // namespace
}  // namespace romface::cli
