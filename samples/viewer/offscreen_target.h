// An offscreen framebuffer for headless screenshots: multisampled colour + depth when the GL
// offers MSAA, resolved into a single-sample framebuffer that is read back as RGBA8.
#pragma once

#include <string>
#include <vector>

#include <epoxy/gl.h>

namespace romface_viewer {

class OffscreenTarget {
 public:
  OffscreenTarget() = default;
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;
  ~OffscreenTarget() { destroy(); }

  // `samples` is clamped to GL_MAX_SAMPLES; 0 or 1 means no MSAA.
  bool create(int width, int height, int samples, std::string& error);
  void destroy();

  void bind() const;  // draw into it
  int samples() const { return samples_; }

  // Resolves and reads the image: width * height * 4 bytes, top row first.
  void read_rgba(std::vector<unsigned char>& pixels) const;

 private:
  int width_ = 0;
  int height_ = 0;
  int samples_ = 0;
  GLuint draw_framebuffer_ = 0;  // multisampled (or the resolve one when samples_ <= 1)
  GLuint resolve_framebuffer_ = 0;
  GLuint renderbuffers_[3] = {};  // draw colour, draw depth, resolve colour
};

}  // namespace romface_viewer
