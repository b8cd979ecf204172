// A fixed pool of worker threads, started once per Pipeline and reused for every draw.
// parallel_for hands out indices dynamically; determinism comes from what the caller does
// with an index (one screen tile, one chunk of vertices), never from which thread runs it.
// Indices are handed out band first: worker w takes [n*w/W, n*(w+1)/W) from its front, then
// steals from the back of the other bands. Consecutive indices (neighbouring rows, tiles,
// primitives) so stay with one thread loop after loop and their cache lines with one core:
// with plain first-come order, two threads on two cores spent more CPU than one thread on
// the same frame (bench/RESULTS.md).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <functional>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

namespace penumbra {

// A band of task indices [front, back), taken from the front by its owner and from the back
// by thieves; one 64-bit word, so a claim is one compare-and-swap. Padded to a cache line so
// two bands' claims never share one.
struct alignas(64) TaskBand {
  std::atomic<std::uint64_t> range{0};
  static std::uint64_t pack(std::uint32_t front, std::uint32_t back) { return std::uint64_t{back} << 32 | front; }
  // Claims one index: the front one when `own`, else the back one. False when empty.
  bool claim(bool own, std::size_t& task) {
    std::uint64_t cur = range.load(std::memory_order_relaxed);
    for (;;) {
      const std::uint32_t f = static_cast<std::uint32_t>(cur), b = static_cast<std::uint32_t>(cur >> 32);
      if (f >= b) return false;
      const std::uint64_t next = own ? pack(f + 1, b) : pack(f, b - 1);
      if (range.compare_exchange_weak(cur, next, std::memory_order_relaxed)) {
        task = own ? f : b - 1;
        return true;
      }
    }
  }
};

class ThreadPool {
 public:
  // threads <= 0: std::thread::hardware_concurrency().
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }  // the caller takes part

  // Runs f(i, worker) for i in [0, n), worker in [0, size()); returns when all are done.
  // An exception thrown by f is rethrown here (the first one; the rest of the work stops).
  void parallel_for(std::size_t n, const std::function<void(std::size_t, int)>& f);
  // The same over [0, cuts.back()), with worker w's own band [cuts[w], cuts[w + 1]) in place of
  // the equal counts: for a caller that knows its items' costs (the raster phase cuts by
  // estimated tile cost). cuts holds size() + 1 non-decreasing indices from 0, the last below
  // 2^32; anything else is std::invalid_argument. With one thread the items run in order.
  void parallel_for(std::span<const std::size_t> cuts, const std::function<void(std::size_t, int)>& f);

  static int default_threads();

 private:
  void worker_loop(int id);
  void run_items(int worker);
  // cuts: nullptr for equal bands, else size() + 1 band bounds (checked by the caller).
  void run_bands(std::size_t n, const std::function<void(std::size_t, int)>& f, const std::size_t* cuts = nullptr);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(std::size_t, int)>* job_ = nullptr;
  std::size_t job_size_ = 0;
  std::unique_ptr<TaskBand[]> bands_;   // one per thread (size())
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
  std::size_t generation_ = 0;
  int active_ = 0;
  bool stop_ = false;
};

}  // namespace penumbra
