#include "contact_sheet.h"

#include <algorithm>
#include <cmath>

namespace romface_viewer {

ContactSheet::ContactSheet(int frame_width, int frame_height, size_t count, int max_width)
    : frame_width_(std::max(frame_width, 1)),
      frame_height_(std::max(frame_height, 1)),
      count_(count) {
  columns_ = std::clamp(static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count)))), 1, 8);
  rows_ = std::max(1, static_cast<int>((count + size_t(columns_) - 1) / size_t(columns_)));
  tile_width_ = std::clamp(max_width / columns_, 1, frame_width_);
  tile_height_ = std::max(1, static_cast<int>(std::lround(static_cast<double>(tile_width_) *
                                                          frame_height_ / frame_width_)));
  pixels_.assign(size_t(width()) * size_t(height()) * 4, 0);
  for (size_t i = 3; i < pixels_.size(); i += 4) pixels_[i] = 255;
}

void ContactSheet::add(const std::vector<unsigned char>& rgba) {
  if (added_ >= count_ || rgba.size() != size_t(frame_width_) * size_t(frame_height_) * 4) return;
  if (added_ == 0)  // the first frame's background behind every tile
    for (size_t i = 0; i < pixels_.size(); i += 4) std::copy_n(rgba.data(), 4, &pixels_[i]);
  const int column = static_cast<int>(added_ % size_t(columns_));
  const int row = static_cast<int>(added_ / size_t(columns_));
  for (int ty = 0; ty < tile_height_; ++ty) {
    const int y0 = ty * frame_height_ / tile_height_;
    const int y1 = std::max(y0 + 1, (ty + 1) * frame_height_ / tile_height_);
    for (int tx = 0; tx < tile_width_; ++tx) {
      const int x0 = tx * frame_width_ / tile_width_;
      const int x1 = std::max(x0 + 1, (tx + 1) * frame_width_ / tile_width_);
      unsigned sum[4] = {0, 0, 0, 0};
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
          for (int c = 0; c < 4; ++c)
            sum[c] += rgba[(size_t(y) * size_t(frame_width_) + size_t(x)) * 4 + size_t(c)];
      const unsigned n = unsigned((y1 - y0) * (x1 - x0));
      unsigned char* out = &pixels_[(size_t(row * tile_height_ + ty) * size_t(width()) +
                                     size_t(column * tile_width_ + tx)) *
                                    4];
      for (int c = 0; c < 4; ++c) out[c] = static_cast<unsigned char>((sum[c] + n / 2) / n);
    }
  }
  ++added_;
}

}  // namespace romface_viewer
