// A profile as a picture for designers: each marker's range per axis around its rest, and, with a
// take, each marker's trajectory over time against the profile's range (small multiples),
// grouped by face region when the marker names suggest one. Self-contained SVG: no scripts, no
// external fonts or images.
#pragma once

#include <string>
#include <vector>

namespace romface::pipeline {

struct ReportMarker {
  std::string name;
  double rest[3] = {0, 0, 0};
  double min[3] = {0, 0, 0};
  double max[3] = {0, 0, 0};
  bool stable = false;  // a head-rigid marker of the profile's stabilisation
};

struct ReportTake {
  std::string name;
  std::vector<double> times;    // seconds, one per frame
  std::vector<double> offsets;  // frames x markers x 3 in the report's marker order: position
                                // minus rest, capture units; NaN where missing
};

struct ReportInput {
  std::string title;     // e.g. the profile's file name
  std::string units;     // "mm", "cm" or "m"
  double rate_hz = 0.0;  // 0: unknown
  std::vector<ReportMarker> markers;
  const ReportTake* take = nullptr;  // optional
};

// Face region of a marker from its name ("Brows & forehead", "Mouth & lips", ...), or "" when the
// name suggests none.
std::string marker_region(const std::string& name);

// The SVG document.
std::string render_svg_report(const ReportInput& input);

}  // namespace romface::pipeline
