// Test support: run a command line, capture its exit code, stdout and stderr.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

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

// A command line running in the background (through /bin/sh, which execs it: pid() is the
// command's own), stdout and stderr sent to temporary files that can be read while it runs.
// The destructor kills (SIGKILL) and reaps a process still running, and removes the files.
//
//   BackgroundProcess recorder(cli_command() + " record ...");
//   REQUIRE(recorder.wait_for_output("listening on", 5.0));
//   ... run the sender ...
//   const ProcessResult r = recorder.wait(10.0);
class BackgroundProcess {
 public:
  explicit BackgroundProcess(const std::string& command) {
    static int counter = 0;
    base_ = std::string(ROMFACE_TEST_TMP_DIR) + "/bg." + std::to_string(getpid()) + "." +
            std::to_string(counter++);
    const std::string full = "exec " + command + " >" + base_ + ".out 2>" + base_ + ".err </dev/null";
    pid_ = fork();
    if (pid_ == 0) {
      execl("/bin/sh", "sh", "-c", full.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  ~BackgroundProcess() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
    std::remove((base_ + ".out").c_str());
    std::remove((base_ + ".err").c_str());
  }
  BackgroundProcess(const BackgroundProcess&) = delete;
  BackgroundProcess& operator=(const BackgroundProcess&) = delete;

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  std::string out() const { return read_text_file(base_ + ".out"); }
  std::string err() const { return read_text_file(base_ + ".err"); }
  void send_signal(int signal) const {
    if (running()) ::kill(pid_, signal);
  }

  // Polls stdout until it contains `text` (true), the process exits or `seconds` pass (false).
  bool wait_for_output(const std::string& text, double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (;;) {
      if (out().find(text) != std::string::npos) return true;
      if (!running() || std::chrono::steady_clock::now() > until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  // Waits for the exit (at most `seconds`; then kills it: exit_code -1) and returns its output.
  ProcessResult wait(double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (running() && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (running()) {
      ::kill(pid_, SIGKILL);
      reap(0);
      exit_code_ = -1;
    }
    ProcessResult r;
    r.exit_code = exit_code_;
    r.out = out();
    r.err = err();
    return r;
  }

  // Whether it still runs (reaps it if it has exited). A process killed by a signal exits with
  // 128 + the signal, as the shell reports it.
  bool running() const { return const_cast<BackgroundProcess*>(this)->reap(WNOHANG); }

 private:
  bool reap(int options) {
    if (pid_ <= 0 || reaped_) return false;
    int status = 0;
    const pid_t got = waitpid(pid_, &status, options);
    if (got == 0) return true;
    reaped_ = true;
    exit_code_ = got < 0 ? -1 : WIFEXITED(status) ? WEXITSTATUS(status)
                              : WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
    return false;
  }

  std::string base_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  int exit_code_ = -1;
};

}  // namespace romface_test
