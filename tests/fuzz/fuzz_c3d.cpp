// libFuzzer entry for the C3D reader (editor_tools/core/c3d.h). A take that parses must have
// consistent sizes (positions = frames x markers x 3, one time and frame number per frame) and
// no infinite value (missing samples are NaN); a refusal must say something.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "c3d.h"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  romface::tools::Take take;
  romface::tools::TakeError error;
  if (!romface::tools::parse_c3d(data, size, "fuzz.c3d", take, error)) {
    check(!error.message.empty());
    return 0;
  }
  const std::size_t frames = take.frame_count(), markers = take.marker_count();
  check(take.positions.size() == frames * markers * 3);
  check(take.times.size() == frames);
  for (const double v : take.positions) check(!std::isinf(v));
  for (const double t : take.times) check(std::isfinite(t));
  check(std::isfinite(take.data_rate_hz));
  return 0;
}
