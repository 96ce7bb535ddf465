#include "png_writer.h"

#include <stb/stb_image_write.h>

namespace romface_viewer {

bool write_png(const std::string& path, int width, int height,
               const std::vector<unsigned char>& rgba, std::string& error) {
  if (width <= 0 || height <= 0 ||
      rgba.size() != static_cast<size_t>(width) * static_cast<size_t>(height) * 4) {
    error = path + ": image size does not match its pixel data";
    return false;
  }
  if (!stbi_write_png(path.c_str(), width, height, 4, rgba.data(), width * 4)) {
    error = path + ": cannot write the PNG file";
    return false;
  }
  return true;
}

}  // namespace romface_viewer
