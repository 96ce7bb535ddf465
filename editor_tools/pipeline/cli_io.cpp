#include "cli_io.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <cstring>

#include "errors.h"

namespace romface::pipeline {

namespace {
bool same_file(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  if (stat(a.c_str(), &sa) != 0 || stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}
}  // namespace

void refuse_to_overwrite_inputs(const std::string& output, const std::vector<std::string>& inputs) {
  for (const std::string& input : inputs)
    if (input == output || same_file(input, output))
      throw UsageError{"output " + output + " is also an input: refusing to overwrite it"};
}

namespace {
bool g_sync_outputs = false;
unsigned g_threads = 0;
}  // namespace

void set_thread_count(unsigned threads) { g_threads = threads; }

tools::Parallel& worker_pool() {
  static tools::Parallel pool(g_threads);
  return pool;
}

void set_sync_outputs(bool sync) { g_sync_outputs = sync; }
bool sync_outputs() { return g_sync_outputs; }

namespace {
using Clock = std::chrono::steady_clock;
struct Laps {
  bool enabled = std::getenv("ROMFACE_TIMINGS") != nullptr;
  Clock::time_point start = Clock::now();
  Clock::time_point last = start;
};
Laps& laps() {
  static Laps l;
  return l;
}
}  // namespace

void timing_lap(const char* stage) {
  Laps& l = laps();
  if (!l.enabled) return;
  const Clock::time_point now = Clock::now();
  const auto ms = [](Clock::duration d) {
    return std::chrono::duration<double, std::milli>(d).count();
  };
  std::fprintf(stderr, "romface timing: %s %.2f ms (total %.2f ms)\n", stage, ms(now - l.last),
               ms(now - l.start));
  l.last = now;
}

Progress::Progress(const std::string& label, size_t total)
    : label_(label), total_(total ? total : 1), enabled_(isatty(STDERR_FILENO) != 0) {}

Progress::~Progress() { finish(); }

void Progress::update(size_t done) {
  if (!enabled_ || finished_) return;
  const size_t percent = done >= total_ ? 100 : done * 100 / total_;
  if (percent == shown_) return;
  shown_ = percent;
  const size_t width = 30, filled = percent * width / 100;
  std::fprintf(stderr, "\r%s [%s%s] %3zu%%", label_.c_str(), std::string(filled, '#').c_str(),
               std::string(width - filled, ' ').c_str(), percent);
  std::fflush(stderr);
}

void Progress::finish() {
  if (!enabled_ || finished_) return;
  update(total_);
  std::fprintf(stderr, "\n");
  finished_ = true;
}

}  // namespace romface::pipeline
