// ThreadPool (pipeline/thread_pool.h): parallel_for runs every index exactly once, on worker
// ids in [0, size()), however the band-first claims and the steals interleave; an exception
// stops the loop, is rethrown to the caller, and leaves the pool usable. The overload taking
// band cuts (the raster phase's cost-cut bands) does the same and rejects cuts that do not
// describe one band per thread.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <span>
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

TEST(ThreadPool, BandCutsRunEveryIndexExactlyOnce) {
  // One band per thread, as the raster phase cuts them: long, empty and one-item bands, so
  // owners of empty bands steal and thieves meet owners at a band's last item.
  for (const std::vector<std::size_t>& cuts :
       {std::vector<std::size_t>{0, 5000, 5001, 5001, 9000, 12000}, std::vector<std::size_t>{0, 0, 0, 7},
        std::vector<std::size_t>{0, 3000, 3000}, std::vector<std::size_t>{0, 1, 2}, std::vector<std::size_t>{0, 40}}) {
    const int threads = static_cast<int>(cuts.size()) - 1;
    ThreadPool pool(threads);
    const std::size_t n = cuts.back();
    for (int run = 0; run < 5; ++run) {
      SCOPED_TRACE(testing::Message() << threads << " threads, n " << n << ", run " << run);
      std::vector<std::atomic<int>> hits(n);
      std::atomic<int> bad_worker{0};
      std::vector<std::size_t> order;   // one thread: the items in order
      pool.parallel_for(std::span<const std::size_t>(cuts), [&](std::size_t i, int w) {
        if (w < 0 || w >= threads) ++bad_worker;
        volatile unsigned x = 0;
        for (unsigned k = 0; k < (i % 89 == 0 ? 3000u : 10u); ++k) x = x + k;
        ++hits[i];
        if (threads == 1) order.push_back(i);
      });
      EXPECT_EQ(bad_worker.load(), 0);
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << "index " << i;
      if (threads == 1) {
        for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(order[i], i);
      }
    }
  }
}

TEST(ThreadPool, BandCutsThatAreNotOneBandPerThreadAreRejected) {
  ThreadPool pool(3);
  std::atomic<int> ran{0};
  const auto f = [&](std::size_t, int) { ++ran; };
  const std::vector<std::size_t> too_few{0, 5, 10}, not_from_zero{1, 5, 6, 10}, decreasing{0, 6, 5, 10};
  EXPECT_THROW(pool.parallel_for(std::span<const std::size_t>(too_few), f), std::invalid_argument);
  EXPECT_THROW(pool.parallel_for(std::span<const std::size_t>(not_from_zero), f), std::invalid_argument);
  EXPECT_THROW(pool.parallel_for(std::span<const std::size_t>(decreasing), f), std::invalid_argument);
  const std::vector<std::size_t> huge{0, 1, 2, std::size_t{1} << 33};
  EXPECT_THROW(pool.parallel_for(std::span<const std::size_t>(huge), f), std::invalid_argument);
  EXPECT_EQ(ran.load(), 0);
  const std::vector<std::size_t> good{0, 5, 6, 10};
  pool.parallel_for(std::span<const std::size_t>(good), f);
  EXPECT_EQ(ran.load(), 10) << "a rejected call leaves the pool usable";
}

TEST(ThreadPool, BandCutsGiveEachWorkerItsOwnBandFirst) {
  // Worker 0 (the caller) owns the empty band [0, 0), worker 1 all of [0, n): worker 1 can only
  // take from its front, so its first item is 0; worker 0 can only steal from that band's back,
  // so its first item is n - 1 (the front and the back meet only at the last item). Equal-count
  // bands would start worker 0 at 0 and worker 1 at n / 2. (Either worker may find nothing
  // left if the other ran the whole loop while it was descheduled; not in every run.)
  ThreadPool pool(2);
  constexpr std::size_t n = 2000;
  const std::vector<std::size_t> cuts{0, 0, n};
  int caller_ran = 0;
  for (int run = 0; run < 20; ++run) {
    SCOPED_TRACE(testing::Message() << "run " << run);
    std::array<std::atomic<std::size_t>, 2> first{n, n};
    pool.parallel_for(std::span<const std::size_t>(cuts), [&](std::size_t i, int w) {
      std::size_t none = n;
      first[static_cast<std::size_t>(w)].compare_exchange_strong(none, i);
      volatile unsigned x = 0;
      for (unsigned k = 0; k < 2000u; ++k) x = x + k;
    });
    if (first[0].load() != n) {
      ++caller_ran;
      EXPECT_EQ(first[0].load(), n - 1);
    }
    if (first[1].load() != n) {
      EXPECT_EQ(first[1].load(), 0u);
    }
  }
  EXPECT_GT(caller_ran, 0) << "in 20 loops of about 4 ms the caller never took an item";
}
