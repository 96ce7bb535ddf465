// The whole-face fit (face_fit.h). Double precision inside; every array in the solver's block.
#include "face_fit.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>

#include "quaternion.h"
#include "rig.h"
#include "rigid.h"

namespace romface {
namespace {

// A rigid-plus-linear transform: column-major 3x3 `m` and translation `t` (x' = m x + t).
struct Affine {
  double m[9];
  double t[3];
};

void apply(const Affine& a, const double* x, double* out) {
  for (int r = 0; r < 3; ++r)
    out[r] = a.m[r] * x[0] + a.m[3 + r] * x[1] + a.m[6 + r] * x[2] + a.t[r];
}
void apply_linear(const double* m, const double* x, double* out) {
  for (int r = 0; r < 3; ++r) out[r] = m[r] * x[0] + m[3 + r] * x[1] + m[6 + r] * x[2];
}
void compose(const Affine& a, const Affine& b, Affine& out) {  // out = a * b
  Affine o;
  for (int c = 0; c < 3; ++c) apply_linear(a.m, b.m + 3 * c, o.m + 3 * c);
  apply(a, b.t, o.t);
  out = o;
}
bool invert(const Affine& a, Affine& out) {
  const double* m = a.m;
  const double c0 = m[4] * m[8] - m[7] * m[5], c1 = m[7] * m[2] - m[1] * m[8],
               c2 = m[1] * m[5] - m[4] * m[2];
  const double det = m[0] * c0 + m[3] * c1 + m[6] * c2;
  if (!(std::fabs(det) > 1e-300) || !std::isfinite(det)) return false;
  const double k = 1.0 / det;
  Affine o;
  o.m[0] = c0 * k;
  o.m[1] = c1 * k;
  o.m[2] = c2 * k;
  o.m[3] = (m[6] * m[5] - m[3] * m[8]) * k;
  o.m[4] = (m[0] * m[8] - m[6] * m[2]) * k;
  o.m[5] = (m[3] * m[2] - m[0] * m[5]) * k;
  o.m[6] = (m[3] * m[7] - m[6] * m[4]) * k;
  o.m[7] = (m[6] * m[1] - m[0] * m[7]) * k;
  o.m[8] = (m[0] * m[4] - m[3] * m[1]) * k;
  double t[3];
  apply_linear(o.m, a.t, t);
  for (int r = 0; r < 3; ++r) o.t[r] = -t[r];
  out = o;
  return true;
}

void qrotate(const double* q, const double* v, double* out) {  // q v q*
  const double p[4] = {v[0], v[1], v[2], 0.0}, c[4] = {-q[0], -q[1], -q[2], q[3]};
  double a[4], b[4];
  quat_mul(q, p, a);
  quat_mul(a, c, b);
  out[0] = b[0];
  out[1] = b[1];
  out[2] = b[2];
}
void local_affine(const double* t, const double* q, const float* s, Affine& out) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                       2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                       2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) out.m[3 * c + k] = r[3 * c + k] * double(s[c]);
  for (int k = 0; k < 3; ++k) out.t[k] = t[k];
}

enum ParamKind : uint8_t {
  PARAM_POSITION = 0,
  PARAM_ROTATION = 1,
  PARAM_HEAD_T = 2,  // the head correction's translation (model units) ...
  PARAM_HEAD_R = 3,  // ... and rotation vector (radians), about the attachments' centre
};
constexpr uint32_t kHeadParam = 0xffffffffu;  // Param::driven of the head correction
constexpr uint32_t kMaxLinked = 64;           // driven bones one marker links, at most, for order

struct Param {
  uint32_t driven;  // index into the rig's DrivenBone array
  uint8_t kind;
  uint8_t index;  // axis (position) or channel (rotation)
  double lo, hi;  // limit-space offset (position) or radians (rotation)
};

struct Weight {
  uint32_t bone;
  double w;
  double q[3];  // the skin point in the bone's rest frame
};

struct Attached {
  uint32_t marker;
  uint32_t weight_begin, weight_count;
  uint32_t param_begin, param_count;   // the parameters that move its point or target, ascending
  double rest[3];                      // model space
  double gain_plus[3], gain_minus[3];  // capture displacement -> model, per model axis and side
  uint8_t child;                       // rides the jaw
};

// How a point X moving with a parameter's bone moves per unit of it: G X + g0 (G is zero for a
// position axis), model space; set per Gauss-Newton step.
struct ParamMotion {
  double G[9];  // column-major
  double g0[3];
  bool linear;  // G is non-zero (a rotation channel)
};

}  // namespace

struct FaceFit {
  const romface_rig* rig;
  FaceFitSettings settings;
  double robust_scale;  // c, model units
  double length;        // L, model units: the parameters' typical skin sweep
  int32_t jaw_bone;     // skeleton bone the jaw children ride, or -1
  uint32_t param_count, attached_count, bone_count;
  uint32_t fk_count;  // the first fk_count bones of topo: those a skin point or a fitted bone needs
  Param* params;
  uint32_t* first_param;  // per driven bone: its first parameter (position axes, then channels)
  Attached* attached;
  Weight* weights;
  uint32_t* topo;          // every bone, parent before child
  Affine* rest_inverse;    // per bone: inverse rest model transform
  Affine* model;           // per bone: model transform of the current evaluation
  Affine* parent_inverse;  // per bone: inverse of its parent's model transform (identity: root)
  double* local_t;         // per bone: local translation of the current evaluation
  double* local_q;         // per bone: local rotation of the current evaluation
  // Per frame.
  double *x, *trial, *prior, *gradient, *hessian, *factor, *step, *residual, *target, *robust;
  double* point;            // 3 per attachment: its skin point under the current evaluation
  double* static_point;     // 3 per attachment: its weights on bones that do not move this frame
  double* jrow;             // 3 * param_count: one marker's Jacobian rows (x, y, z blocks)
  uint32_t* slot_of;        // per parameter: its row in jrow for the marker being summed
  uint32_t* marker_params;  // every attachment's parameters (Attached::param_begin)
  ParamMotion* motion;      // per parameter, at the current step's pose
  uint32_t* free_start;     // per free slot: the first free slot its envelope holds
  // Per frame: which parameters' point motion (motion_fixed) and which markers' Jacobian rows
  // (rows_fixed; kept in marker_jacobian, 3 per marker parameter) stay the same all frame.
  uint8_t* motion_fixed;
  uint8_t* rows_fixed;
  double* marker_jacobian;
  bool rows_ready;       // marker_jacobian and the fixed motions are this frame's
  double* inv_diagonal;  // per free slot: 1 / the Cholesky factor's diagonal
  // The head correction's part of the normal equations: its coupling to each bone parameter
  // (6 per parameter), its own block (row-major 6 x 6) from the moments of the targets about the
  // centre, and W = L^-1 coupling (6 per free slot) for its Schur complement.
  double* head_coupling;
  double* head_solve;
  double head_hessian[36];
  double head_moments[10];
  uint8_t* in_row;  // scratch, at least max(param_count, bone_count)
  // The bones the fit moves this frame (fitted, or below a fitted bone), in topo order: once the
  // frame's first pose is evaluated, only they are evaluated again (the others keep theirs).
  uint32_t* moving_topo;
  uint8_t* moving;  // per bone
  uint32_t moving_count;
  int32_t inverted_parent;  // this pass: the last parent inverted (-1: none yet) ...
  uint32_t inverted_for;    // ... into this bone's parent_inverse
  bool in_frame;            // evaluating within one frame's solve
  bool pose_ready;          // the non-moving bones' model transforms are this frame's
  bool static_ready;        // static_point is this frame's
  uint32_t* free_params;
  uint8_t *none_fitted, *all_fitted;  // driven_count each: the set-up's evaluations
  uint32_t* driven_order;             // the driven bones in parameter order (order_driven)
  uint32_t* driven_degree;            // set-up scratch, driven_count
  uint8_t* driven_link;               // set-up scratch, driven_count^2
  int32_t* attachment_of;             // per rig marker: its attachment, or -1
  double* prior_weight;               // per parameter: the prior's weight this iteration (0..1)
  // The normal equations' envelope: H[p][q] can be non-zero only for first_coupled[p] <= q <= p
  // (the parameters no marker links are never summed: a face's lips do not meet its brows).
  uint32_t* first_coupled;
  double* prior_scale;  // per parameter: (L / its skin sweep)^2 in [1, kMaxPriorScale]
  // The jaw as the profile saw it: the rigid motion of its markers' skin points (when 3 or more
  // are attached), from rest (jaw_redo) and back (jaw_undo); else the jaw bone's motion.
  uint32_t jaw_point_count;
  uint32_t jaw_points[kMaxFitPoints];  // attachment indices
  Affine jaw_redo, jaw_undo;
  // The head correction (when the profile stabilises): a small rigid motion of every target that
  // the fit finds, taking up what the stabilisation left (a stable marker on moving skin).
  uint32_t head_first;  // its 6 parameters' index, or kHeadParam
  bool head_on;         // fitted this frame
  double centre[3];
  Affine head;                 // of the current evaluation
  const float* frame;          // this frame's markers
  const uint8_t* measured;     // per rig marker: its FitSample (NULL: all samples)
  const float* sample;         // per rig marker: a stand-in's sample (FIT_OUTLIER, FIT_BLENDING)
  const float* sample_weight;  // per rig marker: a blending marker's weight
  uint8_t* fault;              // per attachment: this frame's Fault
  const uint8_t* active;
  bool warm;
};

namespace {

// Offsets into the block, 64-byte aligned; pointers only when the block is there.
struct Carver {
  char* base;
  size_t at = 0;
  template <typename T>
  T* take(size_t count) {
    T* p = base ? reinterpret_cast<T*>(base + at) : nullptr;
    at += (sizeof(T) * count + 63) & ~size_t(63);
    return p;
  }
};

struct Counts {
  uint32_t params, weights, marker_params;
};
// Parameters of bone b and its driven ancestors.
uint32_t chain_params(const romface_rig* rig, int32_t b) {
  uint32_t n = 0;
  for (; b >= 0; b = rig->bones[b].parent) {
    const int32_t dv = rig->bones[b].driven;
    if (dv < 0) continue;
    const DrivenBone& db = rig->driven[dv];
    n += ((db.drive & DRIVE_POSITION) ? 3u : 0u) + db.rotation_count;
  }
  return n;
}
int32_t jaw_bone_of(const romface_rig* rig);
Counts counts_of(const romface_rig* rig) {
  Counts c{0, 0, 0};
  for (uint32_t d = 0; d < rig->driven_count; ++d) {
    const DrivenBone& db = rig->driven[d];
    c.params += ((db.drive & DRIVE_POSITION) ? 3u : 0u) + db.rotation_count;
  }
  const int32_t jaw = jaw_bone_of(rig);
  for (uint32_t k = 0; k < rig->attachment_count; ++k) {
    const RigAttachment& ra = rig->attachments[k];
    c.weights += ra.weight_count + 1;
    // An upper bound: the weights' chains, the jaw's (a child's target) and the head's 6.
    c.marker_params += (jaw >= 0 ? chain_params(rig, jaw) : 0u) + 6u;
    for (uint32_t i = 0; i < ra.weight_count; ++i)
      c.marker_params += chain_params(rig, int32_t(ra.bones[i]));
  }
  if (rig->prepare.stable_count > 0) c.params += 6;
  return c;
}

size_t layout_bytes(const romface_rig* rig, char* base, FaceFit* fit) {
  const Counts c = counts_of(rig);
  const size_t P = c.params, K = rig->attachment_count, B = rig->bone_count;
  Carver cv{base};
  cv.take<FaceFit>(1);
  FaceFit f{};
  f.params = cv.take<Param>(P);
  f.first_param = cv.take<uint32_t>(rig->driven_count);
  f.attached = cv.take<Attached>(K);
  f.weights = cv.take<Weight>(c.weights);
  f.topo = cv.take<uint32_t>(B);
  f.rest_inverse = cv.take<Affine>(B);
  f.model = cv.take<Affine>(B);
  f.parent_inverse = cv.take<Affine>(B);
  f.local_t = cv.take<double>(3 * B);
  f.local_q = cv.take<double>(4 * B);
  double** vectors[10] = {&f.x,      &f.trial, &f.prior,    &f.gradient, &f.hessian,
                          &f.factor, &f.step,  &f.residual, &f.target,   &f.robust};
  const size_t sizes[10] = {P, P, P, P, P * P, P * P, P, 3 * K, 3 * K, K};
  for (int i = 0; i < 10; ++i) *vectors[i] = cv.take<double>(sizes[i]);
  f.jrow = cv.take<double>(3 * P);
  f.point = cv.take<double>(3 * K);
  f.static_point = cv.take<double>(3 * K);
  f.slot_of = cv.take<uint32_t>(P);
  f.marker_params = cv.take<uint32_t>(c.marker_params);
  f.motion = cv.take<ParamMotion>(P);
  f.free_start = cv.take<uint32_t>(P);
  f.motion_fixed = cv.take<uint8_t>(P);
  f.rows_fixed = cv.take<uint8_t>(K);
  f.marker_jacobian = cv.take<double>(3 * size_t(c.marker_params));
  f.inv_diagonal = cv.take<double>(P);
  f.head_coupling = cv.take<double>(6 * P);
  f.head_solve = cv.take<double>(6 * P);
  f.in_row = cv.take<uint8_t>(P > B ? P : B);
  f.moving_topo = cv.take<uint32_t>(B);
  f.moving = cv.take<uint8_t>(B);
  f.free_params = cv.take<uint32_t>(P);
  f.none_fitted = cv.take<uint8_t>(rig->driven_count);
  f.driven_order = cv.take<uint32_t>(rig->driven_count);
  f.driven_degree = cv.take<uint32_t>(rig->driven_count);
  f.driven_link = cv.take<uint8_t>(size_t(rig->driven_count) * rig->driven_count);
  f.all_fitted = cv.take<uint8_t>(rig->driven_count);
  f.attachment_of = cv.take<int32_t>(rig->marker_count);
  f.prior_weight = cv.take<double>(P);
  f.prior_scale = cv.take<double>(P);
  f.first_coupled = cv.take<uint32_t>(P);
  f.fault = cv.take<uint8_t>(K);
  if (fit) {
    f.rig = fit->rig;
    f.settings = fit->settings;
    f.param_count = c.params;
    f.attached_count = uint32_t(K);
    f.bone_count = uint32_t(B);
    *fit = f;
  }
  return cv.at;
}

// ---- the pose of a parameter vector

void update_jaw_frame(FaceFit* f);

bool param_active(const FaceFit* f, const Param& pp) {
  return pp.driven == kHeadParam ? f->head_on : f->active[pp.driven] != 0;
}

// The head correction of x: H(p) = R (p - centre) + centre + t (identity when off).
void head_of(FaceFit* f, const double* x) {
  Affine h{{1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}};
  if (f->head_first != kHeadParam && f->head_on) {
    const double* t = x + f->head_first;
    const double* w = t + 3;
    const double angle = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    double q[4] = {0, 0, 0, 1};
    if (angle > 0.0) {
      const double sh = std::sin(0.5 * angle) / angle;
      q[0] = w[0] * sh;
      q[1] = w[1] * sh;
      q[2] = w[2] * sh;
      q[3] = std::cos(0.5 * angle);
    }
    const float one[3] = {1, 1, 1};
    const double zero[3] = {0, 0, 0};
    local_affine(zero, q, one, h);
    double rc[3];
    apply_linear(h.m, f->centre, rc);
    for (int j = 0; j < 3; ++j) h.t[j] = f->centre[j] - rc[j] + t[j];
  }
  f->head = h;
}
// --------------------------------------------------------------

// A fitted bone's local translation from its offsets x (limit space: the parent's axes, or the
// model's through its parent's inverse), onto its rest translation t.
void bone_translation(const FaceFit* f, uint32_t b, const DrivenBone& d, const double* xp,
                      double* t) {
  if (d.space == LIMITS_LOCAL) {
    for (int k = 0; k < 3; ++k) t[k] += xp[k];
    return;
  }
  double target[3];
  for (int k = 0; k < 3; ++k) target[k] = double(d.rest_model_t[k]) + xp[k];
  apply(f->parent_inverse[b], target, t);
}

// A fitted bone's parent's inverse (its derivatives and model-space limits need it), kept while
// the parent does not move; a sibling's of this pass when they share the parent.
void invert_parent(FaceFit* f, uint32_t b, int32_t p) {
  if (f->pose_ready && p >= 0 && !f->moving[p]) return;
  const Affine identity{{1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}};
  if (p >= 0 && p == f->inverted_parent) {
    f->parent_inverse[b] = f->parent_inverse[f->inverted_for];
  } else if (p < 0 || !invert(f->model[p], f->parent_inverse[b])) {
    f->parent_inverse[b] = identity;
  }
  f->inverted_parent = p;
  f->inverted_for = b;
}

// Bone b's local pose (a fitted bone's from x, another's from `poses`) and model transform.
// Within a frame, a fitted bone without rotation channels under a bone that does not move keeps
// its model rotation and scale: only its translation is posed again.
void pose_bone(FaceFit* f, uint32_t b, const double* x, const romface_transform* poses) {
  const romface_rig* rig = f->rig;
  const RigBone& bone = rig->bones[b];
  double* t = f->local_t + 3 * b;
  double* q = f->local_q + 4 * b;
  const int32_t p = bone.parent;
  const bool fitted = bone.driven >= 0 && f->active[bone.driven];
  if (fitted) invert_parent(f, b, p);
  const romface_transform& src = fitted ? bone.rest : poses[b];
  for (int k = 0; k < 3; ++k) t[k] = double(src.translation[k]);
  if (fitted) {
    const DrivenBone& d = rig->driven[bone.driven];
    const double* xp = x + f->first_param[bone.driven];
    if (d.drive & DRIVE_POSITION) {
      bone_translation(f, b, d, xp, t);
      xp += 3;
    }
    if (d.rotation_count == 0 && f->pose_ready && (p < 0 || !f->moving[p])) {
      if (p >= 0) apply(f->model[p], t, f->model[b].t);  // its rest rotation: linear unchanged
      else std::memcpy(f->model[b].t, t, sizeof(double) * 3);
      return;
    }
    for (int k = 0; k < 4; ++k) q[k] = double(src.rotation[k]);
    for (uint32_t c = 0; c < d.rotation_count; ++c) {
      const double half = 0.5 * xp[c], sh = std::sin(half);
      const double r[4] = {double(d.rotation_axis[c][0]) * sh, double(d.rotation_axis[c][1]) * sh,
                           double(d.rotation_axis[c][2]) * sh, std::cos(half)};
      quat_mul(r, q, q);
    }
  } else {
    for (int k = 0; k < 4; ++k) q[k] = double(src.rotation[k]);
  }
  Affine local;
  local_affine(t, q, src.scale, local);
  if (p >= 0) compose(f->model[p], local, f->model[b]);
  else f->model[b] = local;
}

// Every needed bone, parent before child (within a frame, after its first pose, only the
// moving ones); the jaw's frame and the head correction.
void evaluate_pose(FaceFit* f, const double* x, const romface_transform* poses) {
  f->inverted_parent = -1;
  if (f->pose_ready) {
    for (uint32_t o = 0; o < f->moving_count; ++o) pose_bone(f, f->moving_topo[o], x, poses);
  } else {
    for (uint32_t o = 0; o < f->fk_count; ++o) pose_bone(f, f->topo[o], x, poses);
    f->pose_ready = f->in_frame;
  }
  if (f->jaw_bone >= 0) update_jaw_frame(f);
  head_of(f, x);
}

// This frame's moving bones: the fitted ones and every bone below one.
void find_moving_bones(FaceFit* f) {
  const romface_rig* rig = f->rig;
  f->moving_count = 0;
  for (uint32_t o = 0; o < f->fk_count; ++o) {
    const uint32_t b = f->topo[o];
    const RigBone& bone = rig->bones[b];
    const bool fitted = bone.driven >= 0 && f->active[bone.driven];
    f->moving[b] = uint8_t(fitted || (bone.parent >= 0 && f->moving[bone.parent]));
    if (f->moving[b]) f->moving_topo[f->moving_count++] = b;
  }
  // A position axis under a bone that does not move moves every point alike all frame.
  for (uint32_t p = 0; p < f->param_count; ++p) {
    const Param& pp = f->params[p];
    const int32_t parent =
        pp.driven == kHeadParam ? -1 : rig->bones[rig->driven[pp.driven].bone].parent;
    f->motion_fixed[p] = uint8_t(pp.driven != kHeadParam && pp.kind == PARAM_POSITION &&
                                 (parent < 0 || !f->moving[parent]));
  }
  for (uint32_t k = 0; k < f->attached_count; ++k) {
    const Attached& a = f->attached[k];
    bool fixed = true;
    for (uint32_t i = 0; i < a.param_count && fixed; ++i) {
      const uint32_t p = f->marker_params[a.param_begin + i];
      fixed = f->motion_fixed[p] || !param_active(f, f->params[p]);
    }
    f->rows_fixed[k] = uint8_t(fixed);
  }
  f->rows_ready = false;
}

// The skin point of attachment k under the current pose.
void skin_point(const FaceFit* f, const Attached& a, double* out) {
  out[0] = out[1] = out[2] = 0.0;
  for (uint32_t i = 0; i < a.weight_count; ++i) {
    const Weight& w = f->weights[a.weight_begin + i];
    double p[3];
    apply(f->model[w.bone], w.q, p);
    for (int k = 0; k < 3; ++k) out[k] += w.w * p[k];
  }
}

// The jaw's motion from rest as the profile measures it: a rigid fit of its markers' skin points
// onto their rest (what remove_jaw_rigid undoes); with fewer than 3 attached, the jaw bone's.
void update_jaw_frame(FaceFit* f) {
  if (f->jaw_point_count >= 3) {
    double current[3 * kMaxFitPoints], reference[3 * kMaxFitPoints];
    for (uint32_t i = 0; i < f->jaw_point_count; ++i) {
      const Attached& a = f->attached[f->jaw_points[i]];
      skin_point(f, a, current + 3 * i);
      for (int j = 0; j < 3; ++j) reference[3 * i + j] = a.rest[j];
    }
    const FitInput input{nullptr, nullptr, current, reference, f->jaw_point_count};
    romface_rigid rigid;
    if (fit_rigid(input, &rigid) == ROMFACE_OK) {
      const RigidMatrix m = rigid_matrix(rigid);  // current -> rest, row-major
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) f->jaw_undo.m[3 * c + r] = m.m[3 * r + c];
        f->jaw_undo.t[r] = m.t[r];
      }
      if (invert(f->jaw_undo, f->jaw_redo)) return;
    }
  }
  compose(f->model[f->jaw_bone], f->rest_inverse[f->jaw_bone], f->jaw_redo);
  if (!invert(f->jaw_redo, f->jaw_undo)) f->jaw_undo = f->jaw_redo;
}

// ---- set-up ------------------------------------------------------------------------------------

void order_bones(FaceFit* f) {
  const romface_rig* rig = f->rig;
  // By depth (a parent is shallower than its children), stable: no allocation needed.
  uint32_t n = 0;
  for (uint32_t depth = 0; n < f->bone_count && depth <= f->bone_count; ++depth)
    for (uint32_t b = 0; b < f->bone_count; ++b) {
      uint32_t d = 0;
      for (int32_t p = rig->bones[b].parent; p >= 0; p = rig->bones[p].parent) ++d;
      if (d == depth) f->topo[n++] = b;
    }
}

// Keeps, in topo order, only the bones the fit evaluates: the driven bones, the attachments'
// bones and every ancestor of them (the others never move a skin point).
void keep_needed_bones(FaceFit* f) {
  const romface_rig* rig = f->rig;
  uint8_t* needed = f->in_row;  // scratch: at least bone_count bytes (see the layout)
  for (uint32_t b = 0; b < f->bone_count; ++b) needed[b] = 0;
  const auto mark = [&](uint32_t b) {
    for (int32_t p = int32_t(b); p >= 0 && !needed[p]; p = rig->bones[p].parent) needed[p] = 1;
  };
  for (uint32_t d = 0; d < rig->driven_count; ++d) mark(rig->driven[d].bone);
  for (uint32_t k = 0; k < rig->attachment_count; ++k)
    for (uint32_t i = 0; i < rig->attachments[k].weight_count; ++i)
      mark(rig->attachments[k].bones[i]);
  uint32_t n = 0;
  for (uint32_t o = 0; o < f->bone_count; ++o)
    if (needed[f->topo[o]]) f->topo[n++] = f->topo[o];
  f->fk_count = n;
  for (uint32_t b = 0; b < f->bone_count; ++b) needed[b] = 0;
}

// The driven bones a marker links: those of its weights' chains (and the jaw's for a jaw child),
// pairwise in `link` (driven_count^2 bytes).
void link_driven(const romface_rig* rig, uint8_t* link) {
  const uint32_t D = rig->driven_count;
  std::memset(link, 0, size_t(D) * D);
  const int32_t jaw = jaw_bone_of(rig);
  for (uint32_t k = 0; k < rig->attachment_count; ++k) {
    const RigAttachment& ra = rig->attachments[k];
    bool child = false;
    for (uint32_t c = 0; jaw >= 0 && c < rig->prepare.child_count; ++c)
      child = child || rig->prepare.child_markers[c] == ra.marker;
    uint32_t seen[kMaxLinked], n = 0;
    for (uint32_t i = 0; i <= ra.weight_count; ++i) {
      int32_t b = i < ra.weight_count ? int32_t(ra.bones[i]) : (child ? jaw : -1);
      for (; b >= 0 && n < kMaxLinked; b = rig->bones[b].parent)
        if (rig->bones[b].driven >= 0) seen[n++] = uint32_t(rig->bones[b].driven);
    }
    for (uint32_t i = 0; i < n; ++i)
      for (uint32_t j = 0; j < n; ++j) link[size_t(seen[i]) * D + seen[j]] = 1;
  }
}

// The driven bones' order in the parameter vector: reverse Cuthill-McKee over the bones the
// markers link, which keeps the normal equations' envelope narrow (a bone most markers link,
// the jaw, comes late rather than first, where every later row's envelope would reach it).
void order_driven(const romface_rig* rig, uint8_t* link, uint32_t* degree, uint8_t* done,
                  uint32_t* order) {
  const uint32_t D = rig->driven_count;
  link_driven(rig, link);
  for (uint32_t d = 0; d < D; ++d) {
    degree[d] = 0;
    done[d] = 0;
    for (uint32_t e = 0; e < D; ++e) degree[d] += e != d ? link[size_t(d) * D + e] : 0u;
  }
  const auto before = [&](uint32_t a, uint32_t b) {
    return degree[a] < degree[b] || (degree[a] == degree[b] && a < b);
  };
  uint32_t n = 0;
  for (uint32_t head = 0; n < D;) {
    if (head == n) {  // a new component: from its least linked bone
      uint32_t start = D;
      for (uint32_t d = 0; d < D; ++d)
        if (!done[d] && (start == D || before(d, start))) start = d;
      done[start] = 1;
      order[n++] = start;
    }
    const uint32_t u = order[head++], first = n;
    for (uint32_t e = 0; e < D; ++e)
      if (!done[e] && link[size_t(u) * D + e]) {
        done[e] = 1;
        order[n++] = e;
      }
    std::sort(order + first, order + n, before);
  }
  std::reverse(order, order + D);
}

void lay_out_params(FaceFit* f) {
  const romface_rig* rig = f->rig;
  uint32_t n = 0;
  for (uint32_t o = 0; o < rig->driven_count; ++o) {
    const uint32_t d = f->driven_order[o];
    const DrivenBone& db = rig->driven[d];
    f->first_param[d] = n;
    if (db.drive & DRIVE_POSITION)
      for (uint8_t j = 0; j < 3; ++j)
        f->params[n++] =
            Param{d, PARAM_POSITION, j, double(db.offset_min[j]), double(db.offset_max[j])};
    for (uint8_t c = 0; c < db.rotation_count; ++c)
      f->params[n++] =
          Param{d, PARAM_ROTATION, c, double(db.rotation_min[c]), double(db.rotation_max[c])};
  }
  f->head_first = kHeadParam;
  if (rig->prepare.stable_count == 0) return;
  // At most 5 capture mm and 5.7 degrees.
  const double mm = double(rig->model_scale) / (1000.0 * rig->metres_per_unit);
  const double t = std::isfinite(mm) && mm > 0.0 ? 5.0 * mm : 0.005;
  f->head_first = n;
  for (uint8_t j = 0; j < 3; ++j) f->params[n++] = Param{kHeadParam, PARAM_HEAD_T, j, -t, t};
  for (uint8_t j = 0; j < 3; ++j) f->params[n++] = Param{kHeadParam, PARAM_HEAD_R, j, -0.1, 0.1};
}

// The driven bone the jaw's children ride: the rotation-driven bone its chin drives.
int32_t jaw_bone_of(const romface_rig* rig) {
  const PrepareSpec& prep = rig->prepare;
  if (prep.jaw_count == 0 || prep.child_count == 0) return -1;
  const uint32_t chin = prep.jaw_markers[0];
  int32_t best = -1;
  for (uint32_t d = 0; d < rig->driven_count; ++d) {
    const DrivenBone& db = rig->driven[d];
    for (uint32_t t = 0; t < db.term_count; ++t)
      if (rig->terms[db.term_begin + t].marker == chin && (best < 0 || db.rotation_count > 0))
        best = int32_t(db.bone);
  }
  return best;
}

void bind_attachments(FaceFit* f) {
  const romface_rig* rig = f->rig;
  for (uint32_t m = 0; m < rig->marker_count; ++m) f->attachment_of[m] = -1;
  for (uint32_t k = 0; k < rig->attachment_count; ++k)
    f->attachment_of[rig->attachments[k].marker] = int32_t(k);
  uint32_t w = 0;
  for (uint32_t k = 0; k < rig->attachment_count; ++k) {
    const RigAttachment& ra = rig->attachments[k];
    Attached& a = f->attached[k];
    a.marker = ra.marker;
    for (int j = 0; j < 3; ++j) a.rest[j] = double(ra.rest[j]);
    a.weight_begin = w;
    a.weight_count = ra.weight_count;
    for (uint32_t i = 0; i < ra.weight_count; ++i) {
      Weight& wt = f->weights[w++];
      wt.bone = ra.bones[i];
      wt.w = double(ra.weights[i]);
      apply(f->rest_inverse[wt.bone], a.rest, wt.q);
    }
    f->weights[w] = Weight{f->jaw_bone >= 0 ? uint32_t(f->jaw_bone) : 0u, -1.0, {0, 0, 0}};
    ++w;  // the jaw child's moving target (used when a.child)
    a.child = 0;
    for (uint32_t c = 0; f->jaw_bone >= 0 && c < rig->prepare.child_count; ++c)
      if (rig->prepare.child_markers[c] == ra.marker) a.child = 1;
  }
  f->jaw_point_count = 0;
  for (uint32_t j = 0; f->jaw_bone >= 0 && j < rig->prepare.jaw_count; ++j) {
    const int32_t k = f->attachment_of[rig->prepare.jaw_markers[j]];
    if (k >= 0 && f->jaw_point_count < kMaxFitPoints)
      f->jaw_points[f->jaw_point_count++] = uint32_t(k);
  }
}

// The parameters of bone b's fitted ancestors (b included), each passed to `visit`.
template <typename Visit>
void ancestor_params(const FaceFit* f, uint32_t b, const Visit& visit) {
  const romface_rig* rig = f->rig;
  for (int32_t a = int32_t(b); a >= 0; a = rig->bones[a].parent) {
    const int32_t dv = rig->bones[a].driven;
    if (dv < 0) continue;
    const DrivenBone& d = rig->driven[dv];
    const uint32_t first = f->first_param[dv];
    const uint32_t n = ((d.drive & DRIVE_POSITION) ? 3u : 0u) + d.rotation_count;
    for (uint32_t p = first; p < first + n; ++p) visit(p);
  }
}

// Every marker links the parameters that move its point or its target: the envelope.
void measure_envelope(FaceFit* f) {
  for (uint32_t p = 0; p < f->param_count; ++p) f->first_coupled[p] = p;
  for (uint32_t k = 0; k < f->attached_count; ++k) {
    const Attached& a = f->attached[k];
    uint32_t lowest = f->param_count;
    const auto low = [&](uint32_t p) { lowest = p < lowest ? p : lowest; };
    const uint32_t extra = a.child ? 1u : 0u;  // the jaw's pseudo-weight
    for (uint32_t i = 0; i < a.weight_count + extra; ++i)
      ancestor_params(f, f->weights[a.weight_begin + i].bone, low);
    const bool head = f->head_first != kHeadParam && !a.child;
    for (uint32_t i = 0; head && i < 6; ++i) low(f->head_first + i);
    const auto lower = [&](uint32_t p) {
      f->first_coupled[p] = lowest < f->first_coupled[p] ? lowest : f->first_coupled[p];
    };
    for (uint32_t i = 0; i < a.weight_count + extra; ++i)
      ancestor_params(f, f->weights[a.weight_begin + i].bone, lower);
    for (uint32_t i = 0; head && i < 6; ++i) lower(f->head_first + i);
  }
}

// Per attachment, the bone parameters that move its point or its target (those measure_envelope
// links), ascending: the rows its Jacobian has (the head correction's are handled apart).
void list_marker_params(FaceFit* f) {
  uint8_t* mark = f->in_row;  // scratch: at least param_count bytes
  for (uint32_t p = 0; p < f->param_count; ++p) mark[p] = 0;
  uint32_t n = 0;
  for (uint32_t k = 0; k < f->attached_count; ++k) {
    Attached& a = f->attached[k];
    const auto set = [&](uint32_t p) { mark[p] = 1; };
    const uint32_t extra = a.child ? 1u : 0u;  // the jaw's pseudo-weight
    for (uint32_t i = 0; i < a.weight_count + extra; ++i)
      ancestor_params(f, f->weights[a.weight_begin + i].bone, set);
    a.param_begin = n;
    for (uint32_t p = 0; p < f->param_count; ++p)
      if (mark[p]) {
        f->marker_params[n++] = p;
        mark[p] = 0;
      }
    a.param_count = n - a.param_begin;
  }
}

// `point` (model space) with the jaw's motion from rest taken out, as the profile's was.
void jaw_removed(const FaceFit* f, double* point) {
  double out[3];
  apply(f->jaw_undo, point, out);
  for (int j = 0; j < 3; ++j) point[j] = out[j];
}

constexpr double kMaxPriorScale = 25.0;

// The skin's sweep: each parameter alone at each of its limits; per attachment and model axis
// the farthest the skin point goes each way; then the actor's range onto it (gain per side), and
// L, the RMS over parameters of the farthest any skin point moves.
void measure_sweeps(FaceFit* f, const romface_transform* rest_poses, double* x) {
  const romface_rig* rig = f->rig;
  const uint32_t K = f->attached_count, P = f->param_count;
  double* plus = f->target;  // 3 K scratch each
  double* minus = f->residual;
  for (uint32_t i = 0; i < 3 * K; ++i) plus[i] = minus[i] = 0.0;
  double sum_sq = 0.0;
  uint32_t moving = 0;
  for (uint32_t p = 0; p < P; ++p) {
    double farthest = 0.0;
    for (const double value : {f->params[p].lo, f->params[p].hi}) {
      for (uint32_t i = 0; i < P; ++i) x[i] = 0.0;
      x[p] = value;
      evaluate_pose(f, x, rest_poses);
      for (uint32_t k = 0; k < K; ++k) {
        const Attached& a = f->attached[k];
        double pt[3];
        skin_point(f, a, pt);
        // A jaw child's displacement has the jaw's motion taken out, as the profile's was.
        if (a.child) jaw_removed(f, pt);
        double d2 = 0.0;
        for (int j = 0; j < 3; ++j) {
          const double d = pt[j] - a.rest[j];
          d2 += d * d;
          if (d > plus[3 * k + j]) plus[3 * k + j] = d;
          if (-d > minus[3 * k + j]) minus[3 * k + j] = -d;
        }
        farthest = std::fmax(farthest, std::sqrt(d2));
      }
    }
    f->prior_scale[p] = farthest;  // the sweep for now; the scale once L is known
    if (farthest > 0.0) {
      sum_sq += farthest * farthest;
      ++moving;
    }
  }
  f->length = moving ? std::sqrt(sum_sq / moving) : 1.0;
  // A parameter the markers barely see is held nearer rom: its data is mostly others' error.
  for (uint32_t p = 0; p < P; ++p) {
    if (f->params[p].driven == kHeadParam) {
      f->prior_scale[p] = 1.0;
      continue;
    }
    const double seen = f->prior_scale[p] / f->length;
    f->prior_scale[p] = seen > 0.0 ? std::fmin(std::fmax(1.0 / (seen * seen), 1.0), kMaxPriorScale)
                                   : kMaxPriorScale;
  }
  for (uint32_t k = 0; k < K; ++k) {
    Attached& a = f->attached[k];
    const uint32_t m = a.marker;
    for (int j = 0; j < 3; ++j) {
      const int c = rig->model_source[j];
      const double s = double(rig->model_sign[j]);
      const double up = double(rig->marker_max[3 * m + c]) - double(rig->marker_rest[3 * m + c]);
      const double down = double(rig->marker_rest[3 * m + c]) - double(rig->marker_min[3 * m + c]);
      const double actor_plus = s > 0 ? up : down, actor_minus = s > 0 ? down : up;
      // Capped at 4x the mapping's scale: an axis the actor barely moved must not blow up noise.
      const double cap = 4.0 * double(rig->model_scale);
      a.gain_plus[j] = actor_plus > 1e-9 ? std::fmin(plus[3 * k + j] / actor_plus, cap) : 0.0;
      a.gain_minus[j] = actor_minus > 1e-9 ? std::fmin(minus[3 * k + j] / actor_minus, cap) : 0.0;
    }
  }
}

// ---- one frame
// -----------------------------------------------------------------------------------

// What a frame's fit found wrong with an attachment's marker.
enum Fault : uint8_t {
  kFaultNone = 0,
  kFaultSwapped = 1,  // read as its swap partner's marker this frame (repair_swaps)
  kFaultBeyond = 2,   // an outlier (FIT_OUTLIER) no swap explains: left out
};

// Targets from the frame: rest + the displacement in model axes, scaled per side (u_k). A jaw
// child's target rides the jaw: its point in the jaw's rest frame (the pseudo-weight's q). False
// for a missing marker (its robust weight is then 0).
// Attachment k's target from the frame's marker `source` (k's own, or its swap partner's):
// rest + the displacement from k's rest, in model axes, scaled per side. False when missing.
bool target_from(FaceFit* f, uint32_t k, const float* m, double* u) {
  const romface_rig* rig = f->rig;
  const Attached& a = f->attached[k];
  const bool present = std::isfinite(m[0]) && std::isfinite(m[1]) && std::isfinite(m[2]);
  for (int j = 0; j < 3; ++j) {
    const int c = rig->model_source[j];
    const double d = present ? double(rig->model_sign[j]) *
                                   (double(m[c]) - double(rig->marker_rest[3 * a.marker + c]))
                             : 0.0;
    u[j] = a.rest[j] + d * (d >= 0.0 ? a.gain_plus[j] : a.gain_minus[j]);
  }
  return present;
}

void set_target(FaceFit* f, uint32_t k, const float* m) {
  Attached& a = f->attached[k];
  double* u = f->target + 3 * k;
  f->robust[k] = target_from(f, k, m, u) ? 1.0 : 0.0;  // 0: left out of the sum
  if (a.child)
    apply(f->rest_inverse[f->jaw_bone], u, f->weights[a.weight_begin + a.weight_count].q);
}

// Marker m's sample this frame (an outlier's, a blending marker's: the frame holds a stand-in).
const float* sample_of(const FaceFit* f, uint32_t m) {
  const bool apart = f->measured && f->measured[m] >= FIT_OUTLIER;
  return (apart ? f->sample : f->frame) + 3 * size_t(m);
}

// Stand-ins are left out; an outlier (beyond the solver's outlier gate: a ghost, a swap) is not
// weighed by its residual, which a small gain could make look like plausible skin motion: it is a
// swap candidate (repair_swaps), else left out.
void set_targets(FaceFit* f) {
  for (uint32_t k = 0; k < f->attached_count; ++k) {
    const uint32_t m = f->attached[k].marker;
    const uint8_t sample = f->measured ? f->measured[m] : uint8_t(FIT_SAMPLE);
    set_target(f, k, sample_of(f, m));
    if (sample == FIT_STAND_IN) f->robust[k] = 0.0;
    f->fault[k] = sample == FIT_OUTLIER && f->robust[k] > 0.0 ? kFaultBeyond : kFaultNone;
  }
}

double robust_weight(const double* r, double c2);

// A swap candidate: its marker in model axes (m_j = sign_j marker[source_j]), its marker's rest
// likewise, and where its rest target lands under the current evaluation, less its skin point.
struct SwapCandidate {
  uint32_t k;
  double marker[3], marker_rest[3], offset[3];
  const double* linear;  // the target's motion (the head correction's or the jaw's)
};

SwapCandidate swap_candidate(const FaceFit* f, uint32_t k) {
  const romface_rig* rig = f->rig;
  const Attached& a = f->attached[k];
  SwapCandidate c{k, {}, {}, {}, nullptr};
  const float* m = sample_of(f, a.marker);
  for (int j = 0; j < 3; ++j) {
    const int src = rig->model_source[j];
    const double sign = double(rig->model_sign[j]);
    c.marker[j] = sign * double(m[src]);
    c.marker_rest[j] = sign * double(rig->marker_rest[3 * a.marker + src]);
  }
  const Affine& motion = a.child ? f->jaw_redo : f->head;
  double t[3];
  apply(motion, a.rest, t);
  for (int j = 0; j < 3; ++j) c.offset[j] = t[j] - f->point[3 * size_t(k) + j];
  c.linear = motion.m;
  return c;
}

// Whether candidate a's skin point (current evaluation) is near the target candidate b's marker
// would give it (target_from's displacement, gained per side, under the target's motion): within
// 3 robust scales.
bool swap_fits(const FaceFit* f, const SwapCandidate& a, const SwapCandidate& b) {
  const Attached& at = f->attached[a.k];
  double e[3];
  for (int j = 0; j < 3; ++j) {
    const double d = b.marker[j] - a.marker_rest[j];
    e[j] = d * (d >= 0.0 ? at.gain_plus[j] : at.gain_minus[j]);
  }
  double moved[3];
  apply_linear(a.linear, e, moved);
  double d2 = 0.0;
  for (int j = 0; j < 3; ++j) d2 += (moved[j] + a.offset[j]) * (moved[j] + a.offset[j]);
  return d2 < 9.0 * f->robust_scale * f->robust_scale;
}

// Target k under the current evaluation: a jaw child's rides the jaw; the others take the head
// correction. (A child's displacement is measured in the jaw's frame, fitted to the stabilised
// jaw markers: what the stabilisation got wrong cancels out of it.)
void target_of(const FaceFit* f, uint32_t k, double* out) {
  if (f->attached[k].child) apply(f->jaw_redo, f->target + 3 * k, out);
  else apply(f->head, f->target + 3 * k, out);
}

// A label swap, the commonest fault of optical capture: two outliers (far from their targets at
// the start pose) that each fit the other's place read each other's data this frame. Their rom
// values, which came from the swapped labels, no longer pull their bones (blend_prior).
constexpr uint32_t kMaxSwapCandidates = 16;
bool repair_swaps(FaceFit* f) {
  const double c2 = f->robust_scale * f->robust_scale;
  SwapCandidate outliers[kMaxSwapCandidates];
  uint32_t n = 0;  // present (robust > 0), so their markers are finite
  for (uint32_t k = 0; k < f->attached_count && n < kMaxSwapCandidates; ++k)
    if (f->robust[k] > 0.0 &&
        (f->fault[k] == kFaultBeyond || robust_weight(f->residual + 3 * k, c2) < 0.01))
      outliers[n++] = swap_candidate(f, k);
  bool any = false;
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t j = i + 1; j < n; ++j) {
      const uint32_t a = outliers[i].k, b = outliers[j].k;
      if (f->fault[a] == kFaultSwapped || f->fault[b] == kFaultSwapped) continue;
      const float* ma = sample_of(f, f->attached[a].marker);
      const float* mb = sample_of(f, f->attached[b].marker);
      if (!swap_fits(f, outliers[i], outliers[j]) || !swap_fits(f, outliers[j], outliers[i]))
        continue;
      set_target(f, a, mb);
      set_target(f, b, ma);
      f->fault[a] = f->fault[b] = kFaultSwapped;
      any = true;
    }
  // Beyond the range and no swap to explain it: left out.
  for (uint32_t k = 0; k < f->attached_count; ++k)
    if (f->fault[k] == kFaultBeyond && f->robust[k] > 0.0) {
      f->robust[k] = 0.0;
      any = true;
    }
  return any;
}

// The prior's weight of parameter pp (times its prior_weight and prior_scale): its bone's own
// "prior" when the mapping gives one, else the solver's; in the cost's units (L^2 per range^2).
double prior_lambda(const FaceFit* f, const Param& pp) {
  const float own = pp.driven == kHeadParam ? -1.0f : f->rig->driven[pp.driven].solve_prior;
  return double(own >= 0.0f ? own : f->settings.prior) * f->length * f->length;
}

// The residuals from the current evaluation's skin points and targets, and the robust cost with
// the prior at x (the pose unchanged: after a swap or a new prior).
double refresh_cost(FaceFit* f, const double* x) {
  const double c2 = f->robust_scale * f->robust_scale;
  double cost = 0.0;
  for (uint32_t k = 0; k < f->attached_count; ++k) {
    double* r = f->residual + 3 * k;
    const double* point = f->point + 3 * k;
    double t[3];
    target_of(f, k, t);
    for (int j = 0; j < 3; ++j) r[j] = point[j] - t[j];
    if (!(f->robust[k] > 0.0)) continue;
    const double s = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    cost += 0.5 * c2 * s / (c2 + s);  // Geman-McClure: a far outlier costs at most c^2/2
  }
  for (uint32_t p = 0; p < f->param_count; ++p) {
    const Param& pp = f->params[p];
    const double range = pp.hi - pp.lo;
    if (!param_active(f, pp) || !(range > 0.0)) continue;
    const double u = (x[p] - f->prior[p]) / range;
    cost += 0.5 * prior_lambda(f, pp) * f->prior_weight[p] * f->prior_scale[p] * u * u;
  }
  return cost;
}

// Attachment k's weights on the bones that move this frame (moving = 1) or on the others (0),
// summed onto `out`.
void add_weights(const FaceFit* f, const Attached& a, uint8_t moving, double* out) {
  for (uint32_t i = 0; i < a.weight_count; ++i) {
    const Weight& w = f->weights[a.weight_begin + i];
    if (f->moving[w.bone] != moving) continue;
    double p[3];
    apply(f->model[w.bone], w.q, p);
    for (int j = 0; j < 3; ++j) out[j] += w.w * p[j];
  }
}

// The skin points of the current pose (evaluate_pose first), then refresh_cost. Within a frame,
// the weights on bones that do not move are summed once (static_point).
double evaluate_cost(FaceFit* f, const double* x) {
  if (f->pose_ready && !f->static_ready) {
    for (uint32_t k = 0; k < f->attached_count; ++k) {
      double* out = f->static_point + 3 * k;
      out[0] = out[1] = out[2] = 0.0;
      add_weights(f, f->attached[k], 0, out);
    }
    f->static_ready = true;
  }
  for (uint32_t k = 0; k < f->attached_count; ++k) {
    double* out = f->point + 3 * k;
    if (!f->static_ready) {
      skin_point(f, f->attached[k], out);
      continue;
    }
    for (int j = 0; j < 3; ++j) out[j] = f->static_point[3 * k + j];
    add_weights(f, f->attached[k], 1, out);
  }
  return refresh_cost(f, x);
}

// How a point X moving with parameter p's bone moves per unit of p, at the current pose:
// G X + g0. A position axis moves every point alike (its parent's axis, or the model's); a
// rotation channel turns X about the bone's pivot: d/dtheta (t + R v) = axis x (R v) in parent
// space, v = parent_inverse X - t, the axis as the later channels turned it.
void param_motion(const FaceFit* f, uint32_t p, ParamMotion& out) {
  const Param& pp = f->params[p];
  const romface_rig* rig = f->rig;
  const DrivenBone& d = rig->driven[pp.driven];
  const uint32_t b = d.bone;
  const int32_t parent = rig->bones[b].parent;
  static const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double* pm = parent >= 0 ? f->model[parent].m : identity;
  if (pp.kind == PARAM_POSITION) {
    out.linear = false;
    const bool local = d.space == LIMITS_LOCAL && parent >= 0;
    for (int j = 0; j < 3; ++j) out.g0[j] = local ? pm[3 * pp.index + j] : (j == pp.index);
    return;
  }
  double axis[3] = {double(d.rotation_axis[pp.index][0]), double(d.rotation_axis[pp.index][1]),
                    double(d.rotation_axis[pp.index][2])};
  const double* xp = f->x + f->first_param[pp.driven] + ((d.drive & DRIVE_POSITION) ? 3 : 0);
  for (uint32_t c = pp.index + 1u; c < d.rotation_count; ++c) {
    const double half = 0.5 * xp[c], sh = std::sin(half);
    const double q[4] = {double(d.rotation_axis[c][0]) * sh, double(d.rotation_axis[c][1]) * sh,
                         double(d.rotation_axis[c][2]) * sh, std::cos(half)};
    qrotate(q, axis, axis);
  }
  // [axis]x, column-major; then G = pm [axis]x inverse_linear, g0 = pm [axis]x (inverse_t - t).
  const double cross[9] = {0, axis[2], -axis[1], -axis[2], 0, axis[0], axis[1], -axis[0], 0};
  double pc[9];
  for (int c = 0; c < 3; ++c) apply_linear(pm, cross + 3 * c, pc + 3 * c);
  const Affine& inverse = f->parent_inverse[b];
  for (int c = 0; c < 3; ++c) apply_linear(pc, inverse.m + 3 * c, out.G + 3 * c);
  const double* t = f->local_t + 3 * b;
  const double v[3] = {inverse.t[0] - t[0], inverse.t[1] - t[1], inverse.t[2] - t[2]};
  apply_linear(pc, v, out.g0);
  out.linear = true;
}

// One weight's point: every fitted ancestor's parameters (the bone itself included) in `rows`
// (x, y and z rows `stride` apart), at their slots.
void add_point_rows(FaceFit* f, uint32_t bone, double weight, const double* q, double* rows,
                    uint32_t stride) {
  const romface_rig* rig = f->rig;
  if (!f->moving[bone]) return;  // no fitted bone above it
  double X[3];
  apply(f->model[bone], q, X);
  for (int32_t b = int32_t(bone); b >= 0; b = rig->bones[b].parent) {
    const int32_t dv = rig->bones[b].driven;
    if (dv < 0 || !f->active[dv]) continue;
    const DrivenBone& d = rig->driven[dv];
    const uint32_t first = f->first_param[dv];
    const uint32_t n = ((d.drive & DRIVE_POSITION) ? 3u : 0u) + d.rotation_count;
    for (uint32_t p = first; p < first + n; ++p) {
      const ParamMotion& m = f->motion[p];
      double dx[3] = {m.g0[0], m.g0[1], m.g0[2]};
      if (m.linear)
        for (int j = 0; j < 3; ++j) dx[j] += m.G[j] * X[0] + m.G[3 + j] * X[1] + m.G[6 + j] * X[2];
      double* row = rows + f->slot_of[p];
      for (int j = 0; j < 3; ++j) row[j * stride] += weight * dx[j];
    }
  }
}

// The IRLS weight of the Geman-McClure loss at residual r: c^4 / (c^2 + |r|^2)^2 (1 at 0,
// 1e-4 at 10 c).
double robust_weight(const double* r, double c2) {
  const double d = c2 + r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  return c2 * c2 / (d * d);
}

// Attachment k's Jacobian rows (its bone parameters' slots) and their sum into the normal
// equations, weighted by wk: the lower triangle of the envelope (damped_step reads no other).
// The head correction's columns are -I and [v]x (v = target - centre; -dT/dw_j = v x e_j): its
// coupling to each bone parameter (-J, J x v) goes to head_coupling, its own block to moments of
// v (head_block), its gradient (-r, r x v) directly.
// Attachment k's Jacobian rows (x, y, z blocks `stride` apart) at the current pose.
void marker_rows(FaceFit* f, const Attached& a, double* rows, uint32_t stride) {
  const uint32_t* list = f->marker_params + a.param_begin;
  for (uint32_t i = 0; i < a.param_count; ++i) {
    f->slot_of[list[i]] = i;
    rows[i] = rows[stride + i] = rows[2 * stride + i] = 0.0;
  }
  for (uint32_t i = 0; i < a.weight_count; ++i) {
    const Weight& w = f->weights[a.weight_begin + i];
    add_point_rows(f, w.bone, w.w, w.q, rows, stride);
  }
  if (a.child) {
    const Weight& w = f->weights[a.weight_begin + a.weight_count];
    add_point_rows(f, w.bone, -1.0, w.q, rows, stride);
  }
}

void add_marker(FaceFit* f, uint32_t k, double wk) {
  const uint32_t P = f->param_count;
  const Attached& a = f->attached[k];
  const uint32_t* list = f->marker_params + a.param_begin;
  const uint32_t T = a.param_count;
  // A marker whose rows stay the same all frame (every parameter a position axis under a bone
  // that does not move) keeps them from the frame's first step.
  double* rows = f->jrow;
  uint32_t stride = P;
  if (f->rows_fixed[k]) {
    rows = f->marker_jacobian + 3 * size_t(a.param_begin);
    stride = T;
  }
  if (!f->rows_fixed[k] || !f->rows_ready) marker_rows(f, a, rows, stride);
  const double *jx = rows, *jy = rows + stride, *jz = rows + 2 * stride;
  const double* r = f->residual + 3 * k;
  const bool head = f->head_first != kHeadParam && f->head_on && !a.child;
  double v[3] = {0, 0, 0};
  if (head) {
    target_of(f, k, v);
    for (int j = 0; j < 3; ++j) v[j] -= f->centre[j];
    const double moments[10] = {1,           v[0],        v[1],        v[2],        v[0] * v[0],
                                v[0] * v[1], v[0] * v[2], v[1] * v[1], v[1] * v[2], v[2] * v[2]};
    for (int j = 0; j < 10; ++j) f->head_moments[j] += wk * moments[j];
    const double rv[3] = {r[1] * v[2] - r[2] * v[1], r[2] * v[0] - r[0] * v[2],
                          r[0] * v[1] - r[1] * v[0]};
    double* g = f->gradient + f->head_first;
    for (int j = 0; j < 3; ++j) {
      g[j] -= wk * r[j];
      g[3 + j] += wk * rv[j];
    }
  }
  for (uint32_t i = 0; i < T; ++i) {
    const uint32_t p = list[i];
    const double wx = wk * jx[i], wy = wk * jy[i], wz = wk * jz[i];
    if (wx == 0.0 && wy == 0.0 && wz == 0.0) continue;  // an inactive parameter
    f->gradient[p] += wx * r[0] + wy * r[1] + wz * r[2];
    double* row = f->hessian + size_t(p) * P;
    for (uint32_t j = 0; j <= i; ++j) row[list[j]] += wx * jx[j] + wy * jy[j] + wz * jz[j];
    if (!head) continue;
    double* b = f->head_coupling + 6 * size_t(p);
    b[0] -= wx;
    b[1] -= wy;
    b[2] -= wz;
    b[3] += wy * v[2] - wz * v[1];
    b[4] += wz * v[0] - wx * v[2];
    b[5] += wx * v[1] - wy * v[0];
  }
}

// The head correction's 6 x 6 block from the moments of v (sum w, w v, w v v^T):
// [[sum w I, -[sum w v]x], [[sum w v]x, tr(S) I - S]], S = sum w v v^T.
void head_block(FaceFit* f) {
  const double* m = f->head_moments;
  const double s[3] = {m[1], m[2], m[3]};
  const double S[9] = {m[4], m[5], m[6], m[5], m[7], m[8], m[6], m[8], m[9]};
  const double skew[9] = {0, s[2], -s[1], -s[2], 0, s[0], s[1], -s[0], 0};  // [s]x, column-major
  double* C = f->head_hessian;                                              // row-major 6 x 6
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const double sk = skew[3 * c + r];  // [s]x (r, c)
      C[6 * r + c] = r == c ? m[0] : 0.0;
      C[6 * r + 3 + c] = -sk;
      C[6 * (3 + r) + c] = sk;
      C[6 * (3 + r) + 3 + c] = (r == c ? m[4] + m[7] + m[9] : 0.0) - S[3 * r + c];
    }
}

// Gauss-Newton normal equations at the current pose (IRLS weights of the robust loss).
void build_normal_equations(FaceFit* f) {
  const uint32_t P = f->param_count;
  const uint32_t bones_end = f->head_first == kHeadParam ? P : f->head_first;
  for (uint32_t p = 0; p < bones_end; ++p)  // the envelope only: nothing else is summed or read
    std::memset(f->hessian + size_t(p) * P + f->first_coupled[p], 0,
                sizeof(double) * (p - f->first_coupled[p] + 1));
  std::memset(f->gradient, 0, sizeof(double) * P);
  std::memset(f->head_coupling, 0, sizeof(double) * 6 * bones_end);
  std::memset(f->head_moments, 0, sizeof f->head_moments);
  for (uint32_t p = 0; p < bones_end; ++p)
    if (param_active(f, f->params[p]) && !(f->rows_ready && f->motion_fixed[p]))
      param_motion(f, p, f->motion[p]);
  const double c2 = f->robust_scale * f->robust_scale;
  for (uint32_t k = 0; k < f->attached_count; ++k) {
    // A marker left out this step still gets its fixed rows for the next.
    if (f->robust[k] > 0.0) add_marker(f, k, robust_weight(f->residual + 3 * k, c2));
    else if (f->rows_fixed[k] && !f->rows_ready)
      marker_rows(f, f->attached[k], f->marker_jacobian + 3 * size_t(f->attached[k].param_begin),
                  f->attached[k].param_count);
  }
  f->rows_ready = f->in_frame;
  head_block(f);
  for (uint32_t p = 0; p < P; ++p) {
    const Param& pp = f->params[p];
    const double range = pp.hi - pp.lo;
    if (!param_active(f, pp) || !(range > 0.0)) continue;
    const double w = prior_lambda(f, pp) * f->prior_weight[p] * f->prior_scale[p] / (range * range);
    if (p < bones_end) f->hessian[size_t(p) * P + p] += w;
    else f->head_hessian[7 * (p - bones_end)] += w;
    f->gradient[p] += w * (f->x[p] - f->prior[p]);
  }
}

// The bones' block A (free slots [0, n)) factored in place, A + mu diag = L L^T, row i of L held
// from free_start[i] (the envelope of a Cholesky factor is the matrix's); false if not positive
// definite. Each row by column updates (each L[i][j] found is taken from the row's later entries
// at once): independent updates, not a chain of short dot products.
bool factor_bones(FaceFit* f, uint32_t n, uint32_t stride, double mu) {
  const uint32_t P = f->param_count;
  double* L = f->factor;
  const uint32_t* start = f->free_start;
  double* inv = f->inv_diagonal;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t pi = f->free_params[i], si = start[i];
    const double* hi = f->hessian + size_t(pi) * P;
    double* li = L + size_t(i) * stride;
    for (uint32_t j = si; j < i; ++j) li[j] = hi[f->free_params[j]];
    double v = hi[pi];
    v += mu * (v + 1e-12);
    for (uint32_t j = si; j < i; ++j) {
      const double lij = li[j] * inv[j];
      li[j] = lij;
      v -= lij * lij;
      for (uint32_t k = j + 1; k < i; ++k)
        if (start[k] <= j) li[k] -= lij * L[size_t(k) * stride + j];
    }
    if (!(v > 0.0)) return false;
    li[i] = std::sqrt(v);
    inv[i] = 1.0 / li[i];
  }
  return true;
}

// The head's free columns eliminated (a Schur complement): W = L^-1 B (all 6 columns, n rows),
// then S = C + mu diag - W^T W over the nh free head columns `hc`, factored into `ls` (nh x nh,
// row-major). False if not positive definite.
bool factor_head(FaceFit* f, uint32_t n, uint32_t stride, const uint32_t* hc, uint32_t nh,
                 double mu, double* ls) {
  const double* L = f->factor;
  double* W = f->head_solve;
  for (uint32_t i = 0; i < n; ++i) {
    const double* li = L + size_t(i) * stride;
    double w[6];
    std::memcpy(w, f->head_coupling + 6 * size_t(f->free_params[i]), sizeof w);
    for (uint32_t k = f->free_start[i]; k < i; ++k)
      for (int c = 0; c < 6; ++c) w[c] -= li[k] * W[6 * k + c];
    for (int c = 0; c < 6; ++c) W[6 * i + c] = w[c] * f->inv_diagonal[i];
  }
  double WW[36] = {};  // W^T W's lower triangle, all 6 columns, row by row (independent sums)
  for (uint32_t i = 0; i < n; ++i)
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b <= a; ++b) WW[6 * a + b] += W[6 * i + a] * W[6 * i + b];
  double S[36];
  for (uint32_t a = 0; a < nh; ++a)
    for (uint32_t b = 0; b <= a; ++b) {
      double v = f->head_hessian[6 * hc[a] + hc[b]];
      if (a == b) v += mu * (v + 1e-12);
      S[6 * a + b] = v - WW[6 * hc[a] + hc[b]];  // hc ascends: hc[a] >= hc[b]
    }
  for (uint32_t a = 0; a < nh; ++a) {
    for (uint32_t b = 0; b < a; ++b) {
      double v = S[6 * a + b];
      for (uint32_t k = 0; k < b; ++k) v -= ls[6 * a + k] * ls[6 * b + k];
      ls[6 * a + b] = v / ls[6 * b + b];
    }
    double v = S[6 * a + a];
    for (uint32_t k = 0; k < a; ++k) v -= ls[6 * a + k] * ls[6 * a + k];
    if (!(v > 0.0)) return false;
    ls[6 * a + a] = std::sqrt(v);
  }
  return true;
}

// Solves (H_FF + mu diag) step_F = -g_F over the free parameters: the bones' block by its
// envelope Cholesky, the head's free columns by their Schur complement; false if not positive
// definite. step is indexed by free slot (the head's last).
bool damped_step(FaceFit* f, uint32_t nfree, double mu) {
  uint32_t n = 0;  // free bone slots (free_params ascends: the head's come last)
  while (n < nfree && f->params[f->free_params[n]].driven != kHeadParam) ++n;
  const uint32_t nh = nfree - n;
  uint32_t hc[6];
  for (uint32_t j = 0; j < nh; ++j) hc[j] = f->free_params[n + j] - f->head_first;
  double ls[36];
  if (!factor_bones(f, n, nfree, mu) || (nh > 0 && !factor_head(f, n, nfree, hc, nh, mu, ls)))
    return false;
  const double* L = f->factor;
  const double* W = f->head_solve;
  const double* inv = f->inv_diagonal;
  double* y = f->step;
  for (uint32_t i = 0; i < n; ++i) {  // L y = -g
    const double* li = L + size_t(i) * nfree;
    double v = -f->gradient[f->free_params[i]];
    for (uint32_t k = f->free_start[i]; k < i; ++k) v -= li[k] * y[k];
    y[i] = v * inv[i];
  }
  double z[6], wy[6] = {};
  for (uint32_t i = 0; i < n; ++i)
    for (int c = 0; c < 6; ++c) wy[c] += W[6 * i + c] * y[i];
  for (uint32_t a = 0; a < nh; ++a) {  // the head: Ls z = -g_h - W^T y, Ls^T x_h = z
    double v = -f->gradient[f->free_params[n + a]] - wy[hc[a]];
    for (uint32_t k = 0; k < a; ++k) v -= ls[6 * a + k] * z[k];
    z[a] = v / ls[6 * a + a];
  }
  for (uint32_t a = nh; a-- > 0;) {
    double v = z[a];
    for (uint32_t k = a + 1; k < nh; ++k) v -= ls[6 * k + a] * z[k];
    z[a] = v / ls[6 * a + a];
    y[n + a] = z[a];
  }
  for (uint32_t i = 0; i < n; ++i)  // L^T x = y - W x_h
    for (uint32_t a = 0; a < nh; ++a) y[i] -= W[6 * i + hc[a]] * z[a];
  for (uint32_t i = n; i-- > 0;) {  // by columns of L^T: row i of L, once y[i] is final
    const double* li = L + size_t(i) * nfree;
    const double yi = y[i] * inv[i];
    y[i] = yi;
    for (uint32_t k = f->free_start[i]; k < i; ++k) y[k] -= li[k] * yi;
  }
  return true;
}

// The free set: parameters not held at a limit by a gradient pushing out of it; and each free
// slot's envelope start: the first free slot at or after its first coupled parameter.
uint32_t free_set(FaceFit* f) {
  uint32_t n = 0;
  for (uint32_t p = 0; p < f->param_count; ++p) {
    const Param& pp = f->params[p];
    if (!param_active(f, pp) || !(pp.hi > pp.lo)) continue;
    const double g = f->gradient[p];
    if ((f->x[p] <= pp.lo && g > 0.0) || (f->x[p] >= pp.hi && g < 0.0)) continue;
    f->free_params[n++] = p;
  }
  for (uint32_t i = 0; i < n; ++i)  // free_params ascends
    f->free_start[i] = uint32_t(
        std::lower_bound(f->free_params, f->free_params + i, f->first_coupled[f->free_params[i]]) -
        f->free_params);
  return n;
}

// The prior is rom's value, which its driving markers give: for a bone whose marker the fit
// finds to be an outlier (a swap, a ghost: its robust weight at the start's residuals) it is the
// last frame's fit instead, as much as the marker is not trusted (held, as a missing marker is).
constexpr double kHoldWeight = 0.1;
void blend_prior(FaceFit* f, const double* previous) {
  const romface_rig* rig = f->rig;
  const double c2 = f->robust_scale * f->robust_scale;
  for (uint32_t p = 0; p < f->param_count; ++p) {
    f->prior_weight[p] = 1.0;
    if (f->params[p].driven == kHeadParam) continue;
    const DrivenBone& d = rig->driven[f->params[p].driven];
    double w = 1.0;
    for (uint32_t t = 0; t < d.term_count; ++t) {
      const uint32_t m = rig->terms[d.term_begin + t].marker;
      const int32_t k = f->attachment_of[m];
      if (k < 0) continue;
      // rom read the other label, or held its outlier while the fit reads it back: stale.
      if (f->fault[k] == kFaultSwapped) w = 0.0;
      // rom's input blends from its hold to the sample: trusted as much as the sample is in it.
      else if (f->measured && f->measured[m] == FIT_BLENDING)
        w = std::fmin(w, double(f->sample_weight[m]));
      // rom held a stand-in (an outlier's too, as a missing marker's): its value is no sample's.
      else if (f->robust[k] > 0.0 && !(f->measured && f->measured[m] != FIT_SAMPLE))
        w = std::fmin(w, robust_weight(f->residual + 3 * k, c2));
    }
    // No last fit (a first frame): toward rest.
    f->prior[p] = w * f->prior[p] + (1.0 - w) * (previous ? previous[p] : 0.0);
    // Held faintly: the other markers on the bone's skin, if any, say where it is.
    f->prior_weight[p] = w + (1.0 - w) * kHoldWeight;
  }
}

// The start and the prior: rom's values, clamped; warm frames start from the last fit.
void start_values(FaceFit* f, const float* rom_offset, const float* rom_angle) {
  for (uint32_t p = 0; p < f->param_count; ++p) {
    const Param& pp = f->params[p];
    const double v = pp.driven == kHeadParam     ? 0.0
                     : pp.kind == PARAM_POSITION ? double(rom_offset[3 * pp.driven + pp.index])
                                                 : double(rom_angle[3 * pp.driven + pp.index]);
    const double prior = std::isfinite(v) ? std::fmin(std::fmax(v, pp.lo), pp.hi) : 0.0;
    f->prior[p] = prior;
    const bool keep = f->warm && param_active(f, pp) && std::isfinite(f->x[p]);
    f->x[p] = keep ? std::fmin(std::fmax(f->x[p], pp.lo), pp.hi) : prior;
  }
}

// The RMS of the present markers' residuals at the current evaluation (model units).
double residual_rms(const FaceFit* f) {
  double sum = 0.0;
  uint32_t present = 0;
  for (uint32_t k = 0; k < f->attached_count; ++k) {
    if (!(f->robust[k] > 0.0)) continue;
    const double* r = f->residual + 3 * k;
    sum += r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    ++present;
  }
  return present ? std::sqrt(sum / present) : 0.0;
}

// The start: the last fit (warm) or rom's pose, whichever fits the frame better (a fast move
// leaves the last fit far behind); then the prior blended (blend_prior). Returns the cost at x,
// the pose evaluated there; `evaluations` counts the cost evaluations.
double choose_start(FaceFit* f, const romface_transform* poses, uint32_t& evaluations) {
  for (uint32_t p = 0; p < f->param_count; ++p) f->prior_weight[p] = 1.0;
  evaluations = 1;
  if (!f->warm) {
    std::memcpy(f->x, f->prior, sizeof(double) * f->param_count);
    evaluate_pose(f, f->x, poses);
    evaluate_cost(f, f->x);
    if (repair_swaps(f)) refresh_cost(f, f->x);
    blend_prior(f, nullptr);
    return refresh_cost(f, f->x);
  }
  double* previous = f->step;  // scratch until the first step
  std::memcpy(previous, f->x, sizeof(double) * f->param_count);
  evaluate_pose(f, f->x, poses);
  const double warm_cost = evaluate_cost(f, f->x);
  // rom's pose is tried only when the last fit no longer fits (a fast move, a marker back).
  if (!(residual_rms(f) < f->robust_scale)) {
    evaluate_pose(f, f->prior, poses);
    const double rom_cost = evaluate_cost(f, f->prior);
    ++evaluations;
    if (rom_cost < warm_cost) {
      std::memcpy(f->x, f->prior, sizeof(double) * f->param_count);
    } else {  // back to the last fit: its residuals, for the swaps and the blend
      evaluate_pose(f, f->x, poses);
      evaluate_cost(f, f->x);
    }
  }
  if (repair_swaps(f)) refresh_cost(f, f->x);
  blend_prior(f, previous);
  return refresh_cost(f, f->x);
}

// A step that lowers the cost by less than this, per present marker, in units of c^2, ends the
// fit: a mean squared residual change of (0.045 c)^2, 0.09 mm at the default c, below what a
// capture's noise lets one see.
constexpr double kGainFloor = 1e-3;

// Levenberg-Marquardt on the free set, each trial projected onto the limits; at most `cap` cost
// evaluations, and it stops once a step gains less than kGainFloor. Leaves the pose evaluated
// at the final x. Returns the evaluations made.
uint32_t minimise(FaceFit* f, const romface_transform* poses, uint32_t cap) {
  const uint32_t P = f->param_count;
  uint32_t evaluations = 0;
  double cost = choose_start(f, poses, evaluations);
  uint32_t present = 0;
  for (uint32_t k = 0; k < f->attached_count; ++k) present += f->robust[k] > 0.0 ? 1u : 0u;
  const double floor = kGainFloor * f->robust_scale * f->robust_scale * double(present);
  double mu = 1e-3, last_gain = 0.0;
  while (evaluations < cap) {
    build_normal_equations(f);
    const uint32_t nfree = free_set(f);
    if (nfree == 0) break;
    bool accepted = false;
    double largest = 0.0, gain = 0.0;
    while (evaluations < cap && mu < 1e12 && !accepted) {
      if (!damped_step(f, nfree, mu)) {
        mu *= 10.0;
        continue;
      }
      // The step, then a quarter of it, before more damping: one factorisation serves both.
      for (double share = 1.0; share > 0.2 && evaluations < cap && !accepted; share *= 0.25) {
        std::memcpy(f->trial, f->x, sizeof(double) * P);
        largest = 0.0;
        for (uint32_t i = 0; i < nfree; ++i) {
          const uint32_t p = f->free_params[i];
          const Param& pp = f->params[p];
          const double v = std::fmin(std::fmax(f->x[p] + share * f->step[i], pp.lo), pp.hi);
          largest = std::fmax(largest, std::fabs(v - f->x[p]) / (pp.hi - pp.lo));
          f->trial[p] = v;
        }
        evaluate_pose(f, f->trial, poses);
        const double trial_cost = evaluate_cost(f, f->trial);
        ++evaluations;
        if (trial_cost < cost) {
          std::memcpy(f->x, f->trial, sizeof(double) * P);
          gain = cost - trial_cost;
          cost = trial_cost;
          mu = std::fmax(mu * (share == 1.0 ? 0.3 : 1.0), 1e-9);
          accepted = true;
        }
      }
      if (!accepted) mu *= 4.0;
    }
    if (!accepted) {
      evaluate_pose(f, f->x, poses);  // back to x: the last evaluation was a refused trial
      evaluate_cost(f, f->x);
      break;
    }
    if (largest < 1e-3) break;  // a thousandth of every range: converged
    if (gain < floor) break;    // below the noise: another step would not show
    // Steps gaining less each time by a ratio q leave about gain q / (1 - q) to gain.
    const double q = last_gain > 0.0 ? gain / last_gain : 1.0;
    if (q < 0.5 && gain * q < floor * (1.0 - q)) break;
    last_gain = gain;
  }
  return evaluations;
}

}  // namespace

FaceFitResult face_fit_solve(FaceFit* f, const FaceFitFrame& in, const uint8_t* active,
                             romface_transform* poses, uint32_t* status, float* offsets_out) {
  const romface_rig* rig = f->rig;
  f->active = active;
  f->frame = in.frame;
  f->measured = in.measured;
  f->sample = in.sample;
  f->sample_weight = in.sample_weight;
  f->head_on = false;
  for (uint32_t d = 0; d < rig->driven_count; ++d) f->head_on = f->head_on || active[d] != 0;
  find_moving_bones(f);
  f->in_frame = true;
  f->pose_ready = f->static_ready = false;
  start_values(f, in.rom_offset, in.rom_angle);
  set_targets(f);
  FaceFitResult result{};
  result.iterations = minimise(f, poses, f->settings.iterations < 1 ? 1 : f->settings.iterations);
  f->in_frame = f->pose_ready = f->static_ready = false;
  // The fitted bones' local poses, offsets and limit flags.
  for (uint32_t d = 0; d < rig->driven_count; ++d) {
    if (!active[d]) continue;
    const DrivenBone& db = rig->driven[d];
    romface_transform& pose = poses[db.bone];
    const double* t = f->local_t + 3 * db.bone;
    const double* q = f->local_q + 4 * db.bone;
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int k = 0; k < 3; ++k) pose.translation[k] = float(t[k]);
    for (int k = 0; k < 4; ++k) pose.rotation[k] = float(n > 0.0 ? q[k] / n : (k == 3 ? 1 : 0));
    const uint32_t first = f->first_param[d];
    const uint32_t count = ((db.drive & DRIVE_POSITION) ? 3u : 0u) + db.rotation_count;
    bool clamped = false;
    for (uint32_t p = first; p < first + count; ++p) {
      const Param& pp = f->params[p];
      const double eps = 1e-7 * (pp.hi - pp.lo);
      clamped |= pp.hi > pp.lo && (f->x[p] <= pp.lo + eps || f->x[p] >= pp.hi - eps);
    }
    if (db.drive & DRIVE_POSITION)
      for (int j = 0; j < 3; ++j) offsets_out[3 * d + j] = float(f->x[first + j]);
    status[db.bone] = (status[db.bone] & ~uint32_t(ROMFACE_BONE_CLAMPED)) |
                      (clamped ? uint32_t(ROMFACE_BONE_CLAMPED) : 0u);
    result.clamped += clamped ? 1u : 0u;
  }
  result.rms = float(residual_rms(f));
  f->warm = true;
  return result;
}

void face_fit_model_transforms(const FaceFit* f, float* model_linear, float* model_t) {
  for (uint32_t o = 0; o < f->fk_count; ++o) {
    const uint32_t b = f->topo[o];
    for (int k = 0; k < 9; ++k) model_linear[9 * b + k] = float(f->model[b].m[k]);
    for (int k = 0; k < 3; ++k) model_t[3 * b + k] = float(f->model[b].t[k]);
  }
}

size_t face_fit_bytes(const romface_rig* rig) {
  if (!rig || rig->attachment_count == 0 || rig->driven_count == 0) return 0;
  return layout_bytes(rig, nullptr, nullptr);
}

FaceFit* face_fit_init(void* block, const romface_rig* rig, const FaceFitSettings& settings) {
  FaceFit* f = new (block) FaceFit{};
  f->rig = rig;
  f->settings = settings;
  layout_bytes(rig, static_cast<char*>(block), f);
  f->jaw_bone = -1;  // until the rest transforms are known
  order_bones(f);
  keep_needed_bones(f);
  order_driven(rig, f->driven_link, f->driven_degree, f->none_fitted, f->driven_order);
  for (uint32_t d = 0; d < rig->driven_count; ++d) f->none_fitted[d] = 0;
  lay_out_params(f);
  // Rest model transforms (the rig's, in double) and their inverses.
  for (uint32_t d = 0; d < rig->driven_count; ++d) f->all_fitted[d] = 1;
  f->active = f->none_fitted;
  evaluate_pose(f, f->x, rig->rest_poses);
  for (uint32_t b = 0; b < f->bone_count; ++b) {
    Affine identity{{1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}};
    if (!invert(f->model[b], f->rest_inverse[b])) f->rest_inverse[b] = identity;
  }
  f->jaw_bone = jaw_bone_of(rig);
  bind_attachments(f);
  measure_envelope(f);
  list_marker_params(f);
  for (uint32_t k = 0; k < f->attached_count; ++k)
    for (int j = 0; j < 3; ++j) f->centre[j] += f->attached[k].rest[j] / double(f->attached_count);
  // Sweeps with every driven bone fitted (the parameters alone at their limits).
  f->active = f->all_fitted;
  measure_sweeps(f, rig->rest_poses, f->x);
  for (uint32_t p = 0; p < f->param_count; ++p) f->x[p] = 0.0;
  f->robust_scale = settings.robust_scale > 0.0f
                        ? double(settings.robust_scale)
                        : 2.0 * double(rig->model_scale) / (1000.0 * double(rig->metres_per_unit));
  if (!(f->robust_scale > 0.0) || !std::isfinite(f->robust_scale)) f->robust_scale = 0.002;
  f->warm = false;
  return f;
}

void face_fit_reset(FaceFit* fit) {
  if (fit) fit->warm = false;
}
void face_fit_set_prior(FaceFit* fit, float prior) {
  if (fit) fit->settings.prior = prior;
}
float face_fit_prior(const FaceFit* fit) { return fit ? fit->settings.prior : 0.0f; }

}  // namespace romface
