// What the fuzz targets of the editor tools share: a failed check that names its line, a private
// folder for the readers that take a path (the glTF loader, the profile and bake loaders), and
// the project's sample data (read at start-up only, never per input).
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#ifndef ROMFACE_FUZZ_SOURCE_DIR
#error "ROMFACE_FUZZ_SOURCE_DIR (the source tree, for the sample data) is set by CMakeLists.txt"
#endif

namespace romface::fuzz {

// Prints "fuzz: <what>: <detail> (line N)" (line 0: not a check) and aborts: libFuzzer then
// writes the input as a crash.
[[noreturn]] inline void fail_at(const char* what, int line, const std::string& detail) {
  std::fprintf(stderr, "fuzz: %s%s%s (line %d)\n", what, detail.empty() ? "" : ": ", detail.c_str(),
               line);
  std::abort();
}
#define FUZZ_CHECK(ok)                                    \
  do {                                                    \
    if (!(ok)) romface::fuzz::fail_at(#ok, __LINE__, ""); \
  } while (0)
#define FUZZ_CHECK_MSG(ok, detail)                            \
  do {                                                        \
    if (!(ok)) romface::fuzz::fail_at(#ok, __LINE__, detail); \
  } while (0)

// A C++ exception other than the tools' DataError escaping a stage is a bug (the CLI would print
// "internal error: ..."): report it as a crash, with its text.
[[noreturn]] inline void unexpected_exception(const char* stage) {
  try {
    throw;
  } catch (const std::exception& e) {
    fail_at(stage, 0, std::string("exception escaped: ") + e.what());
  } catch (...) {
    fail_at(stage, 0, "unknown exception escaped");
  }
}

// A folder of this process (under $TMPDIR or /tmp; run_all.sh points TMPDIR at /dev/shm), removed
// at exit with what was written into it.
class ScratchDir {
 public:
  ScratchDir() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/romface-fuzz-XXXXXX";
    if (!mkdtemp(pattern.data())) {
      std::perror("romface fuzz: mkdtemp");
      std::abort();
    }
    dir_ = pattern;
  }
  ~ScratchDir() {
    for (const std::string& name : written_) std::remove((dir_ + "/" + name).c_str());
    rmdir(dir_.c_str());
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  // Writes `size` bytes to <dir>/<name> and returns the path.
  std::string write(const std::string& name, const void* data, std::size_t size) {
    const std::string path = dir_ + "/" + name;
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || (size && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
      std::perror(path.c_str());
      std::abort();
    }
    bool known = false;
    for (const std::string& w : written_) known = known || w == name;
    if (!known) written_.push_back(name);
    return path;
  }
  const std::string& path() const { return dir_; }

 private:
  std::string dir_;
  std::vector<std::string> written_;
};

// <source tree>/<relative>, e.g. "samples/data/animface.profile.json".
inline std::string source_path(const std::string& relative) {
  return std::string(ROMFACE_FUZZ_SOURCE_DIR) + "/" + relative;
}

inline std::string read_source_file(const std::string& relative) {
  std::ifstream in(source_path(relative), std::ios::binary);
  if (!in) fail_at("read_source_file", __LINE__, "cannot open " + source_path(relative));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace romface::fuzz
