// Soft-shadow accuracy where the error lives: in the penumbra region (truth strictly between 0
// and 1, away from geometric edges: shadows::penumbra_mask), against the ray-traced truth
// (Embree, shadows/ground_truth.h), for wedges, PCSS and accumulated hard shadows, on bunny,
// fence, torus and boxes under small, medium and large sphere lights. A whole-image mean is
// mostly lit floor and hides a broken penumbra; here a technique that loses its penumbra (a hard
// shadow, a penumbra of the wrong width) fails.
//
// Bounds: each is the error this tree measures (bench/RESULTS.md, "Penumbra-region error",
// 2026-12-21) plus 20 % plus 0.005. The truth is deterministic (a fixed seed), so the margin is
// not for run-to-run noise but for legitimate small changes of a technique; 0.005 is about
// three standard errors of a region's mean error under the truth's own noise at 256 samples
// (sigma <= 0.5 / sqrt(256) per pixel, regions of 100 or more pixels). A technique that draws a
// hard shadow instead of a soft one is off by 0.2 to 0.5 in the region.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "app/bench_command.h"
#include "app/render_algo.h"
#include "scene/builtin.h"
#include "shadows/area_light.h"
#include "shadows/shadow_map.h"
#include "shadows/error_metrics.h"
#include "shadows/ground_truth.h"

using namespace penumbra;

namespace {

constexpr int kW = 240, kH = 180, kTruthSamples = 256;

struct Case {
  const char* scene;
  const char* light;    // small, medium, large
  float ratio;          // light radius / distance from the light to the casters' centre
};

struct Measured {
  shadows::ErrorMetrics region;   // over the penumbra region
  std::size_t region_pixels = 0;
};

// The scene with its light made a sphere of radius ratio x distance to the casters' centre.
scene::Scene with_light(const char* name, float ratio) {
  scene::Scene sc = scene::make_builtin_scene(name);
  const shadows::PreparedScene ps = shadows::prepare(sc);
  const float dist = glm::length(ps.light.position - shadows::caster_bounds(ps).centre());
  sc.light.shape = scene::LightShape::Sphere;
  sc.light.radius = ratio * dist;
  return sc;
}

Measured measure(const scene::Scene& sc, const std::string& algo) {
  const shadows::PreparedScene ps = shadows::prepare(sc);
  Pipeline p(PipelineOptions{.threads = 2});
  Framebuffer fb = shadows::make_frame_buffer(kW, kH);
  app::AlgoArgs a;
  a.algo = algo;
  shadows::FrameOptions fo;
  fo.width = kW;
  fo.height = kH;
  shadows::PassTimes t;
  app::FrameStats st;
  app::render_algorithm(p, fb, ps, sc, a, fo, t, st);
  const shadows::GroundTruth gt(ps);
  const shadows::AreaLight light = shadows::area_light_from(ps.light, shadows::caster_bounds(ps).centre());
  const shadows::CameraMatrices cam = app::technique_camera(algo, ps.camera, kW, kH);
  shadows::TraceOptions to;
  to.threads = 2;
  const shadows::VisibilityImage truth = gt.visibility(fb, cam, light, kTruthSamples, 1, to);
  const std::vector<std::uint8_t> region = shadows::penumbra_mask(truth, fb.depth_data().data());
  Measured m;
  m.region = shadows::compare_visibility(fb.color(1).floats().data(), truth.visibility.data(), region, kW, kH);
  m.region_pixels = m.region.pixels;
  return m;
}

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      {"bunny", "small", 0.03f}, {"bunny", "medium", 0.1f}, {"bunny", "large", 0.25f},
      {"fence", "small", 0.03f}, {"fence", "medium", 0.1f}, {"fence", "large", 0.25f},
      {"torus", "small", 0.03f}, {"torus", "medium", 0.1f}, {"torus", "large", 0.25f},
      {"boxes", "small", 0.03f}, {"boxes", "medium", 0.1f}, {"boxes", "large", 0.25f},
  };
  return c;
}

// What this tree measured (bench/RESULTS.md, "Penumbra-region error"): region MAE and RMSE.
struct Expected {
  const char* scene;
  const char* light;
  const char* algo;
  double mae, rmse;
};
const std::vector<Expected>& measured() {
  static const std::vector<Expected> m = {
      {"bunny", "small", "wedges", 0.0366, 0.0910},
      {"bunny", "small", "pcss", 0.1095, 0.1670},
      {"bunny", "small", "accum", 0.0338, 0.0643},
      {"bunny", "medium", "wedges", 0.0348, 0.0865},
      {"bunny", "medium", "pcss", 0.1267, 0.1802},
      {"bunny", "medium", "accum", 0.0209, 0.0361},
      {"bunny", "large", "wedges", 0.0442, 0.0943},
      {"bunny", "large", "pcss", 0.1146, 0.1642},
      {"bunny", "large", "accum", 0.0157, 0.0218},
      {"fence", "small", "wedges", 0.0302, 0.0645},
      {"fence", "small", "pcss", 0.1083, 0.1608},
      {"fence", "small", "accum", 0.0190, 0.0241},
      {"fence", "medium", "wedges", 0.0204, 0.0308},
      {"fence", "medium", "pcss", 0.1351, 0.1939},
      {"fence", "medium", "accum", 0.0201, 0.0267},
      {"fence", "large", "wedges", 0.0172, 0.0245},
      {"fence", "large", "pcss", 0.1736, 0.2481},
      {"fence", "large", "accum", 0.0262, 0.0338},
      {"torus", "small", "wedges", 0.0224, 0.0633},
      {"torus", "small", "pcss", 0.0831, 0.1298},
      {"torus", "small", "accum", 0.0288, 0.0603},
      {"torus", "medium", "wedges", 0.0178, 0.0566},
      {"torus", "medium", "pcss", 0.0837, 0.1219},
      {"torus", "medium", "accum", 0.0190, 0.0340},
      {"torus", "large", "wedges", 0.0209, 0.0607},
      {"torus", "large", "pcss", 0.0925, 0.1230},
      {"torus", "large", "accum", 0.0179, 0.0264},
      {"boxes", "small", "wedges", 0.0066, 0.0084},
      {"boxes", "small", "pcss", 0.0505, 0.0599},
      {"boxes", "small", "accum", 0.0155, 0.0194},
      {"boxes", "medium", "wedges", 0.0064, 0.0081},
      {"boxes", "medium", "pcss", 0.0433, 0.0549},
      {"boxes", "medium", "accum", 0.0162, 0.0197},
      {"boxes", "large", "wedges", 0.0083, 0.0116},
      {"boxes", "large", "pcss", 0.0654, 0.0866},
      {"boxes", "large", "accum", 0.0153, 0.0192},
  };
  return m;
}

double bound(double measured) { return 1.2 * measured + 0.005; }

}  // namespace

// Every scene and light size, every soft technique: the penumbra region's mean and RMS error
// against the truth within the bound of what was measured, over at least 300 region pixels.
TEST(PenumbraAccuracy, RegionErrorWithinTheMeasuredBounds) {
  std::size_t checked = 0;
  for (const Case& c : cases()) {
    const scene::Scene sc = with_light(c.scene, c.ratio);
    for (const char* algo : {"wedges", "pcss", "accum"}) {
      SCOPED_TRACE(testing::Message() << c.scene << ", " << c.light << " light (radius " << c.ratio << " x distance), " << algo);
      const Expected* e = nullptr;
      for (const Expected& x : measured())
        if (std::string(x.scene) == c.scene && std::string(x.light) == c.light && std::string(x.algo) == algo) e = &x;
      ASSERT_NE(e, nullptr);
      const Measured m = measure(sc, algo);
      std::printf("%s %s %s: %zu px, mae %.4f rmse %.4f p99 %.4f (bounds %.4f, %.4f)\n", c.scene, c.light, algo, m.region_pixels,
                  m.region.mae, m.region.rmse, m.region.p99, bound(e->mae), bound(e->rmse));
      EXPECT_GE(m.region_pixels, 300u);
      EXPECT_LE(m.region.mae, bound(e->mae));
      EXPECT_LE(m.region.rmse, bound(e->rmse));
      ++checked;
    }
  }
  EXPECT_EQ(checked, measured().size());
}
