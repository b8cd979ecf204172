// `penumbra bench`: run time against error. One configuration alone (--format json, for
// scripts), or a sweep over algorithms and their quality knobs (--quick for a small one)
// written as CSV and Markdown.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "app/render_algo.h"
#include "scene/scene.h"
#include "shadows/error_metrics.h"
#include "shadows/ground_truth.h"

namespace penumbra::app {

struct BenchConfig {
  AlgoArgs algo;
  std::string scene_name = "bunny";
  int width = 640, height = 480;
  int threads = 2;
  Simd simd = Simd::Sse2;  // lane width of lane fragment shaders (--simd)
  int frames = 5;          // timed frames (after one warm-up frame)
  bool truth = false;      // compare the visibility against the ray-traced ground truth
  int truth_samples = 1024;
};

struct BenchRow {
  BenchConfig config;
  double median_ms = 0, min_ms = 0, max_ms = 0;
  std::vector<std::pair<std::string, double>> pass_median_ms;
  std::optional<shadows::ErrorMetrics> error;
  FrameStats stats;
};

// The camera the technique renders with (its depth buffer is what the ground truth reads).
shadows::CameraMatrices technique_camera(const std::string& algo, const scene::Camera& c, int w, int h);

BenchRow run_bench(const scene::Scene& sc, const BenchConfig& cfg);

// run_bench's timing on the caller's pipeline and frame buffer (shadows::make_frame_buffer at
// cfg.width x cfg.height): one warm-up frame, then cfg.frames timed ones; no truth. fb keeps the
// last frame, so a caller (the sweep) can compare it with a ground truth it computed or cached.
BenchRow time_frames(Pipeline& p, Framebuffer& fb, const shadows::PreparedScene& ps, const scene::Scene& sc,
                     const BenchConfig& cfg);
// The error of fb's visibility (target 1) against `truth`, over the pixels that receive light.
shadows::ErrorMetrics truth_error(const Framebuffer& fb, const shadows::VisibilityImage& truth);

// The median of v (the mean of the middle two for an even count; 0 for none).
double median_of(std::vector<double> v);

// One JSON object: algo, scene, res, threads, frames, median_ms, min_ms, max_ms, <pass>_median_ms,
// the technique's stats, and with the truth mae, rmse, max_err, p99, frac_over_005, frac_over_001, pixels.
std::string to_json(const BenchRow& r);
// The CSV's columns and one row's cells (csv_header() and to_csv() joined: app/table.h), so a
// table with more columns (the sweep's) can hold them.
std::vector<std::string> csv_columns();
std::vector<std::string> csv_cells(const BenchRow& r);
std::string csv_header();
std::string to_csv(const BenchRow& r);

}  // namespace penumbra::app
