// `penumbra bench --blocks large-lights` (issue 23 item 1): where the soft-shadow techniques
// break as the area light grows. Over the scenes bunny, fence, torus and slabs (two slabs whose
// penumbrae overlap), sphere and rect lights at light radius / caster distance 0.05, 0.1, 0.3
// and 0.5, for wedges, pcss and accum (default knobs) and wedges-split at K = 4 and 16
// (issue 23 item 2): the visibility error against the
// ray-traced truth (MAE, p99, max) over every receiving pixel and over the penumbra region
// (shadows::penumbra_mask), the median frame time, and an error heat map per row.
//
// Light size. The caster distance d is the distance from the scene light's centre to the centre
// of the casters' world bounding box (shadows::caster_bounds of the prepared scene, the point
// the techniques aim the light at). For a ratio k the light's "radius" is r = k d:
//   - sphere: radius r (the emitter is the disk of radius r facing the receiver, area_light.h);
//   - rect:   a square of side 2r (half side r, as the built-in scenes' default rect of a
//     sphere of radius r), facing the casters' centre: the same extent across as the disk.
// The light's position stays the scene's own, so only its size changes along a row of ratios.
#pragma once

#include <string>
#include <vector>

#include "app/bench_sweep.h"
#include "shadows/error_metrics.h"

namespace penumbra::app {

struct LargeLightCase {
  std::string scene;          // a built-in scene name
  scene::LightShape shape = scene::LightShape::Sphere;
  double ratio = 0.1;         // light radius / caster distance
};

// One column of the block: an algorithm with the knobs it runs with beyond its defaults
// (wedges-split runs at two K).
struct LargeLightAlgo {
  std::string algo;
  shadows::KnobSequence knobs;
  // "wedges-split --split 16", or the algorithm's name alone without knobs.
  std::string label() const;
};

// The scenes, shapes, ratios and algorithms of the block, in run order; large_light_algorithms
// the distinct algorithm names of large_light_entries (what --algo can choose).
const std::vector<std::string>& large_light_scenes();
const std::vector<double>& large_light_ratios();
const std::vector<LargeLightAlgo>& large_light_entries();
const std::vector<std::string>& large_light_algorithms();

// The scene with its light resized to `ratio` (see above); `distance` gets d.
scene::Scene large_light_scene(const std::string& name, scene::LightShape shape, double ratio, float* distance = nullptr);

struct LargeLightRow {
  std::string scene, algo, knobs;
  std::string label;                // the entry's label (LargeLightAlgo::label): algo and its own knobs
  scene::LightShape shape = scene::LightShape::Sphere;
  double ratio = 0;
  float distance = 0, radius = 0;   // caster distance d and r = ratio d
  int width = 0, height = 0, threads = 2, frames = 0, truth_samples = 0;
  double median_ms = 0, min_ms = 0, max_ms = 0;
  shadows::ErrorMetrics all;        // every receiving pixel (shadows::receiver_mask(truth, true))
  shadows::ErrorMetrics penumbra;   // the penumbra region (shadows::penumbra_mask)
  double truth_ms = 0;              // time to trace this row's truth; 0 when shared with a row before
  std::string heatmap;              // the PNG written for the row (relative to the output folder)
  std::string failure;              // non-empty: the row did not run, and why
};

struct LargeLightsResult {
  std::vector<LargeLightRow> rows;
  std::vector<std::string> sheets;  // contact sheets written (relative to the output folder)
  int width = 0, height = 0, truth_samples = 0;
  double seconds = 0;
  std::string load_before, load_after;
};

// Runs the block: o.width x o.height when set, else 320x240 (o.quick) or 640x480; 2 threads;
// o.frames timed frames after a warm-up; truth rays o.truth_samples, else 256 (quick) or 1024.
// Honours o.algorithms (rows of other algorithms are left out; std::invalid_argument when that
// leaves none or names an unknown algorithm). Heat maps (max error 0.5, as
// shadows::write_error_heatmap) go to o.out_dir/large-lights/, with one contact sheet per scene
// and light shape (rows: the ratios; columns: the truth's visibility, then each algorithm's
// error). A row that fails is kept with its failure and the block goes on.
LargeLightsResult run_large_lights(const SweepOptions& o);

// large_lights.csv and large_lights.md into o.out_dir; returns the paths.
std::vector<std::string> write_large_lights_outputs(const SweepOptions& o, const LargeLightsResult& r);
std::vector<std::string> large_lights_csv_columns();
std::string large_lights_markdown(const SweepOptions& o, const LargeLightsResult& r);

}  // namespace penumbra::app
