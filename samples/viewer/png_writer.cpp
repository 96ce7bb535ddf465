#include "png_writer.h"

#include <unistd.h>

#include <cstdio>

#include <stb/stb_image_write.h>

namespace romface_viewer {

bool write_png(const std::string& path, int width, int height,
               const std::vector<unsigned char>& rgba, std::string& error) {
  if (width <= 0 || height <= 0 ||
      rgba.size() != static_cast<size_t>(width) * static_cast<size_t>(height) * 4) {
    error = path + ": image size does not match its pixel data";
    return false;
  }
  // A temporary beside it, renamed into place: never a half-written image.
  const std::string temporary = path + ".tmp." + std::to_string(getpid());
  if (!stbi_write_png(temporary.c_str(), width, height, 4, rgba.data(), width * 4)) {
    std::remove(temporary.c_str());
    error = path + ": cannot write the PNG file";
    return false;
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    error = path + ": cannot write the PNG file (renaming its temporary failed)";
    return false;
  }
  return true;
}

}  // namespace romface_viewer
