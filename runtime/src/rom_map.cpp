// The ROM map (docs/method.md sections 4.3 and 4.4): rest-anchored (default) and the thesis'
// formula.
#include "rom_map.h"

#include <cmath>

namespace romface {

namespace {
// Slopes beyond this (bone units per marker unit) come from a near-empty marker range: treat
// the side as degenerate rather than amplifying noise into a step.
constexpr double kMaxSlope = 1e9;

double safe_slope(double rise, double run) {
  if (!(run > 0.0) || !(std::fabs(rise) > 0.0)) return 0.0;
  const double s = rise / run;
  return (std::isfinite(s) && std::fabs(s) <= kMaxSlope) ? s : 0.0;
}
}  // namespace

AxisLine make_axis_line(romface_method method, double marker_min, double marker_rest,
                        double marker_max, double bone_min, double bone_rest, double bone_max,
                        double scale, double direct_offset, double origin) {
  AxisLine line{float(marker_rest), float(bone_rest - origin), 0.0f, 0.0f};
  switch (method) {
    case ROMFACE_METHOD_ROM_THESIS: {
      // p = (m - m_min) / (m_max - m_min); bone = b_rest + (b_max - b_min) * (p - p_bone_rest)
      //     = b_min + (b_max - b_min) * p
      const double slope = safe_slope(bone_max - bone_min, marker_max - marker_min);
      line.at_pivot = float(
          (slope == 0.0 ? bone_rest : bone_min + slope * (marker_rest - marker_min)) - origin);
      line.slope_below = line.slope_above = float(slope);
      break;
    }
    case ROMFACE_METHOD_DISPLACEMENT:
      line.slope_below = line.slope_above = float(scale);
      break;
    case ROMFACE_METHOD_DIRECT:
      line.at_pivot = float(direct_offset + scale * marker_rest - origin);
      line.slope_below = line.slope_above = float(scale);
      break;
    case ROMFACE_METHOD_ROM:
    default:
      line.slope_below = float(safe_slope(bone_rest - bone_min, marker_rest - marker_min));
      line.slope_above = float(safe_slope(bone_max - bone_rest, marker_max - marker_rest));
      break;
  }
  return line;
}

}  // namespace romface

extern "C" double romface_rom_map(romface_method method, double marker, double marker_min,
                                  double marker_rest, double marker_max, double bone_min,
                                  double bone_rest, double bone_max) {
  if (!(bone_min <= bone_max) || !std::isfinite(marker))
    return std::isfinite(bone_rest) ? bone_rest : 0.0;
  double value;
  if (method == ROMFACE_METHOD_ROM_THESIS) {
    const double run = marker_max - marker_min;
    value = run > 0.0 ? bone_min + (bone_max - bone_min) * (marker - marker_min) / run : bone_rest;
  } else {
    if (marker < marker_rest) {
      const double run = marker_rest - marker_min;
      value =
          run > 0.0 ? bone_rest + (marker - marker_rest) * (bone_rest - bone_min) / run : bone_rest;
    } else {
      const double run = marker_max - marker_rest;
      value =
          run > 0.0 ? bone_rest + (marker - marker_rest) * (bone_max - bone_rest) / run : bone_rest;
    }
  }
  return value < bone_min ? bone_min : (value > bone_max ? bone_max : value);
}
