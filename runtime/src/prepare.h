// Frame preparation shared by the tools (romface_profile_prepare_frame) and the solver: head
// stabilisation by a rigid fit of the stable markers, then jaw/lower-lip hierarchy removal.
#pragma once

#include "model.h"
#include "rigid.h"

namespace romface {

// A view of the profile's preparation settings (the profile and the rig each hold a copy).
struct PrepareSpec {
  uint32_t marker_count;
  uint32_t stable_count;
  const uint32_t* stable_markers;
  const double* stable_reference;
  HierarchyMethod hierarchy_method;
  uint32_t jaw_count;
  const uint32_t* jaw_markers;
  const double* jaw_reference;
  uint32_t child_count;
  const uint32_t* child_markers;
  const float* child_weights;
};

PrepareSpec prepare_spec_of(const romface_profile& profile);

struct PrepareResult {
  bool stabilise_failed;  // asked for, but the fit was degenerate: `fallback` was applied
  bool jaw_failed;        // jaw fit degenerate: child markers were set missing (NaN)
  romface_rigid head;     // the head transform applied (fit, or fallback)
};

// In-place on `xyz` (marker_count * 3 floats). `fallback` (may be NULL) is applied when the
// head fit fails (the solver passes its last good fit). Allocation-free.
PrepareResult prepare_frame(const PrepareSpec& spec, float* xyz, bool stabilise,
                            const romface_rigid* fallback);

}  // namespace romface
