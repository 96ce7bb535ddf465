// The issue-10 actor's recorded take and its default cleaning, shared by fast_events.cpp (cleaned
// markers) and fast_events_bones.cpp (the runtime solve of them). The actor itself is
// synthetic_face.h's make_fast_event_face().
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "clean.h"
#include "synthetic_face.h"

namespace romface_test {

inline std::size_t frame_at(const romface::tools::Take& take, double seconds) {
  return std::min(take.frame_count() - 1, std::size_t(std::lround(seconds * take.data_rate_hz)));
}

// The recorded take with a few holes: a 3-frame gap in the left upper lid on the 150 ms blink's
// closing ramp (filled), a 2 s long one in the left puffer (left: filtered run by run).
inline romface::tools::Take recorded_with_gaps(const FastEventFace& actor) {
  romface::tools::Take take = actor.face.take;
  const double rate = take.data_rate_hz;
  blank(take, actor.face.index("LEyelidUpper"), frame_at(take, 2.96), 3);
  blank(take, actor.face.index("LPuffer"), frame_at(take, 5.0), std::size_t(2 * rate));
  return take;
}

// The default cleaning of a take: gap fill 10 frames, 10 Hz order 4 (CleanSettings' default
// filter: the adaptive one).
inline romface::tools::CleanSettings default_cleaning() {
  romface::tools::CleanSettings s;
  s.max_gap = 10;
  s.cutoff_hz = 10.0;
  s.order = 4;
  return s;
}

}  // namespace romface_test
