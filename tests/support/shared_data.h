// The shared data set (../shared/data beside the checkout): CI has it, a fresh clone does not.
// A test case that needs it starts with ROMFACE_NEEDS_SHARED_DATA(dir): when `dir` is missing the
// case prints one line naming it and returns, and CTest reports the case Skipped (the real-files
// executables carry SKIP_REGULAR_EXPRESSION "romface-test: SKIPPED: ", tests/tools/CMakeLists.txt).
// The set's place is the build's ROMFACE_SHARED_DATA_DIR, or the environment variable of that
// name when it is set (tests/tools/shared_data_missing.cmake points it at a missing folder).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

namespace romface_test {

inline std::string shared_data_dir() {
  const char* env = std::getenv("ROMFACE_SHARED_DATA_DIR");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string(ROMFACE_SHARED_DATA_DIR);
}

// True when `dir` is a directory; otherwise prints the skip line naming it.
inline bool shared_data_present(const std::string& dir) {
  if (std::filesystem::is_directory(dir)) return true;
  std::cout << "romface-test: SKIPPED: the shared data set is missing: no directory " << dir
            << " (clone the shared data beside the checkout as ../shared, or point the CMake "
               "option or the environment variable ROMFACE_SHARED_DATA_DIR at its data folder)"
            << std::endl;
  return false;
}

}  // namespace romface_test

// Only at the start of a TEST_CASE: nothing may have been checked before a skip.
#define ROMFACE_NEEDS_SHARED_DATA(dir) \
  if (!romface_test::shared_data_present(dir)) return
