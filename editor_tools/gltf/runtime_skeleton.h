// The bridge to the runtime: the skin's joints as a romface_skeleton_desc (names, parents,
// rest locals), and romface_transform poses (what romface_solve writes) as LocalTransforms.
// Bone i of the runtime skeleton is joint i of the skin.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <romface/romface.h>

#include "local_transform.h"

namespace romface_gltf {

struct GltfModel;

class RuntimeSkeleton {
 public:
  explicit RuntimeSkeleton(const GltfModel& model);
  RuntimeSkeleton(const RuntimeSkeleton&) = delete;
  RuntimeSkeleton& operator=(const RuntimeSkeleton&) = delete;

  // Points into this object: valid while it lives.
  const romface_skeleton_desc& desc() const { return desc_; }

 private:
  std::vector<std::string> names_;
  std::vector<const char*> name_pointers_;
  std::vector<std::int32_t> parents_;
  std::vector<romface_transform> rest_pose_;
  romface_skeleton_desc desc_{};
};

romface_transform to_romface_transform(const LocalTransform& transform);
LocalTransform from_romface_transform(const romface_transform& transform);

// Converts a whole runtime pose (count transforms) into `out` (resized to count).
void from_romface_pose(const romface_transform* pose, size_t count,
                       std::vector<LocalTransform>& out);

}  // namespace romface_gltf
