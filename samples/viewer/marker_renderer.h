// Draws the marker overlay: round points of a fixed size in pixels, one colour each, depth-
// tested against the faces (or on top of them), and lines (marker to bone). GL 3.3 core;
// destroy() before the context goes.
#pragma once

#include <string>
#include <vector>

#include <epoxy/gl.h>
#include <glm/glm.hpp>

namespace romface_viewer {

struct OverlayPoint {
  glm::vec3 position;  // model space
  glm::vec3 colour;    // linear RGB
};

class MarkerRenderer {
 public:
  MarkerRenderer() = default;
  MarkerRenderer(const MarkerRenderer&) = delete;
  MarkerRenderer& operator=(const MarkerRenderer&) = delete;
  ~MarkerRenderer() { destroy(); }

  bool create(std::string& error);
  void destroy();
  // depth_test false: drawn over everything (markers on the skin would fight it).
  void draw(const glm::mat4& view, const glm::mat4& projection,
            const std::vector<OverlayPoint>& points, float size_pixels, bool depth_test = true);
  // Pairs of points, each pair a line in the first point's colour; over everything.
  void draw_lines(const glm::mat4& view, const glm::mat4& projection,
                  const std::vector<OverlayPoint>& ends);

 private:
  GLuint program_ = 0;
  GLuint line_program_ = 0;
  GLint line_view_projection_location_ = -1;
  GLuint vertex_array_ = 0;
  GLuint buffer_ = 0;
  GLint view_projection_location_ = -1;
  GLint size_location_ = -1;
};

}  // namespace romface_viewer
