// `penumbra bench --scaling` (issue 8 target 3: 2 threads >= 1.8x 1 thread): the 1-thread and
// the N-thread frame time of each algorithm measured in ONE process, frames interleaved
// A B B A A B ..., so the neighbours' noise on a shared machine hits both sides alike; with the
// process CPU time per frame (cores used) and a check that both sides' frames are the same bytes
// (design contract 1: the bench doubles as a determinism check).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "app/render_algo.h"
#include "pipeline/framebuffer.h"
#include "scene/scene.h"

namespace penumbra::app {

struct ScalingOptions {
  std::vector<AlgoArgs> algos;   // one row each, in this order
  std::string scene_name = "bunny";
  int width = 640, height = 480;
  int threads = 2;               // N of the N-thread side; at least 2
  int frames = 20;               // timed pairs (one 1-thread and one N-thread frame each)
  std::function<void(const std::string&)> progress;  // one line per algorithm, when set
};

struct ScalingRow {
  std::string algo, scene;
  int width = 0, height = 0, threads = 0, frames = 0;
  double ms_1t = 0, ms_nt = 0;          // medians of the timed frames' wall clock
  double min_ms_1t = 0, min_ms_nt = 0;
  double ratio_median = 0;              // ms_1t / ms_nt
  double ratio_pairs = 0;               // median over the pairs of 1-thread / N-thread frame
  double ratio_min = 0;                 // min_ms_1t / min_ms_nt
  double cpu_ms_1t = 0, cpu_ms_nt = 0;  // medians of the process CPU time per frame
  double cores_1t = 0, cores_nt = 0;    // CPU time / wall clock, summed over the timed frames
  bool image_identical = false;         // colour 0, visibility 1, depth and stencil bytes equal
  std::string mismatch;                 // frame_difference of the two sides' last frames
  std::string load;                     // load average when the row started
};

struct ScalingResult {
  std::vector<ScalingRow> rows;
  std::string load_before, load_after;
  double seconds = 0;
  bool all_identical() const;
};

// Empty when a and b hold the same bytes in colour target 0, colour target 1 (the visibility),
// depth and stencil; else names the first that differs ("colour target 1 (visibility)
// differs"). Floats are compared as bytes, so -0 != +0 and every NaN pattern counts.
std::string frame_difference(const Framebuffer& a, const Framebuffer& b);

// For each of o.algos: a 1-thread and an o.threads-thread Pipeline, each with its own frame
// buffer, prepared scene and TechniqueState; one warm-up frame each, then o.frames pairs, the
// order of a pair alternating. Throws std::invalid_argument for threads < 2 or frames < 1.
ScalingResult run_scaling(const scene::Scene& sc, const ScalingOptions& o);

// The share of N cores below which the N-thread side counts as starved (scaling_markdown).
inline constexpr double kEnoughCores = 0.9;

// A Markdown table (one row per algorithm) under a line giving the scene, sizes and loads, and
// a note when the N-thread side of some row got fewer than kEnoughCores * N cores.
std::string scaling_markdown(const ScalingOptions& o, const ScalingResult& r);
// One JSON object per row: algo, scene, res, threads, frames, ms_1t, ms_nt, min_ms_1t,
// min_ms_nt, ratio_median, ratio_pairs, ratio_min, cpu_ms_1t, cpu_ms_nt, cores_1t, cores_nt,
// image_identical, mismatch (only when not identical), load_1min.
std::string scaling_json(const ScalingRow& r);
std::string scaling_csv_header();
std::string scaling_csv(const ScalingRow& r);

}  // namespace penumbra::app
