// The in-process, interleaved thread-scaling bench: 1 thread against N threads, same process.
#include "app/bench_scaling.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "app/bench_command.h"
#include "app/cli_common.h"
#include "app/table.h"
#include "pipeline/draw.h"
#include "shadows/frame.h"

namespace penumbra::app {

namespace {

template <class T>
bool same_vector_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_target(const Framebuffer& a, const Framebuffer& b, int i) {
  if (a.has_color(i) != b.has_color(i)) return false;
  if (!a.has_color(i)) return true;
  const ColorTarget &x = a.color(i), &y = b.color(i);
  return x.format() == y.format() && same_vector_bytes(x.rgba8(), y.rgba8()) && same_vector_bytes(x.floats(), y.floats());
}

// Process CPU time (every thread of the process) in ms. While one side renders the other
// side's workers are blocked, so the difference over a frame is that frame's CPU.
double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

// One side of the comparison: its pipeline, frame buffer, prepared scene and technique state,
// and the wall and CPU time of each timed frame.
struct Side {
  Pipeline pipeline;
  Framebuffer fb;
  shadows::PreparedScene ps;
  TechniqueState state;
  std::vector<double> wall_ms, cpu_ms;

  Side(int threads, const scene::Scene& sc, int w, int h)
      : pipeline(PipelineOptions{.threads = threads}), fb(shadows::make_frame_buffer(w, h)), ps(shadows::prepare(sc)) {}

  void frame(const scene::Scene& sc, const AlgoArgs& a, const shadows::FrameOptions& fo, bool timed) {
    shadows::PassTimes t;
    FrameStats st;
    const double c0 = process_cpu_ms();
    const auto t0 = shadows::Clock::now();
    render_algorithm(pipeline, fb, ps, sc, a, fo, t, st, state);
    const double ms = shadows::ms_since(t0);
    const double cpu = process_cpu_ms() - c0;
    if (!timed) return;
    wall_ms.push_back(ms);
    cpu_ms.push_back(cpu);
  }
};

double sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}

std::string first_word(const std::string& s) { return s.substr(0, s.find(' ')); }

}  // namespace

bool ScalingResult::all_identical() const {
  return std::all_of(rows.begin(), rows.end(), [](const ScalingRow& r) { return r.image_identical; });
}

std::string frame_difference(const Framebuffer& a, const Framebuffer& b) {
  if (a.width() != b.width() || a.height() != b.height()) return "frame sizes differ";
  if (!same_target(a, b, 0)) return "colour target 0 differs";
  if (!same_target(a, b, 1)) return "colour target 1 (visibility) differs";
  if (!same_vector_bytes(a.depth_data(), b.depth_data())) return "depth differs";
  if (!same_vector_bytes(a.stencil_data(), b.stencil_data())) return "stencil differs";
  return {};
}

ScalingResult run_scaling(const scene::Scene& sc, const ScalingOptions& o) {
  if (o.threads < 2)
    throw std::invalid_argument("bench --scaling: --threads must be at least 2 (the 1-thread side always runs; got " +
                                std::to_string(o.threads) + ")");
  if (o.frames < 1) throw std::invalid_argument("bench --scaling: --frames must be at least 1");
  const auto t_start = shadows::Clock::now();
  ScalingResult res;
  res.load_before = load_average();
  shadows::FrameOptions fo;
  fo.width = o.width;
  fo.height = o.height;
  for (const AlgoArgs& a : o.algos) {
    ScalingRow row;
    row.algo = a.algo;
    row.scene = o.scene_name;
    row.width = o.width;
    row.height = o.height;
    row.threads = o.threads;
    row.frames = o.frames;
    row.load = load_average();
    // Both sides live through the whole row; one at a time renders, the other's workers wait.
    const auto one = std::make_unique<Side>(1, sc, o.width, o.height);
    const auto many = std::make_unique<Side>(o.threads, sc, o.width, o.height);
    one->frame(sc, a, fo, false);   // warm-up: first-use allocations (shadow maps, buffers), caches
    many->frame(sc, a, fo, false);
    // A B, B A, A B, ...: a slow drift (another process starting, the CPU clocking down) costs
    // each side the same on average, and each pair's two frames are adjacent in time.
    for (int f = 0; f < o.frames; ++f) {
      Side& first = f % 2 == 0 ? *one : *many;
      Side& second = f % 2 == 0 ? *many : *one;
      first.frame(sc, a, fo, true);
      second.frame(sc, a, fo, true);
    }
    std::vector<double> pair_ratios;
    for (int f = 0; f < o.frames; ++f) pair_ratios.push_back(one->wall_ms[f] / many->wall_ms[f]);
    row.ms_1t = median_of(one->wall_ms);
    row.ms_nt = median_of(many->wall_ms);
    row.min_ms_1t = *std::min_element(one->wall_ms.begin(), one->wall_ms.end());
    row.min_ms_nt = *std::min_element(many->wall_ms.begin(), many->wall_ms.end());
    row.ratio_median = row.ms_1t / row.ms_nt;
    row.ratio_pairs = median_of(pair_ratios);
    row.ratio_min = row.min_ms_1t / row.min_ms_nt;
    row.cpu_ms_1t = median_of(one->cpu_ms);
    row.cpu_ms_nt = median_of(many->cpu_ms);
    row.cores_1t = sum(one->cpu_ms) / sum(one->wall_ms);
    row.cores_nt = sum(many->cpu_ms) / sum(many->wall_ms);
    row.mismatch = frame_difference(one->fb, many->fb);
    row.image_identical = row.mismatch.empty();
    if (o.progress)
      o.progress(row.algo + ": 1 thread " + fmt("%.2f", row.ms_1t) + " ms, " + std::to_string(o.threads) + " threads " +
                 fmt("%.2f", row.ms_nt) + " ms, ratio " + fmt("%.3f", row.ratio_median) + " (pairs " +
                 fmt("%.3f", row.ratio_pairs) + "), cores " + fmt("%.2f", row.cores_nt) + ", image " +
                 (row.image_identical ? "identical" : "DIFFERS: " + row.mismatch));
    res.rows.push_back(std::move(row));
  }
  res.load_after = load_average();
  res.seconds = shadows::ms_since(t_start) / 1000.0;
  return res;
}

std::string scaling_markdown(const ScalingOptions& o, const ScalingResult& r) {
  const std::string n = std::to_string(o.threads);
  std::ostringstream m;
  m << "Scene " << o.scene_name << ", " << o.width << "x" << o.height << ", 1 thread against " << n
    << " threads in one process: one warm-up frame each, then " << o.frames
    << " pairs interleaved A B B A ... (medians; `pairs`: median of each pair's 1T / " << n
    << "T; `min`: min 1T / min " << n << "T; `cores`: process CPU / wall clock). " << fmt("%.0f", r.seconds)
    << " s; load average before " << r.load_before << ", after " << r.load_after << ".\n\n";
  Table t({"algo", "ms 1T", "ms " + n + "T", "1T / " + n + "T", "pairs", "min", "CPU ms 1T", "CPU ms " + n + "T", "cores 1T",
           "cores " + n + "T", "load", "image identical"});
  for (const ScalingRow& row : r.rows)
    t.add({row.algo, fmt("%.2f", row.ms_1t), fmt("%.2f", row.ms_nt), fmt("%.3f", row.ratio_median), fmt("%.3f", row.ratio_pairs),
           fmt("%.3f", row.ratio_min), fmt("%.2f", row.cpu_ms_1t), fmt("%.2f", row.cpu_ms_nt), fmt("%.2f", row.cores_1t),
           fmt("%.2f", row.cores_nt), first_word(row.load), row.image_identical ? "yes" : "**NO**: " + row.mismatch});
  m << t.markdown();
  // A ratio only measures the renderer when its N threads got N cores: on a shared machine the
  // neighbours decide how many it got, and cores_nt says so.
  int starved = 0;
  double least = 0;
  for (const ScalingRow& row : r.rows)
    if (row.cores_nt < kEnoughCores * row.threads) {
      least = starved++ == 0 ? row.cores_nt : std::min(least, row.cores_nt);
    }
  if (starved > 0)
    m << "\nThe " << n << "-thread side got fewer than " << fmt("%.1f", kEnoughCores * o.threads) << " cores in " << starved
      << " of " << r.rows.size() << " rows (least " << fmt("%.2f", least)
      << "): there the ratios measure what the machine gave, not how the renderer scales.\n";
  return m.str();
}

std::string scaling_json(const ScalingRow& r) {
  nlohmann::ordered_json j;
  j["algo"] = r.algo;
  j["scene"] = r.scene;
  j["res"] = std::to_string(r.width) + "x" + std::to_string(r.height);
  j["threads"] = r.threads;
  j["frames"] = r.frames;
  j["ms_1t"] = r.ms_1t;
  j["ms_nt"] = r.ms_nt;
  j["min_ms_1t"] = r.min_ms_1t;
  j["min_ms_nt"] = r.min_ms_nt;
  j["ratio_median"] = r.ratio_median;
  j["ratio_pairs"] = r.ratio_pairs;
  j["ratio_min"] = r.ratio_min;
  j["cpu_ms_1t"] = r.cpu_ms_1t;
  j["cpu_ms_nt"] = r.cpu_ms_nt;
  j["cores_1t"] = r.cores_1t;
  j["cores_nt"] = r.cores_nt;
  j["image_identical"] = r.image_identical;
  if (!r.image_identical) j["mismatch"] = r.mismatch;
  j["load_1min"] = first_word(r.load);
  return j.dump();
}

std::string scaling_csv_header() {
  return csv_line({"algo", "scene", "res", "threads", "frames", "ms_1t", "ms_nt", "min_ms_1t", "min_ms_nt", "ratio_median", "ratio_pairs",
                   "ratio_min", "cpu_ms_1t", "cpu_ms_nt", "cores_1t", "cores_nt", "image_identical", "mismatch", "load_1min"});
}

std::string scaling_csv(const ScalingRow& r) {
  auto num = [](double v) { return stream_number(v); };
  return csv_line({r.algo, r.scene, std::to_string(r.width) + "x" + std::to_string(r.height), std::to_string(r.threads),
                   std::to_string(r.frames), num(r.ms_1t), num(r.ms_nt), num(r.min_ms_1t), num(r.min_ms_nt), num(r.ratio_median),
                   num(r.ratio_pairs), num(r.ratio_min), num(r.cpu_ms_1t), num(r.cpu_ms_nt), num(r.cores_1t), num(r.cores_nt),
                   r.image_identical ? "true" : "false", r.mismatch, first_word(r.load)});
}

}  // namespace penumbra::app
