// A skinned glTF 2.0 model as plain arrays: the first skinned mesh, its skin's joints, the node
// hierarchy and the animations. Loading never throws; failures return false with a message that
// names the file and what is wrong.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "local_transform.h"

namespace romface_gltf {

constexpr int kMaxInfluences = 8;  // JOINTS_0/1 + WEIGHTS_0/1

// The first primitive of the first mesh that a node draws with a skin. Rest pose, model space.
struct SkinnedMesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;      // unit length; computed from the triangles when absent
  std::vector<glm::uvec4> joints[2];   // skin joint indices (JOINTS_0, JOINTS_1; zeros if absent)
  std::vector<glm::vec4> weights[2];   // WEIGHTS_0, WEIGHTS_1, zeros if absent; sum normalised to 1
  std::vector<std::uint32_t> indices;  // triangle list
  bool normals_computed = false;
  glm::vec3 bounds_min{0.0f};
  glm::vec3 bounds_max{0.0f};
};

struct Node {
  std::string name;
  int parent = -1;            // node index, -1 for roots
  std::vector<int> children;  // node indices
  LocalTransform rest_local;  // translation/rotation/scale, or the decomposed matrix
  int mesh = -1;
  int skin = -1;
};

// One joint of the skin, in skin order (the order JOINTS_n indices refer to).
struct Joint {
  std::string name;
  int node = -1;              // node index
  int parent = -1;            // joint index of the parent node, -1 if the parent is not a joint
  LocalTransform rest_local;  // the node's rest local transform
  glm::mat4 inverse_bind{1.0f};
  // For a joint whose parent is not a joint: the world matrix of that parent (identity when the
  // joint is a scene root). Joint model matrices are relative to the scene, as glTF skinning is.
  glm::mat4 root_parent_world{1.0f};
};

enum class AnimationPath { translation, rotation, scale, weights };
enum class AnimationInterpolation { linear, step, cubic_spline };

struct AnimationChannel {
  int target_node = -1;
  AnimationPath path = AnimationPath::translation;
  AnimationInterpolation interpolation = AnimationInterpolation::linear;
  std::vector<float> times;  // seconds, ascending
  // components_per_key floats per key (x3 for cubic spline: in-tangent, value, out-tangent).
  // Rotations are (x, y, z, w).
  std::vector<float> values;
  int components_per_key = 0;  // 3 translation/scale, 4 rotation, morph target count for weights
};

struct Animation {
  std::string name;
  std::vector<AnimationChannel> channels;
  float duration = 0.0f;  // last key time over all channels, seconds
  // The rate the keys were sampled at, from the animation's extras.frameRate (as romface bake
  // writes it; a positive finite number, else 0: unknown).
  double frame_rate_hz = 0.0;
};

struct GltfModel {
  std::string source_path;
  std::vector<Node> nodes;
  std::vector<Joint> joints;
  SkinnedMesh mesh;
  std::vector<Animation> animations;

  int joint_index_of_node(int node) const;        // -1 when the node is not a joint
  int find_joint(const std::string& name) const;  // -1 when no joint has this name
  std::vector<LocalTransform> rest_pose() const;  // joints' rest_local, skin order
  std::vector<int> joint_parents() const;         // joints' parent, skin order
};

// Loads a .glb (or .gltf) file. On failure returns false and sets `error` to
// "<path>: <what is wrong>"; `out` is then unspecified.
bool load_gltf_model(const std::string& path, GltfModel& out, std::string& error);

}  // namespace romface_gltf
