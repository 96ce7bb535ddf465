// Head stabilisation and jaw removal (docs/method.md sections 2.3 and 2.4; live use: 5.1).
#include "prepare.h"

#include <cmath>
#include <cstring>

namespace romface {

PrepareSpec prepare_spec_of(const romface_profile& p) {
  return PrepareSpec{p.marker_count,     p.stable_count,  p.stable_markers, p.stable_reference,
                     p.hierarchy_method, p.jaw_count,     p.jaw_markers,    p.jaw_reference,
                     p.child_count,      p.child_markers, p.child_weights};
}

namespace {
bool finite3(const float* p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// A turn by `angle` radians about the unit `axis` through a point (Rodrigues' formula).
struct RotationAbout {
  const double* axis;
  double angle;
  void apply(const double* p, const double* origin, double* out) const {
    const double c = std::cos(angle), s = std::sin(angle);
    const double v[3] = {p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]};
    const double dot = axis[0] * v[0] + axis[1] * v[1] + axis[2] * v[2];
    const double cross[3] = {axis[1] * v[2] - axis[2] * v[1], axis[2] * v[0] - axis[0] * v[2],
                             axis[0] * v[1] - axis[1] * v[0]};
    for (int k = 0; k < 3; ++k)
      out[k] = origin[k] + v[k] * c + cross[k] * s + axis[k] * dot * (1.0 - c);
  }
};
}  // namespace

namespace {

// Head stabilisation: the rigid fit of the stable markers to their reference, applied to every
// marker (a failed fit: the fallback, or the identity).
void stabilise_head(const PrepareSpec& spec, float* xyz, const romface_rigid* fallback,
                    PrepareResult& result) {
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

// The rigid method. Returns whether the jaw fit failed (the children are then missing).
bool remove_jaw_rigid(const PrepareSpec& spec, float* xyz) {
  // Express every child in the jaw's rest frame: undo the jaw's rigid motion since rest.
  romface_rigid jaw;
  FitInput input{xyz, spec.jaw_markers, nullptr, spec.jaw_reference, spec.jaw_count};
  const bool ok = fit_rigid(input, &jaw) == ROMFACE_OK;
  const RigidMatrix jaw_matrix = rigid_matrix(jaw);
  for (uint32_t c = 0; c < spec.child_count; ++c) {
    float* p = xyz + 3 * size_t(spec.child_markers[c]);
    if (!ok) {
      p[0] = p[1] = p[2] = NAN;
    } else if (finite3(p)) {
      jaw_matrix.apply(p);
    }
  }
  return !ok;
}

// The thesis method. Returns whether the chin is missing (the children are then missing).
bool remove_jaw_thesis(const PrepareSpec& spec, float* xyz) {
  // The thesis' idea (one marker, the chin, drives the removal; each child takes a weighted
  // share) with its flaw corrected: the thesis subtracts the chin's displacement, but the jaw
  // turns, so a child nearer the hinge moves along another direction than the chin and half the
  // turn stays in it. Here the chin's motion is split into a turn about the hinge (the line
  // through the jaw ends' references) and what is left, a translation; child c undoes
  // weight[c] of both: p' = o + R(-w theta) * (p - w t - o). Exact for a hinged jaw at any angle.
  const double* chin_ref = spec.jaw_reference;
  const double* end_a = spec.jaw_reference + 3;
  const double* end_b = spec.jaw_reference + 6;
  const float* chin = xyz + 3 * size_t(spec.jaw_markers[0]);
  const bool ok = finite3(chin);
  double axis[3], u0[3], u[3], len = 0.0;
  for (int k = 0; k < 3; ++k) axis[k] = end_b[k] - end_a[k], len += axis[k] * axis[k];
  len = std::sqrt(len);  // > 0: the loader refuses coinciding jaw ends for this method
  for (int k = 0; k < 3; ++k) axis[k] /= len;
  double theta = 0.0, t[3] = {0, 0, 0};
  if (ok) {
    // The chin's rest and current offsets from the hinge, in the plane across the hinge.
    double a0 = 0.0, a1 = 0.0;
    for (int k = 0; k < 3; ++k) {
      u0[k] = chin_ref[k] - end_a[k];
      u[k] = double(chin[k]) - end_a[k];
      a0 += u0[k] * axis[k];
      a1 += u[k] * axis[k];
    }
    for (int k = 0; k < 3; ++k) u0[k] -= a0 * axis[k], u[k] -= a1 * axis[k];
    const double cross[3] = {u0[1] * u[2] - u0[2] * u[1], u0[2] * u[0] - u0[0] * u[2],
                             u0[0] * u[1] - u0[1] * u[0]};
    const double sin_part = cross[0] * axis[0] + cross[1] * axis[1] + cross[2] * axis[2];
    const double cos_part = u0[0] * u[0] + u0[1] * u[1] + u0[2] * u[2];
    theta = std::atan2(sin_part, cos_part);
    // What the turn leaves of the chin's motion: t = chin - (o + R(theta) (chin_ref - o)).
    const RotationAbout turn{axis, theta};
    double turned[3];
    turn.apply(chin_ref, end_a, turned);
    for (int k = 0; k < 3; ++k) t[k] = double(chin[k]) - turned[k];
  }
  for (uint32_t c = 0; c < spec.child_count; ++c) {
    float* p = xyz + 3 * size_t(spec.child_markers[c]);
    if (!ok) {
      p[0] = p[1] = p[2] = NAN;
    } else if (finite3(p)) {
      const double w = double(spec.child_weights[c]);
      const double moved[3] = {double(p[0]) - w * t[0], double(p[1]) - w * t[1],
                               double(p[2]) - w * t[2]};
      double back[3];
      RotationAbout{axis, -w * theta}.apply(moved, end_a, back);
      for (int k = 0; k < 3; ++k) p[k] = float(back[k]);
    }
  }
  return !ok;
}

}  // namespace

PrepareResult prepare_frame(const PrepareSpec& spec, float* xyz, bool stabilise,
                            const romface_rigid* fallback) {
  PrepareResult result{false, false, identity_rigid()};
  if (stabilise && spec.stable_count > 0) stabilise_head(spec, xyz, fallback, result);
  if (spec.hierarchy_method == HIERARCHY_RIGID) result.jaw_failed = remove_jaw_rigid(spec, xyz);
  else if (spec.hierarchy_method == HIERARCHY_THESIS)
    result.jaw_failed = remove_jaw_thesis(spec, xyz);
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
