// One image of a whole headless sequence (--frames): every frame shrunk into a grid, in order,
// left to right then top to bottom, on the first frame's background. GL-free.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace romface_viewer {

class ContactSheet {
 public:
  // Frames of frame_width x frame_height RGBA; the grid has ceil(sqrt(count)) columns (at most
  // 8) and tiles at most max_width / columns pixels wide, never wider than the frames.
  ContactSheet(int frame_width, int frame_height, size_t count, int max_width = 1920);

  // The next frame (frame_width * frame_height * 4 bytes, top row first), box-filtered into its
  // tile. Frames past `count` are ignored.
  void add(const std::vector<unsigned char>& rgba);

  int width() const { return columns_ * tile_width_; }
  int height() const { return rows_ * tile_height_; }
  int tile_width() const { return tile_width_; }
  int tile_height() const { return tile_height_; }
  int columns() const { return columns_; }
  const std::vector<unsigned char>& pixels() const { return pixels_; }  // RGBA, top row first

 private:
  int frame_width_, frame_height_;
  size_t count_, added_ = 0;
  int columns_ = 1, rows_ = 1, tile_width_ = 1, tile_height_ = 1;
  std::vector<unsigned char> pixels_;
};

}  // namespace romface_viewer
