// The skinned primitive: positions, normals (computed when absent), up to 8 influences, indices.
#include <algorithm>
#include <cmath>
#include <utility>

#include <tiny_gltf.h>

#include "gltf_accessor.h"
#include "gltf_model.h"
#include "gltf_readers.h"

namespace romface_gltf {
namespace {

const char* const kJointAttributes[] = {"JOINTS_0", "JOINTS_1", "JOINTS_2", "JOINTS_3"};
const char* const kWeightAttributes[] = {"WEIGHTS_0", "WEIGHTS_1", "WEIGHTS_2", "WEIGHTS_3"};

// Converts strips and fans to a triangle list.
bool triangulate(int mode, const std::vector<std::uint32_t>& source,
                 std::vector<std::uint32_t>& triangles, std::string& error) {
  triangles.clear();
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    triangles = source;
    triangles.resize(source.size() / 3 * 3);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 2; i < source.size(); ++i) {
      const bool even = (i % 2) == 0;
      triangles.insert(triangles.end(), {source[i - 2], even ? source[i - 1] : source[i],
                                         even ? source[i] : source[i - 1]});
    }
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t i = 2; i < source.size(); ++i)
      triangles.insert(triangles.end(), {source[0], source[i - 1], source[i]});
  } else {
    error = "primitive mode " + std::to_string(mode) + " is not a triangle mode";
    return false;
  }
  return true;
}

void compute_normals(SkinnedMesh& mesh) {
  mesh.normals.assign(mesh.positions.size(), glm::vec3(0.0f));
  for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    const std::uint32_t a = mesh.indices[i], b = mesh.indices[i + 1], c = mesh.indices[i + 2];
    // Area-weighted: the unnormalised cross product.
    const glm::vec3 face =
        glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
    mesh.normals[a] += face;
    mesh.normals[b] += face;
    mesh.normals[c] += face;
  }
  for (glm::vec3& normal : mesh.normals) {
    const float length = glm::length(normal);
    normal = length > 0.0f ? normal / length : glm::vec3(0.0f, 0.0f, 1.0f);
  }
  mesh.normals_computed = true;
}

// Reads every JOINTS_n/WEIGHTS_n pair, keeps the 8 largest influences per vertex in two vec4
// slots, normalises their sum to 1.
bool read_influences(const tinygltf::Model& gltf, const tinygltf::Primitive& primitive,
                     size_t vertex_count, size_t joint_count, SkinnedMesh& mesh,
                     std::string& error) {
  std::vector<std::vector<std::pair<float, std::uint32_t>>> influences(vertex_count);
  for (size_t set = 0; set < 4; ++set) {
    const auto joints_it = primitive.attributes.find(kJointAttributes[set]);
    const auto weights_it = primitive.attributes.find(kWeightAttributes[set]);
    if (joints_it == primitive.attributes.end() && weights_it == primitive.attributes.end())
      continue;
    if (joints_it == primitive.attributes.end() || weights_it == primitive.attributes.end()) {
      error = std::string(joints_it == primitive.attributes.end() ? kWeightAttributes[set]
                                                                  : kJointAttributes[set]) +
              " has no matching " +
              (joints_it == primitive.attributes.end() ? kJointAttributes[set]
                                                       : kWeightAttributes[set]);
      return false;
    }
    AccessorData joints, weights;
    if (!read_accessor(
            gltf, joints_it->second, {TINYGLTF_TYPE_VEC4},
            {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT}, joints,
            error)) {
      error = std::string(kJointAttributes[set]) + ": " + error;
      return false;
    }
    if (!read_accessor(gltf, weights_it->second, {TINYGLTF_TYPE_VEC4},
                       {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                        TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                       weights, error)) {
      error = std::string(kWeightAttributes[set]) + ": " + error;
      return false;
    }
    if (weights.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT && !weights.normalized) {
      error = std::string(kWeightAttributes[set]) + ": integer weights must be normalized";
      return false;
    }
    if (joints.count != vertex_count || weights.count != vertex_count) {
      error = std::string(kJointAttributes[set]) + "/" + kWeightAttributes[set] + ": " +
              std::to_string(joints.count) + "/" + std::to_string(weights.count) +
              " elements for " + std::to_string(vertex_count) + " vertices";
      return false;
    }
    for (size_t vertex = 0; vertex < vertex_count; ++vertex) {
      for (size_t slot = 0; slot < 4; ++slot) {
        const double weight = weights.values[vertex * 4 + slot];
        const double joint = joints.values[vertex * 4 + slot];
        if (!(weight > 0.0)) continue;
        if (joint >= static_cast<double>(joint_count)) {
          error = std::string(kJointAttributes[set]) + "[" + std::to_string(vertex) + "]: joint " +
                  std::to_string(static_cast<std::uint64_t>(joint)) + " is not in the skin (" +
                  std::to_string(joint_count) + " joints)";
          return false;
        }
        influences[vertex].emplace_back(static_cast<float>(weight),
                                        static_cast<std::uint32_t>(joint));
      }
    }
  }
  for (int set = 0; set < 2; ++set) {
    mesh.joints[set].assign(vertex_count, glm::uvec4(0));
    mesh.weights[set].assign(vertex_count, glm::vec4(0.0f));
  }
  for (size_t vertex = 0; vertex < vertex_count; ++vertex) {
    auto& list = influences[vertex];
    std::stable_sort(list.begin(), list.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    if (list.size() > static_cast<size_t>(kMaxInfluences)) list.resize(kMaxInfluences);
    float sum = 0.0f;
    for (const auto& influence : list) sum += influence.first;
    for (size_t slot = 0; slot < list.size(); ++slot) {
      mesh.joints[slot / 4][vertex][static_cast<int>(slot % 4)] = list[slot].second;
      mesh.weights[slot / 4][vertex][static_cast<int>(slot % 4)] = list[slot].first / sum;
    }
  }
  return true;
}

// POSITION: finite, at least one vertex; the bounds.
bool read_positions(const tinygltf::Model& gltf, const tinygltf::Primitive& primitive,
                    const std::string& where, SkinnedMesh& mesh, std::string& error) {
  const auto position_it = primitive.attributes.find("POSITION");
  if (position_it == primitive.attributes.end()) {
    error = where + ": no POSITION attribute";
    return false;
  }
  AccessorData positions;
  if (!read_accessor(gltf, position_it->second, {TINYGLTF_TYPE_VEC3},
                     {TINYGLTF_COMPONENT_TYPE_FLOAT}, positions, error)) {
    error = where + ".attributes.POSITION: " + error;
    return false;
  }
  const size_t vertex_count = positions.count;
  if (vertex_count == 0) {
    error = where + ": POSITION has no vertices";
    return false;
  }
  mesh.positions.resize(vertex_count);
  mesh.bounds_min = glm::vec3(INFINITY);
  mesh.bounds_max = glm::vec3(-INFINITY);
  for (size_t vertex = 0; vertex < vertex_count; ++vertex) {
    const glm::vec3 p(static_cast<float>(positions.values[vertex * 3]),
                      static_cast<float>(positions.values[vertex * 3 + 1]),
                      static_cast<float>(positions.values[vertex * 3 + 2]));
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      error = where + ".attributes.POSITION[" + std::to_string(vertex) + "] is not finite";
      return false;
    }
    mesh.positions[vertex] = p;
    mesh.bounds_min = glm::min(mesh.bounds_min, p);
    mesh.bounds_max = glm::max(mesh.bounds_max, p);
  }
  return true;
}

// The indices (or, without them, the vertices in order), each of an existing vertex, as
// triangles.
bool read_triangles(const tinygltf::Model& gltf, const tinygltf::Primitive& primitive,
                    const std::string& where, SkinnedMesh& mesh, std::string& error) {
  const size_t vertex_count = mesh.positions.size();
  std::vector<std::uint32_t> source_indices;
  if (primitive.indices >= 0) {
    AccessorData indices;
    if (!read_accessor(
            gltf, primitive.indices, {TINYGLTF_TYPE_SCALAR},
            {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
             TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
            indices, error)) {
      error = where + ".indices: " + error;
      return false;
    }
    source_indices.reserve(indices.count);
    for (size_t i = 0; i < indices.count; ++i) {
      if (indices.values[i] >= static_cast<double>(vertex_count)) {
        error = where + ".indices[" + std::to_string(i) + "]: vertex " +
                std::to_string(static_cast<std::uint64_t>(indices.values[i])) +
                " does not exist (" + std::to_string(vertex_count) + " vertices)";
        return false;
      }
      source_indices.push_back(static_cast<std::uint32_t>(indices.values[i]));
    }
  } else {
    for (size_t i = 0; i < vertex_count; ++i)
      source_indices.push_back(static_cast<std::uint32_t>(i));
  }
  if (!triangulate(primitive.mode, source_indices, mesh.indices, error)) {
    error = where + ": " + error;
    return false;
  }
  return true;
}

// NORMAL, normalised (a zero normal becomes +z); computed from the triangles when absent.
bool read_normals(const tinygltf::Model& gltf, const tinygltf::Primitive& primitive,
                  const std::string& where, SkinnedMesh& mesh, std::string& error) {
  const size_t vertex_count = mesh.positions.size();
  const auto normal_it = primitive.attributes.find("NORMAL");
  if (normal_it == primitive.attributes.end()) {
    compute_normals(mesh);
    return true;
  }
  AccessorData normals;
  if (!read_accessor(gltf, normal_it->second, {TINYGLTF_TYPE_VEC3}, {TINYGLTF_COMPONENT_TYPE_FLOAT},
                     normals, error)) {
    error = where + ".attributes.NORMAL: " + error;
    return false;
  }
  if (normals.count != vertex_count) {
    error = where + ".attributes.NORMAL: " + std::to_string(normals.count) + " normals for " +
            std::to_string(vertex_count) + " vertices";
    return false;
  }
  mesh.normals.resize(vertex_count);
  for (size_t vertex = 0; vertex < vertex_count; ++vertex) {
    const glm::vec3 n(static_cast<float>(normals.values[vertex * 3]),
                      static_cast<float>(normals.values[vertex * 3 + 1]),
                      static_cast<float>(normals.values[vertex * 3 + 2]));
    const float length = glm::length(n);
    mesh.normals[vertex] = length > 0.0f ? n / length : glm::vec3(0.0f, 0.0f, 1.0f);
  }
  return true;
}

}  // namespace

bool read_gltf_mesh(const tinygltf::Model& gltf, int mesh_index, size_t joint_count,
                    SkinnedMesh& mesh, std::string& error) {
  const tinygltf::Mesh& source = gltf.meshes[static_cast<size_t>(mesh_index)];
  const std::string where = "meshes[" + std::to_string(mesh_index) + "].primitives[0]";
  if (source.primitives.empty()) {
    error = "meshes[" + std::to_string(mesh_index) + "] has no primitives";
    return false;
  }
  const tinygltf::Primitive& primitive = source.primitives[0];
  if (!read_positions(gltf, primitive, where, mesh, error) ||
      !read_triangles(gltf, primitive, where, mesh, error) ||
      !read_normals(gltf, primitive, where, mesh, error))
    return false;
  if (!read_influences(gltf, primitive, mesh.positions.size(), joint_count, mesh, error)) {
    error = where + ".attributes." + error;
    return false;
  }
  return true;
}

}  // namespace romface_gltf
