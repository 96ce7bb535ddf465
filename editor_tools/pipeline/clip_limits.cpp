#include "clip_limits.h"

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <array>
#include <cmath>

#include "animation_sampler.h"
#include "errors.h"
#include "skeleton_pose.h"

namespace romface::pipeline {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMovedMetres = 1e-6;  // a bone that moves less than a micron has not moved
constexpr double kMovedDegrees = 1e-4;
const char* const kAxisNames[3] = {"x", "y", "z"};

glm::dvec3 to_dvec3(const glm::vec3& v) {
  return glm::dvec3(double(v.x), double(v.y), double(v.z));
}
glm::dquat to_dquat(const glm::quat& q) {
  return glm::dquat(double(q.w), double(q.x), double(q.y), double(q.z));
}

// Model-space translation of every joint, composed from the joints' locals as the runtime does.
void model_translations(const std::vector<romface_gltf::LocalTransform>& pose,
                        const std::vector<int>& parents, const std::vector<int>& order,
                        std::vector<glm::dmat3>& linear, std::vector<glm::dvec3>& translation) {
  for (int joint : order) {
    const size_t j = size_t(joint);
    glm::dmat3 local = glm::mat3_cast(to_dquat(pose[j].rotation));
    for (int a = 0; a < 3; ++a) local[a] *= double(pose[j].scale[a]);
    const glm::dvec3 t = to_dvec3(pose[j].translation);
    const int parent = parents[j];
    if (parent < 0) {
      linear[j] = local;
      translation[j] = t;
    } else {
      linear[j] = linear[size_t(parent)] * local;
      translation[j] = linear[size_t(parent)] * t + translation[size_t(parent)];
    }
  }
}

// The channel's unit axis: "x", "-y" or [ax, ay, az].
glm::dvec3 channel_axis(const OrderedJson& channel) {
  const OrderedJson& axis = channel.at("axis");
  glm::dvec3 v(0.0);
  if (axis.is_string()) {
    std::string name = axis.get<std::string>();
    double sign = 1.0;
    if (!name.empty() && (name[0] == '-' || name[0] == '+')) {
      sign = name[0] == '-' ? -1.0 : 1.0;
      name = name.substr(1);
    }
    v[name == "x" ? 0 : name == "y" ? 1 : 2] = sign;
    return v;
  }
  for (int a = 0; a < 3; ++a) v[a] = axis.at(size_t(a)).get<double>();
  return glm::normalize(v);
}

// Twist of `q` about `axis` (q = swing * twist): the angle in radians in [-pi, pi], and the twist.
double twist_angle(const glm::dquat& q, const glm::dvec3& axis, glm::dquat& twist) {
  const glm::dquat c = q.w < 0.0 ? -q : q;
  const double along = glm::dot(glm::dvec3(c.x, c.y, c.z), axis);
  const double length = std::sqrt(along * along + c.w * c.w);
  if (length < 1e-12) {  // a half-turn swing: no defined twist
    twist = glm::dquat(1.0, 0.0, 0.0, 0.0);
    return 0.0;
  }
  twist = glm::dquat(c.w / length, axis.x * along / length, axis.y * along / length,
                     axis.z * along / length);
  double angle = 2.0 * std::atan2(along, c.w);
  if (angle > kPi) angle -= 2.0 * kPi;
  if (angle < -kPi) angle += 2.0 * kPi;
  return angle;
}

struct Range {
  double min, max;
  bool moved = false;
  void add(double value, double rest, double tolerance) {
    min = std::min(min, value);
    max = std::max(max, value);
    if (std::fabs(value - rest) > tolerance) moved = true;
  }
};

// Widen by `percent` of the range on both sides; `lo`/`hi` bound the result.
void widen(Range& r, double percent, double lo, double hi) {
  const double extra = (r.max - r.min) * percent / 100.0;
  r.min = std::max(lo, r.min - extra);
  r.max = std::min(hi, r.max + extra);
}

std::string vec_text(const std::array<double, 3>& v) {
  return "[" + float_text(v[0]) + ", " + float_text(v[1]) + ", " + float_text(v[2]) + "]";
}
std::string vec_text(const OrderedJson& v) {
  return "[" + float_text(v.at(0).get<double>()) + ", " + float_text(v.at(1).get<double>()) + ", " +
         float_text(v.at(2).get<double>()) + "]";
}

std::vector<float> sample_times(const romface_gltf::Animation& clip, double rate_hz) {
  std::vector<float> times;
  for (const romface_gltf::AnimationChannel& channel : clip.channels)
    times.insert(times.end(), channel.times.begin(), channel.times.end());
  const double duration = double(clip.duration);
  float first = 0.0f;
  if (!times.empty()) first = std::min(0.0f, *std::min_element(times.begin(), times.end()));
  const double span = duration - double(first);
  // At most kMaxGridSteps (a clip's times come from the file: 1e30 s at 240 Hz has no size_t):
  // a longer clip gets a coarser grid, besides every key time.
  constexpr double kMaxGridSteps = 1e6;
  const double wanted = std::ceil(span * rate_hz);
  const size_t steps = wanted > 0.0 ? size_t(std::min(wanted, kMaxGridSteps)) : 0;  // NaN: 0
  for (size_t k = 0; k <= steps; ++k)
    times.push_back(steps == 0 ? first : float(double(first) + span * double(k) / double(steps)));
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  return times;
}

struct BonePlan {
  size_t entry = 0;  // index in bones[]
  std::string name;
  int joint = -1;
  bool position = false, model_space = false;
  std::vector<glm::dvec3> axes;  // rotation channels
  Range pos[3];
  std::vector<Range> angle;  // degrees
};

// The model's rest pose and what sampling a pose needs: parents, evaluation order, the joints'
// linear parts (scratch) and their model-space translations at rest.
struct Skeleton {
  std::vector<romface_gltf::LocalTransform> rest;
  std::vector<int> parents;
  std::vector<int> order;
  std::vector<glm::dmat3> linear;
  std::vector<glm::dvec3> rest_model;
};

Skeleton rest_skeleton(const romface_gltf::GltfModel& model) {
  Skeleton s;
  s.rest = model.rest_pose();
  s.parents = model.joint_parents();
  std::string order_error;
  if (!romface_gltf::build_evaluation_order(s.parents, s.order, order_error))
    throw DataError{model.source_path + ": " + order_error};
  s.linear.resize(s.rest.size());
  s.rest_model.resize(s.rest.size());
  model_translations(s.rest, s.parents, s.order, s.linear, s.rest_model);
  return s;
}

// What to measure per mapped bone; every range starts at the rest pose, so it stays inside.
std::vector<BonePlan> plan_bones(const OrderedJson& mapping, const romface_gltf::GltfModel& model,
                                 const Skeleton& skeleton, const std::string& default_space,
                                 const std::string& mapping_source) {
  std::vector<std::string> joint_names;
  for (const romface_gltf::Joint& joint : model.joints) joint_names.push_back(joint.name);
  std::vector<BonePlan> plans;
  const OrderedJson& bones = mapping.at("bones");
  for (size_t i = 0; i < bones.size(); ++i) {
    const OrderedJson& entry = bones[i];
    BonePlan plan;
    plan.entry = i;
    plan.name = entry.at("bone").get<std::string>();
    plan.joint = model.find_joint(plan.name);
    if (plan.joint < 0)
      throw DataError{mapping_source + ": bones[" + std::to_string(i) + "].bone: bone " +
                      in_quotes(plan.name) + " is not in the model's skin joints" +
                      did_you_mean(plan.name, joint_names)};
    const std::string drive = entry.value("drive", std::string("position"));
    const size_t j = size_t(plan.joint);
    plan.position = drive != "rotation";
    if (plan.position) {
      const OrderedJson& limits = entry.at("limits");
      plan.model_space = limits.value("space", default_space) == "model";
      for (int a = 0; a < 3; ++a) {
        const double r = plan.model_space ? skeleton.rest_model[j][a] : 0.0;
        plan.pos[a] = Range{r, r};
      }
    }
    if (drive != "position")
      for (const OrderedJson& channel : entry.at("rotation")) {
        plan.axes.push_back(channel_axis(channel));
        plan.angle.push_back(Range{0.0, 0.0});
      }
    plans.push_back(std::move(plan));
  }
  return plans;
}

// Samples the clip at `times` and widens every plan's ranges to what each pose reaches.
void measure_clip(const romface_gltf::GltfModel& model, const romface_gltf::Animation& clip,
                  const std::vector<float>& times, Skeleton& skeleton,
                  std::vector<BonePlan>& plans) {
  const std::vector<romface_gltf::LocalTransform>& rest = skeleton.rest;
  std::vector<glm::dvec3> model_t(rest.size());
  std::vector<romface_gltf::LocalTransform> pose;
  for (float time : times) {
    pose = rest;
    romface_gltf::sample_animation(model, clip, time, pose);
    model_translations(pose, skeleton.parents, skeleton.order, skeleton.linear, model_t);
    for (BonePlan& plan : plans) {
      const size_t j = size_t(plan.joint);
      if (plan.position)
        for (int a = 0; a < 3; ++a) {
          const double value =
              plan.model_space ? model_t[j][a]
                               : double(pose[j].translation[a]) - double(rest[j].translation[a]);
          const double at_rest = plan.model_space ? skeleton.rest_model[j][a] : 0.0;
          plan.pos[a].add(value, at_rest, kMovedMetres);
        }
      // The runtime turns a bone by q_n * ... * q_1 * rest: peel q_1 first, from the right.
      glm::dquat relative = to_dquat(pose[j].rotation) * glm::inverse(to_dquat(rest[j].rotation));
      for (size_t c = 0; c < plan.axes.size(); ++c) {
        glm::dquat twist;
        const double angle = twist_angle(relative, plan.axes[c], twist) * 180.0 / kPi;
        plan.angle[c].add(angle, 0.0, kMovedDegrees);
        relative = relative * glm::inverse(twist);
      }
    }
  }
}

// A bone's position limits from what the clip reached (with the margin); false when the clip
// does not move it (the limits are kept). One report line either way.
bool update_position_limits(const BonePlan& plan, OrderedJson& limits, const std::string& who,
                            const ClipLimitsOptions& options, std::vector<std::string>& lines) {
  const bool pos_moved = plan.pos[0].moved || plan.pos[1].moved || plan.pos[2].moved;
  if (!pos_moved) {
    lines.push_back(who + ": not moved by the clip: position limits kept");
    return false;
  }
  std::array<double, 3> lo{}, hi{};
  std::string locked;
  for (int a = 0; a < 3; ++a) {
    Range r = plan.pos[a];
    widen(r, options.margin_percent, -1e30, 1e30);
    lo[size_t(a)] = round_to_float(r.min);
    hi[size_t(a)] = round_to_float(r.max);
    if (lo[size_t(a)] == hi[size_t(a)])
      locked += std::string(locked.empty() ? "" : ", ") + kAxisNames[a];
  }
  const std::string before =
      "min " + vec_text(limits.at("min")) + " max " + vec_text(limits.at("max"));
  limits["min"] = OrderedJson::array({lo[0], lo[1], lo[2]});
  limits["max"] = OrderedJson::array({hi[0], hi[1], hi[2]});
  lines.push_back(who + ": limits (" + (plan.model_space ? "model" : "local") + " space) " +
                  before + " -> min " + vec_text(lo) + " max " + vec_text(hi) +
                  (locked.empty() ? ""
                                  : " (" + locked +
                                        " locked: the clip does not move "
                                        "the bone along " +
                                        (locked.size() == 1 ? "it" : "them") + ")"));
  return true;
}

// Rotation channel c's angle limits, the same way.
bool update_angle_limits(const BonePlan& plan, size_t c, OrderedJson& channel,
                         const std::string& who, const ClipLimitsOptions& options,
                         std::vector<std::string>& lines) {
  const std::string axis = channel.at("axis").dump();
  if (!plan.angle[c].moved) {
    lines.push_back(who + ": rotation[" + std::to_string(c) + "] about " + axis +
                    ": not turned by the clip: angle limits kept");
    return false;
  }
  Range r = plan.angle[c];
  widen(r, options.margin_percent, -180.0, 180.0);
  const double lo = std::min(0.0, round_to_float(r.min));
  const double hi = std::max(0.0, round_to_float(r.max));
  const std::string before = "[" + float_text(channel.at("min_deg").get<double>()) + ", " +
                             float_text(channel.at("max_deg").get<double>()) + "]";
  channel["min_deg"] = lo;
  channel["max_deg"] = hi;
  lines.push_back(who + ": rotation[" + std::to_string(c) + "] about " + axis + ": " + before +
                  " -> [" + float_text(lo) + ", " + float_text(hi) + "] deg");
  return true;
}

// Writes a bone's measured limits into its mapping entry and counts and reports it.
void update_bone(const BonePlan& plan, const ClipLimitsOptions& options, ClipLimitsResult& result) {
  OrderedJson& entry = result.mapping["bones"][plan.entry];
  const std::string who = "bones[" + std::to_string(plan.entry) + "] " + in_quotes(plan.name);
  bool moved = false, kept_part = false;
  std::vector<std::string> lines;
  if (plan.position) {
    if (update_position_limits(plan, entry["limits"], who, options, lines)) moved = true;
    else kept_part = true;
  }
  for (size_t c = 0; c < plan.axes.size(); ++c) {
    if (update_angle_limits(plan, c, entry["rotation"][c], who, options, lines)) moved = true;
    else kept_part = true;
  }
  if (moved) ++result.changed_bones;
  if (kept_part && !moved) ++result.unmoved_bones;
  result.report.insert(result.report.end(), lines.begin(), lines.end());
}

}  // namespace

ClipLimitsResult derive_limits_from_clip(const OrderedJson& mapping,
                                         const romface_gltf::GltfModel& model,
                                         const romface_gltf::Animation& clip,
                                         const ClipLimitsOptions& options,
                                         const std::string& mapping_source) {
  ClipLimitsResult result;
  result.mapping = mapping;
  const std::string default_space = mapping.value("limits_space", std::string("local"));
  Skeleton skeleton = rest_skeleton(model);
  std::vector<BonePlan> plans = plan_bones(mapping, model, skeleton, default_space, mapping_source);
  const std::vector<float> times = sample_times(clip, options.rate_hz);
  result.sample_count = times.size();
  measure_clip(model, clip, times, skeleton, plans);
  for (const BonePlan& plan : plans) update_bone(plan, options, result);
  return result;
}

}  // namespace romface::pipeline
