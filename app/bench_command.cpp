// The bench: timing (median of several frames after a warm-up) and error against the truth.
#include "app/bench_command.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/table.h"
#include "pipeline/draw_profile.h"
#include "shadows/area_light.h"
#include "shadows/ground_truth.h"
#include "shadows/shadow_map.h"
#include "shadows/shadow_volume.h"

namespace penumbra::app {

shadows::CameraMatrices technique_camera(const std::string& algo, const scene::Camera& c, int w, int h) {
  // Volumes and wedges (the techniques that extrude) need the infinite far plane of eq. 2.3.
  const shadows::TechniqueInfo* t = shadows::find_technique(algo);
  const bool infinite = t && t->traits.extrusion;
  return infinite ? shadows::camera_matrices_infinite(c, w, h) : shadows::camera_matrices(c, w, h);
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

BenchRow time_frames(Pipeline& p, Framebuffer& fb, const shadows::PreparedScene& ps, const scene::Scene& sc,
                     const BenchConfig& cfg) {
  BenchRow row;
  row.config = cfg;
  shadows::FrameOptions fo;
  fo.width = cfg.width;
  fo.height = cfg.height;
  std::vector<double> totals;
  std::vector<std::vector<double>> passes;
  std::vector<std::string> names;
  for (int f = -1; f < std::max(1, cfg.frames); ++f) {
    shadows::PassTimes t;
    FrameStats st;
    const auto t0 = shadows::Clock::now();
    {
      const draw_profile::Scope prof(draw_profile::kFrame);
      render_algorithm(p, fb, ps, sc, cfg.algo, fo, t, st);
    }
    const double ms = shadows::ms_since(t0);
    if (f < 0) continue;  // warm-up: caches, allocations
    totals.push_back(ms);
    if (passes.empty()) {
      for (const auto& [n, v] : t.ms) names.push_back(n);
      passes.resize(names.size());
    }
    for (std::size_t i = 0; i < t.ms.size() && i < passes.size(); ++i) passes[i].push_back(t.ms[i].second);
    row.stats = st;
  }
  row.median_ms = median_of(totals);
  row.min_ms = *std::min_element(totals.begin(), totals.end());
  row.max_ms = *std::max_element(totals.begin(), totals.end());
  for (std::size_t i = 0; i < names.size(); ++i) row.pass_median_ms.emplace_back(names[i], median_of(passes[i]));
  return row;
}

shadows::ErrorMetrics truth_error(const Framebuffer& fb, const shadows::VisibilityImage& truth) {
  const auto mask = shadows::receiver_mask(truth, true);
  return shadows::compare_visibility(fb.color(1).floats().data(), truth.visibility.data(), mask, truth.width, truth.height);
}

BenchRow run_bench(const scene::Scene& sc, const BenchConfig& cfg) {
  const shadows::PreparedScene ps = shadows::prepare(sc);
  Pipeline p(PipelineOptions{.threads = cfg.threads, .simd = cfg.simd});
  Framebuffer fb = shadows::make_frame_buffer(cfg.width, cfg.height);
  BenchRow row = time_frames(p, fb, ps, sc, cfg);
  if (cfg.truth) {
    const shadows::GroundTruth gt(ps);
    const shadows::AreaLight light = shadows::area_light_from(ps.light, shadows::caster_bounds(ps).centre());
    const shadows::CameraMatrices cam = technique_camera(cfg.algo.algo, ps.camera, cfg.width, cfg.height);
    shadows::TraceOptions to;
    to.threads = cfg.threads;
    row.error = truth_error(fb, gt.visibility(fb, cam, light, cfg.truth_samples, cfg.algo.get_as<std::uint32_t>("--seed"), to));
  }
  return row;
}

std::string to_json(const BenchRow& r) {
  nlohmann::ordered_json j;
  j["algo"] = r.config.algo.algo;
  j["scene"] = r.config.scene_name;
  j["res"] = std::to_string(r.config.width) + "x" + std::to_string(r.config.height);
  j["threads"] = r.config.threads;
  j["simd"] = r.config.simd == Simd::Scalar ? "scalar" : "sse2";
  j["frames"] = r.config.frames;
  j["median_ms"] = r.median_ms;
  j["min_ms"] = r.min_ms;
  j["max_ms"] = r.max_ms;
  for (const auto& [n, v] : r.pass_median_ms) j[n + "_median_ms"] = v;
  for (const auto& [k, v] : r.stats.values) j[k] = v;
  const AlgoArgs& a = r.config.algo;
  if (a.algo == "shadowmap" || a.algo == "pcf" || a.algo == "pcss") j["shadow_res"] = a.get_as<int>("--shadow-res");
  if (a.algo == "pcf") j["pcf"] = a.get_as<int>("--pcf");
  if (a.algo == "pcss") { j["blocker_grid"] = a.get_as<int>("--blocker-grid"); j["filter_grid"] = a.get_as<int>("--filter-grid"); }
  if (r.error) {
    j["mae"] = r.error->mae;
    j["rmse"] = r.error->rmse;
    j["max_err"] = r.error->max_err;
    j["p99"] = r.error->p99;
    j["frac_over_005"] = r.error->frac_over_005;
    j["frac_over_001"] = r.error->frac_over_001;
    j["pixels"] = r.error->pixels;
  }
  return j.dump();
}

std::vector<std::string> csv_columns() {
  return {"algo", "scene", "res", "threads", "shadow_res", "pcf", "blocker_grid", "filter_grid", "samples", "extrude", "median_ms",
          "min_ms", "max_ms", "mae", "rmse", "max_err", "p99", "frac_over_005", "frac_over_001"};
}

std::vector<std::string> csv_cells(const BenchRow& r) {
  const AlgoArgs& a = r.config.algo;
  std::vector<std::string> c = {a.algo, r.config.scene_name, std::to_string(r.config.width) + "x" + std::to_string(r.config.height),
                                std::to_string(r.config.threads), a.text("--shadow-res"), a.text("--pcf"), a.text("--blocker-grid"),
                                a.text("--filter-grid"), a.text("--samples"), a.text("--extrude"), stream_number(r.median_ms),
                                stream_number(r.min_ms), stream_number(r.max_ms)};
  if (r.error)
    for (double v : {r.error->mae, r.error->rmse, r.error->max_err, r.error->p99, r.error->frac_over_005, r.error->frac_over_001})
      c.push_back(stream_number(v));
  else
    c.resize(c.size() + 6);
  return c;
}

std::string csv_header() { return csv_line(csv_columns()); }

std::string to_csv(const BenchRow& r) { return csv_line(csv_cells(r)); }

}  // namespace penumbra::app
