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
#include "shaders/pcss.h"
#include "shaders/shadow_map.h"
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
Texture2D test_map(int n) {
  Texture2D m(TextureFormat::Depth32F, n, n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const float fx = static_cast<float>(x) / static_cast<float>(n), fy = static_cast<float>(y) / static_cast<float>(n);
      float d = 0.5f + 0.3f * std::sin(9.0f * fx) * std::cos(7.0f * fy);
      if ((x / 7 + y / 5) % 4 == 0) d = 1.0f;   // holes: no occluder
      m.set(x, y, glm::vec4(d));
    }
  return m;
}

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
  const Texture2D map = test_map(97);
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
  const Texture2D map = test_map(61);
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

// The shadow-map receivers give the pipeline their memory hint (fs_prefetches, pipeline/draw.h;
// tests/pipeline/test_prefetch_hook.cpp checks the hint's order and that it changes no byte).
static_assert(detail::fs_prefetches<ShadowedLambertFS<HardShadow>, ShadowReceiverVaryings>);
static_assert(detail::fs_prefetches<ShadowedLambertFS<BilinearShadow>, ShadowReceiverVaryings>);
static_assert(detail::fs_prefetches<ShadowedLambertFS<PcfShadow>, ShadowReceiverVaryings>);

// Policies whose taps all sit at uv skip the receiver-plane gradient (receiver_plane_quad):
// their value with dref_duv = 0 equals their value with any gradient, bit for bit; the
// policies that offset taps still get it.
TEST(ShadowSpeedLevers, ReceiverPlaneOnlyWhereTapsAreOffset) {
  const Texture2D map = test_map(61);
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

// The quad's ShadowQuadShare (pipeline/draw.h fs_shares_quad): shadow_coord with it equals
// shadow_coord without it, bit for bit, for whichever lanes a quad shades in whatever order
// (the first can be any lane: the others may fail the depth test or face away), including
// lanes behind the light (w <= 0), with NaN, and edge-on planes; and for an `in` that is a copy of
// the lane rather than the lane object itself.
TEST(ShadowSpeedLevers, QuadShareEqualsPerLaneShadowCoord) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> base(-1.5f, 1.5f), step(-0.02f, 0.02f), w(0.2f, 3.0f), u01(0.0f, 1.0f);
  auto bits = [](float v) { return std::bit_cast<std::uint32_t>(v); };
  int with_gradient = 0, behind = 0, filled = 0;
  for (int it = 0; it < 20000; ++it) {
    Quad<ShadowReceiverVaryings> q;
    const glm::vec4 c(base(rng), base(rng), base(rng), w(rng));
    const glm::vec4 dx(step(rng), step(rng), step(rng), 0.01f * step(rng)), dy(step(rng), step(rng), step(rng), 0.01f * step(rng));
    for (int l = 0; l < 4; ++l) {
      q.lane[l].light_clip = c + static_cast<float>(l & 1) * dx + static_cast<float>(l >> 1) * dy;
      q.lane[l].light_depth = base(rng);
    }
    const float r = u01(rng);
    if (r < 0.05f) q.lane[it % 4].light_clip.w = -q.lane[it % 4].light_clip.w;          // behind the light
    else if (r < 0.07f) q.lane[it % 4].light_clip.x = std::numeric_limits<float>::quiet_NaN();
    else if (r < 0.10f) q.lane[2].light_clip = q.lane[0].light_clip + (q.lane[1].light_clip - q.lane[0].light_clip) * 2.0f;  // det 0
    int order[4] = {0, 1, 2, 3};
    std::shuffle(order, order + 4, rng);
    const int n = 1 + static_cast<int>(rng() % 4);
    ShadowQuadShare share;
    for (int k = 0; k < n; ++k) {
      const int l = order[k];
      q.index = l;
      const ShadowReceiverVaryings copy = q.lane[l];
      const ShadowCoord want = shadow_coord(q.lane[l], &q);
      for (const ShadowCoord& got : {shadow_coord(q.lane[l], &q, &share), shadow_coord(copy, &q, &share)}) {
        ASSERT_EQ(got.inside, want.inside) << "iteration " << it << " lane " << l;
        ASSERT_EQ(bits(got.uv.x), bits(want.uv.x));
        ASSERT_EQ(bits(got.uv.y), bits(want.uv.y));
        ASSERT_EQ(bits(got.ref), bits(want.ref));
        ASSERT_EQ(bits(got.dref_duv.x), bits(want.dref_duv.x)) << "iteration " << it << " lane " << l;
        ASSERT_EQ(bits(got.dref_duv.y), bits(want.dref_duv.y));
        ASSERT_EQ(bits(got.light_depth), bits(want.light_depth));
      }
      with_gradient += want.dref_duv != glm::vec2(0.0f);
      behind += !(q.lane[l].light_clip.w > 0.0f);
    }
    filled += share.filled;   // not when only lane 3 ran and it is outside the light's frustum
  }
  EXPECT_GT(filled, 19000);
  EXPECT_GT(with_gradient, 10000);
  EXPECT_GT(behind, 100);
}

namespace {

// A receiver shader without the per-quad share: the three-argument call, every lane on its own.
template <class FS>
struct WithoutQuadShare {
  FS fs;
  FragmentOutput operator()(const ShadowReceiverVaryings& in, const FragCoord& f, const Quad<ShadowReceiverVaryings>& q) const {
    return fs(in, f, q);
  }
};

template <class FS>
std::pair<std::vector<std::uint8_t>, std::vector<float>> draw_receivers(const FS& fs, int threads, DrawStats* stats) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> pos(-1.0f, 1.0f), size(0.05f, 0.5f);
  std::vector<MeshVertex> verts;
  for (int i = 0; i < 150; ++i) {
    const glm::vec3 c(pos(rng) * 2.0f, pos(rng), pos(rng) * 2.0f);
    const float r = size(rng);
    for (int k = 0; k < 3; ++k) {
      MeshVertex v;
      v.position = c + r * glm::vec3(pos(rng), pos(rng), pos(rng));
      v.normal = glm::normalize(glm::vec3(pos(rng), 1.5f, pos(rng)));
      verts.push_back(v);
    }
  }
  ShadowReceiverVS vs;
  vs.view_projection = glm::mat4(0.5f, 0.0f, 0.0f, 0.0f, 0.0f, 0.5f, 0.0f, 0.0f, 0.0f, 0.0f, 0.2f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f);
  // A perspective light looking down -y from above: w varies over each triangle.
  vs.light_view_projection = glm::mat4(0.4f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.5f, 1.0f, 0.0f, 0.4f, 0.0f, 0.0f, 0.0f, 0.0f, 0.2f, 3.0f);
  vs.light_view = glm::mat4(1.0f);
  FramebufferDesc d;
  d.width = 101;
  d.height = 77;
  d.color = {ColorFormat::RGBA8, ColorFormat::R32F};
  Framebuffer fb(d);
  fb.clear_color(0, glm::vec4(0.0f));
  fb.clear_color(1, glm::vec4(0.0f));
  fb.clear_depth(1.0f);
  Pipeline p(PipelineOptions{.threads = threads});
  MeshView<MeshVertex> mesh;
  mesh.vertices = verts;
  DrawState st;
  *stats = p.draw(fb, st, mesh, vs, fs);
  return {fb.color(0).rgba8(), fb.color(1).floats()};
}

}  // namespace

// The receivers with the share write the bytes they write without it (the lit pass's draw).
TEST(ShadowSpeedLevers, ReceiversWithQuadShareEqualThemWithout) {
  static_assert(detail::fs_shares_quad<ShadowedLambertFS<PcfShadow>, ShadowReceiverVaryings>);
  static_assert(detail::fs_shares_quad<PcssFS, ShadowReceiverVaryings>);
  static_assert(!detail::fs_shares_quad<WithoutQuadShare<PcssFS>, ShadowReceiverVaryings>);
  const Texture2D map = test_map(67);
  DepthRangePyramid pyramid;
  pyramid.build(map);
  PcssShadow pc;
  pc.map = &map;
  pc.pyramid = &pyramid;
  pc.near = 0.5f;
  pc.far = 30.0f;
  pc.extent = 0.6f;
  pc.light_size = 1.5f;
  const ShadowedLambertFS<PcfShadow> pcf{{&map, 3, false}};
  const ShadowedLambertFS<PcfShadow> pcfb{{&map, 4, true}};
  const ShadowedLambertFS<HardShadow> hard{{&map}};
  const PcssFS pcss{pc};
  for (int threads : {1, 2}) {
    DrawStats a, b;
    auto check = [&](const auto& fs, const char* what) {
      const auto with = draw_receivers(fs, threads, &a);
      const auto without = draw_receivers(WithoutQuadShare<std::decay_t<decltype(fs)>>{fs}, threads, &b);
      EXPECT_GT(a.fragments_shaded, 1500u) << what;
      EXPECT_EQ(with.first, without.first) << what << " threads " << threads;
      EXPECT_EQ(with.second, without.second) << what << " threads " << threads;
      std::size_t partly = 0;
      for (float v : with.second) partly += v > 0.0f && v < 1.0f;
      return partly;
    };
    EXPECT_GT(check(pcf, "pcf 3"), 40u);   // filtered edges: the gradient is in play
    check(pcfb, "pcf 4 bilinear");
    check(hard, "hard");
    EXPECT_GT(check(pcss, "pcss"), 100u);
  }
}
