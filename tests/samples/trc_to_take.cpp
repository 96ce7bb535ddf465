// trc_to_take IN.trc OUT.take: a raw baked take of a TRC through the runtime's public take API,
// so the viewer's .take path can be checked against its TRC path on the same frames.
#include <cstdio>
#include <string>

#include <romface/romface.h>

#include "take_io.h"
#include "trc.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: trc_to_take IN.trc OUT.take\n");
    return 2;
  }
  romface::tools::Take trc;
  romface::tools::TakeError trc_error;
  if (!romface::tools::load_trc(argv[1], trc, trc_error)) {
    std::fprintf(stderr, "%s\n", trc_error.to_string().c_str());
    return 1;
  }
  // The tools' one conversion (times checked: a Time column that is not finite and
  // non-decreasing gives frame / rate).
  std::string why;
  const romface::tools::BakedTake take = romface::tools::make_baked_take(trc, false, why);
  if (!take) {
    std::fprintf(stderr, "%s\n", why.c_str());
    return 1;
  }
  romface_error error;
  if (romface_take_save_file(take.get(), argv[2], &error) != ROMFACE_OK) {
    std::fprintf(stderr, "%s\n", error.message);
    return 1;
  }
  std::printf("wrote %s (%zu frames)\n", argv[2], trc.frame_count());
  return 0;
}
