// Writing a baked animation into a glTF model: one animation, LINEAR samplers sharing one time
// accessor, one output accessor per channel, the data appended to the model's binary buffer;
// everything else in the model is kept as loaded.
#pragma once

#include <string>
#include <vector>

namespace tinygltf {
class Model;
}
namespace romface_gltf {
struct GltfModel;
}

namespace romface_gltf {

enum class BakedPath { translation, rotation };

struct BakedChannel {
  int node = -1;  // target node index in the model
  BakedPath path = BakedPath::translation;
  std::vector<float> values;  // 3 (translation) or 4 (rotation x, y, z, w) floats per key
};

struct BakedAnimation {
  std::string name;
  std::vector<float> times;  // seconds, >= 0, strictly increasing; shared by every channel
  std::vector<BakedChannel> channels;
  // The take's frame rate, written as the animation's extras {"frameRate": Hz, "frameCount": N}
  // (glTF times are seconds; DCC tools want the rate to put keys on frames). 0: none written.
  double frame_rate_hz = 0.0;
};

// Reads a .glb or .gltf file. On failure returns false with "<path>: <reason>" in `error`.
bool read_gltf(const std::string& path, tinygltf::Model& model, std::string& error);

// The skeleton of an already loaded model: its nodes (names, parents, rest locals) and the skin
// of the first node with a mesh and a skin, as romface_gltf::load_gltf_model reads them (the
// mesh is not decoded: `bake` only needs the skin for the runtime skeleton). On failure returns
// false with a reason naming the culprit ("no node has both a mesh and a skin").
bool read_gltf_skeleton(const tinygltf::Model& gltf, romface_gltf::GltfModel& out,
                        std::string& error);

// Appends `animation` to `model`. Its keys go into buffer 0 (created if the model has none),
// which becomes the GLB binary chunk. Returns false with a reason if the animation is malformed
// (a channel whose value count does not match the key count, a node out of range, times not
// strictly increasing, a frame rate that is negative or not finite).
bool add_baked_animation(tinygltf::Model& model, const BakedAnimation& animation,
                         std::string& error);

// The model as GLB bytes.
std::string glb_bytes(const tinygltf::Model& model);

}  // namespace romface_gltf
