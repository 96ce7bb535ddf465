// Every solve method reduces, per axis, to a line with a kink at the marker's rest:
//   value = at_pivot + (x - pivot) * (x < pivot ? slope_below : slope_above)
// computed once when the rig is created; the solver then only evaluates and clamps.
#pragma once

#include "romface/romface.h"

namespace romface {

struct AxisLine {
  float pivot;
  float at_pivot;
  float slope_below;
  float slope_above;

  float eval(float x) const {
    return at_pivot + (x - pivot) * (x < pivot ? slope_below : slope_above);
  }
};

// The line for `method` mapping marker range (min, rest, max) onto (bone_min, bone_rest,
// bone_max). For DISPLACEMENT the slope is `scale`; DIRECT is `direct_offset + scale * x`.
// `origin` is subtracted from the value (in double) so lines can give offsets from rest.
AxisLine make_axis_line(romface_method method, double marker_min, double marker_rest,
                        double marker_max, double bone_min, double bone_rest, double bone_max,
                        double scale, double direct_offset, double origin);

}  // namespace romface
