// Where a draw's wall time goes, serial against parallel (issue 8 target 3): a compile-time
// switch, off by default, that costs nothing when off. Configure with
// -DCMAKE_CXX_FLAGS=-DPENUMBRA_DRAW_PROFILE=1 to accumulate steady_clock phases of every
// Pipeline::draw in the process and print them to standard error at exit.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <vector>
#include <algorithm>

#ifndef PENUMBRA_DRAW_PROFILE
#define PENUMBRA_DRAW_PROFILE 0
#endif

namespace penumbra::draw_profile {

inline constexpr bool kEnabled = PENUMBRA_DRAW_PROFILE != 0;

// Phases of Pipeline::draw_impl in order. Serial phases run on the calling thread only;
// for the parallel ones `busy` sums the time each task ran, so wall * threads - busy is the
// time a thread had nothing to do (load imbalance, wake-up latency).
enum Phase : int { kAssembly, kSlots, kVertex, kFrontEnd, kBinning, kWorkList, kRaster, kTotal, kPhases };
inline constexpr const char* kNames[kPhases] = {"assembly+validation (serial)", "vertex slots (serial)",
                                                "vertex stage (parallel)", "gs/clip/setup (parallel)",
                                                "binning (serial)", "work list+touch+hiz (serial)",
                                                "raster tiles (parallel)", "whole draw"};

struct Totals {
  std::atomic<std::uint64_t> wall[kPhases] = {};
  std::atomic<std::uint64_t> busy[kPhases] = {};
  std::atomic<std::uint64_t> draws{0};
  // Load-independent estimate of a parallel phase at 2 threads, from its task durations
  // (meaningful in a 1-thread run): list scheduling of the tasks on 2 workers in the order the
  // pool hands them out (sim2), in ascending task/tile index (sim2_rows, the old row order of
  // the raster tiles), and the bound max(sum / 2, longest task) (ideal2).
  // sim2_cost: in the order of the tiles' estimated cost, heaviest first (what
  // PipelineOptions::largest_tiles_first does with 2 or more threads).
  std::atomic<std::uint64_t> sim2[kPhases] = {}, sim2_rows[kPhases] = {}, ideal2[kPhases] = {}, sim2_cost[kPhases] = {};
  std::atomic<int> threads{1};
  ~Totals() {
    if (!kEnabled || draws.load() == 0) return;
    const double total = static_cast<double>(wall[kTotal].load());
    std::fprintf(stderr, "draw profile: %llu draws, %d threads\n", static_cast<unsigned long long>(draws.load()),
                 threads.load());
    for (int p = 0; p < kPhases; ++p) {
      const double w = static_cast<double>(wall[p].load()) * 1e-6, b = static_cast<double>(busy[p].load()) * 1e-6;
      std::fprintf(stderr, "  %-32s wall %9.2f ms (%5.1f%%)", kNames[p], w, 100.0 * w * 1e6 / total);
      if (b > 0) std::fprintf(stderr, "  busy %9.2f ms  idle %5.1f%%", b, 100.0 * (1.0 - b / (w * threads.load())));
      if (sim2[p].load() > 0)
        std::fprintf(stderr, "  2-thread sim %8.2f ms (rows %8.2f, cost order %8.2f, ideal %8.2f)",
                     static_cast<double>(sim2[p].load()) * 1e-6, static_cast<double>(sim2_rows[p].load()) * 1e-6,
                     static_cast<double>(sim2_cost[p].load()) * 1e-6, static_cast<double>(ideal2[p].load()) * 1e-6);
      std::fprintf(stderr, "\n");
    }
  }
};

inline Totals& totals() {
  static Totals t;
  return t;
}

using Clock = std::chrono::steady_clock;

inline std::uint64_t now_ns() {
  if constexpr (kEnabled)
    return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count());
  else
    return 0;
}

// Adds the wall time since `since` to phase p and returns now.
inline std::uint64_t lap(Phase p, std::uint64_t since) {
  if constexpr (!kEnabled) return 0;
  const std::uint64_t t = now_ns();
  totals().wall[p].fetch_add(t - since, std::memory_order_relaxed);
  return t;
}

inline void add_busy(Phase p, std::uint64_t since) {
  if constexpr (kEnabled) totals().busy[p].fetch_add(now_ns() - since, std::memory_order_relaxed);
}

// Durations of the tasks of one parallel_for, by task index; `key` orders them for sim2_rows.
struct Tasks {
  std::vector<std::uint64_t> d, key, cost;
  explicit Tasks(std::size_t n) {
    if constexpr (kEnabled) { d.assign(n, 0); key.resize(n); for (std::size_t i = 0; i < n; ++i) key[i] = i; }
  }
  void record(std::size_t i, std::uint64_t since) {
    if constexpr (kEnabled) d[i] = now_ns() - since;
  }
  static std::uint64_t schedule(const std::vector<std::uint64_t>& order) {
    std::uint64_t t[2] = {0, 0};
    for (const std::uint64_t x : order) (t[0] <= t[1] ? t[0] : t[1]) += x;
    return std::max(t[0], t[1]);
  }
  void finish(Phase p) {
    if constexpr (!kEnabled) return;
    std::uint64_t sum = 0, mx = 0;
    for (const std::uint64_t x : d) { sum += x; mx = std::max(mx, x); }
    totals().sim2[p].fetch_add(schedule(d));
    std::vector<std::size_t> idx(d.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
    std::vector<std::uint64_t> rows(d.size());
    for (std::size_t i = 0; i < idx.size(); ++i) rows[i] = d[idx[i]];
    totals().sim2_rows[p].fetch_add(schedule(rows));
    totals().ideal2[p].fetch_add(std::max(mx, (sum + 1) / 2));
    if (cost.size() == d.size()) {
      std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return cost[a] != cost[b] ? cost[a] > cost[b] : key[a] < key[b]; });
      for (std::size_t i = 0; i < idx.size(); ++i) rows[i] = d[idx[i]];
      totals().sim2_cost[p].fetch_add(schedule(rows));
    }
  }
};

}  // namespace penumbra::draw_profile
