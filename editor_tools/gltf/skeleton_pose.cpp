#include "skeleton_pose.h"

#include <cassert>

#include "gltf_model.h"

namespace romface_gltf {

bool build_evaluation_order(const std::vector<int>& parents, std::vector<int>& order,
                            std::string& error) {
  const int count = static_cast<int>(parents.size());
  for (int joint = 0; joint < count; ++joint) {
    const int parent = parents[static_cast<size_t>(joint)];
    if (parent < -1 || parent >= count || parent == joint) {
      error = "joint " + std::to_string(joint) + ": parent " + std::to_string(parent) +
              " is not a joint index (or is the joint itself)";
      return false;
    }
  }
  // Each joint in index order, preceded by its not yet placed ancestors: an input that already
  // lists parents first keeps its order. A walk longer than the joint count is a cycle.
  std::vector<bool> placed(parents.size(), false);
  std::vector<int> chain;
  order.clear();
  order.reserve(parents.size());
  for (int joint = 0; joint < count; ++joint) {
    chain.clear();
    for (int at = joint; at != -1 && !placed[static_cast<size_t>(at)];
         at = parents[static_cast<size_t>(at)]) {
      if (static_cast<int>(chain.size()) == count) {
        error = "joint " + std::to_string(joint) + " is on a parent cycle";
        return false;
      }
      chain.push_back(at);
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      placed[static_cast<size_t>(*it)] = true;
      order.push_back(*it);
    }
  }
  return true;
}

bool SkeletonPoser::create(const std::vector<int>& parents,
                           const std::vector<glm::mat4>& inverse_binds,
                           const std::vector<glm::mat4>& root_parent_worlds, std::string& error) {
  if (inverse_binds.size() != parents.size() ||
      (!root_parent_worlds.empty() && root_parent_worlds.size() != parents.size())) {
    error = "skeleton arrays differ in size";
    return false;
  }
  if (!build_evaluation_order(parents, order_, error)) return false;
  parents_ = parents;
  inverse_binds_ = inverse_binds;
  root_parent_worlds_ = root_parent_worlds.empty()
                            ? std::vector<glm::mat4>(parents.size(), glm::mat4(1.0f))
                            : root_parent_worlds;
  models_.assign(parents.size(), glm::mat4(1.0f));
  skinning_.assign(parents.size(), glm::mat4(1.0f));
  return true;
}

bool SkeletonPoser::create(const GltfModel& model, std::string& error) {
  std::vector<glm::mat4> inverse_binds, root_parent_worlds;
  for (const Joint& joint : model.joints) {
    inverse_binds.push_back(joint.inverse_bind);
    root_parent_worlds.push_back(joint.root_parent_world);
  }
  return create(model.joint_parents(), inverse_binds, root_parent_worlds, error);
}

void SkeletonPoser::pose(const LocalTransform* locals, size_t count) {
  assert(count == parents_.size() && "one local transform per joint");
  (void)count;
  for (int joint : order_) {
    const size_t index = static_cast<size_t>(joint);
    const int parent = parents_[index];
    const glm::mat4& above =
        parent == -1 ? root_parent_worlds_[index] : models_[static_cast<size_t>(parent)];
    models_[index] = above * to_matrix(locals[index]);
    skinning_[index] = models_[index] * inverse_binds_[index];
  }
}

}  // namespace romface_gltf
