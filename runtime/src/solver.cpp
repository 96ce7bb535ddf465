// The per-frame solve (docs/method.md sections 4 and 5; the order of steps: 4.1): prepare the
// frame, hold/ease missing markers, map every driven bone (parent before child), clamp, convert
// model targets to parent space with the parent's solved transform, smooth. All state lives in the
// solver's one allocation: no allocation, no locks, no OS calls while solving.
#include <cmath>
#include <cstring>
#include <new>

#include "face_fit.h"
#include "quaternion.h"
#include "rig.h"

namespace romface {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;
// Method slots 0 and 1 (ROM, ROM_THESIS) map the profile's ranges: refinement applies to them.
constexpr int kRomThesisSlot = 1;
static_assert(ROMFACE_METHOD_ROM == 1 && ROMFACE_METHOD_ROM_THESIS == 2, "method slots");

enum MarkerMode : uint8_t {
  MARKER_NEVER_SEEN = 0,  // no valid sample yet: sits at rest
  MARKER_LIVE = 1,
  MARKER_MISSING = 2,  // holding, then easing to rest
};

struct MarkerState {
  float out[3];         // the value the solver used last frame
  float from[3];        // hold value (when missing) or blend start (when coming back)
  double since;         // time the marker went missing / came back
  float blend_seconds;  // coming back: duration of the blend in (0: none)
  uint8_t mode;
};

struct OneEuro {
  float value[6];
  float derivative[6];
};

// Live ROM refinement of one marker axis (romface_refine_desc). Per side, the run of samples
// beyond the range in use: its window of confirm_seconds in kRefineBuckets time buckets, each
// the least extreme sample in it; the least of the window is the level held that long.
constexpr int kRefineBuckets = 8;
struct RefineSide {
  float bucket[kRefineBuckets];
  double run_since;
  double bucket_since;
  uint8_t in_run;
  uint8_t current;
  uint8_t filled;
};
struct RefineAxis {
  float lo, hi;                // the range in use
  float target_lo, target_hi;  // the range it moves to
  RefineSide below, above;
};

float smoothstep(float u) {
  u = u < 0.0f ? 0.0f : (u > 1.0f ? 1.0f : u);
  return u * u * (3.0f - 2.0f * u);
}

// The column-major 3x3 product a * b.
void mul33(const float* a, const float* b, float* out) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      out[3 * c + r] = a[r] * b[3 * c] + a[3 + r] * b[3 * c + 1] + a[6 + r] * b[3 * c + 2];
}
void mul33v(const float* m, const float* v, float* out) {
  for (int r = 0; r < 3; ++r) out[r] = m[r] * v[0] + m[3 + r] * v[1] + m[6 + r] * v[2];
}
// Inverse of a column-major 3x3 (identity if singular: a zero-scale parent cannot be undone).
void inverse33(const float* m, float* out) {
  const double a = double(m[0]), b = double(m[3]), c = double(m[6]), d = double(m[1]),
               e = double(m[4]), f = double(m[7]), g = double(m[2]), h = double(m[5]),
               i = double(m[8]);
  const double A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
  const double det = a * A + b * B + c * C;
  if (!(std::fabs(det) > 1e-30) || !std::isfinite(det)) {
    for (int k = 0; k < 9; ++k) out[k] = (k % 4 == 0) ? 1.0f : 0.0f;
    return;
  }
  const double s = 1.0 / det;
  const double inv[9] = {A * s, -(b * i - c * h) * s, (b * f - c * e) * s,
                         B * s, (a * i - c * g) * s,  -(a * f - c * d) * s,
                         C * s, -(a * h - b * g) * s, (a * e - b * d) * s};
  // inv is row-major (r, c); store column-major.
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) out[3 * col + r] = float(inv[3 * r + col]);
}
void linear_of(const romface_transform& t, float* out) {
  const float x = t.rotation[0], y = t.rotation[1], z = t.rotation[2], w = t.rotation[3];
  const float r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                      2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                      2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) out[3 * c + k] = r[3 * c + k] * t.scale[c];
}

}  // namespace
}  // namespace romface

struct romface_solver {
  romface::Allocator allocator;
  size_t memory_size;
  const romface_rig* rig;
  romface_solver_desc desc;

  // per marker
  romface::MarkerState* markers;
  uint32_t* marker_status;  // ROMFACE_BONE_HELD / _EASING of every marker this frame
  uint8_t* measured;        // per marker: this frame's FitSample (what the fit may use)
  float* frame;             // prepared frame, marker_count * 3
  float* gate_reach;        // per marker: how far outside its profile's box a sample may be
  float* gate_box;          // per marker: its profile's box, then that box widened by the reach (lo
                            // xyz, hi xyz each), within max_abs_coordinate
  uint8_t* valid;           // per marker: this frame's SampleCheck (check_markers)
  float* sample;            // per marker axis: the sample where the frame holds a stand-in
  float* sample_weight;     // per marker: a blending marker's share of its sample
  // per bone
  uint32_t* status;
  uint8_t* changed;      // pose differs from rest (self or an ancestor) this frame
  uint8_t* lin_changed;  // rotation/scale chain differs from rest this frame
  float* model_linear;   // 9 per bone (only for bones in the visit order)
  float* model_t;        // 3 per bone
  // per driven bone
  uint8_t* method_slot;
  romface::OneEuro* filters;
  // live ROM refinement (desc.refine.enabled): per marker axis, and the frame remapped to the
  // profile's ranges for the ROM methods
  romface::RefineAxis* refine;
  float* refined;
  float* offsets;  // 3 per driven bone: the clamped (smoothed) offset in limit space this frame
  float* angles;   // 3 per driven bone: the clamped (smoothed) channel angles this frame (radians)
  // The whole-face fit (method solve; NULL without attachments): which driven bones it fits.
  romface::FaceFit* fit;
  uint8_t* fitted;
  bool any_fitted;

  romface_rigid last_head;
  bool has_head;
  bool has_time;
  double last_time;
  romface_frame_info info;
};

namespace romface {
namespace {

void reset_state(romface_solver* s) {
  const romface_rig* rig = s->rig;
  for (uint32_t m = 0; m < rig->marker_count; ++m) {
    MarkerState& st = s->markers[m];
    std::memset(&st, 0, sizeof st);
    for (int k = 0; k < 3; ++k) st.out[k] = st.from[k] = rig->marker_rest[3 * m + k];
    st.mode = MARKER_NEVER_SEEN;
  }
  std::memset(s->status, 0, sizeof(uint32_t) * rig->bone_count);
  if (s->refine)
    for (uint32_t i = 0; i < 3 * rig->marker_count; ++i) {
      RefineAxis& r = s->refine[i];
      std::memset(&r, 0, sizeof r);
      r.lo = r.target_lo = rig->marker_min[i];
      r.hi = r.target_hi = rig->marker_max[i];
    }
  s->last_head = identity_rigid();
  if (s->fit) face_fit_reset(s->fit);
  s->has_head = false;
  s->has_time = false;
  s->last_time = 0.0;
  s->info = romface_frame_info{};
}

void set_methods(romface_solver* s, romface_method method) {
  s->any_fitted = false;
  for (uint32_t d = 0; d < s->rig->driven_count; ++d) {
    const romface_method m = method == ROMFACE_METHOD_DEFAULT ? s->rig->driven[d].method : method;
    s->method_slot[d] = uint8_t(method_slot(m));
    const bool fitted = m == ROMFACE_METHOD_SOLVE && s->fit;
    if (s->fitted) s->fitted[d] = fitted ? 1 : 0;
    s->any_fitted |= fitted;
  }
}

// Whether `method` can be used with this rig: solve needs the mapping's attachments.
bool method_usable(const romface_rig* rig, romface_method method) {
  if (rig->attachment_count > 0) return true;
  if (method == ROMFACE_METHOD_SOLVE) return false;
  if (method != ROMFACE_METHOD_DEFAULT) return true;
  for (uint32_t d = 0; d < rig->driven_count; ++d)
    if (rig->driven[d].method == ROMFACE_METHOD_SOLVE) return false;
  return true;
}

// How far outside the box of its profile's ranges a marker may be (outlier_gate > 0): the gate
// times its largest range plus 5 mm (lips pressed 3 mm past a ROM take's 1.3 mm stay samples); with
// live refinement the wider of its gate and this one (no widening refinement accepts is an
// outlier). gate_box: the box, then the box widened by the reach on every axis, both within
// max_abs_coordinate (the quick tests).
void set_gates(romface_solver* s) {
  const romface_rig* rig = s->rig;
  const romface_solver_desc& d = s->desc;
  const float limit = d.max_abs_coordinate;
  const float gate = std::fmax(d.outlier_gate, d.refine.enabled ? d.refine.gate : 0.0f);
  const float margin = float(0.005 / rig->metres_per_unit);  // 5 mm in capture units
  for (uint32_t m = 0; m < rig->marker_count; ++m) {
    const float *lo = rig->marker_min + 3 * size_t(m), *hi = rig->marker_max + 3 * size_t(m);
    const float largest = std::fmax(std::fmax(hi[0] - lo[0], hi[1] - lo[1]), hi[2] - lo[2]);
    const float reach = d.outlier_gate > 0.0f ? gate * largest + margin : INFINITY;
    s->gate_reach[m] = reach;
    float* box = s->gate_box + 12 * size_t(m);
    const bool gated = d.outlier_gate > 0.0f;  // else the first box is the limit's alone
    for (int c = 0; c < 3; ++c) {
      box[c] = gated ? std::fmax(lo[c], -limit) : -limit;
      box[3 + c] = gated ? std::fmin(hi[c], limit) : limit;
      box[6 + c] = std::fmax(lo[c] - reach, -limit);
      box[9 + c] = std::fmin(hi[c] + reach, limit);
    }
  }
}

// Whether marker m's sample p, within the widened box, is within the gate's reach of the box.
bool near_box(const romface_solver* s, uint32_t m, const float* p) {
  const float *lo = s->rig->marker_min + 3 * size_t(m), *hi = s->rig->marker_max + 3 * size_t(m);
  float d2 = 0.0f;
  for (int c = 0; c < 3; ++c) {
    const float below = lo[c] - p[c], above = p[c] - hi[c];  // at most one is positive
    const float out = below > 0.0f ? below : (above > 0.0f ? above : 0.0f);
    d2 += out * out;
  }
  const float reach = s->gate_reach[m];
  return d2 <= reach * reach;
}

// Whether marker m's sample p is a number within max_abs_coordinate and the outlier gate. Most
// are inside the profile's box: six comparisons (NaN fails them all).
inline bool in_box(const float* box, const float* p) {  // box: lo xyz, hi xyz; no branches
  return bool(int(p[0] >= box[0]) & int(p[1] >= box[1]) & int(p[2] >= box[2]) &
              int(p[0] <= box[3]) & int(p[1] <= box[4]) & int(p[2] <= box[5]));
}
inline bool plausible(const romface_solver* s, uint32_t m, const float* p) {
  if (in_box(s->gate_box + 12 * size_t(m), p)) return true;
  return in_box(s->gate_box + 12 * size_t(m) + 6, p) &&
         (!std::isfinite(s->gate_reach[m]) || near_box(s, m, p));
}

// Whether a sample the gate refuses is still a number within max_abs_coordinate: then an outlier
// (a ghost, a swap), not an occlusion.
bool within_limit(const float* p, float limit) {
  return std::fabs(p[0]) <= limit && std::fabs(p[1]) <= limit && std::fabs(p[2]) <= limit;
}

// Missing markers, and outliers the gate refuses, hold, then ease to rest; markers
// coming back blend in. Fills marker_status and measured, and returns the number of markers
// substituted this frame.
// What check_markers found of a marker's sample this frame (s->valid).
enum SampleCheck : uint8_t {
  SAMPLE_MISSING = 0,    // not a number within max_abs_coordinate (an occlusion)
  SAMPLE_PLAUSIBLE = 1,  // within the outlier gate (or read back from its swap partner)
  SAMPLE_OUTLIER = 2,    // a number the gate refuses (a ghost, a swap without its partner)
};

// Which markers' samples are plausible (s->valid); a label swap, the commonest fault of optical
// capture, is read back first: two outliers each plausible where the other should be trade
// samples. Returns the markers so read.
constexpr uint32_t kMaxSwapCandidates = 16;
uint32_t check_markers(romface_solver* s) {
  const romface_rig* rig = s->rig;
  uint32_t outliers[kMaxSwapCandidates], n = 0;
  for (uint32_t a = 0; a < rig->active_marker_count; ++a) {
    const uint32_t m = rig->active_markers[a];
    const float* p = s->frame + 3 * size_t(m);
    s->valid[m] = plausible(s, m, p)                            ? SAMPLE_PLAUSIBLE
                  : within_limit(p, s->desc.max_abs_coordinate) ? SAMPLE_OUTLIER
                                                                : SAMPLE_MISSING;
    if (s->valid[m] == SAMPLE_OUTLIER && n < kMaxSwapCandidates) outliers[n++] = m;
  }
  uint32_t swapped = 0;
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t j = i + 1; j < n; ++j) {
      const uint32_t a = outliers[i], b = outliers[j];
      float *pa = s->frame + 3 * size_t(a), *pb = s->frame + 3 * size_t(b);
      if (s->valid[a] != SAMPLE_OUTLIER || s->valid[b] != SAMPLE_OUTLIER || !plausible(s, b, pa) ||
          !plausible(s, a, pb))
        continue;
      for (int k = 0; k < 3; ++k) std::swap(pa[k], pb[k]);
      s->valid[a] = s->valid[b] = SAMPLE_PLAUSIBLE;
      swapped += 2;
    }
  return swapped;
}

uint32_t update_markers(romface_solver* s, double time, romface_frame_info& info) {
  const romface_rig* rig = s->rig;
  const float hold = s->desc.hold_seconds, ease = s->desc.ease_seconds;
  uint32_t substituted = 0;
  std::memset(s->measured, FIT_SAMPLE, rig->marker_count);  // a byte store in the loop aliases all
  info.swapped_markers = check_markers(s);
  for (uint32_t a = 0; a < rig->active_marker_count; ++a) {
    const uint32_t m = rig->active_markers[a];
    MarkerState& st = s->markers[m];
    float* p = s->frame + 3 * size_t(m);
    const bool valid = s->valid[m] == SAMPLE_PLAUSIBLE;
    if (valid && st.mode == MARKER_LIVE && st.blend_seconds == 0.0f) {  // the common case
      st.out[0] = p[0];
      st.out[1] = p[1];
      st.out[2] = p[2];
      s->marker_status[m] = 0;
      continue;
    }
    s->measured[m] = FIT_STAND_IN;
    if (valid) {
      uint32_t status = 0;
      if (st.mode == MARKER_MISSING) {
        // Blend in over as long as it was gone (at most ease_seconds): no jump back.
        const double gone = time - st.since;
        st.blend_seconds = float(gone < double(ease) ? gone : double(ease));
        for (int k = 0; k < 3; ++k) st.from[k] = st.out[k];
        st.since = time;
      }
      st.mode = MARKER_LIVE;
      if (st.blend_seconds > 0.0f) {
        const float u = float((time - st.since) / double(st.blend_seconds));
        if (u >= 1.0f) {
          st.blend_seconds = 0.0f;
        } else {
          const float w = smoothstep(u);
          // The fit reads the sample itself; rom's value is trusted as the sample blends in.
          s->measured[m] = FIT_BLENDING;
          s->sample_weight[m] = w;
          for (int k = 0; k < 3; ++k) s->sample[3 * size_t(m) + k] = p[k];
          for (int k = 0; k < 3; ++k) p[k] = st.from[k] + (p[k] - st.from[k]) * w;
          ++substituted;
          status = ROMFACE_BONE_EASING;
        }
      }
      for (int k = 0; k < 3; ++k) st.out[k] = p[k];
      s->marker_status[m] = status;
      if (status == 0) s->measured[m] = FIT_SAMPLE;
      continue;
    }
    if (s->valid[m] == SAMPLE_OUTLIER) {
      ++info.outlier_markers;
      s->measured[m] = FIT_OUTLIER;  // the fit may read it as a swap's partner
      for (int k = 0; k < 3; ++k) s->sample[3 * size_t(m) + k] = p[k];
    }
    ++info.missing_markers;
    ++substituted;
    if (st.mode == MARKER_LIVE) {
      st.mode = MARKER_MISSING;
      st.since = time;
      st.blend_seconds = 0.0f;
      for (int k = 0; k < 3; ++k) st.from[k] = st.out[k];
    }
    if (st.mode == MARKER_NEVER_SEEN) {
      for (int k = 0; k < 3; ++k) p[k] = st.out[k] = rig->marker_rest[3 * m + k];
      s->marker_status[m] = ROMFACE_BONE_EASING;
      continue;
    }
    const double gone = time - st.since;
    const bool holding = gone <= double(hold);
    const float w =
        holding ? 0.0f
                : (ease > 0.0f ? smoothstep(float((gone - double(hold)) / double(ease))) : 1.0f);
    for (int k = 0; k < 3; ++k) {
      const float rest = rig->marker_rest[3 * m + k];
      p[k] = st.out[k] = st.from[k] + (rest - st.from[k]) * w;
    }
    s->marker_status[m] = holding ? ROMFACE_BONE_HELD : ROMFACE_BONE_EASING;
  }
  return substituted;
}

// One sample beyond a side: extends the run (or starts it); once the run has lasted
// confirm_seconds, returns true with the level held over the last confirm_seconds (the least
// extreme sample of the window, `more` orders extremes: larger above, smaller below).
template <typename More>
bool extend_run(RefineSide& side, float v, double time, float confirm, More more, float& held) {
  const double bucket_seconds = double(confirm) / kRefineBuckets;
  if (!side.in_run) {
    side.in_run = 1;
    side.run_since = side.bucket_since = time;
    side.current = 0;
    side.filled = 1;
    side.bucket[0] = v;
  } else if (time - side.bucket_since >= bucket_seconds) {
    side.bucket_since = time;
    side.current = uint8_t((side.current + 1) % kRefineBuckets);
    side.bucket[side.current] = v;
    if (side.filled < kRefineBuckets) ++side.filled;
  } else if (more(side.bucket[side.current], v)) {
    side.bucket[side.current] = v;
  }
  if (time - side.run_since < double(confirm)) return false;
  held = side.bucket[side.current];
  for (uint8_t i = 0; i < side.filled; ++i)
    if (more(held, side.bucket[i])) held = side.bucket[i];
  return true;
}

// One live sample of a marker axis against its range: runs beyond a side widen the target to
// the level they held for confirm_seconds; the range moves toward the target.
void refine_axis(RefineAxis& r, float v, float rest, float profile_lo, float profile_hi, float dt,
                 double time, const romface_refine_desc& desc) {
  const float above = profile_hi - rest, below = rest - profile_lo;
  // Beyond the outer gate: an outlier (a swapped or ghost marker), never part of a run.
  const bool outlier = (v > rest && above > 0.0f && v - rest > (1.0f + desc.gate) * above) ||
                       (v < rest && below > 0.0f && rest - v > (1.0f + desc.gate) * below);
  float held = 0.0f;
  if (!outlier && above > 0.0f && v > r.hi) {
    if (extend_run(
            r.above, v, time, desc.confirm_seconds, [](float a, float b) { return a > b; }, held) &&
        held > r.target_hi)
      r.target_hi = held;
  } else {
    r.above.in_run = 0;
  }
  if (!outlier && below > 0.0f && v < r.lo) {
    if (extend_run(
            r.below, v, time, desc.confirm_seconds, [](float a, float b) { return a < b; }, held) &&
        held < r.target_lo)
      r.target_lo = held;
  } else {
    r.below.in_run = 0;
  }
  const float k = desc.blend_seconds > 0.0f ? 1.0f - std::exp(-dt / desc.blend_seconds) : 1.0f;
  r.hi += (r.target_hi - r.hi) * k;
  r.lo += (r.target_lo - r.lo) * k;
}

// Updates the refinement from this frame's live markers and writes `refined`: every marker in
// the profile's ranges (v -> rest + (v - rest) * profile_range / live_range per side).
void refine_markers(romface_solver* s, double time, float dt) {
  const romface_rig* rig = s->rig;
  const romface_refine_desc& desc = s->desc.refine;
  for (uint32_t a = 0; a < rig->active_marker_count; ++a) {
    const uint32_t m = rig->active_markers[a];
    const float* p = s->frame + 3 * size_t(m);
    float* out = s->refined + 3 * size_t(m);
    // Only samples the capture gave this frame teach the range (not held or blended ones).
    const bool live = s->markers[m].mode == MARKER_LIVE && s->marker_status[m] == 0;
    for (int k = 0; k < 3; ++k) {
      const size_t i = 3 * size_t(m) + size_t(k);
      RefineAxis& r = s->refine[i];
      const float rest = rig->marker_rest[i];
      if (live) refine_axis(r, p[k], rest, rig->marker_min[i], rig->marker_max[i], dt, time, desc);
      const float v = p[k];
      if (v > rest && r.hi > rest)
        out[k] = rest + (v - rest) * ((rig->marker_max[i] - rest) / (r.hi - rest));
      else if (v < rest && r.lo < rest)
        out[k] = rest + (v - rest) * ((rest - rig->marker_min[i]) / (rest - r.lo));
      else out[k] = v;
    }
  }
}

float one_euro(float x, float& value, float& derivative, bool first, float dt,
               const romface_smoothing_desc& sm) {
  // Less than a microsecond between frames carries no speed information (and would overflow
  // tau / dt): keep the last value.
  if (first || !(dt > 1e-6f)) {
    if (first) {
      value = x;
      derivative = 0.0f;
    }
    return value;
  }
  const auto alpha = [dt](float cutoff) {
    const float tau = float(1.0 / (kTwoPi * double(cutoff)));
    return 1.0f / (1.0f + tau / dt);
  };
  const float dx = (x - value) / dt;
  derivative += alpha(sm.d_cutoff) * (dx - derivative);
  const float cutoff = sm.min_cutoff + sm.beta * std::fabs(derivative);
  value += alpha(cutoff) * (x - value);
  return value;
}

// One contact bone as the resolution sees it: how its signed model coordinate along the
// contact's axis changes per unit of each limit-space offset component (`gradient`), how far
// each component may move before a limit stops it, signed as the gradient (`reach`), and the
// most the bone can gain along the axis inside its limit box (`room`, model units).
struct ContactSide {
  float gradient[3];
  float reach[3];
  float room;
};

// `direction` is +1 to raise the bone along the contact's signed axis, -1 to lower it. The box
// is the bone's limits around its clamped offset, so moving back from the limit it was clamped
// at is always inside it.
ContactSide contact_side(const romface_solver* s, uint32_t b, uint32_t axis, float direction) {
  const romface_rig* rig = s->rig;
  const RigBone& bone = rig->bones[b];
  const DrivenBone& d = rig->driven[bone.driven];
  const float* offset = s->offsets + 3 * size_t(bone.driven);
  ContactSide side{};
  // Model limits and roots: offsets are model displacements. Local limits: the parent's model
  // 3x3 carries them, so the gradient is that matrix' row `axis`.
  const bool through_parent = d.space == LIMITS_LOCAL && bone.parent >= 0;
  for (int j = 0; j < 3; ++j) {
    const float g = through_parent ? s->model_linear[9 * size_t(bone.parent) + 3 * size_t(j) + axis]
                                   : (uint32_t(j) == axis ? 1.0f : 0.0f);
    side.gradient[j] = direction * g;
    if (!(std::fabs(side.gradient[j]) > 1e-12f)) {
      side.gradient[j] = 0.0f;
      continue;
    }
    const float to_limit =
        side.gradient[j] > 0.0f ? d.offset_max[j] - offset[j] : d.offset_min[j] - offset[j];
    // A float step past a limit leaves no reach, not less.
    side.reach[j] = to_limit * side.gradient[j] > 0.0f ? to_limit : 0.0f;
    side.room += side.reach[j] * side.gradient[j];
  }
  return side;
}

// The smallest limit-space change of the bone (Euclidean) that gains `gain` (0 < gain <= room)
// along the axis inside its box: delta_j = clamp(lambda * gradient_j) to its reach, lambda
// found exactly on the piecewise-linear path (each component stops at its limit in turn).
// With a parent that only turns and scales uniformly, and no component at a limit, this is the
// straight move along the model axis.
void contact_delta(const ContactSide& side, float gain, float delta[3]) {
  float stop[3];  // lambda at which each component reaches its limit (0: it cannot move)
  int order[3] = {0, 1, 2};
  for (int j = 0; j < 3; ++j)
    stop[j] = side.gradient[j] != 0.0f ? side.reach[j] / side.gradient[j] : 0.0f;
  for (int a = 1; a < 3; ++a)  // three elements, sorted by insertion: the same order every time
    for (int k = a; k > 0 && stop[order[k]] < stop[order[k - 1]]; --k) {
      const int moved = order[k];
      order[k] = order[k - 1];
      order[k - 1] = moved;
    }
  // Walk lambda up through the stops; between two, the gain grows by the sum of the squared
  // gradients of the components still moving.
  float lambda = 0.0f, gained = 0.0f;
  for (int k = 0; k < 3 && gain < side.room; ++k) {
    if (!(stop[order[k]] > lambda)) continue;
    float slope = 0.0f;
    for (int i = k; i < 3; ++i)
      if (stop[order[i]] > lambda) slope += side.gradient[order[i]] * side.gradient[order[i]];
    const float next = gained + slope * (stop[order[k]] - lambda);
    if (next >= gain) {
      lambda += (gain - gained) / slope;
      break;
    }
    gained = next;
    lambda = stop[order[k]];
  }
  for (int j = 0; j < 3; ++j) {
    const float free_move = lambda * side.gradient[j];
    const bool at_limit = gain >= side.room || std::fabs(free_move) >= std::fabs(side.reach[j]);
    delta[j] = at_limit ? side.reach[j] : free_move;
  }
}

// Moves bone `b` by `delta` (limit space): its offset, its local translation and its model
// position.
void contact_move(romface_solver* s, uint32_t b, const float delta[3],
                  romface_transform* out_poses) {
  const romface_rig* rig = s->rig;
  const RigBone& bone = rig->bones[b];
  float* offset = s->offsets + 3 * size_t(bone.driven);
  const bool local = rig->driven[bone.driven].space == LIMITS_LOCAL;
  float local_delta[3] = {delta[0], delta[1], delta[2]},
        model_delta[3] = {delta[0], delta[1], delta[2]};
  if (bone.parent >= 0) {
    const float* parent = s->model_linear + 9 * size_t(bone.parent);
    if (local) {
      mul33v(parent, delta, model_delta);
    } else {
      float inverse[9];
      inverse33(parent, inverse);
      mul33v(inverse, delta, local_delta);
    }
  }
  for (int j = 0; j < 3; ++j) {
    offset[j] += delta[j];
    out_poses[b].translation[j] += local_delta[j];
    s->model_t[3 * size_t(b) + size_t(j)] += model_delta[j];
  }
}

// Resolves one contact; returns the number of bones newly flagged ROMFACE_BONE_CONSTRAINED.
uint32_t resolve_contact(romface_solver* s, const RigContact& c, romface_transform* out_poses) {
  const float upper = c.sign * s->model_t[3 * size_t(c.upper) + c.axis];
  const float lower = c.sign * s->model_t[3 * size_t(c.lower) + c.axis];
  const float violation = lower + c.gap - upper;
  if (!(violation > 0.0f)) return 0;  // also skips NaN (never produced, but never spread)
  const ContactSide up_side = contact_side(s, c.upper, c.axis, c.sign);
  const ContactSide down_side = contact_side(s, c.lower, c.axis, -c.sign);
  // The upper bone's share first; whatever a limit keeps one bone from taking, the other takes.
  float up = c.weight * violation;
  up = up < up_side.room ? up : up_side.room;
  float down = violation - up;
  down = down < down_side.room ? down : down_side.room;
  up = violation - down;
  up = up < up_side.room ? up : up_side.room;
  float delta[3];
  if (up > 0.0f) {
    contact_delta(up_side, up, delta);
    contact_move(s, c.upper, delta, out_poses);
  }
  if (down > 0.0f) {
    contact_delta(down_side, down, delta);
    contact_move(s, c.lower, delta, out_poses);
  }
  uint32_t flagged = 0;
  for (const uint32_t b : {c.upper, c.lower}) {
    flagged += (s->status[b] & ROMFACE_BONE_CONSTRAINED) ? 0u : 1u;
    s->status[b] |= ROMFACE_BONE_CONSTRAINED;
  }
  return flagged;
}

}  // namespace
}  // namespace romface

using namespace romface;

extern "C" romface_solver_desc romface_default_solver_desc(void) {
  romface_solver_desc d{};
  d.method = ROMFACE_METHOD_DEFAULT;
  d.stabilise = 1;
  d.hold_seconds = 0.25f;
  d.ease_seconds = 0.5f;
  d.max_abs_coordinate = 1e6f;
  d.smoothing.enabled = 0;
  d.smoothing.min_cutoff = 1.5f;
  d.smoothing.beta = 0.5f;
  d.smoothing.d_cutoff = 1.0f;
  d.refine.enabled = 0;
  d.refine.confirm_seconds = 0.1f;
  d.refine.gate = 1.0f;
  d.refine.blend_seconds = 0.5f;
  d.outlier_gate = 0.5f;
  return d;
}

extern "C" romface_result romface_solver_create(const romface_rig* rig,
                                                const romface_solver_desc* desc,
                                                romface_solver** out_solver, romface_error* error) {
  if (out_solver) *out_solver = nullptr;
  if (!rig || !out_solver)
    return fail(error, ROMFACE_ERROR_INVALID_ARGUMENT, "romface_solver_create", "", 0, 0,
                "rig and out_solver must not be NULL");
  romface_solver_desc d = desc ? *desc : romface_default_solver_desc();
  const char* bad = nullptr;
  if (d.method < ROMFACE_METHOD_DEFAULT || d.method >= ROMFACE_METHOD_COUNT_) bad = "method";
  else if (!std::isfinite(d.hold_seconds) || d.hold_seconds < 0.0f) bad = "hold_seconds";
  else if (!std::isfinite(d.ease_seconds) || d.ease_seconds < 0.0f) bad = "ease_seconds";
  else if (!(d.max_abs_coordinate > 0.0f)) bad = "max_abs_coordinate";
  else if (!std::isfinite(d.outlier_gate) || d.outlier_gate < 0.0f) bad = "outlier_gate";
  else if (d.smoothing.enabled &&
           (!(d.smoothing.min_cutoff > 0.0f) || !std::isfinite(d.smoothing.min_cutoff) ||
            !(d.smoothing.beta >= 0.0f) || !std::isfinite(d.smoothing.beta) ||
            !(d.smoothing.d_cutoff > 0.0f) || !std::isfinite(d.smoothing.d_cutoff)))
    bad = "smoothing";
  else if (d.refine.enabled &&
           (!(d.refine.confirm_seconds >= 0.0f) || !std::isfinite(d.refine.confirm_seconds) ||
            !(d.refine.gate > 0.0f) || !std::isfinite(d.refine.gate) ||
            !(d.refine.blend_seconds >= 0.0f) || !std::isfinite(d.refine.blend_seconds)))
    bad = "refine";
  if (bad)
    return fail(error, ROMFACE_ERROR_INVALID_VALUE, "romface_solver_desc", bad, 0, 0,
                "solver setting %s is out of range", bad);
  if (!method_usable(rig, d.method))
    return fail(error, ROMFACE_ERROR_INVALID_VALUE, "romface_solver_desc", "method", 0, 0,
                "method solve needs the mapping's attachments (romface mapping attach), every "
                "marker and bone they name in the profile and the skeleton");

  const size_t markers = rig->marker_count, bones = rig->bone_count, driven = rig->driven_count;
  Layout layout;
  const size_t at_solver = layout.add<romface_solver>(1);
  const size_t at_markers = layout.add<MarkerState>(markers);
  const size_t at_marker_status = layout.add<uint32_t>(markers);
  const size_t at_measured = layout.add<uint8_t>(markers);
  const size_t at_frame = layout.add<float>(3 * markers);
  const size_t at_gate_reach = layout.add<float>(markers);
  const size_t at_gate_box = layout.add<float>(12 * markers);
  const size_t at_valid = layout.add<uint8_t>(markers);
  const size_t at_sample = layout.add<float>(3 * markers);
  const size_t at_sample_weight = layout.add<float>(markers);
  const size_t at_status = layout.add<uint32_t>(bones);
  const size_t at_changed = layout.add<uint8_t>(bones);
  const size_t at_lin = layout.add<uint8_t>(bones);
  const size_t at_model_linear = layout.add<float>(9 * bones);
  const size_t at_model_t = layout.add<float>(3 * bones);
  const size_t at_method = layout.add<uint8_t>(driven);
  const size_t at_filters = layout.add<OneEuro>(driven);
  const size_t refine_axes = d.refine.enabled ? 3 * markers : 0;
  const size_t at_refine = layout.add<RefineAxis>(refine_axes);
  const size_t at_refined = layout.add<float>(refine_axes);
  const size_t at_offsets = layout.add<float>(3 * driven);
  const size_t at_angles = layout.add<float>(3 * driven);
  const size_t at_fitted = layout.add<uint8_t>(driven);
  const size_t fit_bytes = face_fit_bytes(rig);
  const size_t at_fit = layout.add<char>(fit_bytes + 64);
  const Allocator allocator = resolve_allocator(&d.allocator);
  char* block = static_cast<char*>(allocator.alloc(layout.size(), 64));
  if (!block)
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, "romface_solver_create", "", 0, 0,
                "could not allocate %zu bytes for the solver", layout.size());
  std::memset(block, 0, layout.size());
  romface_solver* s = new (block + at_solver) romface_solver{};
  s->allocator = allocator;
  s->memory_size = layout.size();
  s->rig = rig;
  s->desc = d;
  s->markers = reinterpret_cast<MarkerState*>(block + at_markers);
  s->marker_status = reinterpret_cast<uint32_t*>(block + at_marker_status);
  s->measured = reinterpret_cast<uint8_t*>(block + at_measured);
  std::memset(s->measured, 1, markers);
  s->frame = reinterpret_cast<float*>(block + at_frame);
  s->gate_reach = reinterpret_cast<float*>(block + at_gate_reach);
  s->gate_box = reinterpret_cast<float*>(block + at_gate_box);
  s->valid = reinterpret_cast<uint8_t*>(block + at_valid);
  s->sample = reinterpret_cast<float*>(block + at_sample);
  s->sample_weight = reinterpret_cast<float*>(block + at_sample_weight);
  set_gates(s);
  s->status = reinterpret_cast<uint32_t*>(block + at_status);
  s->changed = reinterpret_cast<uint8_t*>(block + at_changed);
  s->lin_changed = reinterpret_cast<uint8_t*>(block + at_lin);
  s->model_linear = reinterpret_cast<float*>(block + at_model_linear);
  s->model_t = reinterpret_cast<float*>(block + at_model_t);
  s->method_slot = reinterpret_cast<uint8_t*>(block + at_method);
  s->filters = reinterpret_cast<OneEuro*>(block + at_filters);
  s->refine = refine_axes ? reinterpret_cast<RefineAxis*>(block + at_refine) : nullptr;
  s->refined = refine_axes ? reinterpret_cast<float*>(block + at_refined) : nullptr;
  s->offsets = reinterpret_cast<float*>(block + at_offsets);
  s->angles = reinterpret_cast<float*>(block + at_angles);
  s->fitted = reinterpret_cast<uint8_t*>(block + at_fitted);
  if (fit_bytes) {
    FaceFitSettings fs;
    if (rig->solve_prior > 0.0f) fs.prior = rig->solve_prior;
    fs.robust_scale = rig->solve_robust_scale;
    if (rig->solve_iterations > 0) fs.iterations = rig->solve_iterations;
    char* at = block + at_fit;
    at += (64 - reinterpret_cast<uintptr_t>(at) % 64) % 64;
    s->fit = face_fit_init(at, rig, fs);
  }
  set_methods(s, d.method);
  reset_state(s);
  *out_solver = s;
  succeed(error);
  return ROMFACE_OK;
}

extern "C" void romface_solver_destroy(romface_solver* solver) {
  if (!solver) return;
  const Allocator allocator = solver->allocator;
  solver->~romface_solver();
  allocator.free(solver);
}

extern "C" void romface_solver_reset(romface_solver* solver) {
  if (solver) reset_state(solver);
}

extern "C" romface_result romface_solver_set_method(romface_solver* solver, romface_method method) {
  if (solver && method >= ROMFACE_METHOD_DEFAULT && method < ROMFACE_METHOD_COUNT_ &&
      !method_usable(solver->rig, method))
    return ROMFACE_ERROR_INVALID_VALUE;
  if (!solver || method < ROMFACE_METHOD_DEFAULT || method >= ROMFACE_METHOD_COUNT_)
    return ROMFACE_ERROR_INVALID_ARGUMENT;
  solver->desc.method = method;
  set_methods(solver, method);
  return ROMFACE_OK;
}

extern "C" romface_result romface_solver_set_solve_prior(romface_solver* solver, float prior) {
  if (!solver) return ROMFACE_ERROR_INVALID_ARGUMENT;
  if (!solver->fit || !std::isfinite(prior) || prior < 0.0f) return ROMFACE_ERROR_INVALID_VALUE;
  face_fit_set_prior(solver->fit, prior);
  return ROMFACE_OK;
}

extern "C" float romface_solver_solve_prior(const romface_solver* solver) {
  return solver ? face_fit_prior(solver->fit) : 0.0f;
}

extern "C" size_t romface_solver_memory_size(const romface_solver* solver) {
  return solver ? solver->memory_size : 0;
}

extern "C" romface_result romface_solver_marker_range(const romface_solver* solver, size_t marker,
                                                      float out_min[3], float out_max[3]) {
  if (!solver || !out_min || !out_max || marker >= solver->rig->marker_count)
    return ROMFACE_ERROR_INVALID_ARGUMENT;
  for (size_t k = 0; k < 3; ++k) {
    const size_t i = 3 * marker + k;
    out_min[k] = solver->refine ? solver->refine[i].lo : solver->rig->marker_min[i];
    out_max[k] = solver->refine ? solver->refine[i].hi : solver->rig->marker_max[i];
  }
  return ROMFACE_OK;
}

extern "C" const uint32_t* romface_solver_bone_status(const romface_solver* solver) {
  return solver ? solver->status : nullptr;
}

extern "C" void romface_solver_frame_info(const romface_solver* solver,
                                          romface_frame_info* out_info) {
  if (!out_info) return;
  *out_info = solver ? solver->info : romface_frame_info{};
}

// ---- romface_solve, step by step
// ----------------------------------------------------------------- Every step works in the
// solver's own arrays: nothing allocates. The steps are static functions of this file, so the
// compiler inlines them back into one loop.
namespace romface {
namespace {

// What every bone of one frame shares.
struct FrameContext {
  const float* rom_frame;  // the markers the ROM methods read (refined ranges, or the frame)
  bool first;              // no history: filters start at the value
  float dt;                // seconds since the last frame
  uint32_t frame_flags;    // status bits of every driven bone (ROMFACE_BONE_UNSTABILISED)
};

// Step 1. Prepare: copy, then (raw frames) drop absurd coordinates, stabilise the head, remove
// the jaw from its children.
uint32_t prepare_input(romface_solver* s, const romface_frame& frame, romface_frame_info& info) {
  const romface_rig* rig = s->rig;
  std::memcpy(s->frame, frame.markers, sizeof(float) * 3 * rig->marker_count);
  if (frame.flags & ROMFACE_FRAME_CLEANED) return 0;
  // Non-finite or absurd coordinates must not reach the fits.
  const float limit = s->desc.max_abs_coordinate;
  for (size_t k = 0; k < 3 * size_t(rig->marker_count); ++k)
    if (!(std::fabs(s->frame[k]) <= limit)) s->frame[k] = NAN;
  const bool stabilise = s->desc.stabilise && rig->prepare.stable_count > 0;
  const PrepareResult prep =
      prepare_frame(rig->prepare, s->frame, stabilise, s->has_head ? &s->last_head : nullptr);
  if (!stabilise) return 0;
  if (prep.stabilise_failed) return ROMFACE_BONE_UNSTABILISED;
  s->last_head = prep.head;
  s->has_head = true;
  info.stabilised = 1;
  info.stabilise_rms = float(prep.head.rms);
  return 0;
}

// Step 3a. The common bones: one marker, local limits, nothing below waits for them.
void solve_simple(romface_solver* s, const FrameContext& fc, romface_transform* out_poses,
                  romface_frame_info& info) {
  const romface_rig* rig = s->rig;
  const romface_smoothing_desc& smoothing = s->desc.smoothing;
  for (uint32_t k = 0; k < rig->simple_count; ++k) {
    const SimpleDrive& d = rig->simple[k];
    const int slot = s->method_slot[d.driven];
    const AxisLine* line = d.position[slot];
    const float* m = (slot <= kRomThesisSlot ? fc.rom_frame : s->frame) + 3 * size_t(d.marker);
    float offset[3];
    bool clamped = false;
    for (int j = 0; j < 3; ++j) {
      const float v = line[j].eval(d.sign[j] * m[d.source[j]]) * d.gain[j];
      const float lo = d.offset_min[j], hi = d.offset_max[j];
      clamped |= (v < lo) | (v > hi);
      offset[j] = v < lo ? lo : (v > hi ? hi : v);
    }
    if (smoothing.enabled) {
      OneEuro& f = s->filters[d.driven];
      for (int j = 0; j < 3; ++j)
        offset[j] = one_euro(offset[j], f.value[j], f.derivative[j], fc.first, fc.dt, smoothing);
    }
    float* t = out_poses[d.bone].translation;
    t[0] += offset[0];
    t[1] += offset[1];
    t[2] += offset[2];
    s->status[d.bone] = ROMFACE_BONE_DRIVEN | fc.frame_flags | s->marker_status[d.marker] |
                        (clamped ? uint32_t(ROMFACE_BONE_CLAMPED) : 0u);
    info.clamped_bones += clamped ? 1u : 0u;
  }
}

// Step 3b, one driven bone's values: its markers' weighted terms, clamped to the limits (soft
// saturation first), then smoothed. Returns the bone's status bits.
uint32_t drive_values(romface_solver* s, const DrivenBone& d, int32_t driven,
                      const FrameContext& fc, float offset[3], float angle[3]) {
  const romface_rig* rig = s->rig;
  const int slot = s->method_slot[driven];
  uint32_t status = ROMFACE_BONE_DRIVEN | fc.frame_flags;
  const DriveTerm* term = rig->terms + d.term_begin;
  const float* source_frame = slot <= kRomThesisSlot ? fc.rom_frame : s->frame;
  for (uint32_t t = 0; t < d.term_count; ++t, ++term) {
    const float* m = source_frame + 3 * size_t(term->marker);
    status |= s->marker_status[term->marker];
    if (d.drive & DRIVE_POSITION)
      for (int j = 0; j < 3; ++j)
        offset[j] += term->weight * term->position[slot][j].eval(d.sign[j] * m[d.source[j]]);
    for (uint32_t c = 0; c < d.rotation_count; ++c)
      angle[c] +=
          term->weight * term->rotation[slot][c].eval(d.rotation_sign[c] * m[d.rotation_source[c]]);
  }
  if (d.drive & DRIVE_POSITION) {
    for (int j = 0; j < 3; ++j) {
      float v = offset[j] * d.gain[j];
      const float lo = d.offset_min[j], hi = d.offset_max[j];
      if (v > hi || v < lo) status |= ROMFACE_BONE_CLAMPED;
      if (d.saturation == SATURATION_SOFT && (v > 0.0f ? hi : -lo) > 0.0f) {
        const float range = v > 0.0f ? hi : -lo;
        const float u = std::fabs(v) / range, knee = d.soft_knee;
        if (u > knee) {
          const float soft = knee + (1.0f - knee) * std::tanh((u - knee) / (1.0f - knee));
          v = (v > 0.0f ? range : -range) * soft;
        }
      }
      offset[j] = v < lo ? lo : (v > hi ? hi : v);
    }
  }
  for (uint32_t c = 0; c < d.rotation_count; ++c) {
    const float a = angle[c];
    if (a > d.rotation_max[c] || a < d.rotation_min[c]) status |= ROMFACE_BONE_CLAMPED;
    angle[c] =
        a < d.rotation_min[c] ? d.rotation_min[c] : (a > d.rotation_max[c] ? d.rotation_max[c] : a);
  }
  const romface_smoothing_desc& smoothing = s->desc.smoothing;
  if (smoothing.enabled) {
    OneEuro& f = s->filters[driven];
    for (int j = 0; j < 3; ++j)
      offset[j] = one_euro(offset[j], f.value[j], f.derivative[j], fc.first, fc.dt, smoothing);
    for (uint32_t c = 0; c < d.rotation_count; ++c)
      angle[c] =
          one_euro(angle[c], f.value[3 + c], f.derivative[3 + c], fc.first, fc.dt, smoothing);
  }
  return status;
}

// Rotation about the bone's own pivot, in parent space, before children are solved. Returns
// whether the pose turned.
bool rotate_bone(const DrivenBone& d, const float angle[3], romface_transform& pose) {
  bool rotated = false;
  for (uint32_t c = 0; c < d.rotation_count; ++c) {
    if (angle[c] == 0.0f) continue;
    const float half = 0.5f * angle[c], sh = std::sin(half);
    const float q[4] = {d.rotation_axis[c][0] * sh, d.rotation_axis[c][1] * sh,
                        d.rotation_axis[c][2] * sh, std::cos(half)};
    quat_mul(q, pose.rotation, pose.rotation);
    rotated = true;
  }
  return rotated;
}

// The clamped offset (limit space) as the bone's local translation.
void place_bone(romface_solver* s, const RigBone& bone, const DrivenBone& d, int32_t p,
                bool parent_changed, bool parent_lin_changed, const float offset[3],
                romface_transform& pose) {
  const romface_rig* rig = s->rig;
  float local_offset[3];
  if (d.space == LIMITS_LOCAL) {
    for (int j = 0; j < 3; ++j) local_offset[j] = offset[j];
  } else if (!parent_lin_changed) {
    // Parent's rotation and scale at rest: exact at rest, cheap otherwise.
    float delta[3] = {offset[0], offset[1], offset[2]};
    if (parent_changed)
      for (int j = 0; j < 3; ++j) delta[j] -= s->model_t[3 * p + j] - rig->bones[p].rest_model_t[j];
    mul33v(d.parent_rest_inverse, delta, local_offset);
  } else {
    // Parent rotated this frame (e.g. lips under an open jaw): local = P^-1 * target.
    float inverse[9], target[3];
    inverse33(s->model_linear + 9 * p, inverse);
    for (int j = 0; j < 3; ++j) target[j] = d.rest_model_t[j] + offset[j] - s->model_t[3 * p + j];
    mul33v(inverse, target, local_offset);
    for (int j = 0; j < 3; ++j) local_offset[j] -= bone.rest.translation[j];
  }
  for (int j = 0; j < 3; ++j) pose.translation[j] = bone.rest.translation[j] + local_offset[j];
}

// The bone's model transform, for the bones below it that need it.
void update_model(romface_solver* s, const RigBone& bone, uint32_t b, int32_t p, bool changed,
                  const romface_transform& pose) {
  float* lin = s->model_linear + 9 * b;
  float* t = s->model_t + 3 * b;
  if (!changed) {
    std::memcpy(lin, bone.rest_model_linear, sizeof(float) * 9);
    std::memcpy(t, bone.rest_model_t, sizeof(float) * 3);
    return;
  }
  float local[9];
  linear_of(pose, local);
  if (p < 0) {
    std::memcpy(lin, local, sizeof local);
    std::memcpy(t, pose.translation, sizeof(float) * 3);
  } else {
    mul33(s->model_linear + 9 * p, local, lin);
    mul33v(s->model_linear + 9 * p, pose.translation, t);
    for (int j = 0; j < 3; ++j) t[j] += s->model_t[3 * p + j];
  }
}

// Step 3b. Everything else, parent before child.
void solve_ordered(romface_solver* s, const FrameContext& fc, romface_transform* out_poses,
                   romface_frame_info& info) {
  const romface_rig* rig = s->rig;
  for (uint32_t o = 0; o < rig->order_count; ++o) {
    const uint32_t b = rig->order[o];
    const RigBone& bone = rig->bones[b];
    const int32_t p = bone.parent;
    const bool parent_changed = p >= 0 && s->changed[p];
    const bool parent_lin_changed = p >= 0 && s->lin_changed[p];
    romface_transform& pose = out_poses[b];
    bool changed = parent_changed, lin_changed = parent_lin_changed;
    if (bone.driven >= 0) {
      const DrivenBone& d = rig->driven[bone.driven];
      float offset[3] = {0, 0, 0};
      float angle[3] = {0, 0, 0};
      const uint32_t status = drive_values(s, d, bone.driven, fc, offset, angle);
      std::memcpy(s->angles + 3 * size_t(bone.driven), angle, sizeof angle);
      const bool rotated = rotate_bone(d, angle, pose);
      if (rotated) lin_changed = changed = true;
      if (d.drive & DRIVE_POSITION) {
        std::memcpy(s->offsets + 3 * size_t(bone.driven), offset, sizeof offset);
        if (offset[0] != 0.0f || offset[1] != 0.0f || offset[2] != 0.0f) changed = true;
        place_bone(s, bone, d, p, parent_changed, parent_lin_changed, offset, pose);
      }
      // Rotations composed in float drift from unit length: keep the output a unit quaternion.
      if (rotated) {
        float* q = pose.rotation;
        const float n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (n > 0.0f && n != 1.0f)
          for (int k = 0; k < 4; ++k) q[k] /= n;
      }
      if (status & ROMFACE_BONE_CLAMPED) ++info.clamped_bones;
      s->status[b] = status;
    }
    s->changed[b] = changed;
    s->lin_changed[b] = lin_changed;
    if (bone.needs_model) update_model(s, bone, b, p, changed, pose);
  }
}

// Step 3c: the whole-face fit over the bones whose method is solve, their ROM values the prior;
// then the model transforms the contacts read.
void fit_face(romface_solver* s, romface_transform* out_poses, romface_frame_info& info) {
  const romface_rig* rig = s->rig;
  for (uint32_t k = 0; k < rig->simple_count; ++k) {  // the tight loop keeps no offsets
    const SimpleDrive& d = rig->simple[k];
    for (int j = 0; j < 3; ++j)
      s->offsets[3 * d.driven + j] =
          out_poses[d.bone].translation[j] - rig->bones[d.bone].rest.translation[j];
  }
  // A sample only when live and not blending back in (update_markers): the others are stand-ins.
  const FaceFitFrame in{s->frame, s->measured, s->sample, s->sample_weight, s->offsets, s->angles};
  const FaceFitResult r = face_fit_solve(s->fit, in, s->fitted, out_poses, s->status, s->offsets);
  info.fit_rms = r.rms;
  info.fit_iterations = r.iterations;
  info.clamped_bones = 0;
  for (uint32_t b = 0; b < rig->bone_count; ++b)
    info.clamped_bones += (s->status[b] & ROMFACE_BONE_CLAMPED) ? 1u : 0u;
  face_fit_model_transforms(s->fit, s->model_linear, s->model_t);
}

}  // namespace
}  // namespace romface

extern "C" romface_result romface_solve(romface_solver* s, const romface_frame* frame,
                                        romface_transform* out_poses, size_t out_count) {
  if (!s || !frame || !out_poses || (!frame->markers && frame->marker_count > 0))
    return ROMFACE_ERROR_INVALID_ARGUMENT;
  const romface_rig* rig = s->rig;
  if (out_count < rig->bone_count) return ROMFACE_ERROR_BUFFER_TOO_SMALL;
  if (frame->marker_count != rig->marker_count) return ROMFACE_ERROR_MARKER_COUNT_MISMATCH;

  double time = std::isfinite(frame->time) ? frame->time : (s->has_time ? s->last_time : 0.0);
  if (s->has_time && time < s->last_time) reset_state(s);  // time went back: start over
  FrameContext fc{};
  fc.first = !s->has_time;
  fc.dt = fc.first ? 0.0f : float(time - s->last_time);
  s->has_time = true;
  s->last_time = time;

  // 1. Prepare: copy, stabilise the head, remove the jaw from its children.
  romface_frame_info info{};
  fc.frame_flags = prepare_input(s, *frame, info);
  // 2. Hold / ease / blend missing markers.
  info.held_markers = update_markers(s, time, info);
  // 2b. Live ROM refinement: the ROM methods read the frame in the profile's ranges.
  if (s->refine) refine_markers(s, time, fc.dt);
  fc.rom_frame = s->refine ? s->refined : s->frame;

  // 3. Rest pose for every bone, then the driven ones.
  std::memcpy(out_poses, rig->rest_poses, sizeof(romface_transform) * rig->bone_count);
  std::memset(s->status, 0, sizeof(uint32_t) * rig->bone_count);
  solve_simple(s, fc, out_poses, info);
  solve_ordered(s, fc, out_poses, info);
  // 3c. Method solve: the fitted bones at once, from their ROM poses.
  if (s->any_fitted) fit_face(s, out_poses, info);
  // 4. Contacts: push crossing pairs apart in model space, within their limits.
  for (uint32_t c = 0; c < rig->contact_count; ++c)
    info.constrained_bones += resolve_contact(s, rig->contacts[c], out_poses);
  s->info = info;
  return ROMFACE_OK;
}
