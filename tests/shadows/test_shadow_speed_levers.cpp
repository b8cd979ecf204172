// Speed levers in the shadow shaders and techniques (issue 8): the separable PCSS and
// bilinear-PCF loops against a plain per-tap reference, and the bunny frames of the
// shadow-map and shadow-volume techniques unchanged by the rasterizer's levers (contract 4).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <limits>
#include <utility>
#include <cmath>
#include <random>

#include "pipeline/draw.h"
#include "scene/builtin.h"
#include "shaders/pcss_shaders.h"
#include "shaders/shadow_map_shaders.h"
#include "tests/support/wavy_shadow_map.h"
#include "shadows/frame.h"
#include "shadows/shadow_map.h"
#include "shadows/shadow_volume.h"

using namespace penumbra;
using namespace penumbra::shaders;

namespace {

// The per-tap loops as first written (one tap() and one full bilinear compare per tap), kept
// here as the reference the separable loops (and their early outs) must equal bit for bit.
float reference_pcss(const PcssShadow& p, const ShadowCoord& sc) {
  if (!sc.inside) return 1.0f;
  const float d_r = std::max(sc.light_depth, p.near);
  const int W = p.map->width(), H = p.map->height();
  const float search_w = p.perspective ? p.light_size * (d_r - p.near) / d_r / p.uv_world(p.near)
                                       : p.light_size * (d_r - p.near) / p.uv_world(p.near);
  const int G = std::max(1, p.blocker_grid);
  float blocker_sum = 0.0f;
  int blockers = 0;
  for (int k = 0; k < G * G; ++k) {
    const glm::vec2 off = p.tap(k, G, search_w, 1.0f, 0.0f);
    const glm::vec2 uv = sc.uv + off;
    const int x = std::clamp(static_cast<int>(std::floor(uv.x * static_cast<float>(W))), -1, W);
    const int y = std::clamp(static_cast<int>(std::floor(uv.y * static_cast<float>(H))), -1, H);
    if (x < 0 || y < 0 || x >= W || y >= H) continue;
    const float d = p.map->data()[p.map->index(x, y)];
    if (d < sc.ref + glm::dot(sc.dref_duv, off)) {
      blocker_sum += p.linear_depth(d);
      ++blockers;
    }
  }
  // No early outs here: they are exact skips (pcss.h), so the shader with them on must
  // still equal this full filter.
  float filter_w = 0.0f;
  if (blockers > 0) {
    const float d_b = std::max(blocker_sum / static_cast<float>(blockers), 1e-6f);
    filter_w = std::max(d_r - d_b, 0.0f) * p.light_size / d_b / p.uv_world(d_r);
  }
  const float texel = 1.0f / static_cast<float>(std::min(W, H));
  filter_w = std::clamp(filter_w, texel, 0.25f);
  int F = std::max(1, p.filter_grid);
  if (p.adaptive) F = std::clamp(static_cast<int>(std::ceil(filter_w / texel)), 2, F);
  float lit = 0.0f;
  for (int k = 0; k < F * F; ++k) {
    const glm::vec2 off = p.tap(k, F, filter_w, 1.0f, 0.0f);
    // The bilinear compare written out from the sampler rule (sampler.h), texel by texel.
    const glm::vec2 uv = sc.uv + off;
    float ref = sc.ref + glm::dot(sc.dref_duv, off);
    ref = std::clamp(ref, 0.0f, 1.0f);
    const float u = std::clamp(uv.x * static_cast<float>(W), -16777216.0f, 16777216.0f) - 0.5f;
    const float v = std::clamp(uv.y * static_cast<float>(H), -16777216.0f, 16777216.0f) - 0.5f;
    const float fu = std::floor(u), fv = std::floor(v);
    const int i0 = static_cast<int>(fu), j0 = static_cast<int>(fv);
    const float a = std::min(std::floor((u - fu) * 256.0f) / 256.0f, 255.0f / 256.0f);
    const float b = std::min(std::floor((v - fv) * 256.0f) / 256.0f, 255.0f / 256.0f);
    auto lit_at = [&](int x, int y) {
      if (x < 0 || y < 0 || x >= W || y >= H) return true;
      return ref <= std::clamp(p.map->data()[p.map->index(x, y)], 0.0f, 1.0f);
    };
    float sum = 0.0f;
    if (lit_at(i0, j0)) sum += (1.0f - a) * (1.0f - b);
    if (lit_at(i0 + 1, j0)) sum += a * (1.0f - b);
    if (lit_at(i0, j0 + 1)) sum += (1.0f - a) * b;
    if (lit_at(i0 + 1, j0 + 1)) sum += a * b;
    lit += sum;
  }
  return lit / static_cast<float>(F * F);
}

// A map of smooth hills with a few steps, so searches find some, all or no blockers.

ShadowCoord random_coord(std::mt19937& rng) {
  std::uniform_real_distribution<float> uv(-0.1f, 1.1f), ref(0.2f, 1.0f), g(-2.0f, 2.0f), ld(0.5f, 20.0f);
  ShadowCoord sc;
  sc.uv = glm::vec2(uv(rng), uv(rng));
  sc.ref = ref(rng);
  sc.dref_duv = glm::vec2(g(rng), g(rng));
  sc.light_depth = ld(rng);
  sc.inside = true;
  return sc;
}

}  // namespace

TEST(ShadowSpeedLevers, SeparablePcssEqualsPerTapReference) {
  const Texture2D map = testing_support::wavy_shadow_map(97);
  DepthRangePyramid pyramid;
  pyramid.build(map);
  std::mt19937 rng(3);
  int filtered = 0;
  for (int blocker : {1, 3, 6}) {
    for (int filter : {1, 4, 8}) {
      for (bool adaptive : {false, true}) {
        PcssShadow p;
        p.map = &map;
        p.near = 0.5f;
        p.far = 30.0f;
        p.extent = 0.6f;
        p.light_size = 1.5f;
        p.blocker_grid = blocker;
        p.filter_grid = filter;
        p.adaptive = adaptive;
        for (int i = 0; i < 1500; ++i) {
          const ShadowCoord sc = random_coord(rng);
          p.pyramid = i % 2 ? &pyramid : nullptr;   // early outs for wide footprints, or not
          const float want = reference_pcss(p, sc);
          const float got = p(sc, glm::ivec2(0));
          ASSERT_EQ(std::bit_cast<std::uint32_t>(got), std::bit_cast<std::uint32_t>(want))
              << "blocker " << blocker << " filter " << filter << " adaptive " << adaptive << " uv " << sc.uv.x << ","
              << sc.uv.y << " ref " << sc.ref << ": " << got << " vs " << want;
          filtered += want > 0.0f && want < 1.0f;
        }
      }
    }
  }
  EXPECT_GT(filtered, 1000);   // the filter ran, not only the early outs
}

TEST(ShadowSpeedLevers, SeparableBilinearPcfEqualsPerTapCompares) {
  const Texture2D map = testing_support::wavy_shadow_map(61);
  std::mt19937 rng(5);
  for (int n : {1, 2, 3, 5}) {
    PcfShadow pcf{&map, n, true};
    for (int i = 0; i < 3000; ++i) {
      const ShadowCoord sc = random_coord(rng);
      const glm::vec2 texel(1.0f / 61.0f);
      const float half = 0.5f * static_cast<float>(n - 1);
      float sum = 0.0f;
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
          const glm::vec2 off = (glm::vec2(static_cast<float>(k), static_cast<float>(j)) - half) * texel;
          sum += texture_compare(map, shadow_sampler(Filter::Linear), glm::vec3(sc.uv + off, sc.ref + glm::dot(sc.dref_duv, off)));
        }
      const float want = sum / static_cast<float>(n * n);
      ASSERT_EQ(std::bit_cast<std::uint32_t>(pcf(sc)), std::bit_cast<std::uint32_t>(want)) << "n " << n;
    }
  }
}

// Policies whose taps all sit at uv skip the receiver-plane gradient (receiver_plane_quad):
// their value with dref_duv = 0 equals their value with any gradient, bit for bit; the
// policies that offset taps still get it.
TEST(ShadowSpeedLevers, ReceiverPlaneOnlyWhereTapsAreOffset) {
  const Texture2D map = testing_support::wavy_shadow_map(61);
  std::mt19937 rng(9);
  const HardShadow hard{&map};
  const BilinearShadow bilinear{&map};
  const PcfShadow pcf1{&map, 1, false}, pcf3{&map, 3, false}, pcf3b{&map, 3, true};
  EXPECT_FALSE(hard.needs_receiver_plane());
  EXPECT_FALSE(bilinear.needs_receiver_plane());
  EXPECT_FALSE(pcf1.needs_receiver_plane());
  EXPECT_TRUE(pcf3.needs_receiver_plane());
  EXPECT_TRUE(pcf3b.needs_receiver_plane());
  const Quad<ShadowReceiverVaryings> q{};
  EXPECT_EQ(receiver_plane_quad(hard, q), nullptr);
  EXPECT_EQ(receiver_plane_quad(pcf3, q), &q);
  struct NoSay {   // a policy that does not say: gets the gradient
    float operator()(const ShadowCoord&) const { return 1.0f; }
  };
  EXPECT_EQ(receiver_plane_quad(NoSay{}, q), &q);
  int differs = 0;
  for (int i = 0; i < 4000; ++i) {
    ShadowCoord sc = random_coord(rng);
    ShadowCoord flat = sc;
    flat.dref_duv = glm::vec2(0.0f);
    auto bits = [](float v) { return std::bit_cast<std::uint32_t>(v); };
    ASSERT_EQ(bits(hard(sc)), bits(hard(flat)));
    ASSERT_EQ(bits(bilinear(sc)), bits(bilinear(flat)));
    ASSERT_EQ(bits(pcf1(sc)), bits(pcf1(flat)));
    differs += pcf3(sc) != pcf3(flat);   // the gradient matters where taps are offset
  }
  EXPECT_GT(differs, 50);
}

namespace {

struct Frame {
  std::vector<std::uint8_t> color;
  std::vector<float> visibility, depth;
  std::vector<std::uint8_t> stencil;
};

Frame render_bunny(const std::string& algo, const PipelineOptions& opt) {
  static const scene::Scene sc = scene::make_builtin_scene("bunny");
  static const shadows::PreparedScene ps = shadows::prepare(sc);
  Pipeline p(opt);
  Framebuffer fb = shadows::make_frame_buffer(160, 120);
  shadows::FrameOptions fo;
  fo.width = 160;
  fo.height = 120;
  shadows::PassTimes t;
  if (algo == "sv-zfail") {
    shadows::ShadowVolumeTechnique sv;
    sv.render(p, fb, ps, std::span<const scene::Light>(&sc.light, 1), shadows::ShadowVolumeSettings{}, fo, t);
  } else {
    shadows::ShadowMapSettings cfg;
    cfg.resolution = 512;
    cfg.filter = algo == "pcss" ? shadows::ShadowFilter::Pcss : shadows::ShadowFilter::Pcf;
    cfg.pcf_bilinear = true;
    shadows::ShadowMapTechnique sm;
    sm.render(p, fb, ps, cfg, fo, t);
  }
  return {fb.color(0).rgba8(), fb.color(1).floats(), fb.depth_data(), fb.stencil_data()};
}

}  // namespace

TEST(ShadowSpeedLevers, BunnyFramesUnchangedByRasterLevers) {
  PipelineOptions on{.threads = 2};
  PipelineOptions off = on;
  off.trivial_accept = false;
  off.fast_no_shader = false;
  for (const char* algo : {"pcf", "pcss", "sv-zfail"}) {
    SCOPED_TRACE(algo);
    const Frame a = render_bunny(algo, on), b = render_bunny(algo, off);
    EXPECT_EQ(a.color, b.color);
    EXPECT_EQ(a.visibility, b.visibility);
    EXPECT_EQ(a.depth, b.depth);
    EXPECT_EQ(a.stencil, b.stencil);
  }
}
