#include "frame_source.h"

#include <cstdio>

namespace romface_viewer {

size_t FrameSource::frame_at(double time) const {
  const size_t count = frame_count();
  if (count == 0) return 0;
  // A tolerance of a thousandth of a frame keeps "time = frame / rate" on that frame despite
  // rounding of the times read from the file.
  const double tolerance = rate_hz() > 0.0 ? 1e-3 / rate_hz() : 1e-6;
  size_t low = 0, high = count;  // first frame later than time is in [low, high]
  while (low < high) {
    const size_t middle = low + (high - low) / 2;
    if (frame_time(middle) <= time + tolerance) low = middle + 1;
    else high = middle;
  }
  return low == 0 ? 0 : low - 1;
}

}  // namespace romface_viewer

namespace romface_viewer {

std::string stalled_message(double seconds_since_frame) {
  char text[96];
  std::snprintf(text, sizeof text, "stalled %.1f s: the face holds, then eases to rest",
                seconds_since_frame);
  return text;
}

}  // namespace romface_viewer
