#include "renderer.h"

#include <glm/gtc/type_ptr.hpp>

#include "gltf_model.h"
#include "skin_shader.h"

namespace romface_viewer {
using namespace romface_gltf;
namespace {

template <typename T>
void upload_attribute(GLuint buffer, const std::vector<T>& data, GLuint location, GLint size,
                      GLenum type, bool integer) {
  glBindBuffer(GL_ARRAY_BUFFER, buffer);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(T)), data.data(),
               GL_STATIC_DRAW);
  glEnableVertexAttribArray(location);
  if (integer) glVertexAttribIPointer(location, size, type, 0, nullptr);
  else glVertexAttribPointer(location, size, type, GL_FALSE, 0, nullptr);
}

}  // namespace

bool Renderer::create(const SkinnedMesh& mesh, size_t joint_count, std::string& error) {
  destroy();
  if (joint_count == 0 || joint_count > static_cast<size_t>(kMaxShaderJoints)) {
    error = "the skin has " + std::to_string(joint_count) + " joints; the renderer supports 1 to " +
            std::to_string(kMaxShaderJoints);
    return false;
  }
  program_ = create_skin_program(error);
  if (!program_) return false;
  view_location_ = glGetUniformLocation(program_, "u_view");
  projection_location_ = glGetUniformLocation(program_, "u_projection");
  model_location_ = glGetUniformLocation(program_, "u_model");
  highlight_location_ = glGetUniformLocation(program_, "u_highlight");

  glGenVertexArrays(1, &vertex_array_);
  glBindVertexArray(vertex_array_);
  glGenBuffers(6, buffers_);
  upload_attribute(buffers_[0], mesh.positions, kAttributePosition, 3, GL_FLOAT, false);
  upload_attribute(buffers_[1], mesh.normals, kAttributeNormal, 3, GL_FLOAT, false);
  upload_attribute(buffers_[2], mesh.joints[0], kAttributeJoints0, 4, GL_UNSIGNED_INT, true);
  upload_attribute(buffers_[3], mesh.joints[1], kAttributeJoints1, 4, GL_UNSIGNED_INT, true);
  upload_attribute(buffers_[4], mesh.weights[0], kAttributeWeights0, 4, GL_FLOAT, false);
  upload_attribute(buffers_[5], mesh.weights[1], kAttributeWeights1, 4, GL_FLOAT, false);
  glGenBuffers(1, &index_buffer_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_buffer_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint32_t)),
               mesh.indices.data(), GL_STATIC_DRAW);
  index_count_ = static_cast<GLsizei>(mesh.indices.size());
  glBindVertexArray(0);

  glGenBuffers(1, &joint_block_);
  glBindBuffer(GL_UNIFORM_BUFFER, joint_block_);
  glBufferData(GL_UNIFORM_BUFFER, static_cast<GLsizeiptr>(kMaxShaderJoints * sizeof(glm::mat4)),
               nullptr, GL_DYNAMIC_DRAW);
  glBindBuffer(GL_UNIFORM_BUFFER, 0);
  joint_count_ = joint_count;

  const GLenum gl_error = glGetError();
  if (gl_error != GL_NO_ERROR) {
    error = "GL error " + std::to_string(gl_error) + " while uploading the mesh";
    destroy();
    return false;
  }
  return true;
}

void Renderer::destroy() {
  if (joint_block_) glDeleteBuffers(1, &joint_block_);
  if (index_buffer_) glDeleteBuffers(1, &index_buffer_);
  if (buffers_[0]) glDeleteBuffers(6, buffers_);
  if (vertex_array_) glDeleteVertexArrays(1, &vertex_array_);
  if (program_) glDeleteProgram(program_);
  program_ = vertex_array_ = index_buffer_ = joint_block_ = 0;
  for (GLuint& buffer : buffers_) buffer = 0;
  view_location_ = projection_location_ = model_location_ = highlight_location_ = -1;
  index_count_ = 0;
  joint_count_ = 0;
}

void Renderer::clear(int width, int height) {
  glViewport(0, 0, width, height);
  glClearColor(kBackgroundRgb[0] / 255.0f, kBackgroundRgb[1] / 255.0f, kBackgroundRgb[2] / 255.0f,
               1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void Renderer::draw(const glm::mat4& view, const glm::mat4& projection, const glm::mat4& model,
                    const std::vector<glm::mat4>& skinning, const std::vector<float>& highlight) {
  if (!program_) return;
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);  // the head is an open mesh (neck, eye sockets): show both sides

  const size_t count = skinning.size() < joint_count_ ? skinning.size() : joint_count_;
  glBindBuffer(GL_UNIFORM_BUFFER, joint_block_);
  glBufferSubData(GL_UNIFORM_BUFFER, 0, static_cast<GLsizeiptr>(count * sizeof(glm::mat4)),
                  skinning.data());
  glBindBuffer(GL_UNIFORM_BUFFER, 0);
  glBindBufferBase(GL_UNIFORM_BUFFER, kJointBlockBinding, joint_block_);

  glUseProgram(program_);
  glUniformMatrix4fv(view_location_, 1, GL_FALSE, glm::value_ptr(view));
  glUniformMatrix4fv(projection_location_, 1, GL_FALSE, glm::value_ptr(projection));
  glUniformMatrix4fv(model_location_, 1, GL_FALSE, glm::value_ptr(model));
  float joint_highlight[kMaxShaderJoints] = {};
  for (size_t joint = 0; joint < highlight.size() && joint < count; ++joint)
    joint_highlight[joint] = highlight[joint];
  glUniform4fv(highlight_location_, kMaxShaderJoints / 4, joint_highlight);
  glBindVertexArray(vertex_array_);
  glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
  glUseProgram(0);
}

}  // namespace romface_viewer
