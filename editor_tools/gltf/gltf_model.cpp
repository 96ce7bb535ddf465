#include "gltf_model.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <utility>

#include <tiny_gltf.h>

#include "gltf_accessor.h"
#include "gltf_readers.h"

namespace romface_gltf {
namespace {

LocalTransform node_rest_local(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    glm::mat4 matrix(1.0f);
    for (int column = 0; column < 4; ++column)
      for (int row = 0; row < 4; ++row)
        matrix[column][row] =
            static_cast<float>(node.matrix[static_cast<size_t>(column * 4 + row)]);
    return decompose(matrix);
  }
  LocalTransform local;
  if (node.translation.size() == 3)
    local.translation =
        glm::vec3(static_cast<float>(node.translation[0]), static_cast<float>(node.translation[1]),
                  static_cast<float>(node.translation[2]));
  if (node.rotation.size() == 4)
    local.rotation = glm::normalize(
        glm::quat(static_cast<float>(node.rotation[3]), static_cast<float>(node.rotation[0]),
                  static_cast<float>(node.rotation[1]), static_cast<float>(node.rotation[2])));
  if (node.scale.size() == 3)
    local.scale = glm::vec3(static_cast<float>(node.scale[0]), static_cast<float>(node.scale[1]),
                            static_cast<float>(node.scale[2]));
  return local;
}

glm::mat4 node_world(const GltfModel& model, int node) {
  glm::mat4 world(1.0f);
  for (int at = node; at != -1; at = model.nodes[static_cast<size_t>(at)].parent)
    world = to_matrix(model.nodes[static_cast<size_t>(at)].rest_local) * world;
  return world;
}

bool load(const std::string& path, GltfModel& out, std::string& error) {
  tinygltf::Model gltf;
  if (!load_tinygltf(path, gltf, error)) return false;
  out = GltfModel();
  out.source_path = path;
  if (!read_gltf_nodes(gltf, out, error)) return false;
  int mesh_node = -1;
  for (size_t node = 0; node < gltf.nodes.size() && mesh_node == -1; ++node) {
    const tinygltf::Node& candidate = gltf.nodes[node];
    if (candidate.mesh >= 0 && candidate.skin >= 0) mesh_node = static_cast<int>(node);
  }
  if (mesh_node == -1) {
    error = "no node has both a mesh and a skin (the viewer needs a skinned mesh)";
    return false;
  }
  const tinygltf::Node& node = gltf.nodes[static_cast<size_t>(mesh_node)];
  if (node.skin >= static_cast<int>(gltf.skins.size()) ||
      node.mesh >= static_cast<int>(gltf.meshes.size())) {
    error = "nodes[" + std::to_string(mesh_node) + "]: mesh or skin index out of range";
    return false;
  }
  if (!read_gltf_skin(gltf, node.skin, true, out, error)) return false;
  if (!read_gltf_mesh(gltf, node.mesh, out.joints.size(), out.mesh, error)) return false;
  return read_gltf_animations(gltf, out, error);
}

}  // namespace

bool read_gltf_nodes(const tinygltf::Model& gltf, GltfModel& out, std::string& error) {
  const int node_count = static_cast<int>(gltf.nodes.size());
  out.nodes.resize(gltf.nodes.size());
  for (int index = 0; index < node_count; ++index) {
    const tinygltf::Node& source = gltf.nodes[static_cast<size_t>(index)];
    Node& node = out.nodes[static_cast<size_t>(index)];
    node.name = source.name.empty() ? "node_" + std::to_string(index) : source.name;
    node.rest_local = node_rest_local(source);
    node.mesh = source.mesh;
    node.skin = source.skin;
    node.children = source.children;
  }
  for (int index = 0; index < node_count; ++index) {
    for (int child : out.nodes[static_cast<size_t>(index)].children) {
      if (child < 0 || child >= node_count) {
        error = "nodes[" + std::to_string(index) + "].children: node " + std::to_string(child) +
                " does not exist";
        return false;
      }
      Node& child_node = out.nodes[static_cast<size_t>(child)];
      if (child_node.parent != -1) {
        error =
            "nodes[" + std::to_string(child) + "] (\"" + child_node.name + "\") has two parents";
        return false;
      }
      child_node.parent = index;
    }
  }
  for (int index = 0; index < node_count; ++index) {
    int steps = 0;
    for (int at = out.nodes[static_cast<size_t>(index)].parent; at != -1;
         at = out.nodes[static_cast<size_t>(at)].parent) {
      if (++steps > node_count) {
        error = "nodes[" + std::to_string(index) + "]: the node hierarchy has a cycle";
        return false;
      }
    }
  }
  return true;
}

bool read_gltf_skin(const tinygltf::Model& gltf, int skin_index, bool inverse_binds, GltfModel& out,
                    std::string& error) {
  const tinygltf::Skin& skin = gltf.skins[static_cast<size_t>(skin_index)];
  const std::string where = "skins[" + std::to_string(skin_index) + "]";
  if (skin.joints.empty()) {
    error = where + ": the skin has no joints";
    return false;
  }
  std::vector<float> binds;
  if (inverse_binds && skin.inverseBindMatrices >= 0) {
    AccessorData data;
    if (!read_accessor(gltf, skin.inverseBindMatrices, {TINYGLTF_TYPE_MAT4},
                       {TINYGLTF_COMPONENT_TYPE_FLOAT}, data, error)) {
      error = where + ".inverseBindMatrices: " + error;
      return false;
    }
    if (data.count < skin.joints.size()) {
      error = where + ".inverseBindMatrices: " + std::to_string(data.count) + " matrices for " +
              std::to_string(skin.joints.size()) + " joints";
      return false;
    }
    binds.assign(data.values.begin(), data.values.end());
  }
  out.joints.resize(skin.joints.size());
  for (size_t joint_index = 0; joint_index < skin.joints.size(); ++joint_index) {
    const int node = skin.joints[joint_index];
    if (node < 0 || node >= static_cast<int>(out.nodes.size())) {
      error = where + ".joints[" + std::to_string(joint_index) + "]: node " + std::to_string(node) +
              " does not exist";
      return false;
    }
    Joint& joint = out.joints[joint_index];
    joint.node = node;
    joint.name = out.nodes[static_cast<size_t>(node)].name;
    joint.rest_local = out.nodes[static_cast<size_t>(node)].rest_local;
    if (!binds.empty())
      for (int column = 0; column < 4; ++column)
        for (int row = 0; row < 4; ++row)
          joint.inverse_bind[column][row] =
              binds[joint_index * 16 + static_cast<size_t>(column * 4 + row)];
  }
  for (size_t joint_index = 0; joint_index < out.joints.size(); ++joint_index) {
    Joint& joint = out.joints[joint_index];
    if (out.joint_index_of_node(joint.node) != static_cast<int>(joint_index)) {
      error = where + ".joints[" + std::to_string(joint_index) + "]: node " +
              std::to_string(joint.node) + " (\"" + joint.name + "\") is listed twice";
      return false;
    }
    const int parent_node = out.nodes[static_cast<size_t>(joint.node)].parent;
    joint.parent = parent_node == -1 ? -1 : out.joint_index_of_node(parent_node);
    if (inverse_binds && joint.parent == -1 && parent_node != -1)
      joint.root_parent_world = node_world(out, parent_node);
  }
  return true;
}

int GltfModel::joint_index_of_node(int node) const {
  for (size_t joint = 0; joint < joints.size(); ++joint)
    if (joints[joint].node == node) return static_cast<int>(joint);
  return -1;
}

int GltfModel::find_joint(const std::string& name) const {
  for (size_t joint = 0; joint < joints.size(); ++joint)
    if (joints[joint].name == name) return static_cast<int>(joint);
  return -1;
}

std::vector<LocalTransform> GltfModel::rest_pose() const {
  std::vector<LocalTransform> pose;
  pose.reserve(joints.size());
  for (const Joint& joint : joints) pose.push_back(joint.rest_local);
  return pose;
}

std::vector<int> GltfModel::joint_parents() const {
  std::vector<int> parents;
  parents.reserve(joints.size());
  for (const Joint& joint : joints) parents.push_back(joint.parent);
  return parents;
}

bool load_gltf_model(const std::string& path, GltfModel& out, std::string& error) {
  bool ok = false;
  try {
    ok = load(path, out, error);
  } catch (const std::exception& exception) {
    error = std::string("unexpected failure: ") + exception.what();
  } catch (...) {
    error = "unexpected failure";
  }
  if (!ok) error = path + ": " + error;
  return ok;
}

}  // namespace romface_gltf
