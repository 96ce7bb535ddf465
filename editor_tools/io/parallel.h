// A small fork-join pool for the tools' data-parallel steps (per axis block, per frame, per
// marker). Work is split into chunks; the calling thread works too; for_each returns when every
// chunk is done. Results never depend on the thread count: callers write each chunk's results
// to the chunk's own slots and merge them in chunk order.
//
// Usage:
//   Parallel parallel(Parallel::default_threads());   // workers start once, live with the pool
//   parallel.for_each(items, 64, [&](std::size_t begin, std::size_t end, unsigned worker) {
//     for (std::size_t i = begin; i < end; ++i) out[i] = work(i, scratch[worker]);
//   });
//
// A pool of 1 thread (or a NULL Parallel* where functions take one) runs everything inline.
// `worker` is 0..threads()-1, stable within a chunk: index per-thread scratch with it. An
// exception thrown by the function is rethrown by for_each (the first one; the remaining chunks
// are skipped). One for_each at a time per pool; not reentrant.
//
// Waiting spins first: a worker polls for the next job, and for_each for the last chunk, for up
// to kSpin before blocking on the condition variable. A tool's stages follow each other within
// a millisecond, and a thread that blocks lets its (virtual) CPU halt: waking it again cost
// 3-5 ms in one run of three on the project's 2-vCPU VM (the parse of a 6.4 MB take took 6.5 or
// 10 ms, bimodally). An idle pool thus burns at most kSpin of CPU before it sleeps.
//
// Placement (Linux): when the process may run on at least `threads` CPUs, worker w is bound to
// the w-th of them other than the one the constructing thread runs on (the calling thread itself
// stays free). Left alone, the scheduler often started the worker on the caller's CPU and moved
// it only milliseconds later: in about half the runs on the 2-vCPU VM the two halves of a parse
// ran one after the other (8.6 ms instead of 4.9). A bound worker on a busy CPU costs only its
// chunks: the calling thread takes chunks too, and results do not depend on who ran which.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace romface::tools {

class Parallel {
 public:
  using ChunkFn = std::function<void(std::size_t begin, std::size_t end, unsigned worker)>;

  // threads >= 1 (0 means default_threads()); threads - 1 workers are started.
  explicit Parallel(unsigned threads);
  ~Parallel();
  Parallel(const Parallel&) = delete;
  Parallel& operator=(const Parallel&) = delete;

  unsigned threads() const { return static_cast<unsigned>(workers_.size()) + 1; }

  // fn over [0, count) in chunks of `grain` items (the last may be shorter).
  void for_each(std::size_t count, std::size_t grain, const ChunkFn& fn);

  // The hardware's thread count, 1 if unknown, at most 64.
  static unsigned default_threads();

  // How long a waiting thread polls before it blocks.
  static constexpr std::chrono::microseconds kSpin{5000};

 private:
  void worker_loop(unsigned worker);
  void run_chunks(unsigned worker);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  // Written under mutex_; atomic so that a spinning thread may poll them without it.
  std::atomic<std::size_t> generation_{0};
  std::atomic<bool> stopping_{false};
  // The current job, guarded by mutex_ (the atomics: polled while spinning).
  const ChunkFn* fn_ = nullptr;
  std::size_t count_ = 0, grain_ = 1, next_ = 0;
  std::atomic<std::size_t> chunks_left_{0};
  std::atomic<unsigned> busy_{0};    // workers inside run_chunks
  std::atomic<bool> failed_{false};  // error_ is set
  std::exception_ptr error_;
};

// for_each on `parallel`, or inline (worker 0, one chunk) when it is NULL.
void for_each_chunk(Parallel* parallel, std::size_t count, std::size_t grain,
                    const Parallel::ChunkFn& fn);

}  // namespace romface::tools
