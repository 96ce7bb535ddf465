// The round trip's skin side (roundtrip.h steps b and c): the head's joints posed in double
// precision, linear blend skinning of points, markers attached to the skin, the driven channels
// of the mapping and the two takes' true channel values.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "gltf_model.h"
#include "roundtrip.h"

namespace romface_roundtrip {

// A point riding the skin: p = sum_i w_i * G_i(pose) * IBM_i * rest.
struct SkinPoint {
  glm::dvec3 rest{0.0};
  std::vector<int> joints;
  std::vector<double> weights;
};

struct DoubleTransform {
  glm::dvec3 translation{0.0};
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
  glm::dvec3 scale{1.0};
};

// The head's skeleton in double precision.
class HeadPoser {
 public:
  explicit HeadPoser(const romface_gltf::GltfModel& model);
  size_t joint_count() const { return parents_.size(); }
  const std::vector<DoubleTransform>& rest() const { return rest_; }
  // Model matrices (model_matrices) and skinning matrices (G_i * IBM_i) of `locals`.
  void pose(const std::vector<DoubleTransform>& locals);
  const std::vector<glm::dmat4>& model_matrices() const { return models_; }
  const std::vector<glm::dmat4>& skinning() const { return skinning_; }
  glm::dvec3 skin(const SkinPoint& point) const;
  glm::dvec3 skin_vertex(const romface_gltf::SkinnedMesh& mesh, size_t vertex) const;

 private:
  std::vector<int> parents_, order_;
  std::vector<DoubleTransform> rest_;
  std::vector<glm::dmat4> inverse_binds_, root_parent_worlds_, models_, skinning_;
};

// Vertex `vertex`'s influences (weight > 0) as a SkinPoint.
SkinPoint vertex_point(const romface_gltf::SkinnedMesh& mesh, size_t vertex);

// The nearest point of the skin's triangles to `p`, with the three vertices' weights blended by
// its barycentric coordinates (the 8 largest kept, renormalised).
SkinPoint attach_to_skin(const romface_gltf::SkinnedMesh& mesh, const glm::dvec3& p);

// The mapping's driven channels (limits_space "local" only: throws std::runtime_error otherwise).
std::vector<ChannelSpec> driven_channels(const nlohmann::json& mapping,
                                         const romface_gltf::GltfModel& model);

// Local transforms of the pose whose driven channels take `values` (specs order; rest elsewhere):
// translation = rest + offset; rotation = q(axis_k, angle_k) ... q(axis_0, angle_0) * rest.
std::vector<DoubleTransform> pose_of_values(const HeadPoser& head,
                                            const std::vector<ChannelSpec>& specs,
                                            const double* values);
// A runtime pose's driven channel values (the inverse of pose_of_values, one rotation channel per
// bone).
void values_of_pose(const HeadPoser& head, const std::vector<ChannelSpec>& specs,
                    const romface_transform* pose, double* values);

// A small deterministic generator: uniform doubles in [0, 1) and Gaussians (Box-Muller).
class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ull + 1) {}
  double uniform();
  double gaussian();

 private:
  uint64_t state_;
};

// The performance: frames x channels, smooth sums of sines, each side reaching a random 0.2-0.9
// of its range, rest for rest_seconds at both ends; the mapping's contacts kept (counted in
// `shortfall` where the limits cannot keep one).
std::vector<double> performance_values(const HeadPoser& head, const std::vector<ChannelSpec>& specs,
                                       const nlohmann::json& mapping,
                                       const RoundTripOptions& options, size_t& shortfall);
// The ROM take: rest, then each channel alone to its max and back, then to its min and back.
std::vector<double> rom_values(const std::vector<ChannelSpec>& specs,
                               const RoundTripOptions& options);

}  // namespace romface_roundtrip
