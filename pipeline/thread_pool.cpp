// Thread pool implementation: one generation counter per parallel_for call.
#include "pipeline/thread_pool.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace penumbra {

int ThreadPool::default_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(std::min(n, 256u));
}

ThreadPool::ThreadPool(int threads) {
  const int n = threads <= 0 ? default_threads() : std::min(threads, 256);
  bands_ = std::make_unique<TaskBand[]>(static_cast<std::size_t>(n));
  for (int i = 1; i < n; ++i) workers_.emplace_back([this, i] { worker_loop(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::run_items(int worker) {
  const int W = size();
  for (;;) {
    if (failed_.load(std::memory_order_relaxed)) break;
    std::size_t i = 0;
    bool got = false;
    for (int k = 0; k < W && !got; ++k) got = bands_[static_cast<std::size_t>((worker + k) % W)].claim(k == 0, i);
    if (!got) break;
    try {
      (*job_)(i, worker);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
      failed_ = true;
    }
  }
}

void ThreadPool::worker_loop(int id) {
  std::size_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    run_items(id);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--active_ == 0) done_.notify_one();
    }
  }
}

void ThreadPool::parallel_for(std::size_t n, const std::function<void(std::size_t, int)>& f) {
  if (n == 0) return;
  if (workers_.empty() || n == 1) {
    for (std::size_t i = 0; i < n; ++i) f(i, 0);
    return;
  }
  // Bands hold 32-bit indices: a larger loop runs as several of at most 2^32 - 1 items.
  constexpr std::size_t kMaxBand = 0xFFFFFFFFu;
  for (std::size_t base = 0; base < n; base += kMaxBand) {
    const std::size_t m = std::min(kMaxBand, n - base);
    if (base == 0 && m == n) { run_bands(n, f); break; }
    run_bands(m, [&](std::size_t i, int w) { f(base + i, w); });
  }
}

void ThreadPool::parallel_for(std::span<const std::size_t> cuts, const std::function<void(std::size_t, int)>& f) {
  const std::size_t W = static_cast<std::size_t>(size());
  if (cuts.size() != W + 1 || cuts[0] != 0)
    throw std::invalid_argument("ThreadPool::parallel_for: " + std::to_string(cuts.size()) + " band cuts for " + std::to_string(W) +
                                " threads; it takes one more than there are threads, the first 0");
  for (std::size_t w = 0; w < W; ++w)
    if (cuts[w + 1] < cuts[w])
      throw std::invalid_argument("ThreadPool::parallel_for: band cut " + std::to_string(w + 1) + " (" + std::to_string(cuts[w + 1]) +
                                  ") is below cut " + std::to_string(w) + " (" + std::to_string(cuts[w]) + ")");
  const std::size_t n = cuts[W];
  if (n > 0xFFFFFFFFu)
    throw std::invalid_argument("ThreadPool::parallel_for: " + std::to_string(n) + " items in bands; at most 2^32 - 1");
  if (n == 0) return;
  if (workers_.empty() || n == 1) {
    for (std::size_t i = 0; i < n; ++i) f(i, 0);
    return;
  }
  run_bands(n, f, cuts.data());
}

void ThreadPool::run_bands(std::size_t n, const std::function<void(std::size_t, int)>& f, const std::size_t* cuts) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &f;
    job_size_ = n;
    const std::size_t W = static_cast<std::size_t>(size());
    for (std::size_t w = 0; w < W; ++w) {
      const std::size_t front = cuts ? cuts[w] : n * w / W, back = cuts ? cuts[w + 1] : n * (w + 1) / W;
      bands_[w].range.store(TaskBand::pack(static_cast<std::uint32_t>(front), static_cast<std::uint32_t>(back)), std::memory_order_relaxed);
    }
    failed_ = false;
    error_ = nullptr;
    active_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  wake_.notify_all();
  run_items(0);
  std::exception_ptr err;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return active_ == 0; });
    job_ = nullptr;
    err = error_;
  }
  if (err) std::rethrow_exception(err);
}

}  // namespace penumbra
