// libFuzzer target for the C3D reader (editor_tools/io/c3d.h): any bytes either parse to a
// consistent take (sizes agree, no infinite coordinate, one time per frame) or fail with a
// message; nothing is read out of bounds (ASan) and no arithmetic is undefined (UBSan).
// Seeds: the real C3D files (tests/fuzz/CMakeLists.txt says how).
#include <cmath>
#include <cstdlib>

#include "c3d.h"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, size_t size) {
  romface::tools::Take take;
  romface::tools::TakeError error;
  romface::tools::C3dInfo info;
  if (romface::tools::parse_c3d(data, size, "fuzz.c3d", take, error, {}, &info)) {
    if (take.positions.size() != take.frame_count() * take.marker_count() * 3) std::abort();
    if (take.times.size() != take.frame_count()) std::abort();
    if (take.marker_count() == 0 || take.frame_count() == 0) std::abort();
    if (!(take.data_rate_hz > 0.0) || !std::isfinite(take.data_rate_hz)) std::abort();
    for (double v : take.positions)
      if (std::isinf(v)) std::abort();
    for (const std::string& name : take.marker_names)
      if (name.empty()) std::abort();
  } else if (error.message.empty()) {
    std::abort();
  }
  // One input in eight again with a subject asked for (its selection path; kept rare for speed).
  if ((size & 7) == 0) {
    romface::tools::C3dReadOptions options;
    options.subject = "S";
    (void)romface::tools::parse_c3d(data, size, "fuzz.c3d", take, error, options);
  }
  return 0;
}
