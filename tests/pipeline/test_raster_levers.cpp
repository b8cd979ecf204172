// Speed levers of the rasterizer (issue 8): trivial accept of 8x8 blocks and the inline path
// for draws without shader work. Design contract 4: each is switchable, and switching it
// leaves every buffer and every count unchanged.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/draw.h"

using namespace penumbra;

namespace {

struct Vtx {
  glm::vec4 clip;
};
struct PosV {
  glm::vec4 position;
};
struct ColV {
  glm::vec4 position;
  glm::vec3 color;
};
struct PassVS {
  PosV operator()(const Vtx& v) const { return {v.clip}; }
};
struct ColorVS {
  ColV operator()(const Vtx& v) const {
    return {v.clip, glm::vec3(v.clip.x * 0.5f + 0.5f, v.clip.y * 0.5f + 0.5f, v.clip.z * 0.5f + 0.5f)};
  }
};
struct NoShaderFS {
  void operator()(const PosV&, const FragCoord&) const {}
};
// Takes the quad (derivatives), so it runs the quad path with helper lanes.
struct QuadFS {
  glm::vec4 operator()(const ColV& in, const FragCoord&, const Quad<ColV>& q) const {
    const ColV dx = q.dfdx();
    return glm::vec4(in.color, 0.5f + 8.0f * dx.color.x);
  }
};

// Random triangles from tiny to larger than the target, some crossing the near plane and
// the viewport edges, with varied w (perspective) and both windings.
std::vector<Vtx> random_triangles(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-1.3f, 1.3f), size(0.0f, 1.0f), depth(-1.2f, 1.0f), w(0.5f, 2.0f);
  std::vector<Vtx> v;
  for (int i = 0; i < n; ++i) {
    const float cx = pos(rng), cy = pos(rng);
    const float s = size(rng);
    const float r = s * s * s * 2.0f + 0.002f;  // mostly small, some very large
    for (int k = 0; k < 3; ++k) {
      const float ww = w(rng);
      v.push_back({glm::vec4((cx + r * (pos(rng))) * ww, (cy + r * (pos(rng))) * ww, depth(rng) * ww, ww)});
    }
  }
  return v;
}

PipelineOptions with(bool trivial, bool fast, bool hierarchical = true) {
  PipelineOptions o{.threads = 2};
  o.trivial_accept = trivial;
  o.fast_no_shader = fast;
  o.hierarchical_reject = hierarchical;
  return o;
}

void expect_same_counts(const DrawStats& a, const DrawStats& b) {
  EXPECT_EQ(a.quads, b.quads);
  EXPECT_EQ(a.fragments, b.fragments);
  EXPECT_EQ(a.fragments_passed, b.fragments_passed);
  EXPECT_EQ(a.depth_failed, b.depth_failed);
  EXPECT_EQ(a.stencil_failed, b.stencil_failed);
  EXPECT_EQ(a.values_sanitized, b.values_sanitized);
}

struct Result {
  Framebuffer fb;
  DrawStats stats;
};

// A depth-only pass with polygon offset (the shadow-map pass), then a two-sided stencil pass
// with the depth test on and writes off (the shadow-volume pass).
Result render_no_shader(const PipelineOptions& opt, const std::vector<Vtx>& tris) {
  Result r{Framebuffer(203, 157), {}};
  r.fb.clear_depth(1.0f);
  r.fb.clear_stencil(0);
  Pipeline p(opt);
  MeshView<Vtx> mesh;
  mesh.vertices = tris;
  DrawState depth;
  depth.depth.test = true;
  depth.depth.func = CompareFunc::LEqual;
  depth.raster.polygon_offset = true;
  depth.raster.offset_factor = 1.5f;
  depth.raster.offset_units = 64.0f;
  depth.color_mask[0] = ColorMask{0};
  MeshView<Vtx> half;   // the first half of the triangles: depth from the "light"
  half.vertices = std::span<const Vtx>(tris).first(tris.size() / 2 / 3 * 3);
  r.stats += p.draw(r.fb, depth, half, PassVS{}, NoShaderFS{});
  DrawState sten;
  sten.depth.test = true;
  sten.depth.write = false;
  sten.color_mask[0] = ColorMask{0};
  sten.stencil.test = true;
  sten.stencil.front.dpfail = StencilOp::IncrWrap;
  sten.stencil.back.dpfail = StencilOp::DecrWrap;
  sten.stencil.front.dppass = StencilOp::Incr;
  sten.stencil.back.sfail = StencilOp::Invert;
  sten.stencil.back.func = CompareFunc::Equal;   // fails wherever a front face counted
  sten.stencil.back.ref = 0;
  r.stats += p.draw(r.fb, sten, mesh, PassVS{}, NoShaderFS{});
  return r;
}

Result render_color(const PipelineOptions& opt, const std::vector<Vtx>& tris) {
  Result r{Framebuffer(203, 157), {}};
  r.fb.clear_color(0, glm::vec4(0.0f));
  r.fb.clear_depth(1.0f);
  Pipeline p(opt);
  MeshView<Vtx> mesh;
  mesh.vertices = tris;
  DrawState st;
  st.depth.test = true;
  r.stats = p.draw(r.fb, st, mesh, ColorVS{}, QuadFS{});
  return r;
}

}  // namespace

TEST(RasterLevers, NoShaderPathAndTrivialAcceptLeaveBuffersAndCountsUnchanged) {
  const std::vector<Vtx> tris = random_triangles(600, 7);
  const Result ref = render_no_shader(with(false, false, false), tris);
  ASSERT_GT(ref.stats.fragments, 10000u);
  ASSERT_GT(ref.stats.depth_failed, 1000u);
  ASSERT_GT(ref.stats.stencil_failed, 100u);
  for (const PipelineOptions& o : {with(false, false), with(true, false), with(false, true), with(true, true)}) {
    SCOPED_TRACE(testing::Message() << "trivial " << o.trivial_accept << " fast " << o.fast_no_shader);
    const Result r = render_no_shader(o, tris);
    EXPECT_EQ(r.fb.depth_data(), ref.fb.depth_data());
    EXPECT_EQ(r.fb.stencil_data(), ref.fb.stencil_data());
    expect_same_counts(r.stats, ref.stats);
  }
}

TEST(RasterLevers, TrivialAcceptLeavesQuadShadingUnchanged) {
  const std::vector<Vtx> tris = random_triangles(300, 11);
  const Result ref = render_color(with(false, false, false), tris);
  ASSERT_GT(ref.stats.fragments, 10000u);
  const Result r = render_color(with(true, true), tris);
  EXPECT_EQ(r.fb.color(0).rgba8(), ref.fb.color(0).rgba8());
  EXPECT_EQ(r.fb.depth_data(), ref.fb.depth_data());
  expect_same_counts(r.stats, ref.stats);
  EXPECT_EQ(r.stats.fragments_shaded, ref.stats.fragments_shaded);
}

// A closed mesh covers each pixel centre once (contract 2): two triangles over the whole
// viewport, drawn with every lever on, produce exactly width x height fragments and
// at least ceil(w/2) x ceil(h/2) quads, and every depth is the plane's.
TEST(RasterLevers, FullScreenQuadCoversEachPixelOnceOnTheFastPath) {
  const int w = 203, h = 157;
  Framebuffer fb(w, h);
  fb.clear_depth(1.0f);
  const float z = 0.25f;   // NDC z: window depth (z + 1) / 2 = 0.625
  const std::vector<Vtx> v = {{{-1, -1, z, 1}}, {{1, -1, z, 1}}, {{1, 1, z, 1}},
                              {{-1, -1, z, 1}}, {{1, 1, z, 1}}, {{-1, 1, z, 1}}};
  Pipeline p(with(true, true));
  DrawState st;
  st.depth.test = true;
  MeshView<Vtx> mesh;
  mesh.vertices = v;
  const DrawStats s = p.draw(fb, st, mesh, PassVS{}, NoShaderFS{});
  EXPECT_EQ(s.fragments, static_cast<std::uint64_t>(w * h));
  EXPECT_EQ(s.fragments_passed, static_cast<std::uint64_t>(w * h));
  // Quads: the diagonal splits some quads between the two triangles, so each triangle counts
  // its own; at least one per aligned 2x2 quad of the viewport.
  EXPECT_GE(s.quads, static_cast<std::uint64_t>(((w + 1) / 2) * ((h + 1) / 2)));
  // Float barycentrics sum to 1 only within rounding: a few ulps of the plane's depth.
  for (float d : fb.depth_data()) ASSERT_NEAR(d, 0.625f, 1e-6f);
}
