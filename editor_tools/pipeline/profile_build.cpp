#include "profile_build.h"

#include "cli_io.h"
#include "errors.h"

namespace romface::pipeline {

ProfileBuilder::ProfileBuilder(const tools::CleanSettings& settings,
                               const tools::RangeChoice& range, tools::Parallel* pool)
    : settings_(settings), range_(range), pool_(pool) {}

tools::CleanReport ProfileBuilder::add_take(tools::Take& take, const std::string& path,
                                            const tools::ProgressFn& on_progress) {
  const bool first = takes_.empty();
  std::string error;
  tools::CleanSettings checked = settings_;
  if (!first) checked.rest = tools::RestChoice{};  // the rest choice is the first take's
  if (!tools::check_settings(take, checked, error)) throw DataError{path + ": " + error};
  if (!first) {
    std::vector<const tools::Take*> takes = takes_;
    std::vector<std::string> paths = paths_;
    takes.push_back(&take);
    paths.push_back(path);
    if (!tools::same_filter_for_takes(settings_, takes, paths, error)) throw DataError{error};
  }
  if (first)
    for (const std::string& name : range_.minmax_markers)
      if (!take.find_marker(name)) {
        std::string message =
            path + ": --minmax-markers: marker \"" + name + "\" is not in the take";
        const std::string near = tools::closest_name(take.marker_names, name);
        if (!near.empty()) message += " (did you mean \"" + near + "\"?)";
        throw DataError{message};
      }
  tools::CleanReport report;
  if (!tools::clean_signal(take, settings_, report, error, pool_))
    throw DataError{path + ": " + error};
  timing_lap("gap fill + filter");
  if (first && prepares() && !tools::preparation_profile(take, settings_, preparation_, error))
    throw DataError{path + ": " + error};
  timing_lap("preparation references");
  if (prepares()) {
    if (!tools::prepare_take(take, preparation_, report, error, on_progress, pool_))
      throw DataError{path + ": " + error};
    timing_lap("stabilise + jaw");
  }
  takes_.push_back(&take);
  paths_.push_back(path);
  return report;
}

bool ProfileBuilder::prepares() const {
  return !settings_.stable.empty() || !settings_.jaw.empty();
}

nlohmann::ordered_json ProfileBuilder::build(std::vector<std::string>& warnings) const {
  nlohmann::ordered_json profile;
  std::string error;
  if (!tools::build_profile(takes_, paths_, settings_, preparation_, range_, profile, error,
                            &warnings, pool_))
    throw DataError{error};
  timing_lap("ranges");
  return profile;
}

}  // namespace romface::pipeline
