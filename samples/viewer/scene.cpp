#include "scene.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "gltf_model.h"
#include "orbit_camera.h"

namespace romface_viewer {

bool Scene::create(const romface_gltf::GltfModel& model, std::string& error) {
  model_ = &model;
  for (romface_gltf::SkeletonPoser& poser : posers_) {
    if (!poser.create(model, error)) {
      error = model.source_path + ": " + error;
      return false;
    }
    const std::vector<romface_gltf::LocalTransform> rest = model.rest_pose();
    poser.pose(rest.data(), rest.size());
  }
  head_min_ = model.mesh.bounds_min;
  head_max_ = model.mesh.bounds_max;
  placement_ = fit_overlay(nullptr, 0, head_min_, head_max_);
  return true;
}

bool Scene::create_gl(std::string& error) {
  if (!renderer_.create(model_->mesh, model_->joints.size(), error)) {
    error = model_->source_path + ": " + error;
    return false;
  }
  return marker_renderer_.create(error);
}

void Scene::destroy_gl() {
  renderer_.destroy();
  marker_renderer_.destroy();
}

void Scene::set_overlay(bool visible, const std::vector<float>& markers,
                        const std::vector<float>& rest, const std::vector<MarkerRegion>& regions) {
  overlay_visible_ = visible;
  overlay_points_.clear();
  rest_points_.clear();
  marker_positions_.assign(regions.size(), glm::vec3(NAN));
  if (!visible) return;
  for (size_t marker = 0; marker < regions.size(); ++marker) {
    const float* position = &markers[marker * 3];
    if (std::isfinite(position[0]) && std::isfinite(position[1]) && std::isfinite(position[2])) {
      marker_positions_[marker] = placement_.to_model(position);
      overlay_points_.push_back({marker_positions_[marker], marker_region_colour(regions[marker])});
    }
    // Beside the head, a grey dot where each marker rests (on the face the skin shows it).
    if (!placement_.on_face)
      rest_points_.push_back({placement_.to_model(&rest[marker * 3]), glm::vec3(0.30f)});
  }
}

glm::vec3 Scene::face_offset(size_t face) const {
  return glm::vec3(1.15f * (head_max_.x - head_min_.x) * static_cast<float>(face), 0.0f, 0.0f);
}

void Scene::bounds(glm::vec3& low, glm::vec3& high) const {
  low = head_min_;
  high = head_max_ + face_offset(face_count_ - 1);
  if (overlay_visible_ && !placement_.on_face) {
    low = glm::min(low, placement_.model_min);
    high = glm::max(high, placement_.model_max);
  }
}

void Scene::render(int width, int height, const OrbitCamera& camera, int left) {
  renderer_.clear(width, height);
  left = std::clamp(left, 0, width - 1);
  glViewport(left, 0, width - left, height);
  const float aspect = static_cast<float>(width - left) / static_cast<float>(height);
  const glm::mat4 view = camera.view();
  const glm::mat4 projection = camera.projection(aspect);
  for (size_t face = 0; face < face_count_; ++face)
    renderer_.draw(view, projection, glm::translate(glm::mat4(1.0f), face_offset(face)),
                   posers_[face].skinning_matrices(), highlights_[face]);
  // Sizes follow the image so headless renders of any size look alike.
  const std::vector<glm::mat4>& posed = posers_[0].model_matrices();
  if (selected_joint_ >= 0 && static_cast<size_t>(selected_joint_) < posed.size()) {
    const float size = std::max(6.0f, static_cast<float>(height) / 40.0f);
    marker_renderer_.draw(
        view, projection,
        {{glm::vec3(posed[static_cast<size_t>(selected_joint_)][3]), glm::vec3(1.0f, 1.0f, 1.0f)}},
        size, false);
  }
  if (overlay_visible_) {
    const float size = std::max(3.0f, static_cast<float>(height) / 70.0f);
    if (placement_.on_face) {
      // Over face 0: a line from each marker to the bone it drives, then the markers on top.
      std::vector<OverlayPoint> ends;
      const std::vector<glm::mat4>& joints = posers_[0].model_matrices();
      for (const auto& [marker, joint] : drives_) {
        if (marker >= marker_positions_.size() || joint < 0 ||
            static_cast<size_t>(joint) >= joints.size())
          continue;
        const glm::vec3 from = marker_positions_[marker];
        if (!std::isfinite(from.x)) continue;
        const glm::vec3 colour(0.95f, 0.95f, 0.95f);
        ends.push_back({from, colour});
        ends.push_back({glm::vec3(joints[static_cast<size_t>(joint)][3]), colour});
      }
      marker_renderer_.draw_lines(view, projection, ends);
      marker_renderer_.draw(view, projection, overlay_points_, size, false);
    } else {
      // Current positions first: where a marker sits at rest its grey rest dot stays hidden.
      marker_renderer_.draw(view, projection, overlay_points_, size);
      marker_renderer_.draw(view, projection, rest_points_, 0.6f * size);
    }
  }
}

}  // namespace romface_viewer
