#include "offscreen_target.h"

#include <algorithm>
#include <cstring>

namespace romface_viewer {

bool OffscreenTarget::create(int width, int height, int samples, std::string& error) {
  destroy();
  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  width_ = width;
  height_ = height;
  samples_ = std::min(samples, static_cast<int>(max_samples));
  if (samples_ < 2) samples_ = 0;

  glGenRenderbuffers(3, renderbuffers_);
  glBindRenderbuffer(GL_RENDERBUFFER, renderbuffers_[0]);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_RGBA8, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, renderbuffers_[1]);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_DEPTH_COMPONENT24, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, renderbuffers_[2]);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, 0);

  glGenFramebuffers(1, &draw_framebuffer_);
  glBindFramebuffer(GL_FRAMEBUFFER, draw_framebuffer_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                            renderbuffers_[0]);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                            renderbuffers_[1]);
  const GLenum draw_status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glGenFramebuffers(1, &resolve_framebuffer_);
  glBindFramebuffer(GL_FRAMEBUFFER, resolve_framebuffer_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                            renderbuffers_[2]);
  const GLenum resolve_status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (draw_status != GL_FRAMEBUFFER_COMPLETE || resolve_status != GL_FRAMEBUFFER_COMPLETE) {
    error = "offscreen framebuffer " + std::to_string(width) + "x" + std::to_string(height) +
            " is incomplete (status " + std::to_string(draw_status) + "/" +
            std::to_string(resolve_status) + ")";
    destroy();
    return false;
  }
  return true;
}

void OffscreenTarget::destroy() {
  if (draw_framebuffer_) glDeleteFramebuffers(1, &draw_framebuffer_);
  if (resolve_framebuffer_) glDeleteFramebuffers(1, &resolve_framebuffer_);
  if (renderbuffers_[0]) glDeleteRenderbuffers(3, renderbuffers_);
  draw_framebuffer_ = resolve_framebuffer_ = 0;
  for (GLuint& renderbuffer : renderbuffers_) renderbuffer = 0;
}

void OffscreenTarget::bind() const { glBindFramebuffer(GL_FRAMEBUFFER, draw_framebuffer_); }

void OffscreenTarget::read_rgba(std::vector<unsigned char>& pixels) const {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, draw_framebuffer_);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_framebuffer_);
  glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_framebuffer_);
  const size_t row_bytes = static_cast<size_t>(width_) * 4;
  pixels.resize(row_bytes * static_cast<size_t>(height_));
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  // GL's first row is the bottom one; images start at the top.
  std::vector<unsigned char> row(row_bytes);
  for (size_t top = 0, bottom = static_cast<size_t>(height_) - 1; top < bottom; ++top, --bottom) {
    std::memcpy(row.data(), &pixels[top * row_bytes], row_bytes);
    std::memcpy(&pixels[top * row_bytes], &pixels[bottom * row_bytes], row_bytes);
    std::memcpy(&pixels[bottom * row_bytes], row.data(), row_bytes);
  }
}

}  // namespace romface_viewer
