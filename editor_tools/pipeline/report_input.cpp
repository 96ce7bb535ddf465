#include "report_input.h"

#include <cmath>

#include "errors.h"

namespace romface::pipeline {

std::string report_file_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::vector<ReportMarker> report_markers(const LoadedProfile& profile) {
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

ReportTake report_take_of(const tools::Take& take, const std::string& path,
                          const LoadedProfile& profile, const std::vector<ReportMarker>& markers,
                          size_t& lacking) {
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
  lacking = markers.size() - found_count;
  ReportTake out;
  out.name = report_file_name(path);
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

}  // namespace romface::pipeline
