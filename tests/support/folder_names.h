// What the tests of atomic outputs (an OutputSet, a command killed mid-way) look at: the names a
// folder holds, and a process id that is certainly dead (for stale temporaries and journals).
#pragma once

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace romface_test {

// The names of the entries of `dir` for which keep(name) is true, sorted.
template <typename Keep>
std::vector<std::string> names_in(const std::string& dir, Keep keep) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::string name = entry.path().filename().string();
    if (keep(name)) names.push_back(std::move(name));
  }
  std::sort(names.begin(), names.end());
  return names;
}

// A temporary ("NAME.tmp", "NAME.tmp.<pid>...") or a journal (".romface-commit...") of an
// atomic write.
inline bool is_write_leftover(const std::string& name) {
  return name.find(".tmp") != std::string::npos || name.rfind(".romface-commit", 0) == 0;
}

// A process id that no longer runs: a child that exited and was reaped.
inline long dead_pid() {
  const pid_t pid = fork();
  if (pid == 0) _exit(0);
  int status = 0;
  waitpid(pid, &status, 0);
  return static_cast<long>(pid);
}

}  // namespace romface_test
