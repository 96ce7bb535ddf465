#include "runtime_skeleton.h"

#include "gltf_model.h"

namespace romface_gltf {

RuntimeSkeleton::RuntimeSkeleton(const GltfModel& model) {
  for (const Joint& joint : model.joints) {
    names_.push_back(joint.name);
    parents_.push_back(joint.parent);
    rest_pose_.push_back(to_romface_transform(joint.rest_local));
  }
  for (const std::string& name : names_) name_pointers_.push_back(name.c_str());
  desc_.bone_count = names_.size();
  desc_.bone_names = name_pointers_.data();
  desc_.parents = parents_.data();
  desc_.rest_pose = rest_pose_.data();
}

romface_transform to_romface_transform(const LocalTransform& transform) {
  romface_transform result;
  for (int axis = 0; axis < 3; ++axis) {
    result.translation[axis] = transform.translation[axis];
    result.scale[axis] = transform.scale[axis];
  }
  result.rotation[0] = transform.rotation.x;
  result.rotation[1] = transform.rotation.y;
  result.rotation[2] = transform.rotation.z;
  result.rotation[3] = transform.rotation.w;
  return result;
}

LocalTransform from_romface_transform(const romface_transform& transform) {
  return make_local_transform(transform.translation, transform.rotation, transform.scale);
}

void from_romface_pose(const romface_transform* pose, size_t count,
                       std::vector<LocalTransform>& out) {
  out.resize(count);
  for (size_t bone = 0; bone < count; ++bone) out[bone] = from_romface_transform(pose[bone]);
}

}  // namespace romface_gltf
