#include "parallel.h"

#include <algorithm>

#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace romface::tools {

namespace {

void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#else
  std::this_thread::yield();
#endif
}

// Polls `ready` for up to Parallel::kSpin (the clock read every 64 polls); true when it held.
template <typename Ready>
bool spin_until(const Ready& ready) {
  const auto until = std::chrono::steady_clock::now() + Parallel::kSpin;
  for (unsigned i = 1;; ++i) {
    if (ready()) return true;
    cpu_relax();
    if (i % 64 == 0 && std::chrono::steady_clock::now() >= until) return false;
  }
}

// Binds each worker to its own CPU, none of them the calling thread's (parallel.h: Placement);
// nothing when the process may run on fewer CPUs than the pool has threads, or off Linux.
void place_workers(std::vector<std::thread>& workers) {
#if defined(__linux__)
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) return;
  const int here = sched_getcpu();
  std::vector<int> others;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &allowed) && c != here) others.push_back(c);
  if (here < 0 || !CPU_ISSET(here, &allowed) || others.size() < workers.size()) return;
  for (std::size_t w = 0; w < workers.size(); ++w) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(others[w], &one);
    pthread_setaffinity_np(workers[w].native_handle(), sizeof one, &one);  // advice: may fail
  }
#else
  (void)workers;
#endif
}

}  // namespace

Parallel::Parallel(unsigned threads) {
  if (threads == 0) threads = default_threads();
  threads = std::min(threads, 64u);
  workers_.reserve(threads - 1);
  for (unsigned w = 1; w < threads; ++w) workers_.emplace_back([this, w] { worker_loop(w); });
  place_workers(workers_);
}

Parallel::~Parallel() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

unsigned Parallel::default_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1u : std::min(n, 64u);
}

// Takes chunks until none is left. Called with the mutex unlocked.
void Parallel::run_chunks(unsigned worker) {
  for (;;) {
    std::size_t begin = 0, end = 0;
    const ChunkFn* fn = nullptr;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (next_ >= count_ || failed_.load()) return;
      begin = next_;
      end = next_ = std::min(count_, next_ + grain_);
      fn = fn_;
    }
    try {
      (*fn)(begin, end, worker);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
      failed_.store(true);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (--chunks_left_ == 0) done_.notify_all();
  }
}

void Parallel::worker_loop(unsigned worker) {
  std::size_t seen = 0;
  for (;;) {
    spin_until([&] { return stopping_.load() || generation_.load() != seen; });
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stopping_.load() || generation_.load() != seen; });
      if (stopping_) return;
      seen = generation_;
      ++busy_;
    }
    run_chunks(worker);
    std::lock_guard<std::mutex> lock(mutex_);
    if (--busy_ == 0) done_.notify_all();
  }
}

void Parallel::for_each(std::size_t count, std::size_t grain, const ChunkFn& fn) {
  if (count == 0) return;
  grain = std::max<std::size_t>(grain, 1);
  const std::size_t chunks = (count + grain - 1) / grain;
  if (workers_.empty() || chunks == 1) {
    for (std::size_t begin = 0; begin < count; begin += grain)
      fn(begin, std::min(count, begin + grain), 0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fn_ = &fn;
    count_ = count;
    grain_ = grain;
    next_ = 0;
    chunks_left_ = chunks;
    error_ = nullptr;
    failed_.store(false);
    ++generation_;
  }
  wake_.notify_all();
  run_chunks(0);
  std::exception_ptr error;
  // Skipped chunks (after an error) never finish: wait for the busy workers instead.
  const auto finished = [&] {
    return (chunks_left_.load() == 0 || failed_.load()) && busy_.load() == 0;
  };
  spin_until(finished);
  {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, finished);
    fn_ = nullptr;
    count_ = next_ = 0;
    error = error_;
    error_ = nullptr;
    failed_.store(false);
  }
  if (error) std::rethrow_exception(error);
}

void for_each_chunk(Parallel* parallel, std::size_t count, std::size_t grain,
                    const Parallel::ChunkFn& fn) {
  if (parallel) {
    parallel->for_each(count, grain, fn);
  } else if (count > 0) {
    fn(0, count, 0);
  }
}

}  // namespace romface::tools
