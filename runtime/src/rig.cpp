// Rig creation: name binding with suggestions, skeleton validation, rest model transforms and the
// per-axis lines of every method, packed into one allocation.
#include "rig.h"

#include "json_reader.h"

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <cmath>
#include <new>
#include <string>
#include <unordered_map>
#include <vector>

namespace romface {

namespace {

constexpr double kPi = 3.14159265358979323846;

bool finite_transform(const romface_transform& t) {
  for (float v : t.translation)
    if (!std::isfinite(v)) return false;
  for (float v : t.rotation)
    if (!std::isfinite(v)) return false;
  for (float v : t.scale)
    if (!std::isfinite(v)) return false;
  return true;
}

glm::dmat3 linear_of(const romface_transform& t) {
  const glm::dquat q(double(t.rotation[3]), double(t.rotation[0]), double(t.rotation[1]),
                     double(t.rotation[2]));
  glm::dmat3 m = glm::mat3_cast(q);
  m[0] *= double(t.scale[0]);
  m[1] *= double(t.scale[1]);
  m[2] *= double(t.scale[2]);
  return m;
}

// Marker statistics along a signed axis: x = sign * m[source].
struct SignedRange {
  double min, rest, max;
};
SignedRange signed_range(const ProfileMarker& m, int source, double sign) {
  if (sign > 0) return {double(m.min[source]), double(m.rest[source]), double(m.max[source])};
  return {-double(m.max[source]), -double(m.rest[source]), -double(m.min[source])};
}

std::string marker_path(size_t bone, const MappingBone& b, size_t k) {  // bone: the entry
  return b.marker_shorthand
             ? "bones[" + std::to_string(bone) + "].marker"
             : "bones[" + std::to_string(bone) + "].markers[" + std::to_string(k) + "]";
}

const char* axis_name(int j) { return j == 0 ? "x" : (j == 1 ? "y" : "z"); }

// ---- step 1: the skeleton ----------------------------------------------------------------------

// What the binding needs to know of a valid skeleton.
struct SkeletonFacts {
  std::unordered_map<std::string, uint32_t> bone_index;
  std::vector<std::string> bone_names;
  std::vector<uint32_t> topo;            // parent before child
  std::vector<glm::dmat3> model_linear;  // rest model transforms (double, stored as float)
  std::vector<glm::dvec3> model_t;
};

// Names, parents and rest poses, then the parent-before-child order (a bone never reached is on
// a cycle), then the rest model transforms. Reports with source "skeleton"; the first problem
// ends the walk (a skeleton is not a file a person edits).
SkeletonFacts check_skeleton(const romface_skeleton_desc& skeleton, const Reporter& reporter) {
  const size_t n = skeleton.bone_count;
  if (n == 0 || n > 65535 || !skeleton.bone_names || !skeleton.parents || !skeleton.rest_pose)
    reporter.fail(ROMFACE_ERROR_INVALID_SKELETON, "",
                  string_printf("the skeleton needs 1 to 65535 bones with names, parents and rest "
                                "poses (bone_count is %zu)",
                                n));
  SkeletonFacts facts;
  facts.bone_names.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const char* name = skeleton.bone_names[i];
    const std::string path = "bones[" + std::to_string(i) + "]";
    if (!name || !*name)
      reporter.fail(ROMFACE_ERROR_INVALID_SKELETON, path, string_printf("bone %zu has no name", i));
    facts.bone_names[i] = name;
    if (!facts.bone_index.emplace(name, uint32_t(i)).second)
      reporter.fail(ROMFACE_ERROR_DUPLICATE_NAME, path,
                    string_printf("bone name \"%s\" is used twice (bones %u and %zu)", name,
                                  facts.bone_index[name], i));
    const int32_t parent = skeleton.parents[i];
    if (parent < -1 || parent >= int32_t(n) || parent == int32_t(i))
      reporter.fail(ROMFACE_ERROR_INVALID_SKELETON, path + ".parent",
                    string_printf("bone \"%s\" has parent index %d, outside [-1, %zu) or itself",
                                  name, parent, n));
    const romface_transform& rest = skeleton.rest_pose[i];
    const float* q = rest.rotation;
    const float qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!finite_transform(rest) || std::fabs(qn - 1.0f) > 1e-3f || rest.scale[0] == 0.0f ||
        rest.scale[1] == 0.0f || rest.scale[2] == 0.0f)
      reporter.fail(ROMFACE_ERROR_INVALID_SKELETON, path + ".rest_pose",
                    string_printf("bone \"%s\" has a rest pose that is not finite, not a unit "
                                  "quaternion or has a zero scale",
                                  name));
  }
  std::vector<uint32_t>& topo = facts.topo;
  topo.reserve(n);
  std::vector<std::vector<uint32_t>> children(n);
  for (size_t i = 0; i < n; ++i)
    if (skeleton.parents[i] < 0) topo.push_back(uint32_t(i));
    else children[size_t(skeleton.parents[i])].push_back(uint32_t(i));
  for (size_t head = 0; head < topo.size(); ++head)
    for (uint32_t c : children[topo[head]]) topo.push_back(c);
  if (topo.size() != n) {
    std::vector<bool> seen(n, false);
    for (uint32_t b : topo) seen[b] = true;
    size_t culprit = 0;
    while (seen[culprit]) ++culprit;
    reporter.fail(ROMFACE_ERROR_INVALID_SKELETON, "bones[" + std::to_string(culprit) + "].parent",
                  "bone \"" + facts.bone_names[culprit] + "\" is on a parent cycle");
  }
  facts.model_linear.resize(n);
  facts.model_t.resize(n);
  for (uint32_t b : topo) {
    const romface_transform& rest = skeleton.rest_pose[b];
    const glm::dvec3 t(double(rest.translation[0]), double(rest.translation[1]),
                       double(rest.translation[2]));
    const int32_t p = skeleton.parents[b];
    if (p < 0) {
      facts.model_linear[b] = linear_of(rest);
      facts.model_t[b] = t;
    } else {
      facts.model_linear[b] = facts.model_linear[size_t(p)] * linear_of(rest);
      facts.model_t[b] = facts.model_linear[size_t(p)] * t + facts.model_t[size_t(p)];
    }
  }
  return facts;
}

// ---- step 2: bind the mapping ------------------------------------------------------------------

// Everything the solver's arrays are made of, before the one allocation.
struct Binding {
  std::vector<std::string> marker_names;  // the profile's, in its order
  std::unordered_map<std::string, uint32_t> marker_index;
  std::vector<DrivenBone> driven;
  std::vector<DriveTerm> terms;
  std::vector<int32_t> driven_of;        // skeleton bone -> index in driven, or -1
  std::vector<int32_t> driven_of_entry;  // mapping entry -> index in driven, or -1 (refused)
  std::vector<RigContact> contacts;
  std::vector<RigAttachment> attachments;
  float attachment_fit_rms = 0.0f;
  // Solver plan (step 4).
  std::vector<uint32_t> needs_model;
  std::vector<uint32_t> order;
  std::vector<SimpleDrive> simple;
  std::vector<uint32_t> active;
};

void index_markers(const romface_profile& profile, Binding& binding) {
  binding.marker_names.resize(profile.marker_count);
  for (uint32_t m = 0; m < profile.marker_count; ++m) {
    binding.marker_names[m] = profile.markers[m].name;
    binding.marker_index.emplace(binding.marker_names[m], m);
  }
}

// Every marker of entry `mb` is in the profile (each unknown one is reported).
bool check_marker_names(const MappingBone& mb, const Binding& binding, const Reporter& reporter) {
  bool known = true;
  for (uint32_t k = 0; k < mb.marker_count; ++k)
    known = reporter.element([&] {
      const char* name = mb.markers[k].name;
      if (binding.marker_index.find(name) == binding.marker_index.end())
        reporter.fail(ROMFACE_ERROR_UNKNOWN_MARKER, marker_path(mb.entry, mb, k),
                      string_printf("marker \"%s\" is not in the profile%s", name,
                                    did_you_mean(name, binding.marker_names).c_str()));
    }) && known;
  return known;
}

// The bone of entry `mb` is in the skeleton.
void check_bone_name(const MappingBone& mb, const SkeletonFacts& facts, const Reporter& reporter) {
  if (facts.bone_index.find(mb.bone) == facts.bone_index.end())
    reporter.fail(ROMFACE_ERROR_UNKNOWN_BONE, "bones[" + std::to_string(mb.entry) + "].bone",
                  string_printf("bone \"%s\" is not in the skeleton%s", mb.bone,
                                did_you_mean(mb.bone, facts.bone_names).c_str()));
}

// The limit-space rest of bone `b` (model: its rest position; local: the offset 0) lies within
// the entry's position limits; the offsets from it.
void bind_limits(const MappingBone& mb, const double rest_value[3], DrivenBone& d,
                 const Reporter& reporter) {
  const std::string path = "bones[" + std::to_string(mb.entry) + "]";
  for (int j = 0; j < 3; ++j) {
    const double lo = double(mb.limit_min[j]), hi = double(mb.limit_max[j]);
    const double tolerance = 1e-6 * (1.0 + std::fabs(rest_value[j]));
    if (rest_value[j] < lo - tolerance || rest_value[j] > hi + tolerance) {
      const bool below = rest_value[j] < lo;
      reporter.fail(ROMFACE_ERROR_REST_OUTSIDE_LIMITS,
                    path + ".limits." + (below ? "min" : "max") + "[" + std::to_string(j) + "]",
                    string_printf("bone \"%s\" rests at %s = %.9g (%s space), outside its limits "
                                  "[%.9g, %.9g]",
                                  mb.bone, axis_name(j), rest_value[j],
                                  mb.limit_space == LIMITS_MODEL ? "model" : "local", lo, hi));
    }
    d.offset_min[j] = float(std::fmin(lo - rest_value[j], 0.0));
    d.offset_max[j] = float(std::fmax(hi - rest_value[j], 0.0));
  }
}

// One term per marker (weights normalised): the per-method lines of every axis and channel.
void bind_terms(const romface_profile& profile, const romface_mapping& mapping,
                const MappingBone& mb, const DrivenBone& d, const glm::dvec3& model_t,
                const double rest_value[3], Binding& binding) {
  const double scale = mapping.scale > 0.0f ? double(mapping.scale) : profile.metres_per_unit;
  double weight_sum = 0.0;
  for (uint32_t k = 0; k < mb.marker_count; ++k) weight_sum += double(mb.markers[k].weight);
  for (uint32_t k = 0; k < mb.marker_count; ++k) {
    DriveTerm t{};
    t.marker = binding.marker_index.find(mb.markers[k].name)->second;  // checked
    t.weight = float(double(mb.markers[k].weight) / weight_sum);
    const ProfileMarker& pm = profile.markers[t.marker];
    for (int slot = 0; slot < kMethodSlots; ++slot) {
      const romface_method method = romface_method(slot + 1);
      for (int j = 0; j < 3; ++j) {
        const SignedRange r = signed_range(pm, d.source[j], double(d.sign[j]));
        const double lo = double(mb.limit_min[j]), hi = double(mb.limit_max[j]);
        // Offset form: the value relative to the bone's rest in limit space. Direct targets
        // are model positions; with local limits they become offsets from the model rest
        // (exact when the parent's rest axes are the model's).
        const double origin = method == ROMFACE_METHOD_DIRECT ? model_t[j] : rest_value[j];
        t.position[slot][j] = make_axis_line(method, r.min, r.rest, r.max, lo, rest_value[j], hi,
                                             scale, double(mapping.offset[j]), origin);
      }
      for (uint32_t c = 0; c < d.rotation_count; ++c) {
        const RotationChannel& ch = mb.rotation[c];
        const SignedRange r = signed_range(pm, d.rotation_source[c], double(d.rotation_sign[c]));
        const double amin = double(d.rotation_min[c]), amax = double(d.rotation_max[c]);
        AxisLine line;
        if (method == ROMFACE_METHOD_ROM_THESIS) {
          line = make_axis_line(method, r.min, r.rest, r.max, amin, 0.0, amax, 1.0, 0.0, 0.0);
        } else {
          line = make_axis_line(ROMFACE_METHOD_ROM, r.min, r.rest, r.max, amin, 0.0, amax, 1.0, 0.0,
                                0.0);
          if (method == ROMFACE_METHOD_DISPLACEMENT) {
            double slope = double(ch.degrees_per_unit) * kPi / 180.0;
            if (slope == 0.0)
              slope =
                  line.slope_above != 0.0f ? double(line.slope_above) : double(line.slope_below);
            line.slope_below = line.slope_above = float(slope);
          }
        }
        t.rotation[slot][c] = line;
      }
    }
    binding.terms.push_back(t);
  }
}

// Mapping entry `i`: its bone in the skeleton, its limits, its rotation channels, then (with a
// profile) its markers and terms. A problem refuses the entry (checking: the next one follows).
void bind_entry(const romface_profile* profile, const romface_mapping& mapping, uint32_t i,
                const romface_skeleton_desc& skeleton, const SkeletonFacts& facts,
                const Reporter& reporter, Binding& binding) {
  const MappingBone& mb = mapping.bones[i];
  const std::string path = "bones[" + std::to_string(mb.entry) + "]";
  const auto found = facts.bone_index.find(mb.bone);
  if (found == facts.bone_index.end()) {
    reporter.element([&] { check_bone_name(mb, facts, reporter); });
    if (profile) check_marker_names(mb, binding, reporter);  // (checking) every unknown name
    reporter.skip();
  }
  const uint32_t b = found->second;
  if (binding.driven_of[b] >= 0)
    reporter.fail(ROMFACE_ERROR_BONE_DRIVEN_TWICE, path + ".bone",
                  string_printf("bone \"%s\" is already driven by an earlier entry", mb.bone));
  DrivenBone d{};
  d.bone = b;
  d.drive = mb.drive;
  d.space = mb.limit_space;
  d.saturation = mb.saturation;
  d.method = mb.method;
  d.soft_knee = mb.soft_knee;
  d.solve_prior = mb.solve_prior;
  d.term_begin = uint32_t(binding.terms.size());
  d.term_count = mb.marker_count;
  const int32_t parent = skeleton.parents[b];
  const glm::dmat3 parent_linear =
      parent < 0 ? glm::dmat3(1.0) : facts.model_linear[size_t(parent)];
  const glm::dmat3 parent_inverse = glm::inverse(parent_linear);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) d.parent_rest_inverse[3 * c + r] = float(parent_inverse[c][r]);
  double rest_value[3];
  for (int j = 0; j < 3; ++j) {
    d.source[j] = mb.axes.source[j];
    d.sign[j] = mb.axes.sign[j];
    d.gain[j] = mb.gain[j];
    d.rest_model_t[j] = float(facts.model_t[b][j]);
    rest_value[j] = mb.limit_space == LIMITS_MODEL ? facts.model_t[b][j] : 0.0;
  }
  bool bound = true;
  if (mb.drive & DRIVE_POSITION)
    bound = reporter.element([&] { bind_limits(mb, rest_value, d, reporter); });
  d.rotation_count = (mb.drive & DRIVE_ROTATION) ? mb.rotation_count : 0;
  for (uint32_t c = 0; c < d.rotation_count; ++c) {
    const RotationChannel& ch = mb.rotation[c];
    for (int k = 0; k < 3; ++k) d.rotation_axis[c][k] = ch.axis[k];
    d.rotation_source[c] = mb.axes.source[ch.driver_axis];
    d.rotation_sign[c] = ch.driver_sign * mb.axes.sign[ch.driver_axis];
    d.rotation_min[c] = float(double(ch.min_degrees) * kPi / 180.0);
    d.rotation_max[c] = float(double(ch.max_degrees) * kPi / 180.0);
  }
  if (profile) bound = check_marker_names(mb, binding, reporter) && bound;
  if (!bound) reporter.skip();  // reported above
  if (profile) bind_terms(*profile, mapping, mb, d, facts.model_t[b], rest_value, binding);
  binding.driven_of[b] = int32_t(binding.driven.size());
  binding.driven_of_entry[i] = int32_t(binding.driven.size());
  binding.driven.push_back(d);
}

// ---- step 3: contact constraints ---------------------------------------------------------------

// A contact moves its bones after the whole skeleton is solved, so nothing below a contact bone
// may depend on its model position: no model-limit bone, no bone of a contact.
void bind_contacts(const romface_mapping& mapping, const romface_skeleton_desc& skeleton,
                   const SkeletonFacts& facts, const Reporter& reporter, Binding& binding) {
  const size_t n = skeleton.bone_count;
  std::vector<uint8_t> model_dependent(n, 0);  // model-limit bones and contact bones
  for (const DrivenBone& d : binding.driven)
    if (d.space == LIMITS_MODEL && (d.drive & DRIVE_POSITION)) model_dependent[d.bone] = 1;
  std::vector<uint32_t> contact_of;  // index in mapping.contacts of each bound contact
  for (uint32_t c = 0; c < mapping.contact_count; ++c) {
    const MappingContact& mc = mapping.contacts[c];
    // The loader checked that both bones are mapping entries; binding them resolved their names
    // (checking: a contact on a refused entry is left out, the entry was reported).
    const int32_t upper = binding.driven_of_entry[mc.upper_entry];
    const int32_t lower = binding.driven_of_entry[mc.lower_entry];
    if (upper < 0 || lower < 0) continue;
    RigContact rc{};
    rc.upper = binding.driven[size_t(upper)].bone;
    rc.lower = binding.driven[size_t(lower)].bone;
    rc.upper_driven = uint32_t(upper);
    rc.lower_driven = uint32_t(lower);
    rc.axis = mc.axis;
    rc.sign = mc.sign;
    rc.gap = mc.gap;
    rc.weight = mc.weight;
    model_dependent[rc.upper] = model_dependent[rc.lower] = 1;
    binding.contacts.push_back(rc);
    contact_of.push_back(c);
  }
  for (size_t k = 0; k < binding.contacts.size(); ++k) {
    const MappingContact& mc = mapping.contacts[contact_of[k]];
    const char* const keys[2] = {"upper", "lower"};
    const uint32_t ends[2] = {binding.contacts[k].upper, binding.contacts[k].lower};
    const char* const names[2] = {mc.upper, mc.lower};
    reporter.element([&] {
      for (int side = 0; side < 2; ++side) {
        for (uint32_t b = 0; b < n; ++b) {
          if (!model_dependent[b] || b == ends[side]) continue;
          bool below = false;
          for (int32_t p = skeleton.parents[b]; p >= 0 && !below; p = skeleton.parents[size_t(p)])
            below = uint32_t(p) == ends[side];
          if (below)
            reporter.fail(ROMFACE_ERROR_INVALID_VALUE,
                          "constraints[" + std::to_string(mc.entry) + "]." + keys[side],
                          string_printf("bone \"%s\" is an ancestor of \"%s\", whose model "
                                        "position depends on it (a contact bone or a bone with "
                                        "model-space limits): a contact bone must not carry "
                                        "such bones",
                                        names[side], facts.bone_names[b].c_str()));
        }
      }
    });
  }
}

// Whether every attachment's names resolve (nothing reported).
bool attachments_bind(const romface_profile* profile, const romface_mapping& mapping,
                      const SkeletonFacts* facts, const Binding& binding) {
  for (uint32_t i = 0; i < mapping.attachment_count; ++i) {
    const MappingAttachment& ma = mapping.attachments[i];
    if (profile && binding.marker_index.find(ma.marker) == binding.marker_index.end()) return false;
    for (uint32_t k = 0; facts && k < ma.weight_count; ++k)
      if (facts->bone_index.find(ma.bones[k]) == facts->bone_index.end()) return false;
  }
  return true;
}

// Whether any bone of the mapping is solved by the whole-face fit (its own or the default method).
bool uses_solve(const romface_mapping& mapping) {
  if (mapping.default_method == ROMFACE_METHOD_SOLVE) return true;
  for (uint32_t i = 0; i < mapping.bone_count; ++i)
    if (mapping.bones[i].method == ROMFACE_METHOD_SOLVE) return true;
  return false;
}

// Step 3b: every attachment's marker in the profile and its weights' bones in the skeleton (each
// unknown name reported, with a suggestion); the resolved indices for the solver. Either may be
// NULL: its names are not checked (and nothing is kept). Creating a rig for a mapping no bone of
// which is solved, an unknown name is not an error: the rig keeps no attachments (the per-bone
// methods do not read them; method solve is then refused by the solver). The checkers report it.
void bind_attachments(const romface_profile* profile, const romface_mapping& mapping,
                      const SkeletonFacts* facts, const Reporter& reporter, Binding& binding) {
  if (!reporter.collecting() && !uses_solve(mapping) &&
      !attachments_bind(profile, mapping, facts, binding))
    return;
  binding.attachment_fit_rms = mapping.attachment_fit_rms;
  for (uint32_t i = 0; i < mapping.attachment_count; ++i) {
    const MappingAttachment& ma = mapping.attachments[i];
    const std::string path = "attachments.markers[" + std::to_string(ma.entry) + "]";
    RigAttachment ra{};
    bool known = reporter.element([&] {
      if (!profile) return;
      const auto m = binding.marker_index.find(ma.marker);
      if (m == binding.marker_index.end())
        reporter.fail(ROMFACE_ERROR_UNKNOWN_MARKER, path + ".marker",
                      string_printf("marker \"%s\" is not in the profile%s", ma.marker,
                                    did_you_mean(ma.marker, binding.marker_names).c_str()));
      ra.marker = m->second;
    });
    for (uint32_t k = 0; k < ma.weight_count; ++k)
      known = reporter.element([&] {
        if (!facts) return;
        const auto b = facts->bone_index.find(ma.bones[k]);
        if (b == facts->bone_index.end())
          reporter.fail(ROMFACE_ERROR_UNKNOWN_BONE, path + ".weights." + ma.bones[k],
                        string_printf("bone \"%s\" (a skin weight of marker \"%s\") is not in "
                                      "the skeleton%s",
                                      ma.bones[k], ma.marker,
                                      did_you_mean(ma.bones[k], facts->bone_names).c_str()));
        ra.bones[k] = b->second;
        ra.weights[k] = ma.weights[k];
      }) && known;
    if (!known || !profile || !facts) continue;
    std::copy(ma.rest, ma.rest + 3, ra.rest);
    ra.weight_count = ma.weight_count;
    ra.distance = ma.distance;
    binding.attachments.push_back(ra);
  }
}

// ---- step 4: which bones the solver visits, parent before child --------------------------------

void plan_solve(const romface_profile& profile, const romface_skeleton_desc& skeleton,
                const SkeletonFacts& facts, Binding& binding) {
  const size_t n = skeleton.bone_count;
  std::vector<uint32_t>& needs_model = binding.needs_model;
  needs_model.assign(n, 0);
  for (const DrivenBone& d : binding.driven) {
    if (d.space != LIMITS_MODEL || !(d.drive & DRIVE_POSITION)) continue;
    for (int32_t p = skeleton.parents[d.bone]; p >= 0; p = skeleton.parents[size_t(p)])
      needs_model[size_t(p)] = 1;
  }
  // Contacts compare model positions: contact bones and their ancestors keep their model
  // transform (which also keeps them off the tight loop).
  for (const RigContact& rc : binding.contacts)
    for (const uint32_t end : {rc.upper, rc.lower})
      for (int32_t b = int32_t(end); b >= 0; b = skeleton.parents[size_t(b)])
        needs_model[size_t(b)] = 1;
  for (uint32_t b : facts.topo) {
    if (binding.driven_of[b] < 0) {
      if (needs_model[b]) binding.order.push_back(b);
      continue;
    }
    const DrivenBone& d = binding.driven[size_t(binding.driven_of[b])];
    if (d.drive == DRIVE_POSITION && d.space == LIMITS_LOCAL && d.saturation == SATURATION_HARD &&
        d.term_count == 1 && !needs_model[b]) {
      SimpleDrive sd{};
      sd.bone = b;
      sd.driven = uint32_t(binding.driven_of[b]);
      const DriveTerm& t = binding.terms[d.term_begin];
      sd.marker = t.marker;
      for (int j = 0; j < 3; ++j) {
        sd.source[j] = d.source[j];
        sd.sign[j] = d.sign[j];
        sd.gain[j] = d.gain[j];
        sd.offset_min[j] = d.offset_min[j];
        sd.offset_max[j] = d.offset_max[j];
      }
      std::memcpy(sd.position, t.position, sizeof sd.position);
      binding.simple.push_back(sd);
    } else {
      binding.order.push_back(b);
    }
  }
  // Markers whose hold/ease state the solver keeps: the driving ones. (Stabilisation and jaw
  // removal read the raw frame; a marker that drives nothing needs no dropout state.)
  std::vector<uint8_t> used(profile.marker_count, 0);
  for (const DriveTerm& t : binding.terms) used[t.marker] = 1;
  for (uint32_t m = 0; m < profile.marker_count; ++m)
    if (used[m]) binding.active.push_back(m);
}

// Steps 1 to 3 over whatever is given: without a skeleton only the marker names are checked,
// without a profile everything but them.
void bind(const romface_profile* profile, const romface_mapping& mapping,
          const romface_skeleton_desc* skeleton, const Reporter& reporter, SkeletonFacts& facts,
          Binding& binding) {
  if (profile) index_markers(*profile, binding);
  binding.driven_of_entry.assign(mapping.bone_count, -1);
  if (!skeleton) {
    for (uint32_t i = 0; i < mapping.bone_count; ++i)
      check_marker_names(mapping.bones[i], binding, reporter);
    bind_attachments(profile, mapping, nullptr, reporter, binding);
    return;
  }
  facts = check_skeleton(*skeleton, reporter.for_source("skeleton"));
  binding.driven_of.assign(skeleton->bone_count, -1);
  for (uint32_t i = 0; i < mapping.bone_count; ++i)
    reporter.element([&] { bind_entry(profile, mapping, i, *skeleton, facts, reporter, binding); });
  bind_contacts(mapping, *skeleton, facts, reporter, binding);
  bind_attachments(profile, mapping, &facts, reporter, binding);
}

// ---- step 5: pack (cannot fail but for memory) -------------------------------------------------

template <typename T>
T* copy_into(char* block, size_t at, const std::vector<T>& from) {
  T* to = reinterpret_cast<T*>(block + at);
  std::copy(from.begin(), from.end(), to);
  return to;
}

template <typename T>
T* copy_into(char* block, size_t at, const T* from, size_t count) {
  T* to = reinterpret_cast<T*>(block + at);
  if (count && from) std::memcpy(to, from, sizeof(T) * count);
  return to;
}

// Over 80 lines on purpose: one layout entry and one copy per array of the rig, side by side so
// that an array added to the rig is visibly laid out, copied and pointed to in one place.
romface_result pack_rig(const romface_profile& profile, const romface_skeleton_desc& skeleton,
                        const SkeletonFacts& facts, const Binding& binding,
                        const romface_rig_desc* desc, const std::string& src, romface_rig** out_rig,
                        romface_error* error) {
  const size_t n = skeleton.bone_count;
  const size_t markers = profile.marker_count;
  Layout layout;
  const size_t at_rig = layout.add<romface_rig>(1);
  const size_t at_bones = layout.add<RigBone>(n);
  const size_t at_rest_poses = layout.add<romface_transform>(n);
  const size_t at_order = layout.add<uint32_t>(binding.order.size());
  const size_t at_driven = layout.add<DrivenBone>(binding.driven.size());
  const size_t at_terms = layout.add<DriveTerm>(binding.terms.size());
  const size_t at_simple = layout.add<SimpleDrive>(binding.simple.size());
  const size_t at_active = layout.add<uint32_t>(binding.active.size());
  const size_t at_contacts = layout.add<RigContact>(binding.contacts.size());
  const size_t at_attachments = layout.add<RigAttachment>(binding.attachments.size());
  const size_t at_marker_names = layout.add<const char*>(markers);
  const size_t at_marker_rest = layout.add<float>(3 * markers);
  const size_t at_marker_min = layout.add<float>(3 * markers);
  const size_t at_marker_max = layout.add<float>(3 * markers);
  const size_t at_stable = layout.add<uint32_t>(profile.stable_count);
  const size_t at_stable_ref = layout.add<double>(3 * size_t(profile.stable_count));
  const size_t at_jaw = layout.add<uint32_t>(profile.jaw_count);
  const size_t at_jaw_ref = layout.add<double>(3 * size_t(profile.jaw_count));
  const size_t at_children = layout.add<uint32_t>(profile.child_count);
  const size_t at_child_w = layout.add<float>(profile.child_count);
  size_t name_bytes = 0;
  for (const std::string& s : facts.bone_names) name_bytes += s.size() + 1;
  for (const std::string& s : binding.marker_names) name_bytes += s.size() + 1;
  const size_t at_names = layout.add<char>(name_bytes);

  const Allocator allocator = resolve_allocator(desc ? &desc->allocator : nullptr);
  char* block = static_cast<char*>(allocator.alloc(layout.size(), 64));
  if (!block)
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, src, "", 0, 0,
                "could not allocate %zu bytes for the rig", layout.size());
  std::memset(block, 0, layout.size());
  romface_rig* rig = new (block + at_rig) romface_rig{};
  rig->allocator = allocator;
  rig->memory_size = layout.size();
  char* names = block + at_names;
  RigBone* bones = reinterpret_cast<RigBone*>(block + at_bones);
  rig->rest_poses = copy_into(block, at_rest_poses, skeleton.rest_pose, n);
  for (size_t i = 0; i < n; ++i) {
    RigBone& rb = bones[i];
    rb.name = copy_string(names, facts.bone_names[i]);
    names += facts.bone_names[i].size() + 1;
    rb.parent = skeleton.parents[i];
    rb.driven = binding.driven_of[i];
    rb.needs_model = binding.needs_model[i];
    rb.rest = skeleton.rest_pose[i];
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r)
        rb.rest_model_linear[3 * c + r] = float(facts.model_linear[i][c][r]);
    for (int k = 0; k < 3; ++k) rb.rest_model_t[k] = float(facts.model_t[i][k]);
  }
  const char** mnames = reinterpret_cast<const char**>(block + at_marker_names);
  float* mrest = reinterpret_cast<float*>(block + at_marker_rest);
  float* mmin = reinterpret_cast<float*>(block + at_marker_min);
  float* mmax = reinterpret_cast<float*>(block + at_marker_max);
  for (uint32_t m = 0; m < profile.marker_count; ++m) {
    mnames[m] = copy_string(names, binding.marker_names[m]);
    names += binding.marker_names[m].size() + 1;
    for (int k = 0; k < 3; ++k) {
      mrest[3 * m + k] = profile.markers[m].rest[k];
      mmin[3 * m + k] = profile.markers[m].min[k];
      mmax[3 * m + k] = profile.markers[m].max[k];
    }
  }
  PrepareSpec& prep = rig->prepare;
  prep = prepare_spec_of(profile);
  prep.stable_markers = copy_into(block, at_stable, profile.stable_markers, profile.stable_count);
  prep.stable_reference =
      copy_into(block, at_stable_ref, profile.stable_reference, 3 * size_t(profile.stable_count));
  prep.jaw_markers = copy_into(block, at_jaw, profile.jaw_markers, profile.jaw_count);
  prep.jaw_reference =
      copy_into(block, at_jaw_ref, profile.jaw_reference, 3 * size_t(profile.jaw_count));
  prep.child_markers = copy_into(block, at_children, profile.child_markers, profile.child_count);
  prep.child_weights = copy_into(block, at_child_w, profile.child_weights, profile.child_count);

  rig->marker_count = profile.marker_count;
  rig->marker_names = mnames;
  rig->marker_rest = mrest;
  rig->marker_min = mmin;
  rig->marker_max = mmax;
  rig->bone_count = uint32_t(n);
  rig->bones = bones;
  rig->order = copy_into(block, at_order, binding.order);
  rig->order_count = uint32_t(binding.order.size());
  rig->driven_count = uint32_t(binding.driven.size());
  rig->driven = copy_into(block, at_driven, binding.driven);
  rig->terms = copy_into(block, at_terms, binding.terms);
  rig->simple_count = uint32_t(binding.simple.size());
  rig->simple = copy_into(block, at_simple, binding.simple);
  rig->contact_count = uint32_t(binding.contacts.size());
  rig->contacts = copy_into(block, at_contacts, binding.contacts);
  rig->attachment_count = uint32_t(binding.attachments.size());
  rig->attachments = copy_into(block, at_attachments, binding.attachments);
  rig->attachment_fit_rms = binding.attachment_fit_rms;
  rig->active_marker_count = uint32_t(binding.active.size());
  rig->active_markers = copy_into(block, at_active, binding.active);
  *out_rig = rig;
  succeed(error);
  return ROMFACE_OK;
}

// Validate (steps 1-3, the first problem stops), plan, then the one allocation.
romface_result create_rig(const romface_profile& profile, const romface_mapping& mapping,
                          const romface_skeleton_desc& skeleton, const romface_rig_desc* desc,
                          romface_rig** out_rig, romface_error* error) {
  const std::string src = mapping.source_name ? mapping.source_name : "<mapping>";
  const Reporter reporter = Reporter::stop_at_first(error, src);
  SkeletonFacts facts;
  Binding binding;
  bind(&profile, mapping, &skeleton, reporter, facts, binding);
  plan_solve(profile, skeleton, facts, binding);
  const romface_result packed =
      pack_rig(profile, skeleton, facts, binding, desc, src, out_rig, error);
  if (packed != ROMFACE_OK) return packed;
  romface_rig* rig = *out_rig;
  for (int j = 0; j < 3; ++j) {
    rig->model_source[j] = mapping.axes.source[j];
    rig->model_sign[j] = mapping.axes.sign[j];
  }
  rig->metres_per_unit = profile.metres_per_unit;
  rig->model_scale = mapping.scale > 0.0f ? mapping.scale : float(profile.metres_per_unit);
  rig->default_method = mapping.default_method;
  rig->solve_prior = mapping.solve_prior;
  rig->solve_robust_scale = mapping.solve_robust_scale;
  rig->solve_iterations = mapping.solve_iterations;
  return ROMFACE_OK;
}

}  // namespace

void check_binding(const romface_profile* profile, const romface_mapping& mapping,
                   const romface_skeleton_desc* skeleton, const Reporter& reporter,
                   const romface_mapping* refused) {
  SkeletonFacts facts;
  Binding binding;
  const bool bound =
      reporter.element([&] { bind(profile, mapping, skeleton, reporter, facts, binding); });
  if (!refused || !bound) return;  // not bound: the skeleton was refused, that ends the checks
  for (uint32_t i = 0; i < refused->bone_count; ++i) {
    const MappingBone& mb = refused->bones[i];
    if (skeleton && mb.bone[0] != '\0')
      reporter.element([&] { check_bone_name(mb, facts, reporter); });
    if (profile) check_marker_names(mb, binding, reporter);
  }
}

}  // namespace romface

using romface::fail;

extern "C" romface_result romface_rig_create(const romface_profile* profile,
                                             const romface_mapping* mapping,
                                             const romface_skeleton_desc* skeleton,
                                             const romface_rig_desc* desc, romface_rig** out_rig,
                                             romface_error* error) {
  if (out_rig) *out_rig = nullptr;
  if (!profile || !mapping || !skeleton || !out_rig)
    return fail(error, ROMFACE_ERROR_INVALID_ARGUMENT, "romface_rig_create", "", 0, 0,
                "profile, mapping, skeleton and out_rig must not be NULL");
  try {
    return romface::create_rig(*profile, *mapping, *skeleton, desc, out_rig, error);
  } catch (const romface::LoadFailure& failure) {
    return failure.code;  // the error is filled
  } catch (const std::bad_alloc&) {
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, "romface_rig_create", "", 0, 0,
                "out of memory while binding the rig");
  } catch (...) {
    return fail(error, ROMFACE_ERROR_INVALID_ARGUMENT, "romface_rig_create", "", 0, 0,
                "unexpected internal error while binding the rig");
  }
}

extern "C" romface_result romface_rig_check(const romface_profile* profile,
                                            const romface_mapping* mapping,
                                            const romface_skeleton_desc* skeleton,
                                            romface_problem_fn fn, void* user) {
  if (!profile || !mapping || !skeleton) return ROMFACE_ERROR_INVALID_ARGUMENT;
  const std::string src = mapping->source_name ? mapping->source_name : "<mapping>";
  const romface::Reporter reporter = romface::Reporter::collect(fn, user, src);
  try {
    return reporter.check(
        [&] { romface::check_binding(profile, *mapping, skeleton, reporter, nullptr); });
  } catch (const std::bad_alloc&) {
    return ROMFACE_ERROR_OUT_OF_MEMORY;
  } catch (...) {
    return ROMFACE_ERROR_INVALID_ARGUMENT;
  }
}

extern "C" void romface_rig_destroy(romface_rig* rig) {
  if (!rig) return;
  const romface::Allocator allocator = rig->allocator;
  rig->~romface_rig();
  allocator.free(rig);
}

extern "C" size_t romface_rig_marker_count(const romface_rig* rig) {
  return rig ? rig->marker_count : 0;
}
extern "C" const char* romface_rig_marker_name(const romface_rig* rig, size_t index) {
  return (rig && index < rig->marker_count) ? rig->marker_names[index] : nullptr;
}
extern "C" int32_t romface_rig_marker_index(const romface_rig* rig, const char* name) {
  if (!rig || !name) return -1;
  for (uint32_t m = 0; m < rig->marker_count; ++m)
    if (std::strcmp(rig->marker_names[m], name) == 0) return int32_t(m);
  return -1;
}
extern "C" size_t romface_rig_bone_count(const romface_rig* rig) {
  return rig ? rig->bone_count : 0;
}
extern "C" const char* romface_rig_bone_name(const romface_rig* rig, size_t index) {
  return (rig && index < rig->bone_count) ? rig->bones[index].name : nullptr;
}
extern "C" int32_t romface_rig_bone_index(const romface_rig* rig, const char* name) {
  if (!rig || !name) return -1;
  for (uint32_t b = 0; b < rig->bone_count; ++b)
    if (std::strcmp(rig->bones[b].name, name) == 0) return int32_t(b);
  return -1;
}
extern "C" int32_t romface_rig_bone_parent(const romface_rig* rig, size_t index) {
  return (rig && index < rig->bone_count) ? rig->bones[index].parent : -1;
}
extern "C" int romface_rig_bone_is_driven(const romface_rig* rig, size_t index) {
  return (rig && index < rig->bone_count && rig->bones[index].driven >= 0) ? 1 : 0;
}
extern "C" size_t romface_rig_memory_size(const romface_rig* rig) {
  return rig ? rig->memory_size : 0;
}
