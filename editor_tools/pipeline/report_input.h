// What `romface report` draws, from a profile and a cleaned take: the profile's markers (rest,
// range, stable or not) and the take's trajectories as offsets from the profile's rest.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "profile_cleaning.h"
#include "svg_report.h"
#include "take.h"

namespace romface::pipeline {

// The file name of a path (after its last '/'), the report's titles.
std::string report_file_name(const std::string& path);

// The profile's markers in its order, the stabilisation markers flagged stable.
std::vector<ReportMarker> report_markers(const LoadedProfile& profile);

// `take` (cleaned like the profile) as offsets from the profile's rest, in the profile's marker
// order; NaN where the take lacks a marker (`lacking` says how many it lacks). Throws DataError
// "<path>: the take is in mm, the profile P in m" and "<path>: the take has none of the
// profile's markers (e.g. "<first>")".
ReportTake report_take_of(const tools::Take& take, const std::string& path,
                          const LoadedProfile& profile, const std::vector<ReportMarker>& markers,
                          size_t& lacking);

}  // namespace romface::pipeline
