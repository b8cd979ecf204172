// Accumulated hard shadows (report 2.3.3): N = 1 equals the hard shadow of its one sample,
// shadow-volume and shadow-map accumulation agree, visibility stays in [0, 1].
#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/image_io.h"
#include "scene/scene.h"
#include "shadows/accumulation.h"
#include "testing/golden.h"

using namespace penumbra;
using namespace penumbra::shadows;

TEST(Accumulation, OneSampleEqualsHardShadowOfThatSample) {
  const PreparedScene ps = prepare(scene::make_default_scene());
  const AreaLight light = area_light_from(ps.light, LightShape::Sphere, 0.5f, glm::vec2(0.0f));
  AccumSettings cfg;
  cfg.samples = 1;
  Pipeline p(PipelineOptions{.threads = 2});
  Framebuffer a = make_frame_buffer(160, 120);
  PassTimes t;
  AccumulationTechnique acc;
  acc.render(p, a, ps, light, cfg, FrameOptions{.width = 160, .height = 120}, t);

  const std::vector<glm::vec3> lights = accumulation_lights(light, caster_bounds(ps).centre(), 1, cfg.seed);
  scene::Light one = ps.light;
  one.position = lights[0];
  Framebuffer b = make_frame_buffer(160, 120);
  ShadowVolumeTechnique sv;
  const scene::Light ls[1] = {one};
  sv.render(p, b, ps, ls, ShadowVolumeSettings{}, FrameOptions{.width = 160, .height = 120}, t);
  EXPECT_EQ(a.color(1).floats(), b.color(1).floats());
}

TEST(Accumulation, VolumesAndShadowMapsAgree) {
  const PreparedScene ps = prepare(scene::make_default_scene());
  const AreaLight light = area_light_from(ps.light, LightShape::Sphere, 0.6f, glm::vec2(0.0f));
  Pipeline p(PipelineOptions{.threads = 2});
  std::vector<float> vis[2];
  for (int k = 0; k < 2; ++k) {
    AccumSettings cfg;
    cfg.samples = 16;
    cfg.source = k == 0 ? AccumSource::ShadowVolumes : AccumSource::ShadowMaps;
    cfg.maps.resolution = 2048;
    Framebuffer fb = make_frame_buffer(160, 120);
    PassTimes t;
    AccumulationTechnique acc;
    acc.render(p, fb, ps, light, cfg, FrameOptions{.width = 160, .height = 120}, t);
    vis[k] = fb.color(1).floats();
    if (k == 0) write_png(testkit::output_path("accumulation/default_16.png"), fb.color(0));
    for (float v : vis[k]) {
      ASSERT_GE(v, 0.0f);
      ASSERT_LE(v, 1.0f + 1e-6f);
    }
  }
  double diff = 0.0;
  for (std::size_t i = 0; i < vis[0].size(); ++i) diff += std::abs(vis[0][i] - vis[1][i]);
  diff /= static_cast<double>(vis[0].size());
  // The two differ only along shadow edges (shadow-map resolution and bias).
  EXPECT_LT(diff, 0.01) << diff;
}
