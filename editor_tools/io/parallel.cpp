#include "parallel.h"

#include <algorithm>

namespace romface::tools {

Parallel::Parallel(unsigned threads) {
  if (threads == 0) threads = default_threads();
  threads = std::min(threads, 64u);
  workers_.reserve(threads - 1);
  for (unsigned w = 1; w < threads; ++w) workers_.emplace_back([this, w] { worker_loop(w); });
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
      if (next_ >= count_ || error_) return;
      begin = next_;
      end = next_ = std::min(count_, next_ + grain_);
      fn = fn_;
    }
    try {
      (*fn)(begin, end, worker);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (--chunks_left_ == 0) done_.notify_all();
  }
}

void Parallel::worker_loop(unsigned worker) {
  std::size_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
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
    ++generation_;
  }
  wake_.notify_all();
  run_chunks(0);
  std::exception_ptr error;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    // Skipped chunks (after an error) never finish: wait for the busy workers instead.
    done_.wait(lock, [&] { return (chunks_left_ == 0 || error_) && busy_ == 0; });
    fn_ = nullptr;
    count_ = next_ = 0;
    error = error_;
    error_ = nullptr;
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
