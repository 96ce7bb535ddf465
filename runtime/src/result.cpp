// Result codes and their messages, generated from the one list in romface.h.
#include "romface/romface.h"

extern "C" uint32_t romface_version(void) {
  return (uint32_t(ROMFACE_VERSION_MAJOR) << 16) | (uint32_t(ROMFACE_VERSION_MINOR) << 8) |
         uint32_t(ROMFACE_VERSION_PATCH);
}

extern "C" const char* romface_result_string(romface_result result) {
  switch (result) {
#define ROMFACE_X_CASE_(name, value, text) \
  case name:                               \
    return text;
    ROMFACE_RESULT_LIST(ROMFACE_X_CASE_)
#undef ROMFACE_X_CASE_
    default:
      return "unknown result code";
  }
}
