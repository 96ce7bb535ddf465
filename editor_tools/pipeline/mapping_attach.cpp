#include "mapping_attach.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "errors.h"
#include "local_transform.h"
#include "skeleton_pose.h"

namespace romface::pipeline {
namespace {

namespace gltf = romface_gltf;

using Influences = std::vector<std::pair<int, double>>;  // joint, weight

Influences vertex_influences(const gltf::SkinnedMesh& mesh, size_t vertex) {
  Influences out;
  for (int set = 0; set < 2; ++set) {
    if (vertex >= mesh.weights[set].size() || vertex >= mesh.joints[set].size()) continue;
    for (int k = 0; k < 4; ++k) {
      const double w = double(mesh.weights[set][vertex][k]);
      if (w > 0.0) out.push_back({int(mesh.joints[set][vertex][k]), w});
    }
  }
  return out;
}

std::vector<glm::dvec3> bind_positions(const gltf::GltfModel& model) {
  std::vector<glm::dvec3> at(model.mesh.positions.size());
  for (size_t v = 0; v < at.size(); ++v) at[v] = glm::dvec3(model.mesh.positions[v]);
  for (uint32_t index : model.mesh.indices)
    if (index >= at.size())
      throw DataError{model.source_path + ": the skinned mesh's index " + std::to_string(index) +
                      " is past its " + std::to_string(at.size()) + " vertices"};
  if (model.mesh.indices.size() < 3)
    throw DataError{model.source_path +
                    ": the skinned mesh has no triangles to attach the markers to"};
  return at;
}

// Every vertex as the rest pose skins it, in the runtime's model space (the module comment).
std::vector<glm::dvec3> rest_model_positions(const gltf::GltfModel& model) {
  gltf::SkeletonPoser poser;
  std::string error;
  if (!poser.create(model, error)) throw DataError{model.source_path + ": " + error};
  const std::vector<gltf::LocalTransform> rest = model.rest_pose();
  poser.pose(rest.data(), rest.size());
  const std::vector<glm::mat4>& skinning = poser.skinning_matrices();
  const size_t joints = model.joints.size();
  std::vector<glm::dmat4> to_model(joints);  // world -> the space of the joint's root's parent
  for (size_t j = 0; j < joints; ++j) {
    size_t root = j;
    while (model.joints[root].parent >= 0) root = size_t(model.joints[root].parent);
    to_model[j] = glm::inverse(glm::dmat4(model.joints[root].root_parent_world));
  }
  const gltf::SkinnedMesh& mesh = model.mesh;
  std::vector<glm::dvec3> out(mesh.positions.size());
  for (size_t v = 0; v < out.size(); ++v) {
    const glm::dvec4 bind(glm::dvec3(mesh.positions[v]), 1.0);
    glm::dvec4 world(0.0);
    double total = 0.0, heaviest = 0.0;
    int heaviest_joint = -1;
    for (const auto& [j, w] : vertex_influences(mesh, v)) {
      if (j < 0 || size_t(j) >= joints) continue;
      world += w * (glm::dmat4(skinning[size_t(j)]) * bind);
      total += w;
      if (w > heaviest) heaviest = w, heaviest_joint = j;
    }
    out[v] = heaviest_joint < 0 ? glm::dvec3(bind)
                                : glm::dvec3(to_model[size_t(heaviest_joint)] * (world / total));
  }
  return out;
}

// The skin point's weights, by bone name (blended_joint_weights).
std::vector<std::pair<std::string, double>> blended_weights(const gltf::GltfModel& model,
                                                            const MeshPoint& point) {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& [j, w] : blended_joint_weights(model.mesh, model.joints.size(), point))
    out.push_back({model.joints[size_t(j)].name, w});
  return out;
}

double rounded(double value) { return std::round(value * 1e6) / 1e6; }

std::string mm_text(double model_units) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f mm", model_units * 1000.0);
  return text;
}

}  // namespace

glm::dvec3 closest_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                               const glm::dvec3& c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {1.0, 0.0, 0.0};
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return {0.0, 1.0, 0.0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return {1.0 - v, v, 0.0};
  }
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return {0.0, 0.0, 1.0};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return {1.0 - w, 0.0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0.0, 1.0 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  if (!std::isfinite(denom)) return {1.0, 0.0, 0.0};  // a degenerate triangle: its first corner
  const double v = vb * denom, w = vc * denom;
  return {1.0 - v - w, v, w};
}

MeshPoint nearest_skin_point(const gltf::SkinnedMesh& mesh, const std::vector<glm::dvec3>& at,
                             const glm::dvec3& p) {
  MeshPoint best;
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const glm::dvec3& a = at[mesh.indices[t]];
    const glm::dvec3& b = at[mesh.indices[t + 1]];
    const glm::dvec3& c = at[mesh.indices[t + 2]];
    const glm::dvec3 bary = closest_on_triangle(p, a, b, c);
    const double d = glm::length(bary.x * a + bary.y * b + bary.z * c - p);
    if (d < best.distance) best = {t, bary, d};
  }
  return best;
}

std::vector<std::pair<int, double>> blended_joint_weights(const gltf::SkinnedMesh& mesh,
                                                          size_t joint_count,
                                                          const MeshPoint& point) {
  std::map<int, double> sum;
  for (int corner = 0; corner < 3; ++corner)
    for (const auto& [j, w] :
         vertex_influences(mesh, mesh.indices[point.triangle + size_t(corner)]))
      if (j >= 0 && size_t(j) < joint_count) sum[j] += point.bary[corner] * w;
  std::vector<std::pair<int, double>> sorted(sum.begin(), sum.end());
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  if (sorted.size() > 8) sorted.resize(8);
  double total = 0.0;
  for (const auto& [j, w] : sorted) total += w;
  std::vector<std::pair<int, double>> out;
  for (const auto& [j, w] : sorted)
    if (w / total >= 1e-6) out.push_back({j, w / total});
  total = 0.0;
  for (const auto& [j, w] : out) total += w;
  for (auto& [j, w] : out) w /= total;
  return out;
}

AttachResult attach_registered(const gltf::GltfModel& model, const std::vector<std::string>& names,
                               const std::vector<glm::dvec3>& registered) {
  const std::vector<glm::dvec3> bind = bind_positions(model);
  const std::vector<glm::dvec3> rest = rest_model_positions(model);
  if (std::none_of(model.mesh.weights[0].begin(), model.mesh.weights[0].end(),
                   [](const glm::vec4& w) { return w.x + w.y + w.z + w.w > 0.0f; }))
    throw DataError{model.source_path + ": the skinned mesh has no skin weights"};
  AttachResult result;
  double sum_squares = 0.0;
  for (size_t m = 0; m < names.size() && m < registered.size(); ++m) {
    const MeshPoint point = nearest_skin_point(model.mesh, bind, registered[m]);
    AttachedMarker attached;
    attached.marker = names[m];
    for (int corner = 0; corner < 3; ++corner)
      attached.position +=
          point.bary[corner] * rest[model.mesh.indices[point.triangle + size_t(corner)]];
    attached.weights = blended_weights(model, point);
    if (attached.weights.empty())  // a point of unweighted skin: what carries the mesh
      throw DataError{model.source_path + ": marker " + in_quotes(names[m]) +
                      " is nearest skin that no joint moves (no skin weights there)"};
    attached.distance = point.distance;
    sum_squares += point.distance * point.distance;
    if (point.distance > (result.markers.empty() ? -1.0 : result.markers[result.farthest].distance))
      result.farthest = result.markers.size();
    result.markers.push_back(std::move(attached));
  }
  result.fit_rms =
      result.markers.empty() ? 0.0 : std::sqrt(sum_squares / double(result.markers.size()));
  return result;
}

double driven_share(const gltf::GltfModel& model,
                    const std::vector<std::pair<std::string, double>>& weights,
                    const std::vector<std::string>& driven) {
  double share = 0.0;
  for (const auto& [bone, weight] : weights)
    for (int j = model.find_joint(bone); j >= 0; j = model.joints[size_t(j)].parent)
      if (std::find(driven.begin(), driven.end(), model.joints[size_t(j)].name) != driven.end()) {
        share += weight;
        break;
      }
  return share;
}

std::vector<std::string> attach_warnings(const gltf::GltfModel& model,
                                         const std::vector<AttachedMarker>& markers,
                                         const std::vector<std::string>& driven,
                                         const std::vector<std::string>& stable) {
  std::vector<std::string> warnings;
  for (const AttachedMarker& a : markers) {
    if (a.distance > kAttachFarFromSkin)
      warnings.push_back("marker " + in_quotes(a.marker) + " sits " + mm_text(a.distance) +
                         " from the skin (more than " + mm_text(kAttachFarFromSkin) +
                         "): the registration is off there, or the marker is not on the face "
                         "(give --landmark pairs, or leave the marker out)");
    if (std::find(stable.begin(), stable.end(), a.marker) != stable.end() ||
        driven_share(model, a.weights, driven) >= kAttachDrivenShare)
      continue;
    std::string list;
    for (const auto& [bone, w] : a.weights) {
      char weight[32];
      std::snprintf(weight, sizeof weight, " %.2f", w);
      list += (list.empty() ? "" : ", ") + bone + weight;
    }
    warnings.push_back("marker " + in_quotes(a.marker) +
                       " sits on skin no driven bone moves (its skin weights: " + list +
                       "): no bone of the mapping can follow it; drive one of these bones or "
                       "a parent of one");
  }
  return warnings;
}

OrderedJson attachments_json(const AttachResult& result) {
  OrderedJson block;
  std::string comment =
      "Where the profile's markers sit on the skin: " + std::to_string(result.markers.size()) +
      " markers registered " + result.how + ", " + mm_text(result.fit_rms) + " RMS from the skin";
  if (!result.markers.empty())
    comment += " (farthest " + result.markers[result.farthest].marker + ", " +
               mm_text(result.markers[result.farthest].distance) + ")";
  block["_comment"] = comment + "; positions at rest in model space, the skin's own weights.";
  block["fit_rms"] = rounded(result.fit_rms);
  OrderedJson markers = OrderedJson::array();
  for (const AttachedMarker& a : result.markers) {
    OrderedJson weights = OrderedJson::object();
    for (const auto& [bone, w] : a.weights) weights[bone] = std::max(rounded(w), 1e-6);
    markers.push_back(
        {{"marker", a.marker},
         {"position", {rounded(a.position.x), rounded(a.position.y), rounded(a.position.z)}},
         {"weights", weights},
         {"distance", rounded(a.distance)}});
  }
  block["markers"] = std::move(markers);
  return block;
}

std::vector<double> distances_to_rest_skin(const gltf::GltfModel& model,
                                           const std::vector<glm::dvec3>& points) {
  bind_positions(model);  // the mesh's indices checked
  const std::vector<glm::dvec3> rest = rest_model_positions(model);
  std::vector<double> out;
  for (const glm::dvec3& p : points)
    out.push_back(nearest_skin_point(model.mesh, rest, p).distance);
  return out;
}

std::vector<std::string> driven_bones(const OrderedJson& mapping) {
  std::vector<std::string> out;
  if (!mapping.is_object() || !mapping.contains("bones") || !mapping["bones"].is_array())
    return out;
  for (const OrderedJson& entry : mapping["bones"])
    if (entry.is_object() && entry.contains("bone") && entry["bone"].is_string())
      out.push_back(entry["bone"].get<std::string>());
  return out;
}

}  // namespace romface::pipeline
