// glTF animations -> plain channels (target node, path, key times, values).
#include <algorithm>
#include <cmath>
#include <utility>

#include <tiny_gltf.h>

#include "gltf_accessor.h"
#include "gltf_model.h"
#include "gltf_readers.h"

namespace romface_gltf {

namespace {

// The channel's node and sampler, which must exist.
bool check_channel_refs(const tinygltf::Animation& source,
                        const tinygltf::AnimationChannel& channel_source, size_t node_count,
                        const std::string& where, std::string& error) {
  if (channel_source.target_node < 0 ||
      channel_source.target_node >= static_cast<int>(node_count)) {
    error = where + ".target.node: node " + std::to_string(channel_source.target_node) +
            " does not exist";
    return false;
  }
  if (channel_source.sampler < 0 ||
      channel_source.sampler >= static_cast<int>(source.samplers.size())) {
    error =
        where + ".sampler: sampler " + std::to_string(channel_source.sampler) + " does not exist";
    return false;
  }
  return true;
}

// The target path (and the accessor type of its values) and the interpolation.
bool read_path_and_interpolation(const tinygltf::AnimationChannel& channel_source,
                                 const tinygltf::AnimationSampler& sampler,
                                 const std::string& where, AnimationChannel& channel,
                                 int& value_type, std::string& error) {
  value_type = TINYGLTF_TYPE_VEC3;
  if (channel_source.target_path == "translation") {
    channel.path = AnimationPath::translation;
  } else if (channel_source.target_path == "rotation") {
    channel.path = AnimationPath::rotation;
    value_type = TINYGLTF_TYPE_VEC4;
  } else if (channel_source.target_path == "scale") {
    channel.path = AnimationPath::scale;
  } else if (channel_source.target_path == "weights") {
    channel.path = AnimationPath::weights;
    value_type = TINYGLTF_TYPE_SCALAR;
  } else {
    error = where + ".target.path: unknown path \"" + channel_source.target_path + "\"";
    return false;
  }
  if (sampler.interpolation.empty() || sampler.interpolation == "LINEAR") {
    channel.interpolation = AnimationInterpolation::linear;
  } else if (sampler.interpolation == "STEP") {
    channel.interpolation = AnimationInterpolation::step;
  } else if (sampler.interpolation == "CUBICSPLINE") {
    channel.interpolation = AnimationInterpolation::cubic_spline;
  } else {
    error = where + ": unknown interpolation \"" + sampler.interpolation + "\"";
    return false;
  }
  return true;
}

// The key times (finite, strictly increasing) and the values, as many per key as the path and
// interpolation say.
bool read_keys(const tinygltf::Model& gltf, const tinygltf::AnimationSampler& sampler,
               int value_type, const std::string& where, AnimationChannel& channel,
               std::string& error) {
  AccessorData times, values;
  if (!read_accessor(gltf, sampler.input, {TINYGLTF_TYPE_SCALAR}, {TINYGLTF_COMPONENT_TYPE_FLOAT},
                     times, error)) {
    error = where + " sampler input: " + error;
    return false;
  }
  if (!read_accessor(gltf, sampler.output, {value_type},
                     {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                     values, error)) {
    error = where + " sampler output: " + error;
    return false;
  }
  if (times.count == 0) {
    error = where + " sampler input has no keys";
    return false;
  }
  const size_t per_key_factor =
      channel.interpolation == AnimationInterpolation::cubic_spline ? 3 : 1;
  const size_t components = values.values.size() / (times.count * per_key_factor);
  if (components == 0 || components * times.count * per_key_factor != values.values.size() ||
      (channel.path != AnimationPath::weights &&
       static_cast<int>(components) != values.components)) {
    error = where + ": " + std::to_string(values.count) + " output values do not match " +
            std::to_string(times.count) + " keys";
    return false;
  }
  channel.components_per_key = static_cast<int>(components);
  channel.times.reserve(times.count);
  for (size_t key = 0; key < times.count; ++key) {
    const float time = static_cast<float>(times.values[key]);
    if (!std::isfinite(time) || (key > 0 && !(time > channel.times.back()))) {
      error = where + " sampler input[" + std::to_string(key) +
              "]: key times must be finite and strictly increasing";
      return false;
    }
    channel.times.push_back(time);
  }
  channel.values.reserve(values.values.size());
  for (double value : values.values) channel.values.push_back(static_cast<float>(value));
  return true;
}

}  // namespace

bool read_gltf_animations(const tinygltf::Model& gltf, GltfModel& out, std::string& error) {
  for (size_t animation_index = 0; animation_index < gltf.animations.size(); ++animation_index) {
    const tinygltf::Animation& source = gltf.animations[animation_index];
    Animation animation;
    animation.name =
        source.name.empty() ? "animation_" + std::to_string(animation_index) : source.name;
    if (source.extras.IsObject() && source.extras.Has("frameRate") &&
        source.extras.Get("frameRate").IsNumber()) {
      const double rate = source.extras.Get("frameRate").GetNumberAsDouble();
      if (std::isfinite(rate) && rate > 0.0) animation.frame_rate_hz = rate;
    }
    for (size_t channel_index = 0; channel_index < source.channels.size(); ++channel_index) {
      const tinygltf::AnimationChannel& channel_source = source.channels[channel_index];
      const std::string where = "animations[" + std::to_string(animation_index) + "].channels[" +
                                std::to_string(channel_index) + "]";
      if (!check_channel_refs(source, channel_source, out.nodes.size(), where, error)) return false;
      const tinygltf::AnimationSampler& sampler =
          source.samplers[static_cast<size_t>(channel_source.sampler)];
      AnimationChannel channel;
      channel.target_node = channel_source.target_node;
      int value_type = TINYGLTF_TYPE_VEC3;
      if (!read_path_and_interpolation(channel_source, sampler, where, channel, value_type,
                                       error) ||
          !read_keys(gltf, sampler, value_type, where, channel, error))
        return false;
      animation.duration = std::max(animation.duration, channel.times.back());
      animation.channels.push_back(std::move(channel));
    }
    out.animations.push_back(std::move(animation));
  }
  return true;
}

}  // namespace romface_gltf
