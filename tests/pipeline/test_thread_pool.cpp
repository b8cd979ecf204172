// ThreadPool (pipeline/thread_pool.h): parallel_for runs every index exactly once, on worker
// ids in [0, size()), however the band-first claims and the steals interleave; an exception
// stops the loop, is rethrown to the caller, and leaves the pool usable.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "pipeline/thread_pool.h"

using namespace penumbra;

TEST(ThreadPool, EveryIndexRunsExactlyOnceOnAValidWorker) {
  for (const int threads : {1, 2, 3, 8}) {
    ThreadPool pool(threads);
    ASSERT_EQ(pool.size(), threads);
    for (const std::size_t n : {std::size_t{2}, std::size_t{3}, std::size_t{7}, std::size_t{64}, std::size_t{1000}, std::size_t{100003}}) {
      for (int run = 0; run < 5; ++run) {
        SCOPED_TRACE(testing::Message() << threads << " threads, n " << n << ", run " << run);
        std::vector<std::atomic<int>> hits(n);
        std::atomic<int> bad_worker{0};
        // Uneven item costs, so some bands empty early and their owners steal.
        pool.parallel_for(n, [&](std::size_t i, int w) {
          if (w < 0 || w >= threads) ++bad_worker;
          volatile unsigned x = 0;
          for (unsigned k = 0; k < (i % 97 == 0 ? 2000u : 10u); ++k) x = x + k;
          ++hits[i];
        });
        EXPECT_EQ(bad_worker.load(), 0);
        for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << "index " << i;
      }
    }
  }
}

TEST(ThreadPool, ExceptionIsRethrownAndThePoolStaysUsable) {
  ThreadPool pool(3);
  EXPECT_THROW(pool.parallel_for(500, [](std::size_t i, int) { if (i == 321) throw std::runtime_error("item 321"); }),
               std::runtime_error);
  std::atomic<std::size_t> sum{0};
  pool.parallel_for(500, [&](std::size_t i, int) { sum += i; });
  EXPECT_EQ(sum.load(), 499u * 500u / 2u);
}
