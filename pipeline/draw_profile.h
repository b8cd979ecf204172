// Where a draw's and a frame's wall time goes, serial against parallel: a
// compile-time switch, off by default, that costs nothing when off. Configure with
// -DCMAKE_CXX_FLAGS=-DPENUMBRA_DRAW_PROFILE=1 to accumulate steady_clock phases of every
// Pipeline::draw, every clear and display resolve, and every bench frame in the process and
// print them to standard error at exit.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ctime>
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
// After the draw's phases, the frame's: framebuffer clears, the display resolve
// of shadows::resolve_display, and whole bench frames (app/bench_command.cpp); what a frame
// spends outside these is the techniques' own CPU work (volume extrusion, wedge set-up, copies).
enum Phase : int { kAssembly, kSlots, kVertex, kFrontEnd, kBinning, kWorkList, kRaster, kTotal,
                   kClear, kResolve, kCopy, kFrame, kPhases };
inline constexpr const char* kNames[kPhases] = {"assembly+validation (serial)", "vertex slots (serial)",
                                                "vertex stage (parallel)", "gs/clip/setup (parallel)",
                                                "binning (serial)", "work list+touch+hiz (serial)",
                                                "raster tiles (parallel)", "whole draw",
                                                "clears", "resolve_display", "texture copies",
                                                "whole frame (bench)"};

struct Totals {
  std::atomic<std::uint64_t> wall[kPhases] = {};
  std::atomic<std::uint64_t> busy[kPhases] = {};
  std::atomic<std::uint64_t> draws{0}, frames{0};
  // Load-independent estimate of a parallel phase at 2 threads, from its task durations
  // (meaningful in a 1-thread run): list scheduling of the tasks on 2 workers in the order the
  // pool hands them out (sim2), in ascending task/tile index (sim2_rows, the old row order of
  // the raster tiles), and the bound max(sum / 2, longest task) (ideal2).
  // sim2_cost: in the order of the tiles' estimated cost, heaviest first (what
  // PipelineOptions::largest_tiles_first does with 2 or more threads).
  std::atomic<std::uint64_t> sim2[kPhases] = {}, sim2_rows[kPhases] = {}, ideal2[kPhases] = {}, sim2_cost[kPhases] = {};
  // Wall time of the parallel_for calls of the phases outside draws (clears, resolves), whose
  // serial bookkeeping around them stays serial in the 2-thread frame estimate.
  std::atomic<std::uint64_t> par_wall[kPhases] = {};
  // CPU time of the whole process (all threads) during each phase, CLOCK_PROCESS_CPUTIME_ID:
  // on a shared machine a phase's wall time also counts the time its threads waited for a
  // core, its CPU time does not. CPU at 2 threads over CPU at 1 thread is the work the split
  // adds (contention, hand-out); wall * threads over CPU is the time lost to waiting.
  std::atomic<std::uint64_t> cpu[kPhases] = {};
  std::atomic<std::uint64_t> cpu_mark{0};
  // Per parallel phase, the sum of its tasks' thread CPU times (CLOCK_THREAD_CPUTIME_ID): the
  // tasks' own work without the time they were preempted. task_cpu at 2 threads over task_cpu
  // at 1 thread is what running two at once costs each task (shared caches, memory bandwidth).
  std::atomic<std::uint64_t> task_cpu[kPhases] = {};
  std::atomic<int> threads{1};
  ~Totals() {
    if (!kEnabled || draws.load() == 0) return;
    const double total = static_cast<double>(wall[kTotal].load());
    std::fprintf(stderr, "draw profile: %llu draws, %d threads\n", static_cast<unsigned long long>(draws.load()),
                 threads.load());
    for (int p = 0; p < kPhases; ++p) {
      const double w = static_cast<double>(wall[p].load()) * 1e-6, b = static_cast<double>(busy[p].load()) * 1e-6;
      // Draw phases in % of all draws, frame phases in % of all frames.
      const double of = p > kTotal && wall[kFrame].load() > 0 ? static_cast<double>(wall[kFrame].load()) : total;
      std::fprintf(stderr, "  %-32s wall %9.2f ms (%5.1f%%)", kNames[p], w, 100.0 * w * 1e6 / of);
      std::fprintf(stderr, "  cpu %9.2f ms", static_cast<double>(cpu[p].load()) * 1e-6);
      if (b > 0) std::fprintf(stderr, "  busy %9.2f ms  idle %5.1f%%  task cpu %9.2f ms", b, 100.0 * (1.0 - b / (w * threads.load())),
                              static_cast<double>(task_cpu[p].load()) * 1e-6);
      if (sim2[p].load() > 0)
        std::fprintf(stderr, "  2-thread sim %8.2f ms (rows %8.2f, cost order %8.2f, ideal %8.2f)",
                     static_cast<double>(sim2[p].load()) * 1e-6, static_cast<double>(sim2_rows[p].load()) * 1e-6,
                     static_cast<double>(sim2_cost[p].load()) * 1e-6, static_cast<double>(ideal2[p].load()) * 1e-6);
      std::fprintf(stderr, "\n");
    }
    const std::uint64_t nf = frames.load();
    if (nf == 0) return;
    // Per frame: the time outside draws, clears and resolves, and the frame at 2 threads
    // estimated from a 1-thread run: each parallel phase's wall replaced by its 2-worker
    // list schedule (sim2); everything else stays serial.
    auto ms = [&](std::uint64_t ns) { return static_cast<double>(ns) * 1e-6 / static_cast<double>(nf); };
    const std::uint64_t frame = wall[kFrame].load();
    const std::uint64_t inside = wall[kTotal].load() + wall[kClear].load() + wall[kResolve].load() + wall[kCopy].load();
    std::int64_t est = static_cast<std::int64_t>(frame);
    for (const Phase p : {kVertex, kFrontEnd, kRaster, kClear, kResolve, kCopy})
      if (sim2[p].load() > 0)
        est -= static_cast<std::int64_t>(par_wall[p].load() > 0 ? par_wall[p].load() : wall[p].load()) -
               static_cast<std::int64_t>(sim2[p].load());
    std::fprintf(stderr, "frame profile: %llu frames; per frame: whole %.3f ms, draws %.3f, clears %.3f, resolve %.3f, "
                 "copies %.3f, other %.3f ms\n", static_cast<unsigned long long>(nf), ms(frame), ms(wall[kTotal].load()),
                 ms(wall[kClear].load()), ms(wall[kResolve].load()), ms(wall[kCopy].load()),
                 frame > inside ? ms(frame - inside) : 0.0);
    std::fprintf(stderr, "  cpu per frame %.3f ms (%.2f threads busy on average)\n", ms(cpu[kFrame].load()),
                 static_cast<double>(cpu[kFrame].load()) / static_cast<double>(std::max<std::uint64_t>(frame, 1)));
    std::fprintf(stderr, "  2-thread estimate (from a 1-thread run) %.3f ms per frame: %.2fx\n",
                 ms(static_cast<std::uint64_t>(std::max<std::int64_t>(est, 1))),
                 static_cast<double>(frame) / static_cast<double>(std::max<std::int64_t>(est, 1)));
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

inline std::uint64_t cpu_ns() {
  if constexpr (kEnabled) {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000u + static_cast<std::uint64_t>(ts.tv_nsec);
  } else {
    return 0;
  }
}

// The start of a draw's chain of laps: the CPU time the first lap counts from; returns it.
inline std::uint64_t mark_cpu() {
  if constexpr (!kEnabled) return 0;
  const std::uint64_t c = cpu_ns();
  totals().cpu_mark.store(c, std::memory_order_relaxed);
  return c;
}

// Adds the wall time since `since` to phase p and returns now; the process CPU time since the
// previous lap (or mark_cpu) goes to p too. kTotal only takes the wall time (ProfTotal in
// Pipeline::draw adds its CPU time).
inline std::uint64_t lap(Phase p, std::uint64_t since) {
  if constexpr (!kEnabled) return 0;
  const std::uint64_t t = now_ns();
  totals().wall[p].fetch_add(t - since, std::memory_order_relaxed);
  if (p != kTotal) {
    const std::uint64_t c = cpu_ns();
    totals().cpu[p].fetch_add(c - totals().cpu_mark.exchange(c, std::memory_order_relaxed), std::memory_order_relaxed);
  }
  return t;
}

inline std::uint64_t thread_cpu_ns() {
  if constexpr (kEnabled) {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000u + static_cast<std::uint64_t>(ts.tv_nsec);
  } else {
    return 0;
  }
}

inline void add_busy(Phase p, std::uint64_t since) {
  if constexpr (kEnabled) totals().busy[p].fetch_add(now_ns() - since, std::memory_order_relaxed);
}


// Adds the wall time of a scope to phase p (clears, resolves, frames).
struct Scope {
  Phase p;
  std::uint64_t t0 = now_ns(), c0 = cpu_ns();
  explicit Scope(Phase phase) : p(phase) {}
  ~Scope() {
    if constexpr (kEnabled) {
      totals().wall[p].fetch_add(now_ns() - t0, std::memory_order_relaxed);
      totals().cpu[p].fetch_add(cpu_ns() - c0, std::memory_order_relaxed);
      if (p == kFrame) totals().frames.fetch_add(1, std::memory_order_relaxed);
    }
  }
  Scope(const Scope&) = delete;
  Scope& operator=(const Scope&) = delete;
};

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

// One task of a parallel phase, timed from construction to destruction: its wall time goes to
// busy[p] and to the phase's Tasks (for the 2-thread schedules), its thread CPU time to
// task_cpu[p].
struct TaskTimer {
  Phase p;
  Tasks& tasks;
  std::size_t i;
  std::uint64_t t = now_ns(), c = thread_cpu_ns();
  TaskTimer(Phase phase, Tasks& k, std::size_t index) : p(phase), tasks(k), i(index) {}
  ~TaskTimer() {
    if constexpr (kEnabled) {
      add_busy(p, t);
      tasks.record(i, t);
      totals().task_cpu[p].fetch_add(thread_cpu_ns() - c, std::memory_order_relaxed);
    }
  }
  TaskTimer(const TaskTimer&) = delete;
  TaskTimer& operator=(const TaskTimer&) = delete;
};

}  // namespace penumbra::draw_profile
