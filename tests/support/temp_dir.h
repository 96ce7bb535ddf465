// A scratch folder for one test process: ROMFACE_TEST_TMP_DIR/<name>.<pid> (CTest runs test
// cases as separate processes in parallel, so every process gets its own), created on first use.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace romface_test {

class TempDir {
 public:
  explicit TempDir(const std::string& name = "test")
      : path_(std::string(ROMFACE_TEST_TMP_DIR) + "/" + name + "." + std::to_string(getpid())) {}

  // PATH/file, the folder created if needed.
  std::string file(const std::string& file) const {
    std::filesystem::create_directories(path_);
    return path_ + "/" + file;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace romface_test
