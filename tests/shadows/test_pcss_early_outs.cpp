// PCSS's early outs as exact skips (design contract 4, issue 8 target 5): the min/max pyramid's
// range queries are superset bounds, the footprint decision is right on hand-made cases, the
// shader returns the same float with the early outs on and off on random maps, and the bunny
// frame's colour and visibility targets are byte-identical with them on and off.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "scene/builtin.h"
#include "shaders/depth_range_pyramid.h"
#include "shaders/pcss_shaders.h"
#include "shaders/shadow_map_shaders.h"
#include "shadows/frame.h"
#include "shadows/shadow_map.h"

using namespace penumbra;
using namespace penumbra::shaders;

namespace {

// Depths in [-0.5, 1.5] (the pyramid stores clamp(d, 0, 1)), some plateaus of equal depth.
Texture2D random_map(int w, int h, std::mt19937& rng) {
  Texture2D m(TextureFormat::Depth32F, w, h);
  std::uniform_real_distribution<float> d(-0.5f, 1.5f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.set(x, y, glm::vec4((x / 5 + y / 3) % 3 == 0 ? 0.75f : d(rng)));
  return m;
}

DepthRange brute_range(const Texture2D& m, int x0, int y0, int x1, int y1) {
  DepthRange r;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) r.add(std::clamp(m.fetch(x, y).x, 0.0f, 1.0f));
  return r;
}

// A shadow map of a scene seen from the light: a receiver plane sloping in depth, holes with
// nothing (depth 1), and rectangular occluders of random sizes and depths in front of it, so
// that searches find none, some or only blockers and footprints reach from one texel to a
// quarter of the map.
Texture2D occluder_map(int w, int h, std::mt19937& rng) {
  Texture2D m(TextureFormat::Depth32F, w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float fx = static_cast<float>(x) / static_cast<float>(w), fy = static_cast<float>(y) / static_cast<float>(h);
      m.set(x, y, glm::vec4((x / 11 + y / 13) % 5 == 0 ? 1.0f : 0.8f + 0.1f * fx - 0.05f * fy));
    }
  std::uniform_int_distribution<int> px(0, w - 1), py(0, h - 1), size(1, std::max(w, h) / 3);
  std::uniform_real_distribution<float> depth(0.2f, 0.6f), noise(-0.01f, 0.01f);
  for (int k = 0; k < 12; ++k) {
    const int x0 = px(rng), y0 = py(rng), sw = size(rng), sh = size(rng);
    const float d = depth(rng);
    for (int y = y0; y < std::min(h, y0 + sh); ++y)
      for (int x = x0; x < std::min(w, x0 + sw); ++x) m.set(x, y, glm::vec4(d + noise(rng)));
  }
  return m;
}

ShadowCoord random_coord(std::mt19937& rng) {
  std::uniform_real_distribution<float> uv(-0.1f, 1.1f), ref(0.2f, 1.0f), g(-2.0f, 2.0f), ld(0.5f, 20.0f);
  ShadowCoord sc;
  sc.uv = glm::vec2(uv(rng), uv(rng));
  sc.ref = ref(rng);
  // A third of the receivers face the light (no depth gradient), as a floor under a spot does.
  sc.dref_duv = rng() % 3 == 0 ? glm::vec2(0.0f) : glm::vec2(g(rng), g(rng));
  sc.light_depth = ld(rng);
  sc.inside = true;
  return sc;
}

std::uint32_t bits(float v) { return std::bit_cast<std::uint32_t>(v); }

}  // namespace

TEST(DepthRangePyramid, NodesAreExactRangesOfTheirTexels) {
  std::mt19937 rng(11);
  for (auto [w, h] : {std::pair{1, 1}, {2, 2}, {5, 3}, {1, 9}, {17, 33}, {64, 64}, {97, 61}}) {
    const Texture2D m = random_map(w, h, rng);
    DepthRangePyramid p;
    p.build(m);
    ASSERT_TRUE(p.built_for(m));
    std::size_t nodes = 0;
    for (int l = 1; l <= p.levels(); ++l) {
      const int s = 1 << l;
      ASSERT_EQ(p.level_width(l), (w + s - 1) / s);
      ASSERT_EQ(p.level_height(l), (h + s - 1) / s);
      nodes += static_cast<std::size_t>(p.level_width(l)) * static_cast<std::size_t>(p.level_height(l));
      for (int y = 0; y < p.level_height(l); ++y)
        for (int x = 0; x < p.level_width(l); ++x) {
          const DepthRange want = brute_range(m, x * s, y * s, std::min(w, (x + 1) * s) - 1, std::min(h, (y + 1) * s) - 1);
          ASSERT_EQ(bits(p.node(l, x, y).min), bits(want.min)) << w << "x" << h << " level " << l << " " << x << "," << y;
          ASSERT_EQ(bits(p.node(l, x, y).max), bits(want.max)) << w << "x" << h << " level " << l << " " << x << "," << y;
        }
    }
    EXPECT_EQ(nodes, DepthRangePyramid::node_count(w, h));
    if (w > 1 || h > 1) {
      EXPECT_EQ(p.level_width(p.levels()), 1);   // the top level is one node
      EXPECT_EQ(p.level_height(p.levels()), 1);
    }
  }
  // About a third of the map's texels: the memory stays small.
  EXPECT_LE(DepthRangePyramid::node_count(2048, 2048), 2048u * 2048u / 3u + 64u);
}

TEST(DepthRangePyramid, RangeIsASupersetBoundExactForSmallRects) {
  std::mt19937 rng(12);
  for (auto [w, h] : {std::pair{7, 5}, {64, 64}, {97, 61}, {256, 256}}) {
    const Texture2D m = random_map(w, h, rng);
    DepthRangePyramid p;
    p.build(m);
    std::uniform_int_distribution<int> px(0, w - 1), py(0, h - 1);
    int loose = 0;
    for (int k = 0; k < 3000; ++k) {
      int x0 = px(rng), x1 = px(rng), y0 = py(rng), y1 = py(rng);
      if (k % 3 == 0) {   // small rectangles, down to one texel
        x1 = std::min(w - 1, x0 + static_cast<int>(rng() % 4));
        y1 = std::min(h - 1, y0 + static_cast<int>(rng() % 4));
      }
      if (x0 > x1) std::swap(x0, x1);
      if (y0 > y1) std::swap(y0, y1);
      const DepthRange want = brute_range(m, x0, y0, x1, y1), got = p.range(m, x0, y0, x1, y1);
      ASSERT_LE(got.min, want.min) << x0 << "," << y0 << " .. " << x1 << "," << y1;
      ASSERT_GE(got.max, want.max) << x0 << "," << y0 << " .. " << x1 << "," << y1;
      if (x1 - x0 < DepthRangePyramid::kSpan && y1 - y0 < DepthRangePyramid::kSpan) {
        ASSERT_EQ(bits(got.min), bits(want.min));
        ASSERT_EQ(bits(got.max), bits(want.max));
      }
      if (x0 == x1 && y0 == y1) {
        const float d = std::clamp(m.fetch(x0, y0).x, 0.0f, 1.0f);
        ASSERT_EQ(bits(got.min), bits(d));
        ASSERT_EQ(bits(got.max), bits(d));
      }
      loose += got.min != want.min || got.max != want.max;
    }
    if (w >= 64) {
      EXPECT_GT(loose, 0) << "large rectangles come from the pyramid's nodes";
    }
  }
}

TEST(PcssEarlyOuts, FootprintDecisionOnHandMadeCases) {
  // A 64 x 64 map of depth 0.5: the decision from a footprint's coordinates and references.
  Texture2D m(TextureFormat::Depth32F, 64, 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) m.set(x, y, glm::vec4(0.5f));
  DepthRangePyramid pyr;
  pyr.build(m);
  PcssShadow p;
  p.map = &m;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Small footprint inside the map.
  EXPECT_EQ(p.footprint_decision(0.5f, 0.52f, 0.5f, 0.52f, 0.3f, 0.5f, false, true, true), 1.0f);   // ref <= depth: lit
  EXPECT_EQ(p.footprint_decision(0.5f, 0.52f, 0.5f, 0.52f, 0.51f, 0.9f, false, true, true), 0.0f);  // ref > depth: umbra
  EXPECT_EQ(p.footprint_decision(0.5f, 0.52f, 0.5f, 0.52f, 0.4f, 0.6f, false, true, true), -1.0f);  // straddles
  EXPECT_EQ(p.footprint_decision(0.5f, 0.52f, 0.5f, 0.52f, 0.3f, 0.5f, false, false, true), -1.0f); // lit not tried
  EXPECT_EQ(p.footprint_decision(0.5f, 0.52f, 0.5f, 0.52f, 0.6f, 0.9f, false, true, false), -1.0f); // umbra not tried
  EXPECT_EQ(p.footprint_decision(0.5f, 0.52f, 0.5f, 0.52f, 0.3f, 0.5f, true, true, true), -1.0f);   // a NaN somewhere
  EXPECT_EQ(p.footprint_decision(nan, 0.52f, 0.5f, 0.52f, 0.3f, 0.5f, false, true, true), -1.0f);
  // References beyond [0, 1] are clamped as the compare clamps them (shadow_ref).
  EXPECT_EQ(p.footprint_decision(0.5f, 0.52f, 0.5f, 0.52f, 1.5f, 7.0f, false, false, true), 0.0f);
  // Touching the border (texels outside are lit): never umbra; lit when every texel is outside.
  EXPECT_EQ(p.footprint_decision(0.995f, 1.01f, 0.5f, 0.52f, 0.6f, 0.9f, false, true, true), -1.0f);
  EXPECT_EQ(p.footprint_decision(1.1f, 1.2f, 0.5f, 0.52f, 0.6f, 0.9f, false, true, true), 1.0f);
  EXPECT_EQ(p.footprint_decision(1.1f, 1.2f, 0.5f, 0.52f, 0.6f, 0.9f, false, false, true), -1.0f);
  // A wide footprint needs the pyramid.
  EXPECT_EQ(p.footprint_decision(0.2f, 0.6f, 0.2f, 0.6f, 0.6f, 0.9f, false, true, true), -1.0f);
  p.pyramid = &pyr;
  EXPECT_EQ(p.footprint_decision(0.2f, 0.6f, 0.2f, 0.6f, 0.6f, 0.9f, false, true, true), 0.0f);
  EXPECT_EQ(p.footprint_decision(0.2f, 0.6f, 0.2f, 0.6f, 0.1f, 0.5f, false, true, true), 1.0f);
  // A pyramid of another size is not used.
  Texture2D other(TextureFormat::Depth32F, 32, 32);
  DepthRangePyramid wrong;
  wrong.build(other);
  p.pyramid = &wrong;
  EXPECT_EQ(p.footprint_decision(0.2f, 0.6f, 0.2f, 0.6f, 0.6f, 0.9f, false, true, true), -1.0f);
}

namespace {

struct Counts {
  int cases = 0, lit = 0, umbra = 0, between = 0, differ = 0;
};

// Every configuration on random maps and coordinates: the shader with early outs on against
// the same shader with them off; `differ` counts unequal floats. With the map's own pyramid
// (a quarter of the cases without one), or with `wrong_pyramid` the pyramid of a map of the
// same size where every texel is a blocker (depth 0).
Counts compare_on_off(bool wrong_pyramid, std::uint32_t seed, bool assert_equal) {
  std::mt19937 rng(seed);
  Counts c;
  for (auto [w, h] : {std::pair{128, 128}, {200, 200}, {61, 97}}) {
    const Texture2D map = occluder_map(w, h, rng);
    DepthRangePyramid pyramid;
    pyramid.build(wrong_pyramid ? Texture2D(TextureFormat::Depth32F, w, h) : map);   // texels start at 0
    for (bool poisson : {false, true})
      for (bool adaptive : {false, true})
        for (int blocker : {1, 4, 6})
          for (int filter : {1, 4, 8, 16})
            for (float light_size : {0.05f, 0.5f, 3.0f}) {
              PcssShadow on;
              on.map = &map;
              on.near = 0.5f;
              on.far = 30.0f;
              on.extent = 0.6f;
              on.light_size = light_size;
              on.blocker_grid = blocker;
              on.filter_grid = filter;
              on.poisson = poisson;
              on.adaptive = adaptive;
              on.seed = seed;
              PcssShadow off = on;
              off.early_out_lit = off.early_out_umbra = false;
              for (int k = 0; k < 60; ++k) {
                const ShadowCoord sc = random_coord(rng);
                on.pyramid = !wrong_pyramid && k % 4 == 3 ? nullptr : &pyramid;
                const glm::ivec2 pixel(static_cast<int>(rng() % 640), static_cast<int>(rng() % 480));
                const float a = on(sc, pixel), b = off(sc, pixel);
                ++c.cases;
                c.lit += b == 1.0f;
                c.umbra += b == 0.0f;
                c.between += b > 0.0f && b < 1.0f;
                c.differ += std::memcmp(&a, &b, sizeof a) != 0;
                if (assert_equal) {
                  EXPECT_EQ(bits(a), bits(b)) << "map " << w << "x" << h << " poisson " << poisson << " adaptive " << adaptive
                                              << " blocker " << blocker << " filter " << filter << " light " << light_size
                                              << " uv " << sc.uv.x << "," << sc.uv.y << " ref " << sc.ref << ": " << a
                                              << " vs " << b;
                  if (bits(a) != bits(b)) return c;
                }
              }
            }
  }
  return c;
}

}  // namespace

TEST(PcssEarlyOuts, OnEqualsOffBitForBitOnRandomMaps) {
  const Counts c = compare_on_off(false, 21, true);
  EXPECT_EQ(c.differ, 0);
  // The cases cover lit, umbra and penumbra results.
  EXPECT_GT(c.lit, c.cases / 10) << c.cases;
  EXPECT_GT(c.umbra, c.cases / 20) << c.cases;
  EXPECT_GT(c.between, c.cases / 10) << c.cases;
}

TEST(PcssEarlyOuts, AWrongPyramidIsCaught) {
  // The check above can fail: with the pyramid of a map where everything is a blocker (depth
  // 0, same size), the umbra early out answers 0 where the filter sees lit texels, in many of
  // the same cases. So the early outs do fire there, on wide footprints, and a wrong one shows.
  const Counts c = compare_on_off(true, 21, false);
  EXPECT_GT(c.differ, 20) << c.cases;
}

namespace {

Framebuffer bunny_pcss_frame(bool early_outs, bool adaptive, bool poisson) {
  static const shadows::PreparedScene ps = shadows::prepare(scene::make_builtin_scene("bunny"));
  Pipeline p(PipelineOptions{.threads = 2});
  Framebuffer fb = shadows::make_frame_buffer(320, 240);
  shadows::ShadowMapSettings cfg;
  cfg.filter = shadows::ShadowFilter::Pcss;
  cfg.resolution = 1024;
  cfg.light_size = 2.0f * ps.light.radius;
  cfg.adaptive = adaptive;
  cfg.poisson = poisson;
  cfg.early_outs = early_outs;
  shadows::FrameOptions fo;
  fo.width = 320;
  fo.height = 240;
  shadows::PassTimes t;
  shadows::ShadowMapTechnique tech;
  tech.render(p, fb, ps, cfg, fo, t);
  return fb;
}

}  // namespace

TEST(PcssEarlyOuts, BunnyFrameIdenticalOnAndOff) {
  for (auto [adaptive, poisson] : {std::pair{false, false}, {true, false}, {false, true}}) {
    SCOPED_TRACE(testing::Message() << "adaptive " << adaptive << " poisson " << poisson);
    const Framebuffer on = bunny_pcss_frame(true, adaptive, poisson), off = bunny_pcss_frame(false, adaptive, poisson);
    EXPECT_EQ(on.color(0).rgba8(), off.color(0).rgba8());
    const auto& a = on.color(1).floats();
    const auto& b = off.color(1).floats();
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
    // The frame has shadowed and lit receivers, where the early outs apply.
    int zero = 0, one = 0;
    for (float v : a) {
      zero += v == 0.0f;
      one += v == 1.0f;
    }
    EXPECT_GT(zero, 1000);
    EXPECT_GT(one, 1000);
  }
}
