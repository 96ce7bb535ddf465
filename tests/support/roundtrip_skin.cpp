#include "roundtrip_skin.h"

#include "mapping_attach.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "skeleton_pose.h"

namespace romface_roundtrip {
namespace {

constexpr double kPi = 3.14159265358979323846;

DoubleTransform to_double(const romface_gltf::LocalTransform& t) {
  DoubleTransform out;
  out.translation = glm::dvec3(t.translation);
  out.rotation = glm::dquat(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  out.scale = glm::dvec3(t.scale);
  return out;
}

glm::dmat4 matrix_of(const DoubleTransform& t) {
  glm::dmat4 m = glm::mat4_cast(glm::normalize(t.rotation));
  for (int c = 0; c < 3; ++c) m[c] *= t.scale[c];
  m[3] = glm::dvec4(t.translation, 1.0);
  return m;
}

glm::dvec3 signed_axis_vector(const nlohmann::json& axis) {
  if (axis.is_array()) return glm::normalize(glm::dvec3(axis[0], axis[1], axis[2]));
  std::string name = axis.get<std::string>();
  double sign = 1.0;
  if (name[0] == '-' || name[0] == '+') {
    sign = name[0] == '-' ? -1.0 : 1.0;
    name.erase(0, 1);
  }
  glm::dvec3 v(0.0);
  v[name == "x" ? 0 : name == "y" ? 1 : 2] = sign;
  return v;
}

// One side's scale: the curve's largest excursion on that side reaches `share` of the limit.
void normalise_side(std::vector<double>& curve, double limit_max, double limit_min,
                    double share_max, double share_min) {
  double top = 0.0, bottom = 0.0;
  for (double v : curve) {
    top = std::max(top, v);
    bottom = std::min(bottom, v);
  }
  for (double& v : curve) {
    if (v > 0.0) v = top > 0.0 ? v / top * share_max * limit_max : 0.0;
    else v = bottom < 0.0 ? v / bottom * share_min * limit_min : 0.0;
  }
}

struct Contact {
  int upper = -1, lower = -1;  // spec index of the bones' first position channel
  int axis = 1;
  double sign = 1.0, gap = 0.0, weight = 0.5;
};

std::vector<Contact> contacts_of(const nlohmann::json& mapping,
                                 const std::vector<ChannelSpec>& specs) {
  std::vector<Contact> contacts;
  const auto found = mapping.find("constraints");
  if (found == mapping.end()) return contacts;
  const auto first_position = [&specs](const std::string& bone) {
    for (size_t s = 0; s < specs.size(); ++s)
      if (specs[s].bone == bone && !specs[s].rotation) return int(s);
    return -1;
  };
  for (const nlohmann::json& entry : *found) {
    if (entry.value("type", std::string("contact")) != "contact") continue;
    Contact c;
    c.upper = first_position(entry.at("upper").get<std::string>());
    c.lower = first_position(entry.at("lower").get<std::string>());
    const glm::dvec3 axis = signed_axis_vector(entry.at("axis"));
    for (int j = 0; j < 3; ++j)
      if (axis[j] != 0.0) c.axis = j, c.sign = axis[j];
    c.gap = entry.value("gap", 0.0);
    c.weight = entry.value("weight", 0.5);
    if (c.upper >= 0 && c.lower >= 0) contacts.push_back(c);
  }
  return contacts;
}

// Moves bone channels [first, first+3) by a model-space step (through its parent's rotation),
// within the limits.
void move_in_model(const HeadPoser& head, const std::vector<ChannelSpec>& specs, int first,
                   const glm::dvec3& step, double* values) {
  const int joint = specs[size_t(first)].joint;
  // The parent's model matrix: the joint's model matrix times its local inverse.
  const glm::dmat4 local = matrix_of(head.rest()[size_t(joint)]);
  const glm::dmat3 parent_linear(head.model_matrices()[size_t(joint)] * glm::inverse(local));
  const glm::dvec3 local_step = glm::inverse(parent_linear) * step;
  for (int k = 0; k < 3; ++k) {
    const ChannelSpec& s = specs[size_t(first + k)];
    double& v = values[first + k];
    v = std::clamp(v + local_step[s.axis], s.min, s.max);
  }
}

// Keeps the mapping's contacts on one frame's values (as the runtime resolves them: the upper
// bone takes `weight` of the violation); returns false if one stays short.
bool keep_contacts(HeadPoser& head, const std::vector<ChannelSpec>& specs,
                   const std::vector<Contact>& contacts, double* values) {
  bool kept = true;
  for (const Contact& c : contacts) {
    double violation = 0.0;
    for (int iteration = 0; iteration < 40; ++iteration) {
      head.pose(pose_of_values(head, specs, values));
      const auto& models = head.model_matrices();
      const double up = models[size_t(specs[size_t(c.upper)].joint)][3][c.axis];
      const double low = models[size_t(specs[size_t(c.lower)].joint)][3][c.axis];
      violation = c.gap - c.sign * (up - low);
      if (violation <= 1e-7) break;
      glm::dvec3 step(0.0);
      step[c.axis] = c.sign * violation;
      move_in_model(head, specs, c.upper, c.weight * step, values);
      move_in_model(head, specs, c.lower, -(1.0 - c.weight) * step, values);
    }
    if (violation > 1e-6) kept = false;
  }
  return kept;
}

}  // namespace

std::string ChannelSpec::label() const {
  static const char* const names[] = {"tx", "ty", "tz"};
  return bone + " " + (rotation ? "r" + std::to_string(axis) : std::string(names[axis]));
}

HeadPoser::HeadPoser(const romface_gltf::GltfModel& model) {
  for (const romface_gltf::Joint& joint : model.joints) {
    parents_.push_back(joint.parent);
    rest_.push_back(to_double(joint.rest_local));
    inverse_binds_.push_back(glm::dmat4(joint.inverse_bind));
    root_parent_worlds_.push_back(glm::dmat4(joint.root_parent_world));
  }
  std::string error;
  if (!romface_gltf::build_evaluation_order(parents_, order_, error))
    throw std::runtime_error("round trip: the head's joints: " + error);
  models_.assign(parents_.size(), glm::dmat4(1.0));
  skinning_ = models_;
}

void HeadPoser::pose(const std::vector<DoubleTransform>& locals) {
  for (int index : order_) {
    const size_t i = size_t(index);
    const glm::dmat4& above =
        parents_[i] < 0 ? root_parent_worlds_[i] : models_[size_t(parents_[i])];
    models_[i] = above * matrix_of(locals[i]);
    skinning_[i] = models_[i] * inverse_binds_[i];
  }
}

glm::dvec3 HeadPoser::skin(const SkinPoint& point) const {
  glm::dvec3 p(0.0);
  const glm::dvec4 rest(point.rest, 1.0);
  for (size_t k = 0; k < point.joints.size(); ++k)
    p += point.weights[k] * glm::dvec3(skinning_[size_t(point.joints[k])] * rest);
  return p;
}

glm::dvec3 HeadPoser::skin_vertex(const romface_gltf::SkinnedMesh& mesh, size_t vertex) const {
  return skin(vertex_point(mesh, vertex));
}

SkinPoint vertex_point(const romface_gltf::SkinnedMesh& mesh, size_t vertex) {
  SkinPoint point;
  point.rest = glm::dvec3(mesh.positions[vertex]);
  for (int set = 0; set < 2; ++set)
    for (int k = 0; k < 4; ++k) {
      const double w = mesh.weights[set][vertex][k];
      if (w <= 0.0) continue;
      point.joints.push_back(int(mesh.joints[set][vertex][k]));
      point.weights.push_back(w);
    }
  return point;
}

// The product's own (romface mapping attach): the nearest point of the triangles, its weights.
SkinPoint attach_to_skin(const romface_gltf::SkinnedMesh& mesh, const glm::dvec3& p) {
  std::vector<glm::dvec3> bind(mesh.positions.size());
  for (size_t v = 0; v < bind.size(); ++v) bind[v] = glm::dvec3(mesh.positions[v]);
  const romface::pipeline::MeshPoint near = romface::pipeline::nearest_skin_point(mesh, bind, p);
  SkinPoint point;
  for (int corner = 0; corner < 3; ++corner)
    point.rest += near.bary[corner] * bind[mesh.indices[near.triangle + size_t(corner)]];
  size_t joints = 0;
  for (int set = 0; set < 2; ++set)
    for (const auto& j : mesh.joints[set])
      for (int k = 0; k < 4; ++k) joints = std::max(joints, size_t(j[k]) + 1);
  for (const auto& [joint, weight] : romface::pipeline::blended_joint_weights(mesh, joints, near)) {
    point.joints.push_back(joint);
    point.weights.push_back(weight);
  }
  return point;
}

std::vector<ChannelSpec> driven_channels(const nlohmann::json& mapping,
                                         const romface_gltf::GltfModel& model) {
  std::vector<ChannelSpec> specs;
  const std::string space = mapping.value("limits_space", std::string("local"));
  for (const nlohmann::json& entry : mapping.at("bones")) {
    ChannelSpec spec;
    spec.bone = entry.at("bone").get<std::string>();
    spec.joint = model.find_joint(spec.bone);
    if (spec.joint < 0) throw std::runtime_error("round trip: no joint \"" + spec.bone + "\"");
    const std::string drive = entry.value("drive", std::string("position"));
    if (drive == "position" || drive == "both") {
      const nlohmann::json& limits = entry.at("limits");
      if (limits.value("space", space) != "local")
        throw std::runtime_error("round trip: " + spec.bone + ": only local limits are measured");
      for (int axis = 0; axis < 3; ++axis) {
        spec.axis = axis;
        spec.min = limits.at("min")[size_t(axis)].get<double>();
        spec.max = limits.at("max")[size_t(axis)].get<double>();
        specs.push_back(spec);
      }
    }
    if (drive == "rotation" || drive == "both") {
      int index = 0;
      for (const nlohmann::json& channel : entry.at("rotation")) {
        spec.rotation = true;
        spec.axis = index++;
        spec.rotation_axis = signed_axis_vector(channel.at("axis"));
        spec.min = channel.at("min_deg").get<double>();
        spec.max = channel.at("max_deg").get<double>();
        specs.push_back(spec);
      }
    }
  }
  return specs;
}

std::vector<DoubleTransform> pose_of_values(const HeadPoser& head,
                                            const std::vector<ChannelSpec>& specs,
                                            const double* values) {
  std::vector<DoubleTransform> locals = head.rest();
  for (size_t s = 0; s < specs.size(); ++s) {
    DoubleTransform& local = locals[size_t(specs[s].joint)];
    if (!specs[s].rotation) {
      local.translation[specs[s].axis] += values[s];
    } else {
      const glm::dquat turn = glm::angleAxis(values[s] * kPi / 180.0, specs[s].rotation_axis);
      local.rotation = turn * local.rotation;
    }
  }
  return locals;
}

void values_of_pose(const HeadPoser& head, const std::vector<ChannelSpec>& specs,
                    const romface_transform* pose, double* values) {
  for (size_t s = 0; s < specs.size(); ++s) {
    const size_t joint = size_t(specs[s].joint);
    const DoubleTransform& rest = head.rest()[joint];
    const romface_transform& p = pose[joint];
    if (!specs[s].rotation) {
      values[s] = double(p.translation[specs[s].axis]) - rest.translation[specs[s].axis];
      continue;
    }
    const glm::dquat q(p.rotation[3], p.rotation[0], p.rotation[1], p.rotation[2]);
    const glm::dquat turn = glm::normalize(q) * glm::inverse(rest.rotation);
    const glm::dvec3 v(turn.x, turn.y, turn.z);
    values[s] = 2.0 * std::atan2(glm::dot(v, specs[s].rotation_axis), turn.w) * 180.0 / kPi;
  }
}

double Random::uniform() {
  // splitmix64: the same bits everywhere (the standard distributions are not).
  uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return double(z >> 11) * (1.0 / 9007199254740992.0);
}

double Random::gaussian() {
  const double u = 1.0 - uniform(), v = uniform();
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * kPi * v);
}

std::vector<double> performance_values(const HeadPoser& head, const std::vector<ChannelSpec>& specs,
                                       const nlohmann::json& mapping,
                                       const RoundTripOptions& options, size_t& shortfall) {
  const size_t frames = size_t(std::lround(options.performance_seconds * options.rate_hz));
  const double rest = options.rest_seconds, ramp = 0.5, end = double(frames) / options.rate_hz;
  Random random(options.seed);
  std::vector<double> values(frames * specs.size());
  for (size_t s = 0; s < specs.size(); ++s) {
    double frequency[3], phase[3], amplitude[3];
    for (int k = 0; k < 3; ++k) {
      frequency[k] = 0.1 + 1.1 * random.uniform();
      phase[k] = 2.0 * kPi * random.uniform();
      amplitude[k] = 0.5 + 0.5 * random.uniform();
    }
    const double share_max = 0.2 + 0.7 * random.uniform();
    const double share_min = 0.2 + 0.7 * random.uniform();
    std::vector<double> curve(frames);
    for (size_t f = 0; f < frames; ++f) {
      const double t = double(f) / options.rate_hz;
      const double in = std::clamp((t - rest) / ramp, 0.0, 1.0);
      const double out = std::clamp((end - rest - t) / ramp, 0.0, 1.0);
      const double envelope = in * in * (3 - 2 * in) * out * out * (3 - 2 * out);
      double sum = 0.0;
      for (int k = 0; k < 3; ++k)
        sum += amplitude[k] * std::sin(2.0 * kPi * frequency[k] * t + phase[k]);
      curve[f] = envelope * sum;
    }
    normalise_side(curve, specs[s].max, specs[s].min, share_max, share_min);
    for (size_t f = 0; f < frames; ++f) values[f * specs.size() + s] = curve[f];
  }
  const std::vector<Contact> contacts = contacts_of(mapping, specs);
  HeadPoser posed = head;
  shortfall = 0;
  for (size_t f = 0; f < frames && !contacts.empty(); ++f)
    if (!keep_contacts(posed, specs, contacts, &values[f * specs.size()])) ++shortfall;
  return values;
}

std::vector<double> rom_values(const std::vector<ChannelSpec>& specs,
                               const RoundTripOptions& options) {
  const size_t rest = size_t(std::lround(options.rest_seconds * options.rate_hz));
  size_t excursion = size_t(std::lround(options.rom_excursion_seconds * options.rate_hz));
  excursion += excursion % 2;  // even: the middle frame is the limit itself
  const size_t frames = 2 * rest + 2 * specs.size() * excursion;
  std::vector<double> values(frames * specs.size(), 0.0);
  size_t frame = rest;
  for (size_t s = 0; s < specs.size(); ++s)
    for (const double limit : {specs[s].max, specs[s].min})
      for (size_t k = 0; k < excursion; ++k, ++frame)
        values[frame * specs.size() + s] =
            limit * 0.5 * (1.0 - std::cos(2.0 * kPi * double(k) / double(excursion)));
  return values;
}

}  // namespace romface_roundtrip
