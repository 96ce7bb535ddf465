// libFuzzer entry for the profile and mapping loaders: any bytes, loaded as both. A load either
// succeeds with an object whose queries hold, or fails with a code and a non-empty message.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "romface/romface.h"

namespace {
void check(bool ok) {
  if (!ok) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  romface_error err;
  romface_profile* profile = nullptr;
  const romface_result pr = romface_profile_load_memory(data, size, nullptr, &profile, &err);
  if (pr == ROMFACE_OK) {
    check(profile != nullptr);
    for (size_t m = 0; m < romface_profile_marker_count(profile); ++m) {
      float rest[3], lo[3], hi[3];
      check(romface_profile_marker_range(profile, m, rest, lo, hi) == ROMFACE_OK);
      for (int k = 0; k < 3; ++k) check(lo[k] <= rest[k] && rest[k] <= hi[k]);
      check(romface_profile_marker_index(profile, romface_profile_marker_name(profile, m)) ==
            int32_t(m));
    }
    romface_profile_destroy(profile);
  } else {
    check(profile == nullptr && err.code == pr && std::strlen(err.message) > 0);
  }
  romface_mapping* mapping = nullptr;
  const romface_result mr = romface_mapping_load_memory(data, size, nullptr, &mapping, &err);
  if (mr == ROMFACE_OK) {
    check(mapping != nullptr);
    for (size_t b = 0; b < romface_mapping_bone_count(mapping); ++b)
      check(romface_mapping_bone_name(mapping, b) != nullptr);
    romface_mapping_destroy(mapping);
  } else {
    check(mapping == nullptr && err.code == mr && std::strlen(err.message) > 0);
  }
  return 0;
}
