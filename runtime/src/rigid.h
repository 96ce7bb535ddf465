// Least-squares rigid fit (Horn 1987, unit quaternions), shared by the tools (through the public
// romface_rigid_fit) and the solver's live head stabilisation and jaw removal. Allocation-free.
#pragma once

#include <cstddef>
#include <cstdint>

#include "romface/romface.h"

namespace romface {

// Most points one fit takes (stable markers, jaw markers). The profile loader refuses more;
// fit_rigid refuses more.
constexpr uint32_t kMaxFitPoints = 64;

// Gathers the points to fit: point i is current[i] (3 values read through `get`) against
// reference + 3*i. Points with a non-finite coordinate are skipped.
struct FitInput {
  const float* frame_xyz;       // marker frame (float), indexed by `indices`, or NULL
  const uint32_t* indices;      // marker indices into frame_xyz (when frame_xyz is set)
  const double* current_xyz;    // or: plain double points (when frame_xyz is NULL)
  const double* reference_xyz;  // count * 3
  size_t count;
};

// Returns ROMFACE_OK, ROMFACE_ERROR_INVALID_ARGUMENT (more than kMaxFitPoints points: refused,
// never truncated) or ROMFACE_ERROR_DEGENERATE (< 3 usable points, or collinear); on failure
// `out` is the identity with rms 0 and points_used the usable count (0 when refused).
romface_result fit_rigid(const FitInput& input, romface_rigid* out);

// The same transform as a 3x3 matrix + translation, for applying it to many points.
struct RigidMatrix {
  double m[9];  // row-major
  double t[3];
  void apply(float* xyz) const {
    const double x = double(xyz[0]), y = double(xyz[1]), z = double(xyz[2]);
    xyz[0] = float(m[0] * x + m[1] * y + m[2] * z + t[0]);
    xyz[1] = float(m[3] * x + m[4] * y + m[5] * z + t[1]);
    xyz[2] = float(m[6] * x + m[7] * y + m[8] * z + t[2]);
  }
};
RigidMatrix rigid_matrix(const romface_rigid& rigid);

// The identity transform.
romface_rigid identity_rigid();

}  // namespace romface
