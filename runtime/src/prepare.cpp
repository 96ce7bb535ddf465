// Head stabilisation and jaw removal (METHOD.md section 2, steps 3 and 4).
#include "prepare.h"

#include <cmath>
#include <cstring>

namespace romface {

PrepareSpec prepare_spec_of(const romface_profile& p) {
  return PrepareSpec{p.marker_count,  p.stable_count,  p.stable_markers, p.stable_reference,
                     p.hierarchy_method, p.jaw_count, p.jaw_markers,    p.jaw_reference,
                     p.child_count,   p.child_markers, p.child_weights};
}

namespace {
bool finite3(const float* p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}
}  // namespace

PrepareResult prepare_frame(const PrepareSpec& spec, float* xyz, bool stabilise,
                            const romface_rigid* fallback) {
  PrepareResult result{false, false, identity_rigid()};
  if (stabilise && spec.stable_count > 0) {
    FitInput input{xyz, spec.stable_markers, nullptr, spec.stable_reference, spec.stable_count};
    if (fit_rigid(input, &result.head) != ROMFACE_OK) {
      result.stabilise_failed = true;
      result.head = fallback ? *fallback : identity_rigid();
    }
    const RigidMatrix head = rigid_matrix(result.head);
    for (uint32_t m = 0; m < spec.marker_count; ++m) {
      float* p = xyz + 3 * size_t(m);
      if (finite3(p)) head.apply(p);
    }
  }
  if (spec.hierarchy_method == HIERARCHY_RIGID) {
    // Express every child in the jaw's rest frame: undo the jaw's rigid motion since rest.
    romface_rigid jaw;
    FitInput input{xyz, spec.jaw_markers, nullptr, spec.jaw_reference, spec.jaw_count};
    const bool ok = fit_rigid(input, &jaw) == ROMFACE_OK;
    result.jaw_failed = !ok;
    const RigidMatrix jaw_matrix = rigid_matrix(jaw);
    for (uint32_t c = 0; c < spec.child_count; ++c) {
      float* p = xyz + 3 * size_t(spec.child_markers[c]);
      if (!ok) {
        p[0] = p[1] = p[2] = NAN;
      } else if (finite3(p)) {
        jaw_matrix.apply(p);
      }
    }
  } else if (spec.hierarchy_method == HIERARCHY_THESIS) {
    // The thesis: remove a weighted part of the chin's displacement from each child.
    const float* chin = xyz + 3 * size_t(spec.jaw_markers[0]);
    const bool ok = finite3(chin);
    result.jaw_failed = !ok;
    float d[3] = {0, 0, 0};
    if (ok)
      for (int k = 0; k < 3; ++k) d[k] = float(double(chin[k]) - spec.jaw_reference[k]);
    for (uint32_t c = 0; c < spec.child_count; ++c) {
      float* p = xyz + 3 * size_t(spec.child_markers[c]);
      if (!ok) {
        p[0] = p[1] = p[2] = NAN;
      } else if (finite3(p)) {
        for (int k = 0; k < 3; ++k) p[k] -= spec.child_weights[c] * d[k];
      }
    }
  }
  return result;
}

}  // namespace romface

extern "C" romface_result romface_profile_prepare_frame(const romface_profile* profile,
                                                        const float* in, float* out,
                                                        size_t marker_count, int stabilise,
                                                        romface_rigid* out_rigid) {
  if (!profile || !in || !out || marker_count != profile->marker_count)
    return ROMFACE_ERROR_INVALID_ARGUMENT;
  if (in != out) std::memmove(out, in, sizeof(float) * 3 * marker_count);
  const romface::PrepareResult r =
      romface::prepare_frame(romface::prepare_spec_of(*profile), out, stabilise != 0, nullptr);
  if (out_rigid) *out_rigid = r.head;
  return r.stabilise_failed ? ROMFACE_ERROR_DEGENERATE : ROMFACE_OK;
}
