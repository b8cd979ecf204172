// Hierarchical depth (pipeline/hiz.h, PipelineOptions::hierarchical_depth). Design contract 4:
// switching it leaves every buffer byte and every count unchanged, and it does skip blocks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/draw.h"
#include "pipeline/hiz.h"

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
  glm::vec4 operator()(const ColV& in, const FragCoord& f) const { return glm::vec4(in.color, f.coord.z); }
};

// Random triangles, from tiny to larger than the target, some crossing the near plane and
// the viewport edges, with varied w and both windings. `flat`: constant NDC depth per
// triangle (large coplanar areas, ties with the buffer).
std::vector<Vtx> random_triangles(int n, std::uint32_t seed, float zlo = -1.2f, float zhi = 1.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-1.3f, 1.3f), size(0.0f, 1.0f), depth(zlo, zhi), w(0.5f, 2.0f);
  std::vector<Vtx> v;
  for (int i = 0; i < n; ++i) {
    const float cx = pos(rng), cy = pos(rng);
    const float s = size(rng);
    const float r = s * s * 2.0f + 0.01f;
    for (int k = 0; k < 3; ++k) {
      const float ww = w(rng);
      v.push_back({glm::vec4((cx + r * pos(rng)) * ww, (cy + r * pos(rng)) * ww, depth(rng) * ww, ww)});
    }
  }
  return v;
}

// Screen-filling rectangle at NDC depth z (two triangles), optionally tilted in depth.
std::vector<Vtx> quad(float z, float tilt = 0.0f, float x0 = -1, float y0 = -1, float x1 = 1, float y1 = 1) {
  auto p = [&](float x, float y) { return Vtx{glm::vec4(x, y, z + tilt * x, 1.0f)}; };
  return {p(x0, y0), p(x1, y0), p(x1, y1), p(x0, y0), p(x1, y1), p(x0, y1)};
}

enum class Stencil { Off, ZFail, ZPass, ZFailEqual };

struct Case {
  CompareFunc func = CompareFunc::Less;
  bool depth_write = true;
  Stencil stencil = Stencil::Off;
  bool offset = false;
  bool clamp = false;
  bool color = false;
};

DrawState state_of(const Case& c) {
  DrawState st;
  st.depth.test = true;
  st.depth.func = c.func;
  st.depth.write = c.depth_write;
  if (!c.color) st.color_mask[0] = ColorMask::none();
  if (c.offset) {
    st.raster.polygon_offset = true;
    st.raster.offset_factor = 1.5f;
    st.raster.offset_units = -300.0f;
  }
  if (c.clamp) {
    st.raster.depth_clamp = true;
    st.viewport.near = 0.2f;
    st.viewport.far = 0.9f;
  }
  switch (c.stencil) {
    case Stencil::Off: break;
    case Stencil::ZFail:
      st.stencil.test = true;
      st.stencil.back.dpfail = StencilOp::IncrWrap;
      st.stencil.front.dpfail = StencilOp::DecrWrap;
      break;
    case Stencil::ZPass:
      st.stencil.test = true;
      st.stencil.front.dppass = StencilOp::IncrWrap;
      st.stencil.back.dppass = StencilOp::DecrWrap;
      break;
    case Stencil::ZFailEqual:   // the stencil outcome depends on the buffer: never skipped
      st.stencil.test = true;
      st.stencil.front.func = CompareFunc::Equal;
      st.stencil.front.sfail = StencilOp::Incr;
      st.stencil.back.dpfail = StencilOp::IncrWrap;
      break;
  }
  return st;
}

struct Result {
  Framebuffer fb{167, 141};
  DrawStats stats;
};

// Occluders with depth writes (Less, or Greater with a 0-cleared buffer), then the case's draw.
Result render(const Case& c, bool hiz, int threads, const std::vector<Vtx>& occluders, const std::vector<Vtx>& tris) {
  Result r;
  const bool greater = c.func == CompareFunc::Greater || c.func == CompareFunc::GEqual;
  r.fb.clear_color(0, glm::vec4(0.0f));
  r.fb.clear_depth(greater ? 0.0f : 1.0f);
  r.fb.clear_stencil(0);
  PipelineOptions o{.threads = threads};
  o.hierarchical_depth = hiz;
  Pipeline p(o);
  DrawState occ;
  occ.depth.test = true;
  occ.depth.func = greater ? CompareFunc::Greater : CompareFunc::Less;
  occ.color_mask[0] = ColorMask::none();
  MeshView<Vtx> m;
  m.vertices = occluders;
  r.stats += p.draw(r.fb, occ, m, PassVS{}, NoShaderFS{});
  m.vertices = tris;
  const DrawState st = state_of(c);
  if (c.color) r.stats += p.draw(r.fb, st, m, ColorVS{}, ColorFS{});
  else r.stats += p.draw(r.fb, st, m, PassVS{}, NoShaderFS{});
  return r;
}

void expect_identical(const Result& a, const Result& b) {
  EXPECT_EQ(a.fb.depth_data(), b.fb.depth_data());
  EXPECT_EQ(a.fb.stencil_data(), b.fb.stencil_data());
  EXPECT_EQ(a.fb.color(0).rgba8(), b.fb.color(0).rgba8());
  EXPECT_EQ(a.stats.quads, b.stats.quads);
  EXPECT_EQ(a.stats.fragments, b.stats.fragments);
  EXPECT_EQ(a.stats.fragments_shaded, b.stats.fragments_shaded);
  EXPECT_EQ(a.stats.fragments_passed, b.stats.fragments_passed);
  EXPECT_EQ(a.stats.depth_failed, b.stats.depth_failed);
  EXPECT_EQ(a.stats.stencil_failed, b.stats.stencil_failed);
  EXPECT_EQ(a.stats.values_sanitized, b.stats.values_sanitized);
}

}  // namespace

TEST(HierarchicalDepth, RandomSoupsAreIdenticalWithTheSwitchOnAndOff) {
  const std::vector<Vtx> occluders = random_triangles(150, 3, -0.2f, 0.6f);
  const std::vector<Vtx> tris = random_triangles(400, 5);
  std::uint64_t rejected = 0, passed = 0;
  for (CompareFunc f : {CompareFunc::Less, CompareFunc::LEqual, CompareFunc::Greater, CompareFunc::GEqual})
    for (bool write : {true, false})
      for (Stencil s : {Stencil::Off, Stencil::ZFail, Stencil::ZPass, Stencil::ZFailEqual})
        for (int variant = 0; variant < 4; ++variant) {
          Case c{f, write, s, (variant & 1) != 0, (variant & 2) != 0, false};
          if (s == Stencil::Off && !write) c.color = true;   // else the draw writes nothing
          SCOPED_TRACE(testing::Message() << "func " << int(f) << " write " << write << " stencil " << int(s)
                                          << " offset " << c.offset << " clamp " << c.clamp);
          const Result off = render(c, false, 2, occluders, tris);
          const Result on = render(c, true, 2, occluders, tris);
          expect_identical(on, off);
          EXPECT_EQ(off.stats.blocks_depth_rejected + off.stats.blocks_depth_passed, 0u);
          rejected += on.stats.blocks_depth_rejected;
          passed += on.stats.blocks_depth_passed;
        }
  EXPECT_GT(rejected, 100u);
  EXPECT_GT(passed, 100u);
}

TEST(HierarchicalDepth, ColourDrawsAreIdenticalAndThreadCountsAgree) {
  const std::vector<Vtx> occluders = random_triangles(200, 13, -0.5f, 0.5f);
  const std::vector<Vtx> tris = random_triangles(500, 17);
  for (CompareFunc f : {CompareFunc::Less, CompareFunc::LEqual, CompareFunc::Greater}) {
    Case c{f, true, Stencil::Off, false, false, true};
    SCOPED_TRACE(int(f));
    const Result off = render(c, false, 1, occluders, tris);
    const Result on1 = render(c, true, 1, occluders, tris);
    const Result on2 = render(c, true, 2, occluders, tris);
    expect_identical(on1, off);
    expect_identical(on2, off);
    EXPECT_GT(on1.stats.blocks_depth_rejected, 0u);
    EXPECT_EQ(on1.stats.blocks_depth_rejected, on2.stats.blocks_depth_rejected);
  }
}

// Ties: the same surface drawn again fails everywhere under Less and passes under LEqual;
// a block may be skipped only if every fragment's rounding is accounted for. Also the
// buffer holding -0 (clear_depth(-0.0f) keeps the sign) against fragments at +0.
TEST(HierarchicalDepth, CoplanarRedrawsAndSignedZerosAreIdentical) {
  std::vector<Vtx> surface = quad(0.1f, 0.3f);
  const std::vector<Vtx> more = random_triangles(100, 23, -0.3f, 0.5f);
  surface.insert(surface.end(), more.begin(), more.end());
  for (CompareFunc f : {CompareFunc::Less, CompareFunc::LEqual, CompareFunc::Greater, CompareFunc::GEqual})
    for (Stencil s : {Stencil::ZFail, Stencil::ZPass}) {
      SCOPED_TRACE(testing::Message() << int(f) << " " << int(s));
      Case c{f, false, s, false, false, false};
      const Result off = render(c, false, 2, surface, surface);
      const Result on = render(c, true, 2, surface, surface);
      expect_identical(on, off);
    }
  // Window depth exactly 0 (NDC -1) against a buffer of -0.
  const std::vector<Vtx> at_zero = quad(-1.0f);
  for (CompareFunc f : {CompareFunc::Less, CompareFunc::LEqual, CompareFunc::Greater, CompareFunc::GEqual}) {
    SCOPED_TRACE(int(f));
    Result r[2];
    for (int h = 0; h < 2; ++h) {
      r[h].fb.clear_depth(-0.0f);
      r[h].fb.clear_stencil(0);
      ASSERT_TRUE(std::signbit(r[h].fb.depth(0, 0)));
      PipelineOptions o{.threads = 2};
      o.hierarchical_depth = h == 1;
      Pipeline p(o);
      DrawState st = state_of(Case{f, false, Stencil::ZPass, false, false, false});
      MeshView<Vtx> m;
      m.vertices = at_zero;
      r[h].stats = p.draw(r[h].fb, st, m, PassVS{}, NoShaderFS{});
    }
    expect_identical(r[1], r[0]);
    ASSERT_EQ(r[0].stats.fragments, 167u * 141u);
    const bool passes = f == CompareFunc::LEqual || f == CompareFunc::GEqual;
    EXPECT_EQ(r[0].stats.fragments_passed, passes ? r[0].stats.fragments : 0u);
  }
}

// The skips fire where they should: a far surface behind a near one is rejected block by
// block (z-pass volume and depth-only pass), a z-fail volume in front of the surface passes
// block by block; the counts still report every fragment.
TEST(HierarchicalDepth, SkipsFireAndCountEveryFragment) {
  Framebuffer fb(128, 128);
  const std::vector<Vtx> near = quad(0.0f), far = quad(0.5f), front = quad(-0.5f);
  for (bool hiz : {false, true}) {
    fb.clear_depth(1.0f);
    fb.clear_stencil(0);
    PipelineOptions o{.threads = 2};
    o.hierarchical_depth = hiz;
    Pipeline p(o);
    MeshView<Vtx> m;
    DrawState depth;
    depth.depth.test = true;
    depth.color_mask[0] = ColorMask::none();
    m.vertices = near;
    const DrawStats first = p.draw(fb, depth, m, PassVS{}, NoShaderFS{});
    EXPECT_EQ(first.blocks_depth_rejected, 0u);
    m.vertices = far;
    const DrawStats hidden = p.draw(fb, depth, m, PassVS{}, NoShaderFS{});
    EXPECT_EQ(hidden.fragments, 128u * 128u);
    EXPECT_EQ(hidden.depth_failed, 128u * 128u);
    // 16 x 16 blocks, two triangles: the diagonal blocks are met by both.
    EXPECT_EQ(hidden.blocks_depth_rejected, hiz ? 16u * 16u + 16u : 0u);
    const DrawState zpass = state_of(Case{CompareFunc::Less, false, Stencil::ZPass, false, false, false});
    const DrawStats zp = p.draw(fb, zpass, m, PassVS{}, NoShaderFS{});
    EXPECT_EQ(zp.depth_failed, 128u * 128u);
    EXPECT_EQ(zp.blocks_depth_rejected, hiz ? 16u * 16u + 16u : 0u);
    const DrawState zfail = state_of(Case{CompareFunc::Less, false, Stencil::ZFail, false, false, false});
    m.vertices = front;
    const DrawStats zf = p.draw(fb, zfail, m, PassVS{}, NoShaderFS{});
    EXPECT_EQ(zf.fragments_passed, 128u * 128u);
    EXPECT_EQ(zf.blocks_depth_passed, hiz ? 16u * 16u + 16u : 0u);
    // Z-fail behind the surface: must be rasterized (it counts), never skipped.
    m.vertices = far;
    const DrawStats counted = p.draw(fb, zfail, m, PassVS{}, NoShaderFS{});
    EXPECT_EQ(counted.blocks_depth_rejected + counted.blocks_depth_passed, 0u);
    EXPECT_EQ(counted.depth_failed, 128u * 128u);
    for (std::uint8_t s : fb.stencil_data()) ASSERT_NE(s, 0);
  }
}

// The cache is per draw: writes between draws (clears, direct pokes) and a different
// framebuffer size on the same pipeline are seen.
TEST(HierarchicalDepth, SeesClearsDirectWritesAndResizes) {
  PipelineOptions o{.threads = 2};
  Pipeline p(o);
  DrawState st = state_of(Case{CompareFunc::Less, false, Stencil::ZPass, false, false, false});
  DrawState depth;
  depth.depth.test = true;
  depth.color_mask[0] = ColorMask::none();
  MeshView<Vtx> m;
  const std::vector<Vtx> near = quad(0.0f), far = quad(0.5f);
  for (int size : {64, 200, 40}) {
    Framebuffer fb(size, size + 7);
    fb.clear_depth(1.0f);
    fb.clear_stencil(0);
    m.vertices = near;
    p.draw(fb, depth, m, PassVS{}, NoShaderFS{});
    m.vertices = far;
    EXPECT_GT(p.draw(fb, st, m, PassVS{}, NoShaderFS{}).blocks_depth_rejected, 0u);
    fb.depth(size / 2, size / 2) = 1.0f;   // one pixel poked open
    const DrawStats s = p.draw(fb, st, m, PassVS{}, NoShaderFS{});
    EXPECT_EQ(s.fragments_passed, 1u);
    EXPECT_EQ(fb.stencil(size / 2, size / 2), 1);
    fb.clear_depth(1.0f);
    const DrawStats all = p.draw(fb, st, m, PassVS{}, NoShaderFS{});
    EXPECT_EQ(all.fragments_passed, static_cast<std::uint64_t>(size) * (size + 7));
    EXPECT_EQ(all.blocks_depth_rejected, 0u);
  }
}

// The triangle bounds hold for every covered centre, including sliver triangles far from
// their block corners and large depth ranges.
TEST(HierarchicalDepth, TriangleBoundsContainEveryFragmentDepth) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> c(0.0, 200.0), zd(-0.5, 1.5);
  HizPolicy pol;
  int checked = 0;
  for (int i = 0; i < 3000; ++i) {
    WindowVertex w[3];
    for (auto& v : w) { v.x = c(rng); v.y = c(rng); v.z = static_cast<float>(zd(rng)); v.inv_w = 1.0f; }
    if (i % 3 == 0) { w[1].x = w[0].x + 0.01 * (i % 7); w[1].y = w[0].y + 150.0; }   // slivers
    RasterState rs;
    rs.polygon_offset = i % 2 == 0;
    rs.offset_factor = 2.0f;
    rs.offset_units = 100.0f;
    TriangleSetup s;
    if (setup_triangle(w, signed_area2(w), rs, Rect{0, 0, 256, 256}, s) != SetupResult::Ok) continue;
    for (int by = s.y0 & ~7; by <= s.y1; by += 8)
      for (int bx = s.x0 & ~7; bx <= s.x1; bx += 8) {
        const int x0 = std::max(bx, s.x0), y0 = std::max(by, s.y0), x1 = std::min(bx + 7, s.x1), y1 = std::min(by + 7, s.y1);
        double lo, hi;
        triangle_depth_bounds(s, x0, y0, x1, y1, pol, lo, hi);
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) {
            std::int64_t e[3];
            bool in = true;
            for (int k = 0; k < 3; ++k) { e[k] = s.edge(k, centre_fixed(x), centre_fixed(y)); in = in && e[k] + s.bias[k] >= 0; }
            if (!in) continue;
            float lin[3];
            linear_barycentrics(s, e, lin);
            float z = interpolate_depth(s, lin);
            z = std::clamp(z, 0.0f, 1.0f);
            ASSERT_GE(static_cast<double>(z), lo) << i;
            ASSERT_LE(static_cast<double>(z), hi) << i;
            ++checked;
          }
      }
  }
  EXPECT_GT(checked, 100000);
}
// Regression: the 8-pixel depth row of the no-shader path loaded and stored 8 pixels from a
// quad start inside a block, reaching into the next tile, which another thread owns; at 2
// threads about one run in seven lost a depth update at x = 128, 129 (a tile's first quad).
// Repeated runs at 2 threads against 1 thread, with and without hierarchical depth.
TEST(HierarchicalDepth, RepeatedTwoThreadRunsEqualOneThread) {
  const std::vector<Vtx> occluders = random_triangles(150, 3, -0.2f, 0.6f);
  const std::vector<Vtx> tris = random_triangles(400, 5);
  for (bool hiz : {false, true}) {
    const Case c{CompareFunc::Greater, false, Stencil::ZFail, false, true, false};
    const Result ref = render(c, hiz, 1, occluders, tris);
    int differ = 0;
    for (int i = 0; i < 30; ++i) {
      const Result r = render(c, hiz, 2, occluders, tris);
      differ += r.fb.stencil_data() != ref.fb.stencil_data() || r.fb.depth_data() != ref.fb.depth_data();
    }
    EXPECT_EQ(differ, 0) << "hierarchical_depth " << hiz << ": " << differ << " of 30 runs differ from 1 thread";
  }
}
