// The ground truth (ray traced, ground_truth.h) against the report's reference, 1024
// accumulated hard shadows (accumulation.h, jittered shadow volumes, report 2.3.3), on the box
// over a floor under a rectangular light: they estimate the same visibility and must agree
// within the noise of two 1024-sample estimates.
//
// The bound. Both are means of N = 1024 stratified binary visibility samples of the same
// emitter (for a rect light the accumulation's points are the very points of the definition,
// area_light.h): the truth with a per-pixel Cranley-Patterson rotation, the accumulation with
// the fixed set. Each one's standard error is at most sigma = 0.5 / sqrt(N) = 1/64
// (noise_sigma, independent samples; stratification only lowers it), so their difference has
// sd <= sqrt(2) sigma = 0.0221 per pixel. Asserted:
//   - mean |truth - accum| over the penumbra <= sqrt(2 / pi) sqrt(2) sigma = 0.0176, the mean
//     absolute value of a normal difference with that sd;
//   - every pixel within 6 sqrt(2) sigma = 0.133 (a 6-sd event);
// and the check can fail: one hard shadow (N = 1, the light centre's stratum) is off by far
// more than the bound on the same pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "scene/builtin.h"
#include "shadows/accumulation.h"
#include "shadows/area_light.h"
#include "shadows/ground_truth.h"
#include "shadows/shadow_map.h"
#include "shadows/shadow_volume.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

constexpr int kW = 96, kH = 72;
constexpr int kN = 1024;
constexpr double kPi = 3.14159265358979323846;

struct Compared {
  double penumbra_mae = 0.0, max_diff = 0.0;
  std::size_t penumbra_pixels = 0, receiving_pixels = 0;
};

// Accumulates N hard shadows, traces the truth from the same depth buffer, compares.
Compared compare(int accum_samples) {
  const scene::Scene sc = scene::make_builtin_scene("boxes");
  const PreparedScene ps = prepare(sc);
  const AreaLight light = area_light_from(ps.light, LightShape::Rect, 0.0f, glm::vec2(1.5f, 1.5f), caster_bounds(ps).centre());
  Pipeline p(PipelineOptions{.threads = 2});
  Framebuffer fb = make_frame_buffer(kW, kH);
  FrameOptions fo;
  fo.width = kW;
  fo.height = kH;
  AccumSettings cfg;
  cfg.samples = accum_samples;
  PassTimes t;
  AccumulationTechnique acc;
  acc.render(p, fb, ps, light, cfg, fo, t);

  // The accumulation draws with the infinite far plane (shadow_volume.h); the truth reads that depth.
  const GroundTruth gt(ps);
  const VisibilityImage truth = gt.visibility(fb, camera_matrices_infinite(ps.camera, kW, kH), light, kN, 7);
  const std::vector<std::uint8_t> mask = receiver_mask(truth, true);
  const std::vector<float>& a = fb.color(1).floats();
  Compared c;
  double sum = 0.0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    ++c.receiving_pixels;
    const double d = std::fabs(double(a[i]) - double(truth.visibility[i]));
    c.max_diff = std::max(c.max_diff, d);
    // Penumbra: either estimate strictly between umbra and full light.
    const bool pen = (truth.visibility[i] > 0.0f && truth.visibility[i] < 1.0f) || (a[i] > 0.0f && a[i] < 1.0f);
    if (pen) {
      ++c.penumbra_pixels;
      sum += d;
    }
  }
  c.penumbra_mae = c.penumbra_pixels ? sum / double(c.penumbra_pixels) : 0.0;
  return c;
}

}  // namespace

TEST(TruthVsAccumulation, AgreeWithinTheNoiseOfTwo1024SampleEstimates) {
  const double sigma = noise_sigma(kN);
  ASSERT_DOUBLE_EQ(sigma, 1.0 / 64.0);
  const double sd_diff = std::sqrt(2.0) * sigma;
  const double mae_bound = std::sqrt(2.0 / kPi) * sd_diff;  // 0.0176
  const double max_bound = 6.0 * sd_diff;                   // 0.133

  const Compared c = compare(kN);
  std::printf("receiving pixels %zu, penumbra pixels %zu, penumbra mean |truth - accum| %.5f (bound %.4f), max %.4f (bound %.3f)\n",
              c.receiving_pixels, c.penumbra_pixels, c.penumbra_mae, mae_bound, c.max_diff, max_bound);
  // The scene must have a penumbra worth comparing (the box's shadow edge on the floor).
  ASSERT_GT(c.penumbra_pixels, 200u);
  EXPECT_LE(c.penumbra_mae, mae_bound);
  EXPECT_LE(c.max_diff, max_bound);
}

TEST(TruthVsAccumulation, OneHardShadowBreaksTheBound) {
  const double mae_bound = std::sqrt(2.0 / kPi) * std::sqrt(2.0) * noise_sigma(kN);
  const Compared c = compare(1);
  std::printf("N = 1: penumbra mean |truth - accum| %.4f over %zu pixels\n", c.penumbra_mae, c.penumbra_pixels);
  ASSERT_GT(c.penumbra_pixels, 200u);
  EXPECT_GT(c.penumbra_mae, 5.0 * mae_bound);
}
