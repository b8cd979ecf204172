// A fixed pool of worker threads, started once per Pipeline and reused for every draw.
// parallel_for hands out indices dynamically; determinism comes from what the caller does
// with an index (one screen tile, one chunk of vertices), never from which thread runs it.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace penumbra {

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

  static int default_threads();

 private:
  void worker_loop(int id);
  void run_items(int worker);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(std::size_t, int)>* job_ = nullptr;
  std::size_t job_size_ = 0;
  std::atomic<std::size_t> next_{0};
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
  std::size_t generation_ = 0;
  int active_ = 0;
  bool stop_ = false;
};

}  // namespace penumbra
