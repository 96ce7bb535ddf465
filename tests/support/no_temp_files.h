// True when no temporary file of an atomic write of `path` ("path.tmp", "path.tmp.<pid>.<n>")
// is left in its folder.
#pragma once

#include <filesystem>
#include <string>

namespace romface_test {

inline bool no_temp_files_of(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string stem = p.filename().string() + ".tmp";
  const std::filesystem::path folder = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(folder)) return true;
  for (const auto& entry : std::filesystem::directory_iterator(folder))
    if (entry.path().filename().string().rfind(stem, 0) == 0) return false;
  return true;
}

}  // namespace romface_test
