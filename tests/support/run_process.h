// Test support: run a command line, capture its exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace romface_test {

struct ProcessResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// `text` as one /bin/sh word: in single quotes, each ' written as '\''.
inline std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

#ifdef ROMFACE_CLI
// The romface executable under test, quoted for a command line.
inline std::string cli_command() { return shell_quote(ROMFACE_CLI); }
#endif

// Runs `command` through /bin/sh with stdout and stderr sent to temporary files.
inline ProcessResult run_process(const std::string& command) {
  static int counter = 0;
  const std::string base = std::string(ROMFACE_TEST_TMP_DIR) + "/proc." + std::to_string(getpid()) +
                           "." + std::to_string(counter++);
  const std::string full = command + " >" + base + ".out 2>" + base + ".err </dev/null";
  const int status = std::system(full.c_str());
  ProcessResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text_file(base + ".out");
  r.err = read_text_file(base + ".err");
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

}  // namespace romface_test
