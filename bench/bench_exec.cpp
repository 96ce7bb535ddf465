// Whole-process wall time of a command (or a sequence of commands), without a shell in the
// measurement: each run posix_spawns the commands one after the other (stdout and stderr to
// /dev/null), waits for each, and fails if one exits non-zero.
//
//   bench_exec [--runs N] [--warmup W] -- CMD ARGS... [--then CMD ARGS...]...
//
// Prints "median_ms min_ms max_ms" of the N timed runs (after W untimed ones).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

extern char** environ;

namespace {

int usage() {
  std::fprintf(stderr, "usage: bench_exec [--runs N] [--warmup W] -- CMD ARGS... [--then CMD ARGS...]...\n");
  return 2;
}

bool run(const std::vector<char*>& argv, const posix_spawn_file_actions_t* actions) {
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], actions, nullptr, argv.data(), environ) != 0) {
    std::fprintf(stderr, "bench_exec: cannot start %s: %s\n", argv[0], std::strerror(errno));
    return false;
  }
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "bench_exec: %s failed (status %d)\n", argv[0], status);
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 15, warmup = 2;
  int i = 1;
  for (; i < argc && std::strcmp(argv[i], "--") != 0; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc) runs = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--warmup") == 0 && i + 1 < argc) warmup = std::atoi(argv[++i]);
    else return usage();
  }
  if (i >= argc || runs < 1 || warmup < 0) return usage();
  std::vector<std::vector<char*>> commands(1);
  for (++i; i < argc; ++i) {
    if (std::strcmp(argv[i], "--then") == 0) {
      commands.emplace_back();
      continue;
    }
    commands.back().push_back(argv[i]);
  }
  for (std::vector<char*>& c : commands) {
    if (c.empty()) return usage();
    c.push_back(nullptr);
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  std::vector<double> times;
  for (int r = 0; r < warmup + runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (const std::vector<char*>& c : commands)
      if (!run(c, &actions)) return 1;
    const auto t1 = std::chrono::steady_clock::now();
    if (r >= warmup) times.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(times.begin(), times.end());
  const std::size_t n = times.size();
  const double median = n % 2 ? times[n / 2] : 0.5 * (times[n / 2 - 1] + times[n / 2]);
  std::printf("%.1f %.1f %.1f\n", median, times.front(), times.back());
  return 0;
}
