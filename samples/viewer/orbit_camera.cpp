#include "orbit_camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace romface_viewer {

void OrbitCamera::frame(const glm::vec3& bounds_min, const glm::vec3& bounds_max, float aspect) {
  target_ = 0.5f * (bounds_min + bounds_max);
  const glm::vec3 half_size = glm::max(0.5f * (bounds_max - bounds_min), glm::vec3(1e-4f));
  radius_ = glm::length(half_size);
  // Fit the box's height and its widest horizontal extent (any yaw) in front of its near face.
  const float tan_vertical = std::tan(glm::radians(kVerticalFovDegrees) * 0.5f);
  const float tan_horizontal = tan_vertical * std::max(aspect, 1e-3f);
  const float half_width = std::max(half_size.x, half_size.z);
  const float margin = 1.15f;
  distance_ =
      margin * std::max(half_size.y / tan_vertical, half_width / tan_horizontal) + half_width;
}

void OrbitCamera::set_angles(float yaw_degrees, float pitch_degrees) {
  yaw_ = yaw_degrees;
  pitch_ = std::clamp(pitch_degrees, -89.0f, 89.0f);
}

void OrbitCamera::orbit(float delta_yaw_degrees, float delta_pitch_degrees) {
  set_angles(std::fmod(yaw_ + delta_yaw_degrees, 360.0f), pitch_ + delta_pitch_degrees);
}

void OrbitCamera::zoom(float wheel_steps) {
  distance_ = std::clamp(distance_ * std::pow(0.9f, wheel_steps), radius_ * 0.2f, radius_ * 50.0f);
}

glm::vec3 OrbitCamera::eye() const {
  const float yaw = glm::radians(yaw_);
  const float pitch = glm::radians(pitch_);
  const glm::vec3 direction(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                            std::cos(yaw) * std::cos(pitch));
  return target_ + distance_ * direction;
}

glm::mat4 OrbitCamera::view() const {
  return glm::lookAt(eye(), target_, glm::vec3(0.0f, 1.0f, 0.0f));
}

glm::mat4 OrbitCamera::projection(float aspect) const {
  const float near_plane = std::max(distance_ - radius_ * 2.0f, distance_ * 0.01f);
  const float far_plane = distance_ + radius_ * 2.0f;
  return glm::perspective(glm::radians(kVerticalFovDegrees), aspect, near_plane, far_plane);
}

}  // namespace romface_viewer
