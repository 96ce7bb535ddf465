// A joint's local transform in parent space, glTF convention: matrix = T * R * S.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace romface_gltf {

struct LocalTransform {
  glm::vec3 translation{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // glm order (w, x, y, z); identity
  glm::vec3 scale{1.0f};
};

// T * R * S.
glm::mat4 to_matrix(const LocalTransform& transform);

// Splits an affine matrix without shear into T, R, S (negative determinant flips scale.x).
LocalTransform decompose(const glm::mat4& matrix);

// From glTF/romface order: rotation as (x, y, z, w).
LocalTransform make_local_transform(const float translation[3], const float rotation_xyzw[4],
                                    const float scale[3]);

}  // namespace romface_gltf
