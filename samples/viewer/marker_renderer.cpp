#include "marker_renderer.h"

#include "gl_program.h"

#include <cstddef>

#include <glm/gtc/type_ptr.hpp>

namespace romface_viewer {
namespace {

const char* const kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_colour;
uniform mat4 u_view_projection;
uniform float u_size;
out vec3 v_colour;
void main() {
  v_colour = a_colour;
  gl_Position = u_view_projection * vec4(a_position, 1.0);
  gl_PointSize = u_size;
}
)";

const char* const kFragmentShader = R"(#version 330 core
in vec3 v_colour;
out vec4 f_colour;
void main() {
  vec2 offset = gl_PointCoord - vec2(0.5);
  float radius_squared = dot(offset, offset);
  if (radius_squared > 0.25) discard;
  // A dark rim keeps light markers visible on light skin.
  vec3 colour = radius_squared > 0.16 ? v_colour * 0.35 : v_colour;
  f_colour = vec4(pow(colour, vec3(1.0 / 2.2)), 1.0);
}
)";

const char* const kLineFragmentShader = R"(#version 330 core
in vec3 v_colour;
out vec4 f_colour;
void main() { f_colour = vec4(pow(v_colour, vec3(1.0 / 2.2)), 1.0); }
)";

}  // namespace

bool MarkerRenderer::create(std::string& error) {
  destroy();
  program_ = build_gl_program("marker", kVertexShader, kFragmentShader, error);
  if (!program_) return false;
  view_projection_location_ = glGetUniformLocation(program_, "u_view_projection");
  size_location_ = glGetUniformLocation(program_, "u_size");
  line_program_ = build_gl_program("marker line", kVertexShader, kLineFragmentShader, error);
  if (!line_program_) return false;
  line_view_projection_location_ = glGetUniformLocation(line_program_, "u_view_projection");
  glGenVertexArrays(1, &vertex_array_);
  glGenBuffers(1, &buffer_);
  glBindVertexArray(vertex_array_);
  glBindBuffer(GL_ARRAY_BUFFER, buffer_);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(OverlayPoint),
                        reinterpret_cast<const void*>(offsetof(OverlayPoint, position)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(OverlayPoint),
                        reinterpret_cast<const void*>(offsetof(OverlayPoint, colour)));
  glBindVertexArray(0);
  return true;
}

void MarkerRenderer::destroy() {
  if (buffer_) glDeleteBuffers(1, &buffer_);
  if (vertex_array_) glDeleteVertexArrays(1, &vertex_array_);
  if (program_) glDeleteProgram(program_);
  if (line_program_) glDeleteProgram(line_program_);
  buffer_ = vertex_array_ = program_ = line_program_ = 0;
}

void MarkerRenderer::draw(const glm::mat4& view, const glm::mat4& projection,
                          const std::vector<OverlayPoint>& points, float size_pixels,
                          bool depth_test) {
  if (!program_ || points.empty()) return;
  if (depth_test) glEnable(GL_DEPTH_TEST);
  else glDisable(GL_DEPTH_TEST);
  glEnable(GL_PROGRAM_POINT_SIZE);
  glUseProgram(program_);
  const glm::mat4 view_projection = projection * view;
  glUniformMatrix4fv(view_projection_location_, 1, GL_FALSE, glm::value_ptr(view_projection));
  glUniform1f(size_location_, size_pixels);
  glBindVertexArray(vertex_array_);
  glBindBuffer(GL_ARRAY_BUFFER, buffer_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(points.size() * sizeof(OverlayPoint)),
               points.data(), GL_STREAM_DRAW);
  glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(points.size()));
  glBindVertexArray(0);
  glUseProgram(0);
  glDisable(GL_PROGRAM_POINT_SIZE);
  glEnable(GL_DEPTH_TEST);
}

void MarkerRenderer::draw_lines(const glm::mat4& view, const glm::mat4& projection,
                                const std::vector<OverlayPoint>& ends) {
  if (!line_program_ || ends.size() < 2) return;
  glDisable(GL_DEPTH_TEST);
  glUseProgram(line_program_);
  const glm::mat4 view_projection = projection * view;
  glUniformMatrix4fv(line_view_projection_location_, 1, GL_FALSE, glm::value_ptr(view_projection));
  glBindVertexArray(vertex_array_);
  glBindBuffer(GL_ARRAY_BUFFER, buffer_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(ends.size() * sizeof(OverlayPoint)),
               ends.data(), GL_STREAM_DRAW);
  glDrawArrays(GL_LINES, 0, static_cast<GLsizei>(ends.size() / 2 * 2));
  glBindVertexArray(0);
  glUseProgram(0);
  glEnable(GL_DEPTH_TEST);
}

}  // namespace romface_viewer
