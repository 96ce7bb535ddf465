// `romface report`: a profile (and optionally a take against it) as an SVG picture for designers.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_io.h"
#include "command.h"
#include "profile_cleaning.h"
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

std::string file_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::vector<ReportMarker> profile_markers(const LoadedProfile& profile) {
  const romface_profile* runtime = profile.runtime.get();
  std::vector<ReportMarker> markers(romface_profile_marker_count(runtime));
  for (size_t index = 0; index < markers.size(); ++index) {
    ReportMarker& marker = markers[index];
    marker.name = romface_profile_marker_name(runtime, index);
    float rest[3], min[3], max[3];
    romface_profile_marker_range(runtime, index, rest, min, max);
    for (int axis = 0; axis < 3; ++axis) {
      marker.rest[axis] = rest[axis];
      marker.min[axis] = min[axis];
      marker.max[axis] = max[axis];
    }
  }
  const auto stabilisation = profile.json.find("stabilisation");
  if (stabilisation != profile.json.end() && stabilisation->is_object())
    for (const nlohmann::json& name : stabilisation->at("markers")) {
      const int32_t index = romface_profile_marker_index(runtime, name.get<std::string>().c_str());
      if (index >= 0) markers[static_cast<size_t>(index)].stable = true;
    }
  return markers;
}

// The cleaned take as offsets from the profile's rest, in the profile's marker order.
ReportTake report_take(const std::string& path, const TakeReadFlags& reading,
                       const LoadedProfile& profile, const std::vector<ReportMarker>& markers) {
  tools::Take take = read_take(path, reading);
  clean_take_like_profile(take, path, profile);
  const std::string profile_units = romface_profile_units(profile.runtime.get());
  if (profile_units != tools::unit_name(take.units))
    throw DataError{path + ": the take is in " + tools::unit_name(take.units) + ", the profile " +
                    profile.path + " in " + profile_units};
  std::vector<int> remap(markers.size(), -1);
  size_t found_count = 0;
  for (size_t marker = 0; marker < markers.size(); ++marker) {
    const auto found = take.find_marker(markers[marker].name);
    if (found) {
      remap[marker] = static_cast<int>(*found);
      ++found_count;
    }
  }
  if (found_count == 0)
    throw DataError{path + ": the take has none of the profile's markers (e.g. \"" +
                    markers[0].name + "\")"};
  if (found_count < markers.size())
    std::fprintf(stderr, "romface report: warning: %s lacks %zu of the profile's %zu markers\n",
                 path.c_str(), markers.size() - found_count, markers.size());
  ReportTake out;
  out.name = file_name(path);
  const size_t frames = take.frame_count();
  out.times = take.times;
  out.offsets.assign(frames * markers.size() * 3, std::nan(""));
  for (size_t frame = 0; frame < frames; ++frame)
    for (size_t marker = 0; marker < markers.size(); ++marker) {
      if (remap[marker] < 0) continue;
      const double* position = take.position(frame, static_cast<size_t>(remap[marker]));
      for (int axis = 0; axis < 3; ++axis)
        out.offsets[(frame * markers.size() + marker) * 3 + static_cast<size_t>(axis)] =
            position[axis] - markers[marker].rest[axis];
    }
  return out;
}

int run_report(const ReportOptions& options) {
  std::vector<std::string> inputs = {options.profile_path};
  if (!options.take_path.empty()) inputs.push_back(options.take_path);
  refuse_to_overwrite_inputs(options.out_path, inputs);
  const LoadedProfile profile = load_profile(options.profile_path);
  ReportInput input;
  input.title = file_name(options.profile_path);
  input.units = romface_profile_units(profile.runtime.get());
  input.rate_hz = romface_profile_rate_hz(profile.runtime.get());
  input.markers = profile_markers(profile);
  ReportTake take;
  if (!options.take_path.empty()) {
    take = report_take(options.take_path, options.reading, profile, input.markers);
    input.take = &take;
  }
  write_file_atomic(options.out_path, render_svg_report(input), inputs);
  std::printf("wrote %s: %zu markers%s\n", options.out_path.c_str(), input.markers.size(),
              input.take ? (", trajectories of " + take.name).c_str() : "");
  return kExitOk;
}

const Registration registration(70, [](CLI::App& app) {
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
