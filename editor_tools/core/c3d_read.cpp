// C3D reader (in progress: see c3d.h for what it reads).
#include "c3d.h"

namespace romface::tools {

bool looks_like_c3d(const void* data, std::size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  return size >= 2 && bytes[1] == 0x50 && bytes[0] >= 2;
}

bool parse_c3d(const void*, std::size_t, std::string_view file_name, Take&, TakeError& error,
               const C3dReadOptions&, C3dInfo*) {
  error = TakeError{};
  error.file = std::string(file_name);
  error.message = "C3D reading is not available yet";
  return false;
}

bool load_c3d(const std::string& path, Take& take, TakeError& error, const C3dReadOptions& options,
              C3dInfo* info) {
  return parse_c3d(nullptr, 0, path, take, error, options, info);
}

}  // namespace romface::tools
