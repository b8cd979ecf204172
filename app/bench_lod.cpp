// The LOD block of the bench: visibility of the simplified caster against the full caster.
#include "app/bench_lod.h"
#include "shaders/camera_depth.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <glm/matrix.hpp>

#include "app/cli_common.h"
#include "app/render_algo.h"
#include "app/table.h"
#include "scene/load.h"
#include "shadows/frame.h"

namespace penumbra::app {

std::vector<int> lod_targets(bool quick) {
  return quick ? std::vector<int>{500, 1500} : std::vector<int>{250, 500, 1000, 2000};
}

namespace {

struct LodAlgo {
  std::string algo;
  shadows::KnobSequence knobs;
};

const std::vector<LodAlgo>& lod_algos() {
  static const std::vector<LodAlgo> k = {{"shadowmap", {}}, {"pcf", {}},     {"pcss", {}},
                                         {"sv-zfail", {}},  {"wedges", {}},  {"accum", {{"--samples", 16}}}};
  return k;
}

std::size_t caster_triangles(const scene::Scene& s) {
  std::size_t n = 0;
  for (const auto& ob : s.objects)
    if (ob.casts_shadow) n += (ob.shadow_mesh ? *ob.shadow_mesh : ob.mesh).triangle_count();
  return n;
}

struct Rendered {
  std::vector<float> vis, depth;
};

Rendered render(const scene::Scene& sc, const LodAlgo& la, int w, int h) {
  const shadows::PreparedScene ps = shadows::prepare(sc);
  const AlgoArgs a = algo_args(la.algo, la.knobs, "lod");
  Pipeline p(PipelineOptions{.threads = 2});
  Framebuffer fb = shadows::make_frame_buffer(w, h);
  shadows::FrameOptions fo;
  fo.width = w;
  fo.height = h;
  shadows::PassTimes t;
  FrameStats st;
  render_algorithm(p, fb, ps, sc, a, fo, t, st);
  return {fb.color(1).floats(), fb.depth_data()};
}

// Pixels of the floor (world y = 0 within depth rounding) in a z-buffer frame's depth: the
// volume techniques' infinite far plane maps depth otherwise, and every technique covers the
// same pixels with the same camera.
std::vector<std::uint8_t> floor_pixels(const scene::Scene& sc, int w, int h) {
  const shadows::PreparedScene ps = shadows::prepare(sc);
  const std::vector<float> depth = render(sc, {"pcf", {}}, w, h).depth;
  const glm::mat4 inv = glm::inverse(shadows::camera_matrices(ps.camera, w, h).view_projection);
  std::vector<std::uint8_t> m(depth.size(), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float d = depth[static_cast<std::size_t>(y * w + x)];
      if (!shaders::camera_depth::is_surface(d)) continue;
      const glm::vec4 c = inv * glm::vec4((static_cast<float>(x) + 0.5f) / static_cast<float>(w) * 2.0f - 1.0f,
                                          (static_cast<float>(y) + 0.5f) / static_cast<float>(h) * 2.0f - 1.0f, shaders::camera_depth::ndc_z(d), 1.0f);
      m[static_cast<std::size_t>(y * w + x)] = std::abs(c.y / c.w) < 0.02f ? 1 : 0;
    }
  return m;
}

}  // namespace

LodResult run_lod(const SweepOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const int w = o.width ? o.width : (o.quick ? 320 : 640), h = o.height ? o.height : (o.quick ? 240 : 480);
  LodResult r;
  scene::SceneOptions so;
  so.light.radius = 0.3f;   // the sweep's medium light
  const scene::Scene full = scene::load_scene("bunny", so);
  const std::vector<std::uint8_t> on_floor = floor_pixels(full, w, h);
  for (const LodAlgo& la : lod_algos()) {
    if (!o.algorithms.empty() && std::find(o.algorithms.begin(), o.algorithms.end(), la.algo) == o.algorithms.end()) continue;
    Rendered ref;
    std::string ref_failure;
    try {
      ref = render(full, la, w, h);
    } catch (const std::exception& e) {
      ref_failure = e.what();
    }
    for (int target : lod_targets(o.quick)) {
      LodRow row;
      row.algo = la.algo;
      row.knobs = shadows::knobs_text(la.knobs);
      row.target = target;
      row.width = w;
      row.height = h;
      row.full_triangles = caster_triangles(full);
      try {
        if (!ref_failure.empty()) throw std::runtime_error(ref_failure);
        scene::SceneOptions lo = so;
        lo.resolution = target;
        const scene::Scene lod = scene::load_scene("bunny", lo);
        row.caster_triangles = caster_triangles(lod);
        const Rendered got = render(lod, la, w, h);
        row.depth_identical = got.depth.size() == ref.depth.size() &&
                              std::memcmp(got.depth.data(), ref.depth.data(), got.depth.size() * sizeof(float)) == 0;
        // Surface pixels (camera_depth::is_surface; the background never counts).
        std::vector<std::uint8_t> mask(ref.depth.size());
        for (std::size_t i = 0; i < mask.size(); ++i) {
          mask[i] = shaders::camera_depth::is_surface(ref.depth[i]) ? 1 : 0;
          row.pixels_differ += mask[i] && got.vis[i] != ref.vis[i];
        }
        row.error = shadows::compare_visibility(got.vis.data(), ref.vis.data(), mask, w, h);
        std::vector<std::uint8_t> floor_mask(mask.size()), self_mask(mask.size());
        for (std::size_t i = 0; i < mask.size(); ++i) {
          floor_mask[i] = mask[i] && on_floor[i] ? 1 : 0;
          self_mask[i] = mask[i] && !on_floor[i] ? 1 : 0;
        }
        row.floor = shadows::compare_visibility(got.vis.data(), ref.vis.data(), floor_mask, w, h);
        row.self = shadows::compare_visibility(got.vis.data(), ref.vis.data(), self_mask, w, h);
      } catch (const std::exception& e) {
        row.failure = e.what();
      }
      if (o.log)
        std::fprintf(o.log, "lod %s --resolution %d: %zu triangles, MAE %.5f (floor %.5f, bunny %.5f), max %.3f, %zu pixels differ%s\n",
                     la.algo.c_str(), target, row.caster_triangles, row.error.mae, row.floor.mae, row.self.mae, row.error.max_err, row.pixels_differ,
                     row.failure.empty() ? (row.depth_identical ? "" : ", DEPTH DIFFERS") : (", failed: " + row.failure).c_str());
      r.rows.push_back(std::move(row));
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::vector<std::string> write_lod_outputs(const SweepOptions& o, const LodResult& r) {
  std::filesystem::create_directories(o.out_dir);
  std::ostringstream md;
  Table csv({"algo", "knobs", "target", "caster_triangles", "full_triangles", "width", "height", "pixels", "pixels_differ", "mae", "rmse",
             "max_err", "p99", "frac_over_005", "frac_over_001", "floor_pixels", "floor_mae", "floor_max_err", "floor_frac_over_005",
             "self_pixels", "self_mae", "self_max_err", "self_frac_over_005", "depth_identical", "failure"});
  Table table({"algo", "N", "caster triangles", "MAE", "RMSE", "max", "> 0.05", "pixels changed", "floor MAE", "floor > 0.05",
               "bunny MAE", "bunny > 0.05", "depth"});
  md << "# Shadow-only silhouette LOD: the simplified caster against the full caster\n\n"
     << "The bunny (medium light, sphere radius 0.3) casts with a mesh simplified by meshoptimizer toward N triangles "
     << "(`--resolution N`) and receives on its full mesh. Error of the visibility against the same algorithm with the "
     << "full caster, over the surface pixels (camera depth > 0: reversed Z); `depth` says whether the camera's depth buffer is the "
     << "full mesh's byte for byte. The floor's pixels show the cast shadow; the bunny's its self-shadowing (the full surface "
     << "under the LOD's shadow: where the LOD lies outside the full surface, it shadows it).\n\n";
  auto num = [](double v) { return stream_number(v); };
  auto count = [](std::size_t n) { return std::to_string(n); };
  for (const LodRow& row : r.rows) {
    const auto& e = row.error;
    csv.add({row.algo, row.knobs, std::to_string(row.target), count(row.caster_triangles), count(row.full_triangles),
             std::to_string(row.width), std::to_string(row.height), count(e.pixels), count(row.pixels_differ), num(e.mae), num(e.rmse),
             num(e.max_err), num(e.p99), num(e.frac_over_005), num(e.frac_over_001), count(row.floor.pixels), num(row.floor.mae),
             num(row.floor.max_err), num(row.floor.frac_over_005), count(row.self.pixels), num(row.self.mae), num(row.self.max_err),
             num(row.self.frac_over_005), row.depth_identical ? "1" : "0", row.failure});
    if (!row.failure.empty()) {
      std::vector<std::string> c = {row.algo, std::to_string(row.target), "-", "failed: " + row.failure};
      c.resize(table.columns());
      table.add(std::move(c));
      continue;
    }
    table.add({row.algo + (row.knobs.empty() ? "" : " " + row.knobs), std::to_string(row.target), count(row.caster_triangles),
               fmt("%.5f", e.mae), fmt("%.4f", e.rmse), fmt("%.3f", e.max_err), fmt("%.2f%%", 100.0 * e.frac_over_005),
               fmt("%.2f%%", e.pixels ? 100.0 * static_cast<double>(row.pixels_differ) / static_cast<double>(e.pixels) : 0.0),
               fmt("%.5f", row.floor.mae), fmt("%.2f%%", 100.0 * row.floor.frac_over_005), fmt("%.5f", row.self.mae),
               fmt("%.2f%%", 100.0 * row.self.frac_over_005), row.depth_identical ? "same" : "DIFFERS"});
  }
  md << table.markdown();
  const std::string c = o.out_dir + "/lod.csv", m = o.out_dir + "/lod.md";
  write_text(c, csv.csv());   // written whole to a temporary name, then moved (contract 5)
  write_text(m, md.str());
  return {c, m};
}

}  // namespace penumbra::app
