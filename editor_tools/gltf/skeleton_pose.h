// Local joint transforms -> model matrices -> skinning matrices. No GL; unit-tested alone.
// Joints may come in any order (a child before its parent is fine); the evaluation order is
// fixed once, when the poser is created, and pose() never allocates.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "local_transform.h"

namespace romface_gltf {

struct GltfModel;

// Parent-before-child order of joints given parents[i] (-1 for a root). Returns false with
// `error` naming the joint when a parent index is out of range or the parents form a cycle.
bool build_evaluation_order(const std::vector<int>& parents, std::vector<int>& order,
                            std::string& error);

class SkeletonPoser {
 public:
  // parents, inverse_binds and root_parent_worlds have one entry per joint; root_parent_worlds
  // may be empty (identity): it is the world matrix above each root joint.
  bool create(const std::vector<int>& parents, const std::vector<glm::mat4>& inverse_binds,
              const std::vector<glm::mat4>& root_parent_worlds, std::string& error);
  bool create(const GltfModel& model, std::string& error);

  size_t joint_count() const { return parents_.size(); }

  // `locals` holds joint_count() transforms in joint order (e.g. the runtime's output).
  void pose(const LocalTransform* locals, size_t count);

  const std::vector<glm::mat4>& model_matrices() const { return models_; }
  const std::vector<glm::mat4>& skinning_matrices() const { return skinning_; }

 private:
  std::vector<int> parents_;
  std::vector<int> order_;
  std::vector<glm::mat4> inverse_binds_;
  std::vector<glm::mat4> root_parent_worlds_;
  std::vector<glm::mat4> models_;
  std::vector<glm::mat4> skinning_;
};

}  // namespace romface_gltf
