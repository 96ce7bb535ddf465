// Draws a skinned mesh with GL 3.3 core: one VAO, GPU skinning with 8 influences from a
// std140 block of joint matrices, key + fill + rim lighting on a neutral background, as many
// times per frame as there are faces (each with its own pose and placement).
// Every call needs the GL context current; destroy() before the context goes.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <epoxy/gl.h>
#include <glm/glm.hpp>

namespace romface_gltf {
struct SkinnedMesh;
}

namespace romface_viewer {
using romface_gltf::SkinnedMesh;

// sRGB-encoded clear colour; tests read it back from the image corners.
constexpr unsigned char kBackgroundRgb[3] = {56, 60, 66};

class Renderer {
 public:
  Renderer() = default;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  ~Renderer() { destroy(); }

  // Uploads the mesh. Fails if joint_count exceeds the shader's joint block.
  bool create(const SkinnedMesh& mesh, size_t joint_count, std::string& error);
  void destroy();

  // Sets the viewport and clears the bound framebuffer to the background.
  void clear(int width, int height);
  // Draws the mesh posed by `skinning` (joint_count matrices, model space), placed in the scene
  // by `model`. `highlight` (empty, or one 0..1 value per joint) tints the vertices the joints
  // move: the bones that hit a limit.
  void draw(const glm::mat4& view, const glm::mat4& projection, const glm::mat4& model,
            const std::vector<glm::mat4>& skinning, const std::vector<float>& highlight);

 private:
  GLuint program_ = 0;
  GLuint vertex_array_ = 0;
  GLuint buffers_[6] = {};  // position, normal, joints0, joints1, weights0, weights1
  GLuint index_buffer_ = 0;
  GLuint joint_block_ = 0;
  GLint view_location_ = -1;
  GLint projection_location_ = -1;
  GLint model_location_ = -1;
  GLint highlight_location_ = -1;
  GLsizei index_count_ = 0;
  size_t joint_count_ = 0;
};

}  // namespace romface_viewer
