// Light-facing rejection (design contract 4, "fragments facing away from the light"): the
// shadow lookup is skipped where N.L <= 0, and the bytes are the same with the skip on and off.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "scene/scene.h"
#include "shaders/shadow_map_shaders.h"
#include "shadows/shadow_map.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

bool same_output(const FragmentOutput& a, const FragmentOutput& b) {
  return std::memcmp(&a.color[0], &b.color[0], sizeof(glm::vec4)) == 0 && std::memcmp(&a.color[1], &b.color[1], sizeof(glm::vec4)) == 0;
}

void expect_same_targets(const Framebuffer& a, const Framebuffer& b, const char* what) {
  EXPECT_TRUE(a.color(0).rgba8() == b.color(0).rgba8()) << what << ": colour differs with light-facing rejection on and off";
  const auto& x = a.color(1).floats();
  const auto& y = b.color(1).floats();
  ASSERT_EQ(x.size(), y.size());
  EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(float)), 0) << what << ": visibility differs with the skip on and off";
}

// The default scene with the light low over the floor, so a large part of the caster faces away.
PreparedScene low_light_scene() {
  scene::Scene s = scene::make_default_scene();
  s.light.position = glm::vec3(4.0f, 1.2f, 2.0f);
  return prepare(s);
}

}  // namespace

// The shader-level contract: for random fragments and lookup values the output is the same
// with the skip on and off, and the lookup runs exactly for the fragments that face the light.
TEST(LightFacingRejection, LookupSkippedExactlyWhereNothingDependsOnIt) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int facing = 0, away = 0;
  for (int i = 0; i < 20000; ++i) {
    const glm::vec3 pos(u(rng), u(rng), u(rng));
    const glm::vec3 n(u(rng), u(rng), u(rng));
    const glm::vec3 light(3.0f * u(rng), 3.0f * u(rng), 3.0f * u(rng));
    const bool front = u(rng) > 0.0f;
    const float value = i % 7 == 0 ? 1.0f : (i % 7 == 1 ? 0.0f : 0.5f * (u(rng) + 1.0f));
    int calls_on = 0, calls_off = 0;
    const glm::vec3 lc(0.9f, 0.8f, 0.7f), albedo(0.6f, 0.5f, 0.4f), ambient(0.1f);
    const FragmentOutput on = shaders::shadowed_lambert(pos, n, front, light, lc, albedo, ambient, true, [&] {
      ++calls_on;
      return value;
    });
    const FragmentOutput off = shaders::shadowed_lambert(pos, n, front, light, lc, albedo, ambient, false, [&] {
      ++calls_off;
      return value;
    });
    ASSERT_TRUE(same_output(on, off)) << "fragment " << i;
    EXPECT_EQ(calls_off, 1);
    const glm::vec3 ns = front ? n : -n;
    const bool faces = shaders::lambert_cosine(pos, ns, light) > 0.0f;
    EXPECT_EQ(calls_on, faces ? 1 : 0);
    // Facing away: the visibility target says attached shadow, the colour is the ambient term.
    if (!faces) {
      EXPECT_EQ(on.color[1].x, 0.0f);
      const glm::vec3 amb = shaders::encode_display(albedo * (ambient + lc * 0.0f));
      EXPECT_EQ(glm::vec3(on.color[0]), amb);
    }
    (faces ? facing : away)++;
  }
  EXPECT_GT(facing, 5000);
  EXPECT_GT(away, 5000);
}

// The colour is what lambert() gives with the lookup's visibility (the skip never changes the
// lighting arithmetic), so images made before the skip existed are unchanged.
TEST(LightFacingRejection, ColourIsLambertOfTheLookup) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < 5000; ++i) {
    const glm::vec3 pos(u(rng), u(rng), u(rng)), n(u(rng), u(rng), u(rng)), light(2.0f, 3.0f * u(rng), 1.0f);
    const float value = 0.5f * (u(rng) + 1.0f);
    const glm::vec3 lc(1.0f), albedo(0.8f), ambient(0.1f);
    const FragmentOutput o = shaders::shadowed_lambert(pos, n, true, light, lc, albedo, ambient, true, [&] { return value; });
    const glm::vec3 ref = shaders::encode_display(shaders::lambert(pos, n, light, lc, albedo, ambient, value));
    ASSERT_EQ(std::memcmp(&o.color[0], &ref, sizeof(glm::vec3)), 0) << "fragment " << i;
  }
}

TEST(LightFacingRejection, ShadowMapFramesIdenticalWithTheSkipOnAndOff) {
  const PreparedScene ps = low_light_scene();
  struct Case {
    const char* name;
    ShadowFilter filter;
    ShadowProjection projection;
  };
  for (const Case& c : {Case{"hard", ShadowFilter::Hard, ShadowProjection::Frustum}, Case{"bilinear", ShadowFilter::Bilinear, ShadowProjection::Frustum},
                        Case{"pcf", ShadowFilter::Pcf, ShadowProjection::Frustum}, Case{"pcss", ShadowFilter::Pcss, ShadowProjection::Frustum},
                        Case{"cube pcf", ShadowFilter::Pcf, ShadowProjection::Cube}, Case{"cube pcss", ShadowFilter::Pcss, ShadowProjection::Cube}}) {
    auto render = [&](bool reject) {
      ShadowMapSettings cfg;
      cfg.filter = c.filter;
      cfg.projection = c.projection;
      cfg.resolution = 512;
      cfg.light_facing_rejection = reject;
      Pipeline p(PipelineOptions{.threads = 2});
      Framebuffer fb = make_frame_buffer(160, 120);
      PassTimes t;
      ShadowMapTechnique tech;
      tech.render(p, fb, ps, cfg, FrameOptions{.width = 160, .height = 120}, t);
      return fb;
    };
    const Framebuffer on = render(true), off = render(false);
    expect_same_targets(on, off, c.name);
    // The skip fires: some visible fragments are in attached shadow (visibility 0 there).
    int zeros = 0;
    for (float v : on.color(1).floats()) zeros += v == 0.0f;
    EXPECT_GT(zeros, 100) << c.name;
  }
}
