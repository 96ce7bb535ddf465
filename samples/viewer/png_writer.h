// Writes RGBA8 images as PNG (stb_image_write).
#pragma once

#include <string>
#include <vector>

namespace romface_viewer {

// `rgba` holds width * height * 4 bytes, top row first. False with `error` on failure.
bool write_png(const std::string& path, int width, int height,
               const std::vector<unsigned char>& rgba, std::string& error);

}  // namespace romface_viewer
