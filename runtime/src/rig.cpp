// Rig creation: name binding with suggestions, skeleton validation, rest model transforms and the
// per-axis lines of every method, packed into one allocation.
#include "rig.h"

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

std::string marker_path(size_t bone, const MappingBone& b, size_t k) {
  return b.marker_shorthand ? "bones[" + std::to_string(bone) + "].marker"
                            : "bones[" + std::to_string(bone) + "].markers[" + std::to_string(k) + "]";
}

const char* axis_name(int j) { return j == 0 ? "x" : (j == 1 ? "y" : "z"); }

romface_result create_rig(const romface_profile& profile, const romface_mapping& mapping,
                          const romface_skeleton_desc& skeleton, const romface_rig_desc* desc,
                          romface_rig** out_rig, romface_error* error) {
  const std::string src = mapping.source_name ? mapping.source_name : "<mapping>";
  const size_t n = skeleton.bone_count;
  // ---- skeleton ----
  if (n == 0 || n > 65535 || !skeleton.bone_names || !skeleton.parents || !skeleton.rest_pose)
    return fail(error, ROMFACE_ERROR_INVALID_SKELETON, "skeleton", "", 0, 0,
                "the skeleton needs 1 to 65535 bones with names, parents and rest poses "
                "(bone_count is %zu)", n);
  std::unordered_map<std::string, uint32_t> bone_index;
  std::vector<std::string> bone_names(n);
  for (size_t i = 0; i < n; ++i) {
    const char* name = skeleton.bone_names[i];
    if (!name || !*name)
      return fail(error, ROMFACE_ERROR_INVALID_SKELETON, "skeleton",
                  "bones[" + std::to_string(i) + "]", 0, 0, "bone %zu has no name", i);
    bone_names[i] = name;
    if (!bone_index.emplace(name, uint32_t(i)).second)
      return fail(error, ROMFACE_ERROR_DUPLICATE_NAME, "skeleton",
                  "bones[" + std::to_string(i) + "]", 0, 0,
                  "bone name \"%s\" is used twice (bones %u and %zu)", name, bone_index[name], i);
    const int32_t parent = skeleton.parents[i];
    if (parent < -1 || parent >= int32_t(n) || parent == int32_t(i))
      return fail(error, ROMFACE_ERROR_INVALID_SKELETON, "skeleton",
                  "bones[" + std::to_string(i) + "].parent", 0, 0,
                  "bone \"%s\" has parent index %d, outside [-1, %zu) or itself", name, parent, n);
    const romface_transform& rest = skeleton.rest_pose[i];
    const float* q = rest.rotation;
    const float qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!finite_transform(rest) || std::fabs(qn - 1.0f) > 1e-3f || rest.scale[0] == 0.0f ||
        rest.scale[1] == 0.0f || rest.scale[2] == 0.0f)
      return fail(error, ROMFACE_ERROR_INVALID_SKELETON, "skeleton",
                  "bones[" + std::to_string(i) + "].rest_pose", 0, 0,
                  "bone \"%s\" has a rest pose that is not finite, not a unit quaternion or has "
                  "a zero scale", name);
  }
  // Parent-before-child order; a bone never reached is on a cycle.
  std::vector<uint32_t> topo;
  topo.reserve(n);
  {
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
      return fail(error, ROMFACE_ERROR_INVALID_SKELETON, "skeleton",
                  "bones[" + std::to_string(culprit) + "].parent", 0, 0,
                  "bone \"%s\" is on a parent cycle", bone_names[culprit].c_str());
    }
  }
  // Rest model transforms (double, then stored as float).
  std::vector<glm::dmat3> model_linear(n);
  std::vector<glm::dvec3> model_t(n);
  for (uint32_t b : topo) {
    const romface_transform& rest = skeleton.rest_pose[b];
    const glm::dvec3 t(double(rest.translation[0]), double(rest.translation[1]),
                       double(rest.translation[2]));
    const int32_t p = skeleton.parents[b];
    if (p < 0) {
      model_linear[b] = linear_of(rest);
      model_t[b] = t;
    } else {
      model_linear[b] = model_linear[size_t(p)] * linear_of(rest);
      model_t[b] = model_linear[size_t(p)] * t + model_t[size_t(p)];
    }
  }

  // ---- profile pieces the rig keeps ----
  // (At most kMaxFitPoints stable and jaw markers: the profile loader's rule.)
  std::unordered_map<std::string, uint32_t> marker_index;
  std::vector<std::string> marker_names(profile.marker_count);
  for (uint32_t m = 0; m < profile.marker_count; ++m) {
    marker_names[m] = profile.markers[m].name;
    marker_index.emplace(marker_names[m], m);
  }
  const double scale =
      mapping.scale > 0.0f ? double(mapping.scale) : profile.metres_per_unit;

  // ---- bind the mapping ----
  std::vector<DrivenBone> driven;
  std::vector<DriveTerm> terms;
  std::vector<int32_t> driven_of(n, -1);
  for (uint32_t i = 0; i < mapping.bone_count; ++i) {
    const MappingBone& mb = mapping.bones[i];
    const std::string path = "bones[" + std::to_string(i) + "]";
    const auto found = bone_index.find(mb.bone);
    if (found == bone_index.end())
      return fail(error, ROMFACE_ERROR_UNKNOWN_BONE, src, path + ".bone", 0, 0,
                  "bone \"%s\" is not in the skeleton%s", mb.bone,
                  did_you_mean(mb.bone, bone_names).c_str());
    const uint32_t b = found->second;
    if (driven_of[b] >= 0)
      return fail(error, ROMFACE_ERROR_BONE_DRIVEN_TWICE, src, path + ".bone", 0, 0,
                  "bone \"%s\" is already driven by an earlier entry", mb.bone);
    DrivenBone d{};
    d.bone = b;
    d.drive = mb.drive;
    d.space = mb.limit_space;
    d.saturation = mb.saturation;
    d.method = mb.method;
    d.soft_knee = mb.soft_knee;
    d.term_begin = uint32_t(terms.size());
    d.term_count = mb.marker_count;
    const int32_t parent = skeleton.parents[b];
    const glm::dmat3 parent_linear = parent < 0 ? glm::dmat3(1.0) : model_linear[size_t(parent)];
    const glm::dmat3 parent_inverse = glm::inverse(parent_linear);
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) d.parent_rest_inverse[3 * c + r] = float(parent_inverse[c][r]);
    double rest_value[3];
    for (int j = 0; j < 3; ++j) {
      d.source[j] = mb.axes.source[j];
      d.sign[j] = mb.axes.sign[j];
      d.gain[j] = mb.gain[j];
      d.rest_model_t[j] = float(model_t[b][j]);
      rest_value[j] = mb.limit_space == LIMITS_MODEL ? model_t[b][j] : 0.0;
    }
    if (mb.drive & DRIVE_POSITION) {
      for (int j = 0; j < 3; ++j) {
        const double lo = double(mb.limit_min[j]), hi = double(mb.limit_max[j]);
        const double tolerance = 1e-6 * (1.0 + std::fabs(rest_value[j]));
        if (rest_value[j] < lo - tolerance || rest_value[j] > hi + tolerance) {
          const bool below = rest_value[j] < lo;
          return fail(error, ROMFACE_ERROR_REST_OUTSIDE_LIMITS, src,
                      path + ".limits." + (below ? "min" : "max") + "[" + std::to_string(j) + "]",
                      0, 0,
                      "bone \"%s\" rests at %s = %.9g (%s space), outside its limits [%.9g, %.9g]",
                      mb.bone, axis_name(j), rest_value[j],
                      mb.limit_space == LIMITS_MODEL ? "model" : "local", lo, hi);
        }
        d.offset_min[j] = float(std::fmin(lo - rest_value[j], 0.0));
        d.offset_max[j] = float(std::fmax(hi - rest_value[j], 0.0));
      }
    }
    d.rotation_count = (mb.drive & DRIVE_ROTATION) ? mb.rotation_count : 0;
    for (uint32_t c = 0; c < d.rotation_count; ++c) {
      const RotationChannel& ch = mb.rotation[c];
      for (int k = 0; k < 3; ++k) d.rotation_axis[c][k] = ch.axis[k];
      d.rotation_source[c] = mb.axes.source[ch.driver_axis];
      d.rotation_sign[c] = ch.driver_sign * mb.axes.sign[ch.driver_axis];
      d.rotation_min[c] = float(double(ch.min_degrees) * kPi / 180.0);
      d.rotation_max[c] = float(double(ch.max_degrees) * kPi / 180.0);
    }
    // Terms: one per marker, weights normalised.
    double weight_sum = 0.0;
    for (uint32_t k = 0; k < mb.marker_count; ++k) weight_sum += double(mb.markers[k].weight);
    for (uint32_t k = 0; k < mb.marker_count; ++k) {
      const auto m = marker_index.find(mb.markers[k].name);
      if (m == marker_index.end())
        return fail(error, ROMFACE_ERROR_UNKNOWN_MARKER, src, marker_path(i, mb, k), 0, 0,
                    "marker \"%s\" is not in the profile%s", mb.markers[k].name,
                    did_you_mean(mb.markers[k].name, marker_names).c_str());
      DriveTerm t{};
      t.marker = m->second;
      t.weight = float(double(mb.markers[k].weight) / weight_sum);
      const ProfileMarker& pm = profile.markers[m->second];
      for (int slot = 0; slot < kMethodSlots; ++slot) {
        const romface_method method = romface_method(slot + 1);
        for (int j = 0; j < 3; ++j) {
          const SignedRange r = signed_range(pm, d.source[j], double(d.sign[j]));
          const double lo = double(mb.limit_min[j]), hi = double(mb.limit_max[j]);
          // Offset form: the value relative to the bone's rest in limit space. Direct targets
          // are model positions; with local limits they become offsets from the model rest
          // (exact when the parent's rest axes are the model's).
          const double origin = method == ROMFACE_METHOD_DIRECT ? model_t[b][j] : rest_value[j];
          const AxisLine line = make_axis_line(method, r.min, r.rest, r.max, lo, rest_value[j],
                                               hi, scale, double(mapping.offset[j]), origin);
          t.position[slot][j] = line;
        }
        for (uint32_t c = 0; c < d.rotation_count; ++c) {
          const RotationChannel& ch = mb.rotation[c];
          const SignedRange r = signed_range(pm, d.rotation_source[c], double(d.rotation_sign[c]));
          const double amin = double(d.rotation_min[c]), amax = double(d.rotation_max[c]);
          AxisLine line;
          if (method == ROMFACE_METHOD_ROM_THESIS) {
            line = make_axis_line(method, r.min, r.rest, r.max, amin, 0.0, amax, 1.0, 0.0, 0.0);
          } else {
            line = make_axis_line(ROMFACE_METHOD_ROM, r.min, r.rest, r.max, amin, 0.0, amax, 1.0,
                                    0.0, 0.0);
            if (method == ROMFACE_METHOD_DISPLACEMENT) {
              double slope = double(ch.degrees_per_unit) * kPi / 180.0;
              if (slope == 0.0) slope = line.slope_above != 0.0f ? double(line.slope_above)
                                                                 : double(line.slope_below);
              line.slope_below = line.slope_above = float(slope);
            }
          }
          t.rotation[slot][c] = line;
        }
      }
      terms.push_back(t);
    }
    driven_of[b] = int32_t(driven.size());
    driven.push_back(d);
  }

  // ---- contact constraints ----
  // A contact moves its bones after the whole skeleton is solved, so nothing below a contact
  // bone may depend on its model position: no model-limit bone, no bone of a contact.
  std::vector<RigContact> contacts;
  std::vector<uint8_t> model_dependent(n, 0);  // model-limit bones and contact bones
  for (const DrivenBone& d : driven)
    if (d.space == LIMITS_MODEL && (d.drive & DRIVE_POSITION)) model_dependent[d.bone] = 1;
  for (uint32_t c = 0; c < mapping.contact_count; ++c) {
    const MappingContact& mc = mapping.contacts[c];
    RigContact rc{};
    // The loader checked that both bones are mapping entries; binding them resolved their names.
    rc.upper = driven[mc.upper_entry].bone;
    rc.lower = driven[mc.lower_entry].bone;
    rc.upper_driven = mc.upper_entry;
    rc.lower_driven = mc.lower_entry;
    rc.axis = mc.axis;
    rc.sign = mc.sign;
    rc.gap = mc.gap;
    rc.weight = mc.weight;
    model_dependent[rc.upper] = model_dependent[rc.lower] = 1;
    contacts.push_back(rc);
  }
  for (uint32_t c = 0; c < mapping.contact_count; ++c) {
    const MappingContact& mc = mapping.contacts[c];
    const char* const keys[2] = {"upper", "lower"};
    const uint32_t ends[2] = {contacts[c].upper, contacts[c].lower};
    const char* const names[2] = {mc.upper, mc.lower};
    for (int side = 0; side < 2; ++side) {
      for (uint32_t b = 0; b < n; ++b) {
        if (!model_dependent[b] || b == ends[side]) continue;
        bool below = false;
        for (int32_t p = skeleton.parents[b]; p >= 0 && !below; p = skeleton.parents[size_t(p)])
          below = uint32_t(p) == ends[side];
        if (below)
          return fail(error, ROMFACE_ERROR_INVALID_VALUE, src,
                      "constraints[" + std::to_string(c) + "]." + keys[side], 0, 0,
                      "bone \"%s\" is an ancestor of \"%s\", whose model position depends on it "
                      "(a contact bone or a bone with model-space limits): a contact bone must "
                      "not carry such bones",
                      names[side], bone_names[b].c_str());
      }
    }
  }

  // ---- which bones the solver visits, parent before child ----
  std::vector<uint32_t> needs_model(n, 0);
  for (const DrivenBone& d : driven) {
    if (d.space != LIMITS_MODEL || !(d.drive & DRIVE_POSITION)) continue;
    for (int32_t p = skeleton.parents[d.bone]; p >= 0; p = skeleton.parents[size_t(p)])
      needs_model[size_t(p)] = 1;
  }
  // Contacts compare model positions: contact bones and their ancestors keep their model
  // transform (which also keeps them off the tight loop).
  for (const RigContact& rc : contacts)
    for (const uint32_t end : {rc.upper, rc.lower})
      for (int32_t b = int32_t(end); b >= 0; b = skeleton.parents[size_t(b)])
        needs_model[size_t(b)] = 1;
  std::vector<uint32_t> order;
  std::vector<SimpleDrive> simple;
  for (uint32_t b : topo) {
    if (driven_of[b] < 0) {
      if (needs_model[b]) order.push_back(b);
      continue;
    }
    const DrivenBone& d = driven[size_t(driven_of[b])];
    if (d.drive == DRIVE_POSITION && d.space == LIMITS_LOCAL &&
        d.saturation == SATURATION_HARD && d.term_count == 1 && !needs_model[b]) {
      SimpleDrive sd{};
      sd.bone = b;
      sd.driven = uint32_t(driven_of[b]);
      const DriveTerm& t = terms[d.term_begin];
      sd.marker = t.marker;
      for (int j = 0; j < 3; ++j) {
        sd.source[j] = d.source[j];
        sd.sign[j] = d.sign[j];
        sd.gain[j] = d.gain[j];
        sd.offset_min[j] = d.offset_min[j];
        sd.offset_max[j] = d.offset_max[j];
      }
      std::memcpy(sd.position, t.position, sizeof sd.position);
      simple.push_back(sd);
    } else {
      order.push_back(b);
    }
  }
  // Markers whose hold/ease state the solver keeps: the driving ones. (Stabilisation and jaw
  // removal read the raw frame; a marker that drives nothing needs no dropout state.)
  std::vector<uint8_t> used(profile.marker_count, 0);
  for (const DriveTerm& t : terms) used[t.marker] = 1;
  std::vector<uint32_t> active;
  for (uint32_t m = 0; m < profile.marker_count; ++m)
    if (used[m]) active.push_back(m);

  // ---- pack ----
  Layout layout;
  const size_t at_rig = layout.add<romface_rig>(1);
  const size_t at_bones = layout.add<RigBone>(n);
  const size_t at_rest_poses = layout.add<romface_transform>(n);
  const size_t at_order = layout.add<uint32_t>(order.size());
  const size_t at_driven = layout.add<DrivenBone>(driven.size());
  const size_t at_terms = layout.add<DriveTerm>(terms.size());
  const size_t at_simple = layout.add<SimpleDrive>(simple.size());
  const size_t at_active = layout.add<uint32_t>(active.size());
  const size_t at_contacts = layout.add<RigContact>(contacts.size());
  const size_t at_marker_names = layout.add<const char*>(profile.marker_count);
  const size_t at_marker_rest = layout.add<float>(3 * size_t(profile.marker_count));
  const size_t at_marker_min = layout.add<float>(3 * size_t(profile.marker_count));
  const size_t at_marker_max = layout.add<float>(3 * size_t(profile.marker_count));
  const size_t at_stable = layout.add<uint32_t>(profile.stable_count);
  const size_t at_stable_ref = layout.add<double>(3 * size_t(profile.stable_count));
  const size_t at_jaw = layout.add<uint32_t>(profile.jaw_count);
  const size_t at_jaw_ref = layout.add<double>(3 * size_t(profile.jaw_count));
  const size_t at_children = layout.add<uint32_t>(profile.child_count);
  const size_t at_child_w = layout.add<float>(profile.child_count);
  size_t name_bytes = 0;
  for (const std::string& s : bone_names) name_bytes += s.size() + 1;
  for (const std::string& s : marker_names) name_bytes += s.size() + 1;
  const size_t at_names = layout.add<char>(name_bytes);

  const Allocator allocator = resolve_allocator(desc ? &desc->allocator : nullptr);
  char* block = static_cast<char*>(allocator.alloc(layout.size(), 64));
  if (!block) return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, src, "", 0, 0,
                          "could not allocate %zu bytes for the rig", layout.size());
  std::memset(block, 0, layout.size());
  romface_rig* rig = new (block + at_rig) romface_rig{};
  rig->allocator = allocator;
  rig->memory_size = layout.size();
  char* names = block + at_names;
  RigBone* bones = reinterpret_cast<RigBone*>(block + at_bones);
  romface_transform* rest_poses = reinterpret_cast<romface_transform*>(block + at_rest_poses);
  std::memcpy(rest_poses, skeleton.rest_pose, sizeof(romface_transform) * n);
  for (size_t i = 0; i < n; ++i) {
    RigBone& rb = bones[i];
    rb.name = copy_string(names, bone_names[i]);
    names += bone_names[i].size() + 1;
    rb.parent = skeleton.parents[i];
    rb.driven = driven_of[i];
    rb.needs_model = needs_model[i];
    rb.rest = skeleton.rest_pose[i];
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) rb.rest_model_linear[3 * c + r] = float(model_linear[i][c][r]);
    for (int k = 0; k < 3; ++k) rb.rest_model_t[k] = float(model_t[i][k]);
  }
  const char** mnames = reinterpret_cast<const char**>(block + at_marker_names);
  float* mrest = reinterpret_cast<float*>(block + at_marker_rest);
  float* mmin = reinterpret_cast<float*>(block + at_marker_min);
  float* mmax = reinterpret_cast<float*>(block + at_marker_max);
  for (uint32_t m = 0; m < profile.marker_count; ++m) {
    mnames[m] = copy_string(names, marker_names[m]);
    names += marker_names[m].size() + 1;
    for (int k = 0; k < 3; ++k) {
      mrest[3 * m + k] = profile.markers[m].rest[k];
      mmin[3 * m + k] = profile.markers[m].min[k];
      mmax[3 * m + k] = profile.markers[m].max[k];
    }
  }
  uint32_t* order_out = reinterpret_cast<uint32_t*>(block + at_order);
  std::copy(order.begin(), order.end(), order_out);
  DrivenBone* driven_out = reinterpret_cast<DrivenBone*>(block + at_driven);
  std::copy(driven.begin(), driven.end(), driven_out);
  DriveTerm* terms_out = reinterpret_cast<DriveTerm*>(block + at_terms);
  std::copy(terms.begin(), terms.end(), terms_out);
  SimpleDrive* simple_out = reinterpret_cast<SimpleDrive*>(block + at_simple);
  std::copy(simple.begin(), simple.end(), simple_out);
  uint32_t* active_out = reinterpret_cast<uint32_t*>(block + at_active);
  std::copy(active.begin(), active.end(), active_out);
  RigContact* contacts_out = reinterpret_cast<RigContact*>(block + at_contacts);
  std::copy(contacts.begin(), contacts.end(), contacts_out);

  PrepareSpec& prep = rig->prepare;
  prep = prepare_spec_of(profile);
  auto copy_u32 = [&](size_t at, const uint32_t* from, uint32_t count) {
    uint32_t* to = reinterpret_cast<uint32_t*>(block + at);
    if (count) std::memcpy(to, from, sizeof(uint32_t) * count);
    return to;
  };
  auto copy_f64 = [&](size_t at, const double* from, size_t count) {
    double* to = reinterpret_cast<double*>(block + at);
    if (count) std::memcpy(to, from, sizeof(double) * count);
    return to;
  };
  prep.stable_markers = copy_u32(at_stable, profile.stable_markers, profile.stable_count);
  prep.stable_reference = copy_f64(at_stable_ref, profile.stable_reference, 3 * size_t(profile.stable_count));
  prep.jaw_markers = copy_u32(at_jaw, profile.jaw_markers, profile.jaw_count);
  prep.jaw_reference = copy_f64(at_jaw_ref, profile.jaw_reference, 3 * size_t(profile.jaw_count));
  prep.child_markers = copy_u32(at_children, profile.child_markers, profile.child_count);
  float* child_w = reinterpret_cast<float*>(block + at_child_w);
  if (profile.child_count && profile.child_weights)
    std::memcpy(child_w, profile.child_weights, sizeof(float) * profile.child_count);
  prep.child_weights = child_w;

  rig->marker_count = profile.marker_count;
  rig->marker_names = mnames;
  rig->marker_rest = mrest;
  rig->marker_min = mmin;
  rig->marker_max = mmax;
  rig->bone_count = uint32_t(n);
  rig->bones = bones;
  rig->rest_poses = rest_poses;
  rig->order = order_out;
  rig->order_count = uint32_t(order.size());
  rig->driven_count = uint32_t(driven.size());
  rig->driven = driven_out;
  rig->terms = terms_out;
  rig->simple_count = uint32_t(simple.size());
  rig->simple = simple_out;
  rig->contact_count = uint32_t(contacts.size());
  rig->contacts = contacts_out;
  rig->active_marker_count = uint32_t(active.size());
  rig->active_markers = active_out;
  *out_rig = rig;
  succeed(error);
  return ROMFACE_OK;
}

}  // namespace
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
  } catch (const std::bad_alloc&) {
    return fail(error, ROMFACE_ERROR_OUT_OF_MEMORY, "romface_rig_create", "", 0, 0,
                "out of memory while binding the rig");
  } catch (...) {
    return fail(error, ROMFACE_ERROR_INVALID_ARGUMENT, "romface_rig_create", "", 0, 0,
                "unexpected internal error while binding the rig");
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
