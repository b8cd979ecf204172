// Golden images of the report's bunny scene for each shadow algorithm (issues 4, 5 and 6):
// byte-exact for any build, compiler and thread count (design contract 1).
#include <gtest/gtest.h>

#include "scene/builtin.h"
#include "shadows/accumulation.h"
#include "shadows/penumbra_wedge.h"
#include "shadows/shadow_map.h"
#include "shadows/shadow_volume.h"
#include "testing/golden.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

constexpr int kW = 320, kH = 240;

FrameOptions frame() {
  FrameOptions fo;
  fo.width = kW;
  fo.height = kH;
  return fo;
}

const PreparedScene& bunny() {
  static const PreparedScene ps = prepare(scene::make_builtin_scene("bunny"));
  return ps;
}

Framebuffer shadow_map_frame(ShadowFilter f, int threads) {
  Pipeline p(PipelineOptions{.threads = threads});
  Framebuffer fb = make_frame_buffer(kW, kH);
  ShadowMapSettings cfg;
  cfg.filter = f;
  cfg.resolution = 1024;
  cfg.light_size = 2.0f * bunny().light.radius;
  PassTimes t;
  ShadowMapTechnique tech;
  tech.render(p, fb, bunny(), cfg, frame(), t);
  return fb;
}

}  // namespace

TEST(GoldenBunny, ShadowMap) { EXPECT_TRUE(testkit::matches_golden("bunny/shadowmap", shadow_map_frame(ShadowFilter::Hard, 2).color(0))); }
TEST(GoldenBunny, Pcf) { EXPECT_TRUE(testkit::matches_golden("bunny/pcf", shadow_map_frame(ShadowFilter::Pcf, 2).color(0))); }
TEST(GoldenBunny, Pcss) { EXPECT_TRUE(testkit::matches_golden("bunny/pcss", shadow_map_frame(ShadowFilter::Pcss, 2).color(0))); }

TEST(GoldenBunny, PcssSameForAnyThreadCount) {
  const Framebuffer a = shadow_map_frame(ShadowFilter::Pcss, 1), b = shadow_map_frame(ShadowFilter::Pcss, 3);
  EXPECT_EQ(a.color(0).rgba8(), b.color(0).rgba8());
  EXPECT_EQ(a.color(1).floats(), b.color(1).floats());
}

TEST(GoldenBunny, ShadowVolumes) {
  Pipeline p(PipelineOptions{.threads = 2});
  Framebuffer fb = make_frame_buffer(kW, kH);
  PassTimes t;
  ShadowVolumeTechnique tech;
  const scene::Light lights[1] = {bunny().light};
  tech.render(p, fb, bunny(), lights, ShadowVolumeSettings{}, frame(), t);
  EXPECT_TRUE(testkit::matches_golden("bunny/sv_zfail", fb.color(0)));
}

TEST(GoldenBunny, Accumulated16) {
  Pipeline p(PipelineOptions{.threads = 2});
  Framebuffer fb = make_frame_buffer(kW, kH);
  PassTimes t;
  AccumulationTechnique tech;
  AccumSettings cfg;
  cfg.samples = 16;
  const AreaLight light = area_light_from(bunny().light, caster_bounds(bunny()).centre());
  tech.render(p, fb, bunny(), light, cfg, frame(), t);
  EXPECT_TRUE(testkit::matches_golden("bunny/accum16", fb.color(0)));
}

namespace {

Framebuffer wedge_frame(const AreaLight& light, WedgeCoverage coverage) {
  Pipeline p(PipelineOptions{.threads = 2});
  Framebuffer fb = make_frame_buffer(kW, kH);
  PassTimes t;
  PenumbraWedgeTechnique tech;
  PenumbraWedgeSettings cfg;
  cfg.coverage = coverage;
  tech.render(p, fb, bunny(), light, cfg, frame(), t);
  return fb;
}

}  // namespace

// Penumbra wedges for the scene's spherical light (exact coverage) and for a rectangular light
// of the same centre (lookup-table coverage): the two configurations of `--algo wedges`.
TEST(GoldenBunny, WedgesSphereExact) {
  const AreaLight light = area_light_from(bunny().light, caster_bounds(bunny()).centre());
  EXPECT_TRUE(testkit::matches_golden("bunny/wedges_sphere", wedge_frame(light, WedgeCoverage::Exact).color(0)));
}

TEST(GoldenBunny, WedgesRectLut) {
  scene::Light l = bunny().light;
  l.shape = scene::LightShape::Rect;
  l.size = glm::vec2(1.2f, 0.6f);
  const AreaLight light = area_light_from(l, caster_bounds(bunny()).centre());
  EXPECT_TRUE(testkit::matches_golden("bunny/wedges_rect_lut", wedge_frame(light, WedgeCoverage::Lut).color(0)));
}
