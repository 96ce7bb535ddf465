// What one image shows: one or two posed faces side by side (the second to the right of the
// first) and the marker overlay to the left. Owns the posers and the GL renderers; create() and
// render() need the GL context current.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "marker_overlay.h"
#include "marker_renderer.h"
#include "renderer.h"
#include "skeleton_pose.h"

namespace romface_gltf {
struct GltfModel;
}

namespace romface_viewer {

class OrbitCamera;

class Scene {
 public:
  static constexpr size_t kMaxFaces = 2;

  // GL-free part: posers for both faces, head box. Call before create_gl().
  bool create(const romface_gltf::GltfModel& model, std::string& error);
  bool create_gl(std::string& error);
  void destroy_gl();

  romface_gltf::SkeletonPoser& poser(size_t face) { return posers_[face]; }
  // Per joint 0..1, tints the vertices (bones at a limit); empty: none.
  void set_highlight(size_t face, const std::vector<float>& highlight) {
    highlights_[face] = highlight;
  }
  void set_face_count(size_t count) { face_count_ = count; }
  size_t face_count() const { return face_count_; }
  // Overlay: placement of the markers, fitted once from the profile's rest positions.
  void set_overlay_placement(const OverlayPlacement& placement) { placement_ = placement; }
  const OverlayPlacement& overlay_placement() const { return placement_; }
  // markers/rest: count * 3 floats (capture units, NaN = missing); names give the colours.
  void set_overlay(bool visible, const std::vector<float>& markers, const std::vector<float>& rest,
                   const std::vector<MarkerRegion>& regions);
  // On the face: a line from each (marker index, joint index) pair's marker to its bone, as
  // posed on face 0.
  void set_overlay_drives(const std::vector<std::pair<size_t, int>>& drives) { drives_ = drives; }
  // The bone being tuned, marked on face 0 (-1: none).
  void set_selected_joint(int joint) { selected_joint_ = joint; }

  // Model-space offset of face `face` (face 0 at the origin, face 1 a head width to its right).
  glm::vec3 face_offset(size_t face) const;
  glm::vec3 head_min() const { return head_min_; }
  glm::vec3 head_max() const { return head_max_; }
  // Box around everything shown, for the camera.
  void bounds(glm::vec3& low, glm::vec3& high) const;

  // Clears the whole width x height framebuffer and draws into its part right of `left` pixels
  // (the interactive panel's column; 0 headless).
  void render(int width, int height, const OrbitCamera& camera, int left = 0);

 private:
  const romface_gltf::GltfModel* model_ = nullptr;
  romface_gltf::SkeletonPoser posers_[kMaxFaces];
  std::vector<float> highlights_[kMaxFaces];
  size_t face_count_ = 1;
  glm::vec3 head_min_{0.0f}, head_max_{0.0f};
  OverlayPlacement placement_;
  bool overlay_visible_ = false;
  std::vector<OverlayPoint> overlay_points_;
  std::vector<OverlayPoint> rest_points_;
  std::vector<glm::vec3> marker_positions_;  // per marker, NaN when missing
  std::vector<std::pair<size_t, int>> drives_;
  int selected_joint_ = -1;
  Renderer renderer_;
  MarkerRenderer marker_renderer_;
};

}  // namespace romface_viewer
