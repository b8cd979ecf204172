// Speed levers of the rasterizer (issue 8): trivial accept of 8x8 blocks, the inline path
// for draws without shader work, and the 32-bit block coverage with row-batched depth.
// Design contract 4: each is switchable, and switching it leaves every buffer and every
// count unchanged. With hierarchical_reject off the rasterizer takes the int64 per-quad path,
// so every comparison against with(false, false, false) is also one against that path.
#include <gtest/gtest.h>

#include <cmath>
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
struct ColorFS {
  glm::vec4 operator()(const ColV& in, const FragCoord&) const { return glm::vec4(in.color, 1.0f); }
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
// `reach` scales the largest triangles: 2 fits the viewport's neighbourhood, 2000 gives
// triangles thousands of viewports wide that only the guard band clips.
std::vector<Vtx> random_triangles(int n, std::uint32_t seed, float reach = 2.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-1.3f, 1.3f), size(0.0f, 1.0f), depth(-1.2f, 1.0f), w(0.5f, 2.0f);
  std::vector<Vtx> v;
  for (int i = 0; i < n; ++i) {
    const float cx = pos(rng), cy = pos(rng);
    const float s = size(rng);
    const float r = s * s * s * reach + 0.002f;  // mostly small, some very large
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

template <class FS = QuadFS>
Result render_color(const PipelineOptions& opt, const std::vector<Vtx>& tris) {
  Result r{Framebuffer(203, 157), {}};
  r.fb.clear_color(0, glm::vec4(0.0f));
  r.fb.clear_depth(1.0f);
  Pipeline p(opt);
  MeshView<Vtx> mesh;
  mesh.vertices = tris;
  DrawState st;
  st.depth.test = true;
  r.stats = p.draw(r.fb, st, mesh, ColorVS{}, FS{});
  return r;
}

// One draw without shader work over a depth ramp and a stencil pattern, with `st`'s tests and
// depth clamp, and a scissor that cuts blocks at odd pixels; the target's width (203) is not a
// multiple of 8, so blocks at the right edge take the per-lane tail instead of the 8-lane row.
Result render_over_ramps(const PipelineOptions& opt, const std::vector<Vtx>& tris, DrawState st) {
  Result r{Framebuffer(203, 157), {}};
  PipelineOptions o = opt;
  o.skip_null_draws = false;   // without depth writes the draw writes nothing, but still counts
  // Ramps, so every compare function meets both outcomes (stencil 0 and 255 included).
  for (int y = 0; y < 157; ++y)
    for (int x = 0; x < 203; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * 203 + x;
      r.fb.depth_data()[i] = static_cast<float>((x * 7 + y * 3) % 101) / 100.0f;
      r.fb.stencil_data()[i] = static_cast<std::uint8_t>((x * 37 + y * 11) % 256);
    }
  Pipeline p(o);
  MeshView<Vtx> mesh;
  mesh.vertices = tris;
  st.color_mask[0] = ColorMask{0};
  if (st.raster.depth_clamp) { st.viewport.near = 0.2f; st.viewport.far = 0.7f; }
  st.raster.scissor_test = true;
  st.raster.scissor = Rect{5, 3, 190, 151};
  r.stats = p.draw(r.fb, st, mesh, PassVS{}, NoShaderFS{});
  return r;
}

// One depth-only draw with the given depth state and depth clamp.
Result render_depth_state(const PipelineOptions& opt, const std::vector<Vtx>& tris, CompareFunc func, bool write,
                          bool clamp) {
  DrawState st;
  st.depth.test = true;
  st.depth.func = func;
  st.depth.write = write;
  st.raster.depth_clamp = clamp;
  return render_over_ramps(opt, tris, st);
}

// One two-sided stencil draw with the given face states, depth state and clamp: the 8-lane
// stencil rows, the per-lane tail and the int64 path all meet the same draw.
Result render_stencil_state(const PipelineOptions& opt, const std::vector<Vtx>& tris, const StencilFaceState& front,
                            const StencilFaceState& back, bool depth_test, CompareFunc depth_func, bool depth_write,
                            bool clamp) {
  DrawState st;
  st.depth.test = depth_test;
  st.depth.func = depth_func;
  st.depth.write = depth_write;
  st.stencil.test = true;
  st.stencil.front = front;
  st.stencil.back = back;
  st.raster.depth_clamp = clamp;
  return render_over_ramps(opt, tris, st);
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

// The 32-bit block coverage (SSE2 and the portable reference) equals the int64 edge tests
// with the top-left rule at every pixel of random sub-rectangles of 8x8 blocks, for
// triangles from sub-pixel size to the guard band's limit (|x|, |y| near 2^15 px).
TEST(RasterLevers, BlockCoverageEqualsInt64EdgeTests) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Rect rect{0, 0, 4096, 4096};
  int blocks = 0, covered = 0, partial = 0;
  for (int n = 0; n < 4000; ++n) {
    const double scale = std::pow(2.0, unit(rng) * 16.0);   // 1 px .. 2^16 px
    const double cx = unit(rng) * 4096.0, cy = unit(rng) * 4096.0;
    WindowVertex w[3];
    for (auto& v : w) { v.x = cx + (unit(rng) - 0.5) * scale; v.y = cy + (unit(rng) - 0.5) * scale; }
    TriangleSetup t;
    if (setup_triangle(w, signed_area2(w), RasterState{}, rect, t) != SetupResult::Ok) continue;
    for (int b = 0; b < 8; ++b) {
      // A random 8x8-aligned block meeting the bounds, then a random sub-rectangle of it.
      std::uniform_int_distribution<int> bx(t.x0 / 8, t.x1 / 8), by(t.y0 / 8, t.y1 / 8);
      const int X = bx(rng) * 8, Y = by(rng) * 8;
      std::uniform_int_distribution<int> off(0, 7);
      int x0 = X + off(rng), x1 = X + off(rng), y0 = Y + off(rng), y1 = Y + off(rng);
      if (x0 > x1) std::swap(x0, x1);
      if (y0 > y1) std::swap(y0, y1);
      ASSERT_TRUE(detail::block_path_applies(t, x0, y0, x1, y1));
      detail::BlockCoverage simd, ref, full;
      detail::block_coverage<false, true>(t, x0, y0, x1, y1, simd);
      detail::block_coverage<false, false>(t, x0, y0, x1, y1, ref);
      detail::block_coverage<true>(t, x0, y0, x1, y1, full);
      ++blocks;
      std::uint64_t quads = 0;
      bool any_in = false, any_out = false;
      for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) {
          const int x = (x0 & ~1) + i, y = (y0 & ~1) + j;
          const bool in_rect = x >= x0 && x <= x1 && y >= y0 && y <= y1;
          bool in = in_rect;
          for (int k = 0; k < 3; ++k) in = in && t.edge(k, centre_fixed(x), centre_fixed(y)) + t.bias[k] >= 0;
          ASSERT_EQ((simd.rows[j] >> i & 1) != 0, in) << "triangle " << n << " pixel " << x << "," << y;
          ASSERT_EQ((ref.rows[j] >> i & 1) != 0, in) << "triangle " << n << " pixel " << x << "," << y;
          ASSERT_EQ((full.rows[j] >> i & 1) != 0, in_rect);
          covered += in;
          any_in = any_in || in;
          any_out = any_out || (in_rect && !in);
        }
      for (int j = 0; j < 8; j += 2)
        for (int i = 0; i < 8; i += 2) quads += ((simd.rows[j] | simd.rows[j + 1]) >> i & 3u) != 0;
      EXPECT_EQ(detail::block_quads(simd), quads);
      partial += any_in && any_out;
      for (int k = 0; k < 3; ++k) EXPECT_EQ(simd.e0[k], t.edge(k, centre_fixed(x0 & ~1), centre_fixed(y0 & ~1)));
    }
  }
  EXPECT_GT(blocks, 20000);
  EXPECT_GT(partial, 2000);   // blocks an edge crosses: the case the shortcut must get right
  EXPECT_GT(covered, 50000);
}

// Triangles up to thousands of viewports wide (guard-band clipping, huge edge coefficients),
// through the no-shader path (polygon offset, two-sided stencil) and both shading paths: the
// block path equals the int64 path.
TEST(RasterLevers, BlockPathEqualsInt64PathOnHugeTriangles) {
  const std::vector<Vtx> tris = random_triangles(300, 29, 2000.0f);
  {
    const Result ref = render_no_shader(with(false, false, false), tris);
    ASSERT_GT(ref.stats.fragments, 10000u);
    ASSERT_GT(ref.stats.primitives_clipped, 10u);
    for (const PipelineOptions& o : {with(false, true), with(true, true), with(true, false)}) {
      SCOPED_TRACE(testing::Message() << "trivial " << o.trivial_accept << " fast " << o.fast_no_shader);
      const Result r = render_no_shader(o, tris);
      EXPECT_EQ(r.fb.depth_data(), ref.fb.depth_data());
      EXPECT_EQ(r.fb.stencil_data(), ref.fb.stencil_data());
      expect_same_counts(r.stats, ref.stats);
    }
  }
  {
    const Result ref = render_color<ColorFS>(with(false, false, false), tris);
    const Result r = render_color<ColorFS>(with(true, true), tris);
    EXPECT_EQ(r.fb.color(0).rgba8(), ref.fb.color(0).rgba8());
    EXPECT_EQ(r.fb.depth_data(), ref.fb.depth_data());
    expect_same_counts(r.stats, ref.stats);
    EXPECT_EQ(r.stats.fragments_shaded, ref.stats.fragments_shaded);
  }
  {
    const Result ref = render_color<QuadFS>(with(false, false, false), tris);
    const Result r = render_color<QuadFS>(with(true, true), tris);
    EXPECT_EQ(r.fb.color(0).rgba8(), ref.fb.color(0).rgba8());
    expect_same_counts(r.stats, ref.stats);
  }
}

// The 8-lane depth test of the no-shader path (clamp, compare, masked write as bit masks)
// equals the per-fragment one for every compare function, with and without depth writes and
// depth clamp, under a scissor, at a target width that is not a multiple of 8.
TEST(RasterLevers, RowDepthTestEqualsPerFragmentTestForEveryCompareFunc) {
  const std::vector<Vtx> tris = random_triangles(400, 31);
  for (CompareFunc f : {CompareFunc::Never, CompareFunc::Less, CompareFunc::Equal, CompareFunc::LEqual, CompareFunc::Greater,
                        CompareFunc::NotEqual, CompareFunc::GEqual, CompareFunc::Always})
    for (bool write : {true, false})
      for (bool clamp : {false, true}) {
        SCOPED_TRACE(testing::Message() << "func " << static_cast<int>(f) << " write " << write << " clamp " << clamp);
        const Result ref = render_depth_state(with(false, false, false), tris, f, write, clamp);
        if (f == CompareFunc::Less) {
          ASSERT_GT(ref.stats.depth_failed, 1000u);
          ASSERT_GT(ref.stats.fragments_passed, 1000u);
        }
        const Result r = render_depth_state(with(true, true), tris, f, write, clamp);
        EXPECT_EQ(r.fb.depth_data(), ref.fb.depth_data());
        expect_same_counts(r.stats, ref.stats);
      }
}

// The 8-lane stencil rows of the no-shader path (NoShaderTarget::row8_stencil) against the
// per-fragment depth_stencil_test: every stencil compare function, every op in each of the
// three slots, partial read and write masks, the two faces different, depth on and off.
TEST(RasterLevers, RowStencilTestEqualsPerFragmentTestForEveryFuncAndOp) {
  const std::vector<Vtx> tris = random_triangles(300, 47);
  const CompareFunc funcs[] = {CompareFunc::Never, CompareFunc::Less, CompareFunc::Equal, CompareFunc::LEqual,
                               CompareFunc::Greater, CompareFunc::NotEqual, CompareFunc::GEqual, CompareFunc::Always};
  const StencilOp ops[] = {StencilOp::Keep, StencilOp::Zero, StencilOp::Replace, StencilOp::Incr,
                           StencilOp::Decr, StencilOp::Invert, StencilOp::IncrWrap, StencilOp::DecrWrap};
  std::uint64_t sfail = 0, dfail = 0, pass = 0;
  for (int fi = 0; fi < 8; ++fi)
    for (int oi = 0; oi < 8; ++oi) {
      StencilFaceState front, back;
      front.func = funcs[fi];
      back.func = funcs[(fi + 3) % 8];
      front.ref = static_cast<std::uint8_t>(37 * fi + 100);
      back.ref = static_cast<std::uint8_t>(255 - 19 * oi);
      front.read_mask = oi % 2 ? 0xFFu : 0xF0u;
      back.read_mask = oi % 3 ? 0x3Cu : 0xFFu;
      front.write_mask = oi % 4 == 1 ? 0x0Fu : 0xFFu;
      back.write_mask = oi % 4 == 2 ? 0xA5u : 0xFFu;
      front.sfail = ops[oi];
      front.dpfail = ops[(oi + 1) % 8];
      front.dppass = ops[(oi + 2) % 8];
      back.sfail = ops[(oi + 5) % 8];
      back.dpfail = ops[(oi + 6) % 8];
      back.dppass = ops[(oi + 7) % 8];
      const bool depth_test = (fi + oi) % 4 != 3;
      const bool depth_write = oi % 2 == 0;
      const bool clamp = fi % 3 == 0;
      const CompareFunc df = funcs[(fi * 5 + oi) % 8];
      SCOPED_TRACE(testing::Message() << "func " << fi << " ops " << oi << " depth " << depth_test << " write " << depth_write
                                      << " clamp " << clamp);
      const Result ref = render_stencil_state(with(false, false, false), tris, front, back, depth_test, df, depth_write, clamp);
      const Result r = render_stencil_state(with(true, true), tris, front, back, depth_test, df, depth_write, clamp);
      EXPECT_EQ(r.fb.stencil_data(), ref.fb.stencil_data());
      EXPECT_EQ(r.fb.depth_data(), ref.fb.depth_data());
      expect_same_counts(r.stats, ref.stats);
      sfail += ref.stats.stencil_failed;
      dfail += ref.stats.depth_failed;
      pass += ref.stats.fragments_passed;
    }
  // Every outcome met many times over the sweep (so each op slot was exercised).
  EXPECT_GT(sfail, 100000u);
  EXPECT_GT(dfail, 100000u);
  EXPECT_GT(pass, 100000u);
}
