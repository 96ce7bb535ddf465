#include "gltf_bake.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gltf_model.h"
#include "gltf_readers.h"
#include "local_transform.h"

namespace romface_gltf {
namespace {

// Appends `bytes` to the buffer, first padding it to a multiple of 4 (float alignment);
// returns the offset the bytes start at.
size_t append_aligned(std::vector<unsigned char>& buffer, const void* bytes, size_t size) {
  while (buffer.size() % 4 != 0) buffer.push_back(0);
  const size_t offset = buffer.size();
  const auto* begin = static_cast<const unsigned char*>(bytes);
  buffer.insert(buffer.end(), begin, begin + size);
  return offset;
}

int add_buffer_view(tinygltf::Model& model, size_t offset, size_t length, const std::string& name) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = length;
  view.name = name;
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size() - 1);
}

int add_float_accessor(tinygltf::Model& model, int view, size_t offset_in_view, size_t count,
                       int type, const std::string& name) {
  tinygltf::Accessor accessor;
  accessor.bufferView = view;
  accessor.byteOffset = offset_in_view;
  accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  accessor.count = count;
  accessor.type = type;
  accessor.name = name;
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size() - 1);
}

}  // namespace

bool read_gltf_skeleton(const tinygltf::Model& gltf, romface_gltf::GltfModel& out,
                        std::string& error) {
  out = romface_gltf::GltfModel();
  if (!romface_gltf::read_gltf_nodes(gltf, out, error)) return false;
  int skin = -1;
  for (const tinygltf::Node& node : gltf.nodes)
    if (node.mesh >= 0 && node.skin >= 0) {
      skin = node.skin;
      break;
    }
  if (skin < 0) {
    error = "no node has both a mesh and a skin (bake needs a skinned mesh)";
    return false;
  }
  if (skin >= static_cast<int>(gltf.skins.size())) {
    error = "skins[" + std::to_string(skin) + "] does not exist";
    return false;
  }
  return romface_gltf::read_gltf_skin(gltf, skin, false, out, error);
}

bool read_gltf(const std::string& path, tinygltf::Model& model, std::string& error) {
  bool ok = false;
  try {
    ok = romface_gltf::load_tinygltf(path, model, error);
  } catch (const std::exception& exception) {
    error = exception.what();
  }
  if (!ok) {
    while (!error.empty() && (error.back() == '\n' || error.back() == ' ')) error.pop_back();
    error = path + ": " + (error.empty() ? "tinygltf could not load the file" : error);
  }
  return ok;
}

// Over 80 lines: the checks, then the buffer, views, accessors, samplers and channels appended
// in the order glTF indexes them.
bool add_baked_animation(tinygltf::Model& model, const BakedAnimation& animation,
                         std::string& error) {
  const size_t keys = animation.times.size();
  if (keys == 0) {
    error = "the animation has no keys";
    return false;
  }
  for (size_t key = 1; key < keys; ++key)
    if (!(animation.times[key] > animation.times[key - 1])) {
      error = "key times are not strictly increasing at key " + std::to_string(key);
      return false;
    }
  if (!(animation.times[0] >= 0.0f)) {
    error = "the first key time is negative";
    return false;
  }
  if (!(animation.frame_rate_hz >= 0.0) || !std::isfinite(animation.frame_rate_hz)) {
    error = "the frame rate " + std::to_string(animation.frame_rate_hz) + " Hz is not a rate";
    return false;
  }
  for (const BakedChannel& channel : animation.channels) {
    const size_t components = channel.path == BakedPath::rotation ? 4 : 3;
    if (channel.node < 0 || channel.node >= static_cast<int>(model.nodes.size())) {
      error = "channel targets node " + std::to_string(channel.node) + ", which does not exist";
      return false;
    }
    if (channel.values.size() != keys * components) {
      error = "channel of node \"" + model.nodes[static_cast<size_t>(channel.node)].name +
              "\" holds " + std::to_string(channel.values.size()) + " floats, " +
              std::to_string(keys) + " keys need " + std::to_string(keys * components);
      return false;
    }
  }

  if (model.buffers.empty()) model.buffers.emplace_back();
  tinygltf::Buffer& buffer = model.buffers[0];
  // Buffer 0 becomes the GLB binary chunk (it holds its data whatever its URI was).
  buffer.uri.clear();
  size_t channel_bytes = 0;
  for (const BakedChannel& channel : animation.channels)
    channel_bytes += channel.values.size() * sizeof(float);
  buffer.data.reserve(buffer.data.size() + 8 + keys * sizeof(float) + channel_bytes);

  const std::string& name = animation.name;
  const size_t times_offset =
      append_aligned(buffer.data, animation.times.data(), keys * sizeof(float));
  const int times_view =
      add_buffer_view(model, times_offset, keys * sizeof(float), name + " times");
  const int times_accessor =
      add_float_accessor(model, times_view, 0, keys, TINYGLTF_TYPE_SCALAR, name + " times");
  model.accessors.back().minValues = {static_cast<double>(animation.times.front())};
  model.accessors.back().maxValues = {static_cast<double>(animation.times.back())};

  // Every channel's values back to back in one buffer view.
  while (buffer.data.size() % 4 != 0) buffer.data.push_back(0);
  const size_t values_offset = buffer.data.size();
  for (const BakedChannel& channel : animation.channels)
    append_aligned(buffer.data, channel.values.data(), channel.values.size() * sizeof(float));
  const int values_view =
      channel_bytes ? add_buffer_view(model, values_offset, channel_bytes, name + " values") : -1;

  tinygltf::Animation out;
  out.name = name;
  if (animation.frame_rate_hz > 0.0)
    out.extras = tinygltf::Value(tinygltf::Value::Object{
        {"frameRate", tinygltf::Value(animation.frame_rate_hz)},
        {"frameCount", tinygltf::Value(static_cast<int>(std::min<size_t>(keys, INT32_MAX)))}});
  size_t offset_in_view = 0;
  for (const BakedChannel& channel : animation.channels) {
    const bool rotation = channel.path == BakedPath::rotation;
    const std::string& node_name = model.nodes[static_cast<size_t>(channel.node)].name;
    const int output = add_float_accessor(model, values_view, offset_in_view, keys,
                                          rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
                                          node_name + (rotation ? " rotation" : " translation"));
    offset_in_view += channel.values.size() * sizeof(float);
    tinygltf::AnimationSampler sampler;
    sampler.input = times_accessor;
    sampler.output = output;
    sampler.interpolation = "LINEAR";
    out.samplers.push_back(sampler);
    tinygltf::AnimationChannel target;
    target.sampler = static_cast<int>(out.samplers.size() - 1);
    target.target_node = channel.node;
    target.target_path = rotation ? "rotation" : "translation";
    out.channels.push_back(target);
  }
  model.animations.push_back(std::move(out));
  return true;
}

namespace {
// An output stream buffer appending straight into a string (no copy out, as ostringstream needs).
class StringSink : public std::streambuf {
 public:
  explicit StringSink(std::string& out) : out_(out) {}

 protected:
  int_type overflow(int_type c) override {
    if (c != traits_type::eof()) out_.push_back(static_cast<char>(c));
    return c;
  }
  std::streamsize xsputn(const char* data, std::streamsize count) override {
    out_.append(data, static_cast<size_t>(count));
    return count;
  }

 private:
  std::string& out_;
};
}  // namespace

namespace {

std::uint32_t read_le32(const std::string& bytes, size_t at) {
  std::uint32_t value = 0;
  for (int i = 3; i >= 0; --i) value = value << 8 | std::uint8_t(bytes[at + size_t(i)]);
  return value;
}

void write_le32(std::string& bytes, size_t at, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) bytes[at + size_t(i)] = char((value >> (8 * i)) & 0xFF);
}

// tinygltf 2.7 writes an object with nothing to say (a scene without nodes, an empty node or
// sampler: all valid glTF) as `null` in its top-level array, which readers (tinygltf's own)
// refuse: such entries become {} again. Returns false when the GLB's JSON chunk is not there.
bool restore_empty_objects(std::string& glb) {
  if (glb.size() < 20 || read_le32(glb, 16) != 0x4E4F534Au) return false;  // "JSON"
  const size_t json_length = read_le32(glb, 12);
  if (20 + json_length > glb.size()) return false;
  nlohmann::json json = nlohmann::json::parse(glb.substr(20, json_length), nullptr, false);
  if (!json.is_object()) return false;
  bool changed = false;
  for (auto& [key, value] : json.items()) {
    if (!value.is_array()) continue;
    for (nlohmann::json& entry : value)
      if (entry.is_null()) {
        entry = nlohmann::json::object();
        changed = true;
      }
  }
  if (!changed) return true;
  std::string text = json.dump();
  while (text.size() % 4 != 0) text.push_back(' ');  // chunks are 4-byte aligned, JSON with spaces
  std::string rebuilt = glb.substr(0, 20) + text + glb.substr(20 + json_length);
  write_le32(rebuilt, 8, std::uint32_t(rebuilt.size()));
  write_le32(rebuilt, 12, std::uint32_t(text.size()));
  glb = std::move(rebuilt);
  return true;
}

}  // namespace

std::string glb_bytes(const tinygltf::Model& model) {
  std::string bytes;
  size_t buffer_bytes = 0;
  for (const tinygltf::Buffer& buffer : model.buffers) buffer_bytes += buffer.data.size();
  bytes.reserve(buffer_bytes + 64 * 1024);
  StringSink sink(bytes);
  std::ostream stream(&sink);
  tinygltf::TinyGLTF writer;
  writer.WriteGltfSceneToStream(&model, stream, false, true);
  restore_empty_objects(bytes);
  return bytes;
}

}  // namespace romface_gltf
