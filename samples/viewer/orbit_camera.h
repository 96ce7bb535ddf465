// Orbit camera around a target: yaw about +Y (0 looks at the face from +Z), pitch up/down,
// distance along the view direction. Frames a bounding box at creation.
#pragma once

#include <glm/glm.hpp>

namespace romface_viewer {

class OrbitCamera {
 public:
  static constexpr float kVerticalFovDegrees = 30.0f;

  // Targets the box centre at a distance where the box's bounding sphere fills the view at
  // `aspect` (width / height) with a small margin.
  void frame(const glm::vec3& bounds_min, const glm::vec3& bounds_max, float aspect);

  void set_angles(float yaw_degrees, float pitch_degrees);
  void orbit(float delta_yaw_degrees, float delta_pitch_degrees);  // pitch clamped to +-89
  void zoom(float wheel_steps);                                    // positive steps move closer

  glm::vec3 eye() const;
  glm::mat4 view() const;
  glm::mat4 projection(float aspect) const;

  float yaw_degrees() const { return yaw_; }
  float pitch_degrees() const { return pitch_; }
  float distance() const { return distance_; }

 private:
  glm::vec3 target_{0.0f};
  float yaw_ = 0.0f;
  float pitch_ = 0.0f;
  float distance_ = 1.0f;
  float radius_ = 0.5f;
};

}  // namespace romface_viewer
