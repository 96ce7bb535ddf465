// trc_to_take IN.trc OUT.take: a raw baked take of a TRC through the runtime's public take API,
// so the viewer's .take path can be checked against its TRC path on the same frames.
#include <cstdio>
#include <string>
#include <vector>

#include <romface/romface.h>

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
  std::vector<const char*> names;
  for (const std::string& name : trc.marker_names) names.push_back(name.c_str());
  const std::vector<float> markers(trc.positions.begin(), trc.positions.end());
  romface_take_desc desc = {};
  desc.marker_count = names.size();
  desc.marker_names = names.data();
  desc.frame_count = trc.frame_count();
  desc.rate_hz = trc.data_rate_hz;
  desc.times = trc.times.data();
  desc.markers = markers.data();
  desc.units = romface::tools::unit_name(trc.units);
  romface_take* take = nullptr;
  romface_error error;
  if (romface_take_create(&desc, &take, &error) != ROMFACE_OK ||
      romface_take_save_file(take, argv[2], &error) != ROMFACE_OK) {
    std::fprintf(stderr, "%s\n", error.message);
    romface_take_destroy(take);
    return 1;
  }
  romface_take_destroy(take);
  std::printf("wrote %s (%zu frames)\n", argv[2], trc.frame_count());
  return 0;
}
