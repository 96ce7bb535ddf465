#include "animation_sampler.h"

#include <algorithm>
#include <cstdlib>

namespace romface_gltf {
namespace {

// The channel's value at `time`, components_per_key floats, written into `out` (up to 4).
void sample_channel(const AnimationChannel& channel, float time, float out[4]) {
  const int components = std::min(channel.components_per_key, 4);
  const size_t stride = static_cast<size_t>(channel.components_per_key);
  const bool cubic = channel.interpolation == AnimationInterpolation::cubic_spline;
  // Cubic spline keys hold (in-tangent, value, out-tangent).
  auto value = [&](size_t key, size_t part) {
    return &channel.values[(cubic ? key * 3 + part : key) * stride];
  };
  const size_t key_count = channel.times.size();
  const size_t value_part = cubic ? 1 : 0;
  if (key_count == 1 || time <= channel.times.front()) {
    std::copy_n(value(0, value_part), components, out);
    return;
  }
  if (time >= channel.times.back()) {
    std::copy_n(value(key_count - 1, value_part), components, out);
    return;
  }
  const size_t next = static_cast<size_t>(
      std::upper_bound(channel.times.begin(), channel.times.end(), time) - channel.times.begin());
  const size_t previous = next - 1;
  const float span = channel.times[next] - channel.times[previous];
  const float t = (time - channel.times[previous]) / span;
  if (channel.interpolation == AnimationInterpolation::step) {
    std::copy_n(value(previous, 0), components, out);
  } else if (cubic) {
    const float t2 = t * t, t3 = t2 * t;
    const float h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2,
                h11 = t3 - t2;
    for (int c = 0; c < components; ++c)
      out[c] = h00 * value(previous, 1)[c] + h10 * span * value(previous, 2)[c] +
               h01 * value(next, 1)[c] + h11 * span * value(next, 0)[c];
  } else {
    for (int c = 0; c < components; ++c)
      out[c] = value(previous, 0)[c] + t * (value(next, 0)[c] - value(previous, 0)[c]);
    if (channel.path == AnimationPath::rotation) {
      const float* a = value(previous, 0);
      const float* b = value(next, 0);
      const glm::quat q =
          glm::slerp(glm::quat(a[3], a[0], a[1], a[2]), glm::quat(b[3], b[0], b[1], b[2]), t);
      out[0] = q.x, out[1] = q.y, out[2] = q.z, out[3] = q.w;
    }
  }
}

}  // namespace

int find_animation(const GltfModel& model, const std::string& name_or_index) {
  for (size_t index = 0; index < model.animations.size(); ++index)
    if (model.animations[index].name == name_or_index) return static_cast<int>(index);
  char* end = nullptr;
  const long index = std::strtol(name_or_index.c_str(), &end, 10);
  if (!name_or_index.empty() && *end == '\0' && index >= 0 &&
      index < static_cast<long>(model.animations.size()))
    return static_cast<int>(index);
  return -1;
}

void sample_animation(const GltfModel& model, const Animation& animation, float time_seconds,
                      std::vector<LocalTransform>& pose) {
  for (const AnimationChannel& channel : animation.channels) {
    const int joint = model.joint_index_of_node(channel.target_node);
    if (joint < 0 || channel.path == AnimationPath::weights || channel.times.empty()) continue;
    float value[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    sample_channel(channel, time_seconds, value);
    LocalTransform& local = pose[static_cast<size_t>(joint)];
    if (channel.path == AnimationPath::translation)
      local.translation = glm::vec3(value[0], value[1], value[2]);
    else if (channel.path == AnimationPath::scale)
      local.scale = glm::vec3(value[0], value[1], value[2]);
    else local.rotation = glm::normalize(glm::quat(value[3], value[0], value[1], value[2]));
  }
}

}  // namespace romface_gltf
