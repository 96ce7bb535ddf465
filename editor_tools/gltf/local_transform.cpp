#include "local_transform.h"

#include <glm/gtc/matrix_transform.hpp>

namespace romface_gltf {

glm::mat4 to_matrix(const LocalTransform& transform) {
  glm::mat4 matrix = glm::mat4_cast(transform.rotation);
  matrix[0] *= transform.scale.x;
  matrix[1] *= transform.scale.y;
  matrix[2] *= transform.scale.z;
  matrix[3] = glm::vec4(transform.translation, 1.0f);
  return matrix;
}

LocalTransform decompose(const glm::mat4& matrix) {
  LocalTransform result;
  result.translation = glm::vec3(matrix[3]);
  glm::vec3 axes[3] = {glm::vec3(matrix[0]), glm::vec3(matrix[1]), glm::vec3(matrix[2])};
  result.scale = glm::vec3(glm::length(axes[0]), glm::length(axes[1]), glm::length(axes[2]));
  if (glm::dot(glm::cross(axes[0], axes[1]), axes[2]) < 0.0f) result.scale.x = -result.scale.x;
  glm::mat3 rotation(1.0f);
  for (int axis = 0; axis < 3; ++axis) {
    if (result.scale[axis] != 0.0f) rotation[axis] = axes[axis] / result.scale[axis];
  }
  result.rotation = glm::normalize(glm::quat_cast(rotation));
  return result;
}

LocalTransform make_local_transform(const float translation[3], const float rotation_xyzw[4],
                                    const float scale[3]) {
  LocalTransform result;
  result.translation = glm::vec3(translation[0], translation[1], translation[2]);
  result.rotation =
      glm::quat(rotation_xyzw[3], rotation_xyzw[0], rotation_xyzw[1], rotation_xyzw[2]);
  result.scale = glm::vec3(scale[0], scale[1], scale[2]);
  return result;
}

}  // namespace romface_gltf
