// Where a draw's wall time goes, serial against parallel (issue 8 target 3): a compile-time
// switch, off by default, that costs nothing when off. Configure with
// -DCMAKE_CXX_FLAGS=-DPENUMBRA_DRAW_PROFILE=1 to accumulate steady_clock phases of every
// Pipeline::draw in the process and print them to standard error at exit.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>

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

}  // namespace penumbra::draw_profile
