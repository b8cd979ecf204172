// Homogeneous clipping (pipeline/clip.h) and its end-to-end effect through rasterize_triangle
// and Pipeline::draw: near/far planes, w <= 0, the guard band, depth clamp, non-finite input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "pipeline/clip.h"
#include "pipeline/draw.h"
#include "pipeline/raster.h"

using namespace penumbra;

namespace {

using Tri = std::array<glm::vec4, 3>;
using PixelSet = std::set<std::pair<int, int>>;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

Viewport viewport(int w, int h, int x = 0, int y = 0) {
  Viewport v;
  v.x = x;
  v.y = y;
  v.width = w;
  v.height = h;
  return v;
}

ClipConfig config16(bool depth_clamp = false) { return make_clip_config(viewport(16, 16), depth_clamp); }

// Pixels of a fragment list; fails the test if any pixel appears twice.
PixelSet pixels_once(const std::vector<RasterFragment>& frags) {
  PixelSet s;
  for (const auto& f : frags) EXPECT_TRUE(s.insert({f.x, f.y}).second) << "pixel " << f.x << "," << f.y << " twice";
  return s;
}

PixelSet raster(const Tri& t, const Viewport& vp, const RasterState& rs = {}) {
  return pixels_once(rasterize_triangle(t, vp, rs));
}

bool finite4(const glm::vec4& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.w);
}

// A half-plane in window coordinates: inside where cross(d, c - p) > 0 (left of p + s d).
struct HalfPlane {
  glm::dvec2 p, d;
  double distance(glm::dvec2 c) const {
    return (d.x * (c.y - p.y) - d.y * (c.x - p.x)) / std::sqrt(d.x * d.x + d.y * d.y);
  }
};

// Analytic coverage of a convex region (intersection of half-planes) over a viewport, as the
// dEQP verifier does it: a pixel centre is surely inside, surely outside, or too close to an
// edge (within `margin` px) for the snapped rasterizer to be predictable.
struct Expectation {
  PixelSet inside, outside;
  int ambiguous = 0;
};
Expectation analytic(const std::vector<HalfPlane>& planes, const Viewport& vp, double margin = 0.01) {
  Expectation e;
  for (int y = vp.y; y < vp.y + vp.height; ++y)
    for (int x = vp.x; x < vp.x + vp.width; ++x) {
      const glm::dvec2 c{x + 0.5, y + 0.5};
      double dmin = 1e300;
      for (const auto& h : planes) dmin = std::min(dmin, h.distance(c));
      if (dmin > margin) e.inside.insert({x, y});
      else if (dmin < -margin) e.outside.insert({x, y});
      else ++e.ambiguous;
    }
  return e;
}

// Clip-space (x, y) of an NDC point to window coordinates of vp.
glm::dvec2 window_of(double xn, double yn, const Viewport& vp) {
  return {vp.x + (xn + 1.0) * 0.5 * vp.width, vp.y + (yn + 1.0) * 0.5 * vp.height};
}
// A clip-space direction (w = 0) to a window-space direction.
glm::dvec2 window_dir(double dx, double dy, const Viewport& vp) { return {dx * 0.5 * vp.width, dy * 0.5 * vp.height}; }

void expect_matches(const PixelSet& got, const Expectation& e) {
  for (const auto& p : e.inside) EXPECT_TRUE(got.count(p)) << "missing " << p.first << "," << p.second;
  for (const auto& p : e.outside) EXPECT_FALSE(got.count(p)) << "extra " << p.first << "," << p.second;
}

// Checks what every clipped polygon must satisfy: finite vertices, w >= kMinW, inside every
// active plane (to rounding), weights summing to 1 that reproduce the position.
void check_polygon(const Tri& in, const ClipConfig& c, const ClippedPolygon& poly) {
  ASSERT_TRUE(poly.count == 0 || poly.count >= 3) << poly.count;
  for (int i = 0; i < poly.count; ++i) {
    const glm::vec4 p = poly.v[i].position;
    const glm::vec3 w = poly.v[i].weights;
    ASSERT_TRUE(finite4(p)) << "vertex " << i;
    EXPECT_GE(p.w, kMinW) << "vertex " << i << " w " << p.w;
    const double scale = 1e-5 * (std::abs(in[0].w) + std::abs(in[1].w) + std::abs(in[2].w) + std::abs(in[0].x) +
                                 std::abs(in[1].x) + std::abs(in[2].x) + std::abs(in[0].y) + std::abs(in[1].y) +
                                 std::abs(in[2].y) + std::abs(in[0].z) + std::abs(in[1].z) + std::abs(in[2].z));
    EXPECT_LE(p.x, c.guard_x * p.w + scale * c.guard_x);
    EXPECT_GE(p.x, -c.guard_x * p.w - scale * c.guard_x);
    EXPECT_LE(p.y, c.guard_y * p.w + scale * c.guard_y);
    EXPECT_GE(p.y, -c.guard_y * p.w - scale * c.guard_y);
    if (c.clip_z) {
      EXPECT_LE(p.z, p.w + scale);
      EXPECT_GE(p.z, -p.w - scale);
    }
    EXPECT_NEAR(w.x + w.y + w.z, 1.0, 1e-5);
    for (int k = 0; k < 4; ++k) {
      const double r = static_cast<double>(w.x) * in[0][k] + static_cast<double>(w.y) * in[1][k] +
                       static_cast<double>(w.z) * in[2][k];
      EXPECT_NEAR(r, p[k], scale * 10.0) << "vertex " << i << " component " << k;
    }
  }
}

struct In { glm::vec4 pos; };
struct V { glm::vec4 position; };
struct PassVS { V operator()(const In& i) const { return {i.pos}; } };
struct NoColorFS { void operator()(const V&, const FragCoord&) const {} };
// Writes its interpolated position: any NaN that reached a varying would reach the target.
struct PositionFS { glm::vec4 operator()(const V& v, const FragCoord& f) const { return v.position + f.coord; } };

Pipeline make_pipeline(int threads = 2) {
  PipelineOptions o;
  o.threads = threads;
  return Pipeline(o);
}

DrawState counting_state() {
  DrawState st;
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::Incr;
  st.stencil.back.dppass = StencilOp::Incr;
  return st;
}

// Draws the triangles (as a Triangles mesh) with stencil Incr and returns the stencil counts.
Framebuffer count_coverage(const std::vector<glm::vec4>& tris, int w, int h, const Viewport* vp = nullptr) {
  Framebuffer fb(w, h);
  fb.clear_stencil(0);
  std::vector<In> verts;
  for (const auto& p : tris) verts.push_back({p});
  MeshView<In> mesh;
  mesh.vertices = verts;
  DrawState st = counting_state();
  if (vp) st.viewport = *vp;
  Pipeline p = make_pipeline(3);
  p.draw(fb, st, mesh, PassVS{}, NoColorFS{});
  return fb;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// make_clip_config and outcode.

// The guard band is kGuardBandPixels beyond the viewport on every side, in NDC units:
// g = 1 + 2 * 16384 / size.
TEST(ClipConfigTest, GuardBandFromViewport) {
  const ClipConfig c = make_clip_config(viewport(16, 16), false);
  EXPECT_TRUE(c.clip_z);
  EXPECT_EQ(c.guard_x, 2049.0f);
  EXPECT_EQ(c.guard_y, 2049.0f);
  const ClipConfig d = make_clip_config(viewport(20, 10, -7, 3), true);
  EXPECT_FALSE(d.clip_z);  // GL_DEPTH_CLAMP disables the near and far planes (GL 4.6 §13.7)
  EXPECT_NEAR(d.guard_x, 1.0 + 32768.0 / 20.0, 1e-3);
  EXPECT_NEAR(d.guard_y, 1.0 + 32768.0 / 10.0, 1e-3);
}

// Contract 5: unsupported viewports are refused with an error, not silently mis-rasterized.
TEST(ClipConfigTest, RejectsUnsupportedViewports) {
  EXPECT_THROW(make_clip_config(viewport(0, 16), false), PipelineError);
  EXPECT_THROW(make_clip_config(viewport(16, -1), false), PipelineError);
  EXPECT_THROW(make_clip_config(viewport(kMaxViewportSize + 1, 16), false), PipelineError);
  EXPECT_THROW(make_clip_config(viewport(16, 16, -kMaxViewportSize - 1, 0), false), PipelineError);
  EXPECT_NO_THROW(make_clip_config(viewport(kMaxViewportSize, kMaxViewportSize, -kMaxViewportSize, kMaxViewportSize), false));
}

TEST(Outcode, InsideAndEachPlane) {
  const ClipConfig c = config16();
  EXPECT_EQ(outcode({0, 0, 0, 1}, c), 0u);
  EXPECT_EQ(outcode({2000, -2000, 0.99f, 1}, c), 0u);  // inside the guard band
  EXPECT_EQ(outcode({0, 0, -1, 1}, c), 0u);            // on the near plane is inside
  EXPECT_EQ(outcode({0, 0, 1, 1}, c), 0u);             // on the far plane is inside
  const glm::vec4 outside[] = {
      {3000, 0, 0, 1}, {-3000, 0, 0, 1}, {0, 3000, 0, 1}, {0, -3000, 0, 1},  // guard band
      {0, 0, 1.5f, 1}, {0, 0, -1.5f, 1},                                     // far, near
      {0, 0, 0, 0}, {0, 0, 0, -1},                                           // w <= 0 (w < kMinW)
  };
  std::set<std::uint32_t> codes;
  for (const auto& p : outside) {
    const std::uint32_t code = outcode(p, c);
    EXPECT_NE(code, 0u) << p.x << "," << p.y << "," << p.z << "," << p.w;
    codes.insert(code);
  }
  // Opposite planes have distinct bits; the same plane shares one.
  EXPECT_EQ(outcode({3000, 0, 0, 1}, c) & outcode({-3000, 0, 0, 1}, c), 0u);
  EXPECT_EQ(outcode({0, 0, 1.5f, 1}, c) & outcode({0, 0, -1.5f, 1}, c), 0u);
  EXPECT_NE(outcode({3000, 0, 0, 1}, c) & outcode({5000, 7, 0, 1}, c), 0u);
  // Two planes at once: the union of both codes.
  EXPECT_EQ(outcode({3000, 0, 1.5f, 1}, c), outcode({3000, 0, 0, 1}, c) | outcode({0, 0, 1.5f, 1}, c));
  // Under depth clamp z no longer matters.
  EXPECT_EQ(outcode({0, 0, 1.5f, 1}, config16(true)), 0u);
  EXPECT_EQ(outcode({0, 0, -7.0f, 1}, config16(true)), 0u);
  EXPECT_NE(outcode({0, 0, 0, -1}, config16(true)), 0u);
  // NaN is outside.
  EXPECT_NE(outcode({kNaN, 0, 0, 1}, c), 0u);
  EXPECT_NE(outcode({0, 0, 0, kNaN}, c), 0u);
}

// ---------------------------------------------------------------------------------------
// clip_triangle.

TEST(ClipTriangle, InsidePassesUnchanged) {
  const Tri t = {glm::vec4(-0.5f, -0.5f, 0.1f, 1), glm::vec4(0.7f, -0.2f, 0.3f, 2), glm::vec4(0.1f, 0.9f, -0.4f, 1.5f)};
  ClippedPolygon poly;
  clip_triangle(t, config16(), poly);
  ASSERT_EQ(poly.count, 3);
  EXPECT_FALSE(poly.clipped);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(poly.v[i].position, t[i]);
    glm::vec3 w(0.0f);
    w[i] = 1.0f;
    EXPECT_EQ(poly.v[i].weights, w);
  }
}

// GL 4.6 §13.7: a triangle crossing the near plane z = -w becomes a polygon whose new
// vertices lie on the plane, with weights (eq. 13.4) that reproduce them from the inputs.
TEST(ClipTriangle, NearPlaneExactCase) {
  const Tri t = {glm::vec4(0, 0.5f, -2, 1), glm::vec4(-0.5f, -0.5f, 0, 1), glm::vec4(0.5f, -0.5f, 0, 1)};
  ClippedPolygon poly;
  clip_triangle(t, config16(), poly);
  ASSERT_EQ(poly.count, 4);
  EXPECT_TRUE(poly.clipped);
  // By hand: edges 1-0 and 2-0 cross z = -w half way (d = w + z goes 1 -> -1).
  std::set<std::array<float, 7>> got, want;
  for (int i = 0; i < poly.count; ++i) {
    const auto& v = poly.v[i];
    got.insert({v.position.x, v.position.y, v.position.z, v.position.w, v.weights.x, v.weights.y, v.weights.z});
  }
  want.insert({-0.5f, -0.5f, 0, 1, 0, 1, 0});
  want.insert({0.5f, -0.5f, 0, 1, 0, 0, 1});
  want.insert({-0.25f, 0, -1, 1, 0.5f, 0.5f, 0});
  want.insert({0.25f, 0, -1, 1, 0.5f, 0, 0.5f});
  EXPECT_EQ(got, want);
}

TEST(ClipTriangle, NearPlaneGeneralCase) {
  const Tri t = {glm::vec4(0.1f, 1.0f, -2.5f, 2.0f), glm::vec4(-0.5f, -0.5f, 0.2f, 1.0f),
                 glm::vec4(1.0f, -0.9f, 0.5f, 1.5f)};
  ClippedPolygon poly;
  clip_triangle(t, config16(), poly);
  ASSERT_EQ(poly.count, 4);
  check_polygon(t, config16(), poly);
  int on_plane = 0;
  for (int i = 0; i < poly.count; ++i) {
    const glm::vec4 p = poly.v[i].position;
    if (poly.v[i].weights.x > 0.0f) {
      EXPECT_NEAR(p.z, -p.w, 1e-6f) << "new vertex " << i << " must lie on z = -w";
      ++on_plane;
    }
  }
  EXPECT_EQ(on_plane, 2);
  // The far plane likewise (z = w).
  const Tri f = {glm::vec4(0.1f, 0.2f, 3.0f, 1.0f), glm::vec4(-0.5f, -0.5f, 0.2f, 1.0f), glm::vec4(0.6f, -0.4f, 0.5f, 1.5f)};
  clip_triangle(f, config16(), poly);
  ASSERT_EQ(poly.count, 4);
  check_polygon(f, config16(), poly);
  for (int i = 0; i < poly.count; ++i)
    if (poly.v[i].weights.x > 0.0f) {
      EXPECT_NEAR(poly.v[i].position.z, poly.v[i].position.w, 1e-6f);
    }
}

// Vertices at infinity (w = 0, shadow-volume extrusion) and behind the eye (w < 0) are
// ordinary input: every output vertex has w >= kMinW, so the divide is always finite.
TEST(ClipTriangle, InfiniteAndBehindEyeVertices) {
  const ClipConfig c = config16();
  const Tri cases[] = {
      {glm::vec4(-0.3f, -0.2f, 0, 1), glm::vec4(0.3f, -0.2f, 0, 1), glm::vec4(0.4f, 0.7f, 0, 0)},
      {glm::vec4(-0.3f, -0.2f, 0, 1), glm::vec4(0.5f, 0.1f, 0, 0), glm::vec4(0.4f, 0.7f, 0, 0)},
      {glm::vec4(-0.3f, -0.2f, 0, 1), glm::vec4(0.3f, -0.2f, 0, 1), glm::vec4(0.4f, 0.7f, 0, -1)},
      {glm::vec4(-0.3f, -0.2f, 0.5f, 1), glm::vec4(0.3f, -0.2f, -0.5f, -0.5f), glm::vec4(0.4f, 0.7f, 0.2f, -2)},
  };
  for (const auto& t : cases) {
    ClippedPolygon poly;
    clip_triangle(t, c, poly);
    EXPECT_GE(poly.count, 3);
    check_polygon(t, c, poly);
  }
}

// The hardest w = 0 inputs: at infinity with x = y = 0, where only the w >= kMinW plane cuts
// (guard planes pass them: |x| <= g * 0). One is the eye position itself (clip (0, 0, d, 0)),
// which reaches clipping under depth clamp; another is the homogeneous origin.
TEST(ClipTriangle, NoVertexBelowMinWAtZeroW) {
  const Tri cases[] = {
      {glm::vec4(0, 0, -0.2f, 0), glm::vec4(0.5f, -0.5f, 0, 1), glm::vec4(-0.5f, -0.5f, 0, 1)},
      {glm::vec4(0.5f, -0.5f, 0, 1), glm::vec4(0, 0, 3.0f, 0), glm::vec4(-0.5f, 0.5f, 0, 1)},
      {glm::vec4(0, 0, 0, 0), glm::vec4(0.5f, -0.5f, 0, 1), glm::vec4(-0.5f, -0.5f, 0, 1)},
      {glm::vec4(0, 0, 0, 0), glm::vec4(0.5f, -0.5f, 0, 1), glm::vec4(0, 0, 0.5f, 0)},
  };
  for (bool clamp : {false, true}) {
    const ClipConfig c = config16(clamp);
    for (const auto& t : cases) {
      ClippedPolygon poly;
      clip_triangle(t, c, poly);
      check_polygon(t, c, poly);
    }
  }
}

// A deterministic sweep of random triangles with w of both signs, exact zeros and points at
// infinity: the invariants of check_polygon hold for every output vertex.
TEST(ClipTriangle, RandomSweepKeepsInvariants) {
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto next = [&] {  // splitmix64
    state += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  auto uniform = [&](float lo, float hi) {
    return lo + (hi - lo) * static_cast<float>(static_cast<double>(next() >> 11) * 0x1.0p-53);
  };
  auto coord = [&](float range) {
    switch (next() % 8) {
      case 0: return 0.0f;
      case 1: return range * 3000.0f * (next() % 2 ? 1.0f : -1.0f);
      default: return uniform(-range, range);
    }
  };
  for (int i = 0; i < 4000; ++i) {
    Tri t;
    for (auto& p : t) {
      p.w = next() % 4 == 0 ? 0.0f : uniform(-2.0f, 2.0f);
      p.x = coord(2.0f);
      p.y = coord(2.0f);
      p.z = coord(2.0f);
    }
    for (bool clamp : {false, true}) {
      const ClipConfig c = config16(clamp);
      ClippedPolygon poly;
      clip_triangle(t, c, poly);
      SCOPED_TRACE(::testing::Message() << "triangle " << i << (clamp ? " clamped" : ""));
      check_polygon(t, c, poly);
      if (::testing::Test::HasFailure()) return;
    }
  }
}

TEST(ClipTriangle, FullyOutsideOnePlaneIsEmpty) {
  const ClipConfig c = config16();
  const Tri cases[] = {
      {glm::vec4(3000, 0, 0, 1), glm::vec4(4000, 1, 0, 1), glm::vec4(3500, -1, 0, 1)},       // beyond guard +x
      {glm::vec4(0, -5000, 0, 1), glm::vec4(1, -4000, 0, 1), glm::vec4(-1, -9000, 0, 1)},    // beyond guard -y
      {glm::vec4(0, 0, 2, 1), glm::vec4(0.5f, 0, 3, 1), glm::vec4(0, 0.5f, 1.01f, 1)},       // beyond far
      {glm::vec4(0, 0, -2, 1), glm::vec4(0.5f, 0, -3, 1), glm::vec4(0, 0.5f, -1.01f, 1)},    // in front of near
      {glm::vec4(0, 0, 0, -1), glm::vec4(0.5f, 0, 0, -1), glm::vec4(0, 0.5f, 0, -2)},        // behind the eye
      {glm::vec4(0, 0, 0, 0), glm::vec4(0.5f, 0, 0, 0), glm::vec4(0, 0.5f, 0, 0)},           // all at infinity
  };
  for (const auto& t : cases) {
    ClippedPolygon poly;
    clip_triangle(t, c, poly);
    EXPECT_EQ(poly.count, 0);
    EXPECT_TRUE(raster(t, viewport(16, 16)).empty());
  }
}

TEST(ClipTriangle, NonFiniteInputIsDropped) {
  const glm::vec4 good0(-0.5f, -0.5f, 0, 1), good1(0.5f, -0.5f, 0, 1), good2(0, 0.5f, 0, 1);
  const glm::vec4 bad[] = {{kNaN, 0, 0, 1}, {0, kNaN, 0, 1}, {0, 0, kNaN, 1}, {0, 0, 0, kNaN},
                           {kInf, 0, 0, 1}, {0, -kInf, 0, 1}, {0, 0, kInf, 1}, {0, 0, 0, kInf},
                           {kInf, kInf, kInf, kInf}};
  for (bool clamp : {false, true}) {
    for (const auto& b : bad) {
      SCOPED_TRACE(::testing::Message() << b.x << "," << b.y << "," << b.z << "," << b.w << (clamp ? " clamped" : ""));
      ClippedPolygon poly;
      clip_triangle({good0, good1, b}, config16(clamp), poly);
      EXPECT_EQ(poly.count, 0);
      RasterState rs;
      rs.depth_clamp = clamp;
      EXPECT_TRUE(rasterize_triangle({good0, b, good2}, viewport(16, 16), rs).empty());
    }
  }
}

// ---------------------------------------------------------------------------------------
// clip_line (Liang-Barsky).

TEST(ClipLine, ParameterRange) {
  const ClipConfig c = config16();
  float t0 = -1, t1 = -1;
  ASSERT_TRUE(clip_line({-0.5f, 0, 0, 1}, {0.5f, 0.2f, 0, 1}, c, t0, t1));
  EXPECT_EQ(t0, 0.0f);
  EXPECT_EQ(t1, 1.0f);
  // Near: d = w + z goes -2 -> 2, the crossing is half way.
  ASSERT_TRUE(clip_line({0, 0, -3, 1}, {0, 0, 1, 1}, c, t0, t1));
  EXPECT_EQ(t0, 0.5f);
  EXPECT_EQ(t1, 1.0f);
  // Far: d = w - z goes 1 -> -2, the crossing is a third of the way.
  ASSERT_TRUE(clip_line({0, 0, 0, 1}, {0, 0, 3, 1}, c, t0, t1));
  EXPECT_EQ(t0, 0.0f);
  EXPECT_NEAR(t1, 1.0f / 3.0f, 1e-7f);
  // Both ends beyond one plane.
  EXPECT_FALSE(clip_line({0, 0, 2, 1}, {0.5f, 0, 3, 1}, c, t0, t1));
  EXPECT_FALSE(clip_line({0, 0, 0, -1}, {0.5f, 0, 0, -2}, c, t0, t1));
  // Depth clamp keeps the whole segment.
  ASSERT_TRUE(clip_line({0, 0, -3, 1}, {0, 0, 3, 1}, config16(true), t0, t1));
  EXPECT_EQ(t0, 0.0f);
  EXPECT_EQ(t1, 1.0f);
  // Non-finite ends are refused.
  EXPECT_FALSE(clip_line({kNaN, 0, 0, 1}, {0, 0, 0, 1}, c, t0, t1));
  EXPECT_FALSE(clip_line({0, 0, 0, 1}, {0, 0, 0, kInf}, c, t0, t1));
}

// The kept segment's ends have w >= kMinW, also toward points at infinity and behind the eye.
TEST(ClipLine, KeptEndsHavePositiveW) {
  struct Case { glm::vec4 a, b; bool clamp; };
  const Case cases[] = {
      {{0, 0, 0, 1}, {1, 0, 0, 0}, false},        // toward infinity along +x: ends on the guard band
      {{0.5f, 0, 0, -1}, {0.2f, 0, 0, 1}, false}, // from behind the eye
      {{0.5f, 0, 0, 1}, {0, 0, 0, 0}, false},     // toward the homogeneous origin
      {{0.5f, 0.1f, 0, 1}, {0, 0, -0.2f, 0}, true},  // toward the eye position under depth clamp
  };
  for (const auto& k : cases) {
    SCOPED_TRACE(::testing::Message() << k.b.x << "," << k.b.y << "," << k.b.z << "," << k.b.w);
    const ClipConfig c = config16(k.clamp);
    float t0, t1;
    ASSERT_TRUE(clip_line(k.a, k.b, c, t0, t1));
    ASSERT_LE(t0, t1);
    for (float t : {t0, t1}) {
      const glm::vec4 p = k.a + t * (k.b - k.a);  // lerp_varyings' formula
      EXPECT_GE(p.w, kMinW) << "t " << t;
      EXPECT_LE(std::abs(p.x), c.guard_x * p.w * 1.0001f);
    }
  }
  // The segment toward +x at infinity is kept up to x = g w.
  float t0, t1;
  ASSERT_TRUE(clip_line({0, 0, 0, 1}, {1, 0, 0, 0}, config16(), t0, t1));
  const glm::vec4 end = glm::vec4(0, 0, 0, 1) + t1 * (glm::vec4(1, 0, 0, 0) - glm::vec4(0, 0, 0, 1));
  EXPECT_NEAR(end.x / end.w, 2049.0f, 0.01f);
}

// ---------------------------------------------------------------------------------------
// End to end through rasterize_triangle.

// The clipped triangle covers exactly what the hand-clipped polygon (drawn as an unclipped
// fan, all vertices inside) covers, each pixel once.
TEST(ClipRaster, NearClippedTriangleMatchesHandClippedPolygon) {
  const Viewport vp = viewport(16, 16);
  const Tri t = {glm::vec4(0, 0.5f, -2, 1), glm::vec4(-0.5f, -0.5f, 0, 1), glm::vec4(0.5f, -0.5f, 0, 1)};
  // Clipped by hand (see NearPlaneExactCase), triangulated along the other diagonal than
  // the clipper's fan from its first vertex would use.
  const glm::vec4 x01(-0.25f, 0, -1, 1), x20(0.25f, 0, -1, 1);
  PixelSet fan = raster({t[1], t[2], x20}, vp);
  for (const auto& p : raster({t[1], x20, x01}, vp)) EXPECT_TRUE(fan.insert(p).second);
  // Analytically: the trapezoid (4, 4), (12, 4), (10, 8), (6, 8) in window coordinates; its
  // slanted sides x = 4 + (y - 4) / 2 and x = 12 - (y - 4) / 2 pass no pixel centre.
  PixelSet want;
  const int rows[4][2] = {{4, 11}, {5, 10}, {5, 10}, {6, 9}};
  for (int j = 0; j < 4; ++j)
    for (int x = rows[j][0]; x <= rows[j][1]; ++x) want.insert({x, 4 + j});
  EXPECT_EQ(fan, want);
  EXPECT_EQ(raster(t, vp), want);
}

// Perspective-correct barycentrics relative to the input vertices reproduce each fragment's
// own pixel centre from the unclipped positions, and its NDC depth is within [-1, 1].
TEST(ClipRaster, ClippedBarycentricsReproducePixelCentres) {
  const Viewport vp = viewport(16, 16);
  const Tri t = {glm::vec4(0.1f, 1.0f, -2.5f, 2.0f), glm::vec4(-0.5f, -0.5f, 0.2f, 1.0f),
                 glm::vec4(1.0f, -0.9f, 0.5f, 1.5f)};
  const auto frags = rasterize_triangle(t, vp);
  ASSERT_GT(frags.size(), 10u);
  pixels_once(frags);
  for (const auto& f : frags) {
    glm::dvec4 p(0.0);
    for (int k = 0; k < 3; ++k) p += static_cast<double>(f.barycentric[k]) * glm::dvec4(t[k]);
    const double xn = p.x / p.w, yn = p.y / p.w, zn = p.z / p.w;
    EXPECT_NEAR(xn, (f.x + 0.5) / 8.0 - 1.0, 2e-3) << f.x << "," << f.y;
    EXPECT_NEAR(yn, (f.y + 0.5) / 8.0 - 1.0, 2e-3) << f.x << "," << f.y;
    EXPECT_GE(zn, -1.0 - 1e-4);
    EXPECT_LE(zn, 1.0 + 1e-4);
    EXPECT_GE(f.depth, -1e-5f);  // window depth of a near-clipped triangle stays in range
  }
}

// A shadow-volume side quad A, B, B_inf, A_inf with A_inf, B_inf at infinity (w = 0): on
// screen the region between segment AB and the rays from A along dA and from B along dB.
// It must cover the analytic region, and exactly what the same quad extruded to a large
// finite distance covers (the far edge is outside the viewport).
TEST(ClipRaster, ShadowVolumeQuadAtInfinity) {
  const Viewport vp = viewport(32, 32);
  // Chosen so that no pixel centre is within 0.03 px of an edge (checked below).
  const glm::vec4 A(-0.5f, -0.35f, 0, 1), B(-0.432f, 0.4f, 0, 1);
  const glm::vec4 dA(1.0f, -0.3f, 0, 0), dB(1.0f, 0.3746f, 0, 0);
  // A -> A_inf -> B_inf -> B is counter-clockwise; the inside is left of each edge.
  const glm::dvec2 wa = window_of(A.x, A.y, vp), wb = window_of(B.x, B.y, vp);
  const Expectation e = analytic({{wa, window_dir(dA.x, dA.y, vp)}, {wb, -window_dir(dB.x, dB.y, vp)}, {wb, wa - wb}}, vp);
  ASSERT_EQ(e.ambiguous, 0) << "test geometry has pixel centres on an edge";
  ASSERT_GT(e.inside.size(), 100u);

  PixelSet inf = raster({A, dA, dB}, vp);
  for (const auto& p : raster({A, dB, B}, vp)) EXPECT_TRUE(inf.insert(p).second) << "shared edge drawn twice";
  expect_matches(inf, e);
  EXPECT_EQ(inf.size(), e.inside.size());

  const float K = 1e4f;
  const glm::vec4 Af(A.x + K * dA.x, A.y + K * dA.y, 0, 1), Bf(B.x + K * dB.x, B.y + K * dB.y, 0, 1);
  PixelSet fin = raster({A, Af, Bf}, vp);
  for (const auto& p : raster({A, Bf, B}, vp)) EXPECT_TRUE(fin.insert(p).second);
  EXPECT_EQ(inf, fin);

  // Through the full pipeline, with stencil counting: the same pixels, each exactly once.
  const Framebuffer fb = count_coverage({A, dA, dB, A, dB, B}, 32, 32);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) EXPECT_EQ(fb.stencil(x, y), inf.count({x, y}) ? 1 : 0) << x << "," << y;
}

// A triangle with one vertex behind the eye (w < 0): only its w > 0 part is visible, which
// on screen runs from A and B toward the points at infinity where edges A-C and B-C cross
// w = 0, i.e. directions (A + C) / 2 and (B + C) / 2. The naive divide would put C at
// (-0.9, -0.24), in the left half; nothing may land there.
TEST(ClipRaster, BehindEyeVertexStaysOnItsSide) {
  const Viewport vp = viewport(32, 32);
  const glm::vec4 A(-0.5f, -0.35f, 0, 1), B(-0.432f, 0.4f, 0, 1), C(0.9f, 0.2371f, 0, -1);
  const glm::dvec2 wa = window_of(A.x, A.y, vp), wb = window_of(B.x, B.y, vp);
  const glm::dvec2 da = window_dir((A.x + C.x) / 2.0, (A.y + C.y) / 2.0, vp);
  const glm::dvec2 db = window_dir((B.x + C.x) / 2.0, (B.y + C.y) / 2.0, vp);
  const Expectation e = analytic({{wa, da}, {wb, -db}, {wb, wa - wb}}, vp);
  ASSERT_EQ(e.ambiguous, 0);
  const PixelSet got = raster({A, C, B}, vp);
  expect_matches(got, e);
  EXPECT_EQ(got.size(), e.inside.size());
  for (const auto& p : got) EXPECT_GE(p.first, 7) << "fragment in the wrong half at " << p.first << "," << p.second;
  // Entirely behind the eye: nothing, though the naive projection is inside the viewport.
  EXPECT_TRUE(raster({glm::vec4(0.5f, 0.5f, 0, -1), glm::vec4(-0.5f, 0.5f, 0, -1), glm::vec4(0, -0.5f, 0, -1)}, vp).empty());
}

// Inside the guard band no clipping happens, yet only viewport pixels are produced; beyond
// it triangles are clipped. Either way nothing outside the viewport is touched.
TEST(ClipRaster, GuardBandTrianglesStayInViewport) {
  const Viewport vp = viewport(16, 16);
  const Tri big = {glm::vec4(-0.5f, -0.5f, 0, 1), glm::vec4(100, -0.5f, 0, 1), glm::vec4(-0.5f, 100, 0, 1)};
  ClippedPolygon poly;
  clip_triangle(big, config16(), poly);
  EXPECT_FALSE(poly.clipped);
  const PixelSet got = raster(big, vp);
  PixelSet want;
  for (int y = 4; y < 16; ++y)
    for (int x = 4; x < 16; ++x) want.insert({x, y});
  EXPECT_EQ(got, want);
  // Within the guard band but entirely right of the viewport: nothing.
  EXPECT_TRUE(raster({glm::vec4(1.5f, -1, 0, 1), glm::vec4(30, -1, 0, 1), glm::vec4(1.5f, 1, 0, 1)}, vp).empty());
  // Offset viewport: fragments only inside it.
  const Viewport off = viewport(10, 6, 3, 5);
  for (const auto& f : rasterize_triangle({glm::vec4(-50, -50, 0, 1), glm::vec4(50, -50, 0, 1), glm::vec4(0, 50, 0, 1)}, off)) {
    EXPECT_GE(f.x, 3);
    EXPECT_LT(f.x, 13);
    EXPECT_GE(f.y, 5);
    EXPECT_LT(f.y, 11);
  }
  EXPECT_EQ(rasterize_triangle({glm::vec4(-50, -50, 0, 1), glm::vec4(50, -50, 0, 1), glm::vec4(0, 50, 0, 1)}, off).size(), 60u);
}

// Huge triangles (1e6, 1e9 in NDC, and 1e6 via a tiny w) that contain the viewport cover
// every pixel exactly once, in either winding.
TEST(ClipRaster, HugeTriangleCoversViewportOnce) {
  const Viewport vp = viewport(16, 16);
  const Tri cases[] = {
      {glm::vec4(-1e9f, -1e9f, 0, 1), glm::vec4(3e9f, -1e9f, 0, 1), glm::vec4(-1e9f, 3e9f, 0, 1)},
      {glm::vec4(-1e6f, -1e6f, 0, 1), glm::vec4(-1e6f, 3e6f, 0, 1), glm::vec4(3e6f, -1e6f, 0, 1)},
      {glm::vec4(-1.0f, -1.0f, 0, 1e-6f), glm::vec4(3.0f, -1.0f, 0, 1e-6f), glm::vec4(-1.0f, 3.0f, 0, 1e-6f)},
      {glm::vec4(-1e9f, -1e9f, 0.5f, 1), glm::vec4(1e9f, -1e9f, -0.5f, 1), glm::vec4(0, 1e9f, 0, 1)},
  };
  for (const auto& t : cases) {
    const auto frags = rasterize_triangle(t, vp);
    EXPECT_EQ(frags.size(), 256u);
    EXPECT_EQ(pixels_once(frags).size(), 256u);
    for (const auto& f : frags) EXPECT_TRUE(std::isfinite(f.depth));
  }
}

// A huge triangle whose edge crosses the viewport covers exactly what a small exact triangle
// with the same edge line covers, and the analytic half-plane. The edge is the line through
// the origin with slope 20/7 (exact in float at every scale used).
TEST(ClipRaster, HugeTriangleEdgeMatchesSmallTriangle) {
  const Viewport vp = viewport(16, 16);
  const Expectation e = analytic({{window_of(0, 0, vp), window_dir(0.35, 1.0, vp)}}, vp);
  ASSERT_EQ(e.ambiguous, 0);
  const PixelSet small = raster({glm::vec4(-3.5f, -10, 0, 1), glm::vec4(3.5f, 10, 0, 1), glm::vec4(-10, 0, 0, 1)}, vp);
  expect_matches(small, e);
  EXPECT_EQ(small.size(), e.inside.size());
  for (float s : {1e5f, 1e8f}) {
    const PixelSet huge = raster({glm::vec4(-3.5f * s, -10 * s, 0, 1), glm::vec4(3.5f * s, 10 * s, 0, 1),
                                  glm::vec4(-10 * s, 0, 0, 1)}, vp);
    EXPECT_EQ(huge, small) << "scale " << s;
  }
}

// ---------------------------------------------------------------------------------------
// The shared-edge property across the guard band, through Pipeline::draw: stencil Incr
// counts how often each pixel is covered; a watertight mesh gives exactly 1 everywhere in
// its union (design contract 2). Clipping must give both triangles bit-identical vertices on
// the shared edge.

TEST(ClipSharedEdge, DiagonalThroughPixelCentres) {
  // The diagonal y = x passes through the centres (i + 0.5, i + 0.5): the top-left rule
  // alone decides them, so the clipped edges must agree exactly.
  for (float s : {1e6f, 1e9f}) {
    const glm::vec4 q0(-s, -s, 0, 1), q1(s, -s, 0, 1), q2(s, s, 0, 1), q3(-s, s, 0, 1);
    const Framebuffer fb = count_coverage({q0, q1, q2, q0, q2, q3}, 16, 16);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) ASSERT_EQ(fb.stencil(x, y), 1) << "scale " << s << " at " << x << "," << y;
  }
}

TEST(ClipSharedEdge, SlantedEdgeAtHugeScale) {
  for (float s : {1e6f, 1e9f}) {
    const glm::vec4 u(-0.35f * s, -s, 0, 1), v(0.35f * s, s, 0, 1), l(-s, 0, 0, 1), r(s, 0, 0, 1);
    const Framebuffer fb = count_coverage({u, r, v, u, v, l}, 16, 16);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) ASSERT_EQ(fb.stencil(x, y), 1) << "scale " << s << " at " << x << "," << y;
  }
}

// A fan of huge triangles around a vertex inside the viewport: every spoke is an edge shared
// by two clipped triangles, from an inside vertex to one far beyond the guard band.
TEST(ClipSharedEdge, FanAroundInsideVertex) {
  const float angles[] = {0.3f, 1.2f, 2.1f, 2.9f, 3.8f, 4.7f, 5.6f};
  for (float radius : {1e7f, 1e9f}) {
    const glm::vec4 c(0.1f, 0.2f, 0, 1);
    std::vector<glm::vec4> tris;
    for (int k = 0; k < 7; ++k) {
      const float a0 = angles[k], a1 = angles[(k + 1) % 7];
      tris.push_back(c);
      tris.push_back({radius * std::cos(a0), radius * std::sin(a0), 0, 1});
      tris.push_back({radius * std::cos(a1), radius * std::sin(a1), 0, 1});
    }
    const Framebuffer fb = count_coverage(tris, 16, 16);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) ASSERT_EQ(fb.stencil(x, y), 1) << "radius " << radius << " at " << x << "," << y;
  }
}

// An offset, non-square viewport inside a larger framebuffer: exactly once inside it,
// nothing outside it.
TEST(ClipSharedEdge, OffsetViewport) {
  const Viewport vp = viewport(30, 17, 5, 3);
  const float s = 1e8f;
  const glm::vec4 q0(-s, -0.6f * s, 0, 1), q1(0.9f * s, -s, 0, 1), q2(s, 0.6f * s, 0, 1), q3(-0.8f * s, s, 0, 1);
  const Framebuffer fb = count_coverage({q0, q1, q2, q0, q2, q3}, 40, 24, &vp);
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 40; ++x) {
      const bool in_vp = x >= 5 && x < 35 && y >= 3 && y < 20;
      ASSERT_EQ(fb.stencil(x, y), in_vp ? 1 : 0) << x << "," << y;
    }
}

// A near-clipped mesh keeps watertightness too: two triangles sharing an edge that crosses
// the near plane, with perspective w.
TEST(ClipSharedEdge, AcrossNearPlane) {
  // Four coplanar points (z = 0.5 x + 0.5 y - 0.9 w), a and d in front of the near plane, so
  // the shared diagonal a-c crosses it and the visible union is convex.
  const glm::vec4 a(-1.5f, -1.5f, -2.85f, 1.5f), b(2.0f, -1.0f, -1.3f, 2.0f), c(1.0f, 2.5f, -0.5f, 2.5f),
      d(-2.0f, 1.0f, -1.4f, 1.0f);
  const Framebuffer fb = count_coverage({a, b, c, a, c, d}, 16, 16);
  const Framebuffer t1 = count_coverage({a, b, c}, 16, 16), t2 = count_coverage({a, c, d}, 16, 16);
  int covered = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      EXPECT_LE(fb.stencil(x, y), 1) << x << "," << y;
      EXPECT_EQ(fb.stencil(x, y), t1.stencil(x, y) + t2.stencil(x, y));
      covered += fb.stencil(x, y);
    }
  EXPECT_GT(covered, 50);
  // No hole along the shared edge a-c: the union is convex, so a pixel whose four
  // neighbours are covered lies inside it and must be covered itself.
  for (int y = 1; y < 15; ++y)
    for (int x = 1; x < 15; ++x)
      if (fb.stencil(x - 1, y) && fb.stencil(x + 1, y) && fb.stencil(x, y - 1) && fb.stencil(x, y + 1)) {
        EXPECT_EQ(fb.stencil(x, y), 1) << "hole at " << x << "," << y;
      }
}

// ---------------------------------------------------------------------------------------
// Depth clamp (GL 4.6 §13.7, depth clamping): GL_DEPTH_CLAMP disables the near and far
// planes and clamps the fragment's window depth to [min(n, f), max(n, f)].

namespace {
Framebuffer draw_depth(const std::vector<glm::vec4>& tris, bool clamp, float n, float f, DrawStats* stats = nullptr) {
  Framebuffer fb(16, 16);
  fb.clear_depth(0.5f);
  std::vector<In> verts;
  for (const auto& p : tris) verts.push_back({p});
  MeshView<In> mesh;
  mesh.vertices = verts;
  DrawState st;
  st.depth.test = true;
  st.depth.func = CompareFunc::Always;
  st.raster.depth_clamp = clamp;
  st.viewport.width = 16;
  st.viewport.height = 16;
  st.viewport.near = n;
  st.viewport.far = f;
  Pipeline p = make_pipeline();
  const DrawStats s = p.draw(fb, st, mesh, PassVS{}, NoColorFS{});
  if (stats) *stats = s;
  return fb;
}
}  // namespace

TEST(DepthClamp, InFrontOfNearAndBeyondFar) {
  const std::vector<glm::vec4> near_tri = {{-1, -1, -2, 1}, {3, -1, -2, 1}, {-1, 3, -2, 1}};
  const std::vector<glm::vec4> far_tri = {{-1, -1, 1.5f, 1}, {3, -1, 3, 1}, {-1, 3, 1.5f, 1}};
  // Without clamp both are clipped away entirely.
  for (const auto& t : {near_tri, far_tri}) {
    DrawStats s;
    const Framebuffer fb = draw_depth(t, false, 0.25f, 0.75f, &s);
    EXPECT_EQ(s.fragments, 0u);
    for (float d : fb.depth_data()) ASSERT_EQ(d, 0.5f);
  }
  // With clamp they cover the whole viewport at the clamped depth.
  const Framebuffer n = draw_depth(near_tri, true, 0.25f, 0.75f);
  for (float d : n.depth_data()) ASSERT_EQ(d, 0.25f);
  const Framebuffer f = draw_depth(far_tri, true, 0.25f, 0.75f);
  for (float d : f.depth_data()) ASSERT_EQ(d, 0.75f);
  // A reversed depth range clamps to [min, max] just the same.
  const Framebuffer r = draw_depth(near_tri, true, 0.75f, 0.25f);
  for (float d : r.depth_data()) ASSERT_EQ(d, 0.75f);  // z_ndc -2 maps toward n = 0.75
}

// A triangle spanning z_ndc = 3 x (from -3 to 9): its full footprint is drawn, depth is
// n + (f - n) (z + 1) / 2 where that is inside [n, f] and clamped outside.
TEST(DepthClamp, StraddlingTriangleClampsPerFragment) {
  const std::vector<glm::vec4> tri = {{-1, -1, -3, 1}, {3, -1, 9, 1}, {-1, 3, -3, 1}};
  const Framebuffer fb = draw_depth(tri, true, 0.25f, 0.75f);
  bool saw_lo = false, saw_hi = false, saw_mid = false;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      const double xn = (x + 0.5) / 8.0 - 1.0;
      const double want = std::clamp(0.25 + 0.5 * (3.0 * xn + 1.0) / 2.0, 0.25, 0.75);
      const float d = fb.depth(x, y);
      EXPECT_NEAR(d, want, 1e-5) << x << "," << y;
      saw_lo = saw_lo || d == 0.25f;
      saw_hi = saw_hi || d == 0.75f;
      saw_mid = saw_mid || (d > 0.26f && d < 0.74f);
    }
  EXPECT_TRUE(saw_lo && saw_hi && saw_mid);
  // Without clamp only the slab -1 <= 3 x <= 1 is drawn; the rest keeps the cleared 0.5.
  // Depth is interpolated over the snapped clipped triangle: its near/far vertices move by
  // up to 1/512 px, and depth changes by 0.09375 per px here, so allow 1/256 px of slope.
  const Framebuffer nc = draw_depth(tri, false, 0.25f, 0.75f);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      const double zn = 3.0 * ((x + 0.5) / 8.0 - 1.0);
      if (zn < -1.01 || zn > 1.01) {
        EXPECT_EQ(nc.depth(x, y), 0.5f) << x << "," << y;
      } else if (zn > -0.99 && zn < 0.99) {
        EXPECT_NEAR(nc.depth(x, y), 0.25 + 0.5 * (zn + 1.0) / 2.0, 0.09375 / 256.0) << x << "," << y;
      }
    }
}

// Under depth clamp a triangle crossing the near plane is not cut: it covers exactly the
// pixels of the same triangle with every z inside the range.
TEST(DepthClamp, NearCrossingKeepsFootprint) {
  const Viewport vp = viewport(16, 16);
  RasterState rs;
  rs.depth_clamp = true;
  const Tri crossing = {glm::vec4(-0.7f, -0.6f, -2.5f, 1), glm::vec4(0.8f, -0.4f, -2.0f, 1), glm::vec4(0.1f, 0.9f, 0.3f, 1)};
  Tri flat = crossing;
  for (auto& p : flat) p.z = 0.0f;
  const PixelSet clamped = raster(crossing, vp, rs);
  EXPECT_EQ(clamped, raster(flat, vp));
  EXPECT_LT(raster(crossing, vp).size(), clamped.size());  // without clamp part is cut away
  // w <= 0 is still clipped under depth clamp.
  EXPECT_TRUE(raster({glm::vec4(0, 0, 0, -1), glm::vec4(0.5f, 0, 0, -1), glm::vec4(0, 0.5f, 0, -1)}, vp, rs).empty());
}

// ---------------------------------------------------------------------------------------
// Non-finite positions through Pipeline::draw: the primitive is dropped, nothing non-finite
// reaches a colour or depth buffer, and good primitives in the same draw are unaffected.
TEST(ClipNonFinite, DrawDropsPrimitiveAndBuffersStayFinite) {
  const glm::vec4 g0(-1, -1, 0, 1), g1(0, -1, 0, 1), g2(-1, 0, 0, 1);   // lower-left quarter
  const glm::vec4 n0(0, 0, 0, 1), n1(1, 0, 0, 1), n2(0, 1, 0, 1);       // upper-right quarter
  const glm::vec4 bad[] = {{kNaN, 1, 0, 1}, {1, 1, kNaN, 1}, {kInf, 1, 0, 1}, {1, 1, 0, kInf}, {1, 1, kInf, 1}};
  for (bool clamp : {false, true}) {
    for (const auto& b : bad) {
      SCOPED_TRACE(::testing::Message() << b.x << "," << b.y << "," << b.z << "," << b.w << (clamp ? " clamped" : ""));
      FramebufferDesc d;
      d.width = 16;
      d.height = 16;
      d.color[0] = ColorFormat::RGBA32F;
      Framebuffer fb(d);
      fb.clear_depth(1.0f);
      const std::vector<In> verts = {{g0}, {g1}, {g2}, {n0}, {n1}, {b}, {b}, {n0}, {n2}};
      MeshView<In> mesh;
      mesh.vertices = verts;
      DrawState st;
      st.depth.test = true;
      st.depth.func = CompareFunc::Always;
      st.raster.depth_clamp = clamp;
      Pipeline p = make_pipeline();
      const DrawStats s = p.draw(fb, st, mesh, PassVS{}, PositionFS{});
      EXPECT_EQ(s.primitives_rejected, 2u);
      EXPECT_EQ(s.values_sanitized, 0u);
      for (float v : fb.color(0).floats()) ASSERT_TRUE(std::isfinite(v));
      for (float v : fb.depth_data()) ASSERT_TRUE(std::isfinite(v));
      // The good triangle is drawn (depth 0.5), the upper-right quarter untouched.
      EXPECT_EQ(fb.depth(1, 1), 0.5f);
      EXPECT_EQ(fb.depth(12, 12), 1.0f);
      EXPECT_EQ(fb.color(0).load(12, 12), glm::vec4(0.0f));
    }
  }
}

// Lines and points with non-finite ends are dropped the same way.
TEST(ClipNonFinite, LinesAndPointsDropped) {
  const std::vector<In> verts = {{{-0.5f, 0.1f, 0, 1}}, {{kNaN, 0.1f, 0, 1}}, {{0.5f, 0.1f, 0, kInf}}, {{0.2f, 0.3f, 0, 1}}};
  for (Topology t : {Topology::Lines, Topology::Points}) {
    FramebufferDesc d;
    d.width = 16;
    d.height = 16;
    d.color[0] = ColorFormat::RGBA32F;
    Framebuffer fb(d);
    MeshView<In> mesh;
    mesh.vertices = verts;
    mesh.topology = t;
    Pipeline p = make_pipeline();
    const DrawStats s = p.draw(fb, DrawState{}, mesh, PassVS{}, PositionFS{});
    EXPECT_EQ(s.primitives_rejected, 2u) << to_string(t);
    for (float v : fb.color(0).floats()) ASSERT_TRUE(std::isfinite(v));
  }
}

// The eye-position vertex under depth clamp (clip (0, 0, d, 0)): the triangle through the
// eye is seen edge-on, so it covers no pixel; above all, nothing non-finite is produced
// and the draw terminates. The same for a line toward the homogeneous origin.
TEST(ClipNonFinite, EyeVertexUnderDepthClamp) {
  const Viewport vp = viewport(16, 16);
  RasterState rs;
  rs.depth_clamp = true;
  const Tri t = {glm::vec4(0, 0, -0.2f, 0), glm::vec4(0.5f, -0.5f, 0, 1), glm::vec4(-0.5f, -0.25f, 0, 1)};
  const auto frags = rasterize_triangle(t, vp, rs);
  for (const auto& f : frags) EXPECT_TRUE(std::isfinite(f.depth));
  EXPECT_LE(frags.size(), 2u) << "an edge-on triangle covers (almost) nothing";

  FramebufferDesc d;
  d.width = 16;
  d.height = 16;
  d.color[0] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  const std::vector<In> verts = {{t[0]}, {t[1]}, {t[2]}};
  MeshView<In> mesh;
  mesh.vertices = verts;
  DrawState st;
  st.raster.depth_clamp = true;
  Pipeline p = make_pipeline();
  p.draw(fb, st, mesh, PassVS{}, PositionFS{});
  mesh.topology = Topology::LineStrip;
  p.draw(fb, st, mesh, PassVS{}, PositionFS{});
  const std::vector<In> origin_line = {{{0.5f, 0.25f, 0, 1}}, {{0, 0, 0, 0}}};
  MeshView<In> lm;
  lm.vertices = origin_line;
  lm.topology = Topology::Lines;
  const DrawStats s = p.draw(fb, DrawState{}, lm, PassVS{}, PositionFS{});
  EXPECT_LE(s.fragments, 1u) << "the line projects to a single point";
  for (float v : fb.color(0).floats()) ASSERT_TRUE(std::isfinite(v));
}

// Found by tests/fuzz/fuzz_draw (bench/FUZZ.md): a line from a vertex far behind the eye
// (w = -2e30) to an ordinary one. Its near end clips to t0 = 1.0f, and the draw evaluates that
// end as a + t0 (b - a) (lerp_varyings), whose w rounds to 0 (b.w - a.w loses b.w's 1.5), while
// clip_line checked b.w itself: the divide by w = 0 gave NaN window coordinates, snapped to an
// integer (undefined behaviour, reported by UBSan). Every end the draw will use must have
// w >= kMinW, computed as the draw computes it.
TEST(ClipNonFinite, LineEndAtTOneFromAVertexAtHugeNegativeW) {
  struct P { glm::vec4 position; };
  const P a{{-0x1p-3f, -0x1.7p+2f, 0x1p-4f, -0x1.93e594p+99f}};
  const P b{{-0x1.308bf2p-110f, 0x1.b24652p-49f, -0x1p-1f, 0x1.8p+0f}};
  const Viewport vp{11, -30, 13, 3};
  const ClipConfig cfg = make_clip_config(vp, false);
  float t0, t1;
  if (!clip_line(a.position, b.position, cfg, t0, t1)) SUCCEED() << "rejected";
  else {
    // The ends exactly as emit_line (pipeline/draw.h) forms them.
    const P e0 = t0 > 0.0f ? lerp_varyings(a, b, t0) : a;
    const P e1 = t1 < 1.0f ? lerp_varyings(a, b, t1) : b;
    EXPECT_GE(e0.position.w, kMinW) << "t0 = " << t0;
    EXPECT_GE(e1.position.w, kMinW) << "t1 = " << t1;
    for (const P& e : {e0, e1}) {
      const WindowVertex w = to_window(e.position, vp);
      EXPECT_TRUE(std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.z));
    }
  }
  // And through the draw: the buffers stay finite (under UBSan, no report).
  Framebuffer fb(17, 13);
  Pipeline p({.threads = 1});
  struct PassVS { P operator()(const P& v) const { return v; } };
  struct NoFS { void operator()(const P&, const FragCoord&) const {} };
  const std::vector<P> verts = {a, b};
  MeshView<P> mesh;
  mesh.vertices = verts;
  mesh.topology = Topology::Lines;
  DrawState st;
  st.viewport = vp;
  st.depth.test = true;
  st.depth.func = CompareFunc::Always;
  fb.clear_depth(1.0f);
  p.draw(fb, st, mesh, PassVS{}, NoFS{});
  for (float z : fb.depth_data()) ASSERT_TRUE(std::isfinite(z));
}

// Found by tests/fuzz/fuzz_draw (bench/FUZZ.md): a line between vertices at x = -2.4e33 and
// x = 1.5e21 (w ~ 1), clipped to the guard band in float t, keeps an end whose window x is
// ~2e24 px (t's rounding times 1e33), far past the guard band; snapping it to 8 sub-pixel bits
// overflowed int64 (undefined behaviour, reported by UBSan). setup_line refuses ends outside
// the range it can snap (and NaN) instead.
TEST(ClipNonFinite, LineSetupRefusesEndsPastTheSnapRange) {
  const Rect rect{0, 0, 17, 13};
  LineSetup l;
  const WindowVertex inside{5.0, 6.0, 0.5f, 1.0f};
  EXPECT_TRUE(setup_line(inside, WindowVertex{9.0, 2.0, 0.5f, 1.0f}, rect, l));
  for (double far : {2.20904e24, -2.20904e24, 1e300, static_cast<double>(std::numeric_limits<float>::quiet_NaN())}) {
    EXPECT_FALSE(setup_line(inside, WindowVertex{far, 6.0, 0.5f, 1.0f}, rect, l)) << far;
    EXPECT_FALSE(setup_line(WindowVertex{3.0, far, 0.5f, 1.0f}, inside, rect, l)) << far;
  }
}

// Found by tests/fuzz/fuzz_draw (bench/FUZZ.md): a fan with vertices at x ~ 1e33 (w = 1) is
// clipped to the guard band in float, whose rounding at that magnitude leaves window x ~ 1e20
// px; signed_area2 snapped it with int64 overflow (undefined behaviour, reported by UBSan).
// snap saturates instead: far past the guard band (2^18 px) a coordinate is clamped there, so
// the edge-function products stay inside int64 (pipeline/raster.h's precision argument).
TEST(ClipNonFinite, SnapSaturatesFarPastTheGuardBand) {
  EXPECT_EQ(snap(5.5), 5 * 256 + 128);
  EXPECT_EQ(snap(7.56317e20), std::int64_t{1} << 26);
  EXPECT_EQ(snap(-7.56317e20), -(std::int64_t{1} << 26));
  EXPECT_EQ(snap(1e300), std::int64_t{1} << 26);
  EXPECT_EQ(snap(static_cast<double>(std::numeric_limits<float>::quiet_NaN())), 0);
  const WindowVertex w[3] = {{-7.56317e20, 3.0, 0.5f, 1.0f}, {10.0, 2.0, 0.5f, 1.0f}, {4.0, 9.0, 0.5f, 1.0f}};
  EXPECT_NE(signed_area2(w), 0);
}

// glClipControl's depth mode (Viewport::clip_depth). Under ZeroToOne window depth is z / w
// itself (the depth range transform without "+ 1"), the near-side z plane is z >= 0, and a
// reversed projection's depth near / d is the correctly rounded float of near / d at every
// distance (shaders/camera_depth.h).
TEST(ClipControl, ZeroToOneWindowDepthIsZOverW) {
  Viewport gl;
  gl.width = gl.height = 8;
  Viewport zo = gl;
  zo.clip_depth = ClipDepth::ZeroToOne;
  EXPECT_EQ(to_window({0.0f, 0.0f, 0.25f, 0.5f}, gl).z, 0.75f);
  EXPECT_EQ(to_window({0.0f, 0.0f, 0.25f, 0.5f}, zo).z, 0.5f);
  // The reversed projection's depth: clip z = near, w = d.
  const float near = 0.05f;
  for (float d : {0.05f, 1.0f, 3.7f, 1500.0f, 1e5f, 1e7f}) {
    const float want = static_cast<float>(static_cast<double>(near) / static_cast<double>(d));
    EXPECT_EQ(to_window({0.0f, 0.0f, near, d}, zo).z, want) << d;
    EXPECT_GT(to_window({0.0f, 0.0f, near, d}, zo).z, 0.0f) << d;
  }
  // Adjacent distances 1500 and 1500 + 1e-3 stay apart (under OpenGL's default the step there
  // is d^2 / near 2^-24, 2.7 units).
  EXPECT_LT(to_window({0.0f, 0.0f, near, 1500.001f}, zo).z, to_window({0.0f, 0.0f, near, 1500.0f}, zo).z);
}

TEST(ClipControl, ZeroToOneClipsAtZEqualsZero) {
  Viewport zo;
  zo.width = zo.height = 8;
  zo.clip_depth = ClipDepth::ZeroToOne;
  const ClipConfig c0 = make_clip_config(zo, false), cgl = make_clip_config([] {
    Viewport v;
    v.width = v.height = 8;
    return v;
  }(), false);
  EXPECT_NE(outcode({0.0f, 0.0f, -0.1f, 1.0f}, c0), 0u);
  EXPECT_EQ(outcode({0.0f, 0.0f, -0.1f, 1.0f}, cgl), 0u);
  EXPECT_EQ(outcode({0.0f, 0.0f, 0.0f, 1.0f}, c0), 0u) << "z = 0 (a point at infinity of a reversed projection) is inside";
  EXPECT_EQ(outcode({0.0f, 0.0f, 1.0f, 1.0f}, c0), 0u);
  EXPECT_NE(outcode({0.0f, 0.0f, 1.1f, 1.0f}, c0), 0u);
  EXPECT_EQ(outcode({0.0f, 0.0f, -0.1f, 1.0f}, make_clip_config(zo, true)), 0u) << "depth clamp turns the z planes off";
  // A triangle from z = -0.5 to 0.5 across the viewport: ZeroToOne keeps only the half with
  // z >= 0 (its fragments' depths are >= 0), OpenGL's default all of it.
  const Tri t = {glm::vec4(-1.0f, -1.0f, -0.5f, 1.0f), glm::vec4(1.0f, -1.0f, 0.5f, 1.0f), glm::vec4(1.0f, 1.0f, 0.5f, 1.0f)};
  Viewport gl;
  gl.width = gl.height = 8;
  const std::vector<RasterFragment> a = rasterize_triangle(t, zo), b = rasterize_triangle(t, gl);
  EXPECT_GT(a.size(), 0u);
  EXPECT_LT(a.size(), b.size());
  for (const RasterFragment& f : a) EXPECT_GE(f.depth, -1e-6f) << f.x << "," << f.y;
}
