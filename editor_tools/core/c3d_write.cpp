// C3D writer (in progress: see c3d.h for what it writes).
#include "c3d.h"

namespace romface::tools {

bool write_c3d(const Take&, const std::function<bool(const void*, std::size_t)>&, std::string& error,
               const C3dWriteOptions&) {
  error = "C3D writing is not available yet";
  return false;
}

bool format_c3d(const Take& take, std::string& out, std::string& error, const C3dWriteOptions& options) {
  out.clear();
  return write_c3d(take, [&out](const void* bytes, std::size_t size) {
    out.append(static_cast<const char*>(bytes), size);
    return true;
  }, error, options);
}

bool save_c3d(const std::string& path, const Take& take, TakeError& error, const C3dWriteOptions& options) {
  error = TakeError{};
  error.file = path;
  std::string bytes;
  std::string why;
  if (!format_c3d(take, bytes, why, options)) {
    error.message = why;
    return false;
  }
  return false;
}

}  // namespace romface::tools
