#include "method_names.h"

#include "romface/romface.h"

namespace romface::pipeline {

std::vector<std::string> method_names(bool with_default) {
  std::vector<std::string> names;
  for (int method = with_default ? ROMFACE_METHOD_DEFAULT : ROMFACE_METHOD_ROM;
       method < ROMFACE_METHOD_COUNT_; ++method)
    names.push_back(romface_method_name(static_cast<romface_method>(method)));
  return names;
}

}  // namespace romface::pipeline
