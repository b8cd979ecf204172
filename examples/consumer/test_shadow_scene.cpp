// A shadow test on a small scene with penumbra::shadows: the built-in "boxes" scene (a slab
// over a floor, a point light straight above), hard shadow mapping, probes on the visibility.
#include <gtest/gtest.h>

#include "scene/builtin.h"
#include "shadows/frame.h"
#include "shadows/shadow_map.h"
#include "testing/golden.h"
#include "testing/probe.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

constexpr int kW = 160, kH = 120;

struct Rendered {
  PreparedScene scene;
  Framebuffer fb;
  CameraMatrices cam;
  glm::ivec2 pixel_of(glm::vec3 world) const {
    const glm::vec4 c = cam.view_projection * glm::vec4(world, 1.0f);
    return {static_cast<int>((c.x / c.w + 1.0f) * 0.5f * kW), static_cast<int>((c.y / c.w + 1.0f) * 0.5f * kH)};
  }
};

Rendered render(ShadowFilter filter) {
  Rendered r{prepare(scene::make_builtin_scene("boxes")), make_frame_buffer(kW, kH), {}};
  r.cam = camera_matrices(r.scene.camera, kW, kH);
  Pipeline p(PipelineOptions{.threads = 2});
  FrameOptions fo;
  fo.width = kW;
  fo.height = kH;
  ShadowMapSettings cfg;
  cfg.filter = filter;
  cfg.resolution = 512;
  PassTimes t;
  ShadowMapTechnique tech;
  tech.render(p, r.fb, r.scene, cfg, fo, t);
  return r;
}

}  // namespace

TEST(BoxesShadow, FloorUnderTheSlabIsInShadowAndBesideItIsLit) {
  const Rendered r = render(ShadowFilter::Hard);
  // Target 1 is the visibility term (R32F, 1 = lit). The slab's hard shadow on the floor is a
  // square of half-width ~1.3 around the origin (light at height 10, slab at 2.25 .. 2.75).
  EXPECT_TRUE(testkit::probe_color(r.fb, r.pixel_of({0, 0, 0}), {0, 0, 0, 1}, glm::vec4(0), 1));
  EXPECT_TRUE(testkit::probe_color(r.fb, r.pixel_of({0, 0, 2.5f}), {1, 0, 0, 1}, glm::vec4(0), 1));
  EXPECT_TRUE(testkit::probe_color(r.fb, r.pixel_of({2.5f, 0, 0}), {1, 0, 0, 1}, glm::vec4(0), 1));
  // The shadowed floor is darker than the lit floor in the image too.
  const glm::vec4 dark = r.fb.color(0).load(r.pixel_of({0, 0, 0}).x, r.pixel_of({0, 0, 0}).y);
  const glm::vec4 lit = r.fb.color(0).load(r.pixel_of({0, 0, 2.5f}).x, r.pixel_of({0, 0, 2.5f}).y);
  EXPECT_LT(dark.r + dark.g + dark.b, 0.8f * (lit.r + lit.g + lit.b));
}

TEST(BoxesShadow, PcfSoftensOnlyTheShadowEdge) {
  const Rendered hard = render(ShadowFilter::Hard), pcf = render(ShadowFilter::Pcf);
  // Deep inside the umbra and far outside it PCF agrees with the hard shadow.
  for (glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(0, 0, 3.0f), glm::vec3(-3.0f, 0, 0)}) {
    const glm::vec4 h = hard.fb.color(1).load(hard.pixel_of(p).x, hard.pixel_of(p).y);
    EXPECT_TRUE(testkit::probe_color(pcf.fb, pcf.pixel_of(p), h, glm::vec4(1e-6f), 1)) << p.x << " " << p.z;
  }
  // And the shaded picture with its soft-edged shadow, byte for byte.
  EXPECT_TRUE(testkit::matches_golden("boxes/pcf", pcf.fb.color(0)));
}
