// Triangle rasterization through Pipeline::draw: exact coverage and the top-left rule, culling,
// interpolation (smooth, flat, noperspective), polygon offset, scissor, viewport, derivatives, records.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/draw.h"

using namespace penumbra;

namespace {

// ---------------------------------------------------------------------------------------
// Shaders and helpers. Window coordinates are GL's: origin bottom-left, y up, centres +0.5.

struct V { glm::vec4 position; };
struct PosVS { V operator()(const glm::vec4& p) const { V v; v.position = p; return v; } };
struct IdVS { template <class T> T operator()(const T& v) const { return v; } };
struct OneFS { glm::vec4 operator()(const V&, const FragCoord&) const { return glm::vec4(1.0f); } };
struct NoColorFS { void operator()(const V&, const FragCoord&) const {} };

Pipeline make_pipeline(int threads) {
  PipelineOptions o;
  o.threads = threads;
  return Pipeline(o);
}

// Window position in pixels -> clip position for viewport `vp`, scaled by w (GL 4.6 §13.8
// inverted: x_w = vp.x + (x_ndc + 1) * vp.width / 2).
glm::vec4 clip_of(double x, double y, const Viewport& vp, double w = 1.0, double z_ndc = 0.0) {
  const double xn = (x - vp.x) * 2.0 / vp.width - 1.0, yn = (y - vp.y) * 2.0 / vp.height - 1.0;
  return glm::vec4(static_cast<float>(xn * w), static_cast<float>(yn * w), static_cast<float>(z_ndc * w),
                   static_cast<float>(w));
}
Viewport full(int W, int H) {
  Viewport vp;
  vp.width = W;
  vp.height = H;
  return vp;
}

// Pixel-centre coordinates of pixel (x, y).
inline double cx(int x) { return x + 0.5; }

using Image = std::vector<int>;

// Count of fragments per pixel via the stencil buffer (StencilOp::Incr on pass, both faces).
Image stencil_counts(int W, int H, const std::vector<glm::vec4>& clip, Topology topo, const RasterState& rs = {},
                     int threads = 2, const Viewport& vp = {}) {
  FramebufferDesc d;
  d.width = W;
  d.height = H;
  d.color[0] = std::nullopt;
  d.depth = false;
  d.stencil = true;
  Framebuffer fb(d);
  DrawState st;
  st.raster = rs;
  st.viewport = vp;
  st.stencil.test = true;
  for (StencilFaceState* f : {&st.stencil.front, &st.stencil.back}) {
    f->func = CompareFunc::Always;
    f->dppass = StencilOp::Incr;
  }
  Pipeline p = make_pipeline(threads);
  MeshView<glm::vec4> m;
  m.vertices = clip;
  m.topology = topo;
  p.draw(fb, st, m, PosVS{}, NoColorFS{});
  Image out(static_cast<std::size_t>(W) * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) out[static_cast<std::size_t>(y) * W + x] = fb.stencil(x, y);
  return out;
}

// Count of fragments per pixel via additive blending (One, One) of 1.0 into an R32F target.
Image blend_counts(int W, int H, const std::vector<glm::vec4>& clip, Topology topo, const RasterState& rs = {},
                   int threads = 2, const Viewport& vp = {}) {
  FramebufferDesc d;
  d.width = W;
  d.height = H;
  d.color[0] = ColorFormat::R32F;
  d.depth = false;
  d.stencil = false;
  Framebuffer fb(d);
  DrawState st;
  st.raster = rs;
  st.viewport = vp;
  BlendState& b = st.blend[0];
  b.enable = true;
  b.src_rgb = b.dst_rgb = b.src_alpha = b.dst_alpha = BlendFactor::One;
  Pipeline p = make_pipeline(threads);
  MeshView<glm::vec4> m;
  m.vertices = clip;
  m.topology = topo;
  p.draw(fb, st, m, PosVS{}, OneFS{});
  Image out(static_cast<std::size_t>(W) * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float v = fb.color(0).load(x, y).r;
      out[static_cast<std::size_t>(y) * W + x] = static_cast<int>(v);
      if (static_cast<float>(static_cast<int>(v)) != v) out[static_cast<std::size_t>(y) * W + x] = -1000;
    }
  return out;
}

Image predicate_image(int W, int H, const std::function<bool(double, double)>& inside) {
  Image out(static_cast<std::size_t>(W) * H, 0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) out[static_cast<std::size_t>(y) * W + x] = inside(cx(x), cx(y)) ? 1 : 0;
  return out;
}

::testing::AssertionResult same_image(const Image& got, const Image& want, int W) {
  if (got.size() != want.size()) return ::testing::AssertionFailure() << "size mismatch";
  std::ostringstream os;
  int bad = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (got[i] == want[i]) continue;
    if (bad < 12)
      os << " (" << static_cast<int>(i % W) << "," << static_cast<int>(i / W) << "): got " << got[i] << " want "
         << want[i] << ";";
    ++bad;
  }
  if (bad == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << bad << " pixels differ:" << os.str();
}

int total(const Image& im) {
  int s = 0;
  for (int v : im) s += v;
  return s;
}

// --- The documented coverage rule written independently, for the union shapes. Points are in
// 8-bit fixed point (1/256 px). For a counter-clockwise (y-up) convex polygon the inward normal of
// edge p->q is n = (-(q.y - p.y), q.x - p.x). A point exactly on an edge is inside when the edge is
// a left edge (n.x > 0: the interior lies toward +x) or a top edge (n.x == 0, n.y < 0: horizontal
// with the interior below in y-up terms); this is the comment in raster.cpp setup_triangle.
struct Fx { std::int64_t x, y; };
Fx fx_of(double x, double y) {
  return Fx{static_cast<std::int64_t>(std::floor(x * 256.0 + 0.5)), static_cast<std::int64_t>(std::floor(y * 256.0 + 0.5))};
}

std::int64_t cross(Fx o, Fx a, Fx b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

bool convex_ccw(const std::vector<Fx>& poly) {
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i)
    if (cross(poly[i], poly[(i + 1) % n], poly[(i + 2) % n]) <= 0) return false;
  return true;
}

Image expected_convex(int W, int H, const std::vector<Fx>& poly) {
  Image out(static_cast<std::size_t>(W) * H, 0);
  const std::size_t n = poly.size();
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const Fx P{static_cast<std::int64_t>(x) * 256 + 128, static_cast<std::int64_t>(y) * 256 + 128};
      bool in = true;
      for (std::size_t i = 0; i < n && in; ++i) {
        const Fx p = poly[i], q = poly[(i + 1) % n];
        const std::int64_t nx = -(q.y - p.y), ny = q.x - p.x;
        const std::int64_t d = nx * (P.x - p.x) + ny * (P.y - p.y);
        const bool top_left = nx > 0 || (nx == 0 && ny < 0);
        in = d > 0 || (d == 0 && top_left);
      }
      out[static_cast<std::size_t>(y) * W + x] = in ? 1 : 0;
    }
  return out;
}

glm::vec4 clip_fx(Fx p, int W, int H) { return clip_of(static_cast<double>(p.x) / 256.0, static_cast<double>(p.y) / 256.0, full(W, H)); }

void push_tri(std::vector<glm::vec4>& out, Fx a, Fx b, Fx c, int W, int H) {
  out.push_back(clip_fx(a, W, H));
  out.push_back(clip_fx(b, W, H));
  out.push_back(clip_fx(c, W, H));
}

// Portable uniform [0, 1) from the raw engine output (distributions are implementation-defined).
double uni(std::mt19937& g) { return static_cast<double>(g()) / 4294967296.0; }

// Checks both counting mechanisms against the expected image.
void expect_counts(int W, int H, const std::vector<glm::vec4>& clip, Topology topo, const Image& want,
                   const RasterState& rs = {}) {
  EXPECT_TRUE(same_image(stencil_counts(W, H, clip, topo, rs), want, W)) << "stencil Incr count";
  EXPECT_TRUE(same_image(blend_counts(W, H, clip, topo, rs), want, W)) << "additive R32F count";
}

// A fan of triangles (C, P_i, P_i+1) closing on itself; the union is the convex polygon P.
std::vector<glm::vec4> fan_triangles(Fx c, const std::vector<Fx>& outer, int W, int H, bool mix_windings) {
  std::vector<glm::vec4> v;
  for (std::size_t i = 0; i < outer.size(); ++i) {
    const Fx a = outer[i], b = outer[(i + 1) % outer.size()];
    if (mix_windings && (i % 3 == 1)) push_tri(v, c, b, a, W, H);
    else push_tri(v, c, a, b, W, H);
  }
  return v;
}

std::vector<Fx> circle_outer(Fx c, double radius_px, int n, double phase) {
  std::vector<Fx> outer;
  for (int i = 0; i < n; ++i) {
    const double t = phase + 2.0 * 3.14159265358979323846 * i / n;
    outer.push_back(fx_of(static_cast<double>(c.x) / 256.0 + radius_px * std::cos(t),
                          static_cast<double>(c.y) / 256.0 + radius_px * std::sin(t)));
  }
  return outer;
}

}  // namespace

// =======================================================================================
// Watertightness (design contract 2): a closed mesh covers each pixel centre exactly once.

TEST(RasterCoverage, LatticeFanAroundPixelCentreCoversOnce) {
  // Every vertex at a pixel centre: the centre vertex, the spokes along 0/45/90 degrees and the
  // outer edges all pass through pixel centres, the hardest case for the tie rule.
  constexpr int W = 128, H = 96;
  const Fx c = fx_of(60.5, 50.5);
  const int off[8][2] = {{20, 0}, {14, 14}, {0, 20}, {-14, 14}, {-20, 0}, {-14, -14}, {0, -20}, {14, -14}};
  std::vector<Fx> outer;
  for (const auto& o : off) outer.push_back(Fx{c.x + o[0] * 256, c.y + o[1] * 256});
  ASSERT_TRUE(convex_ccw(outer));
  const Image want = expected_convex(W, H, outer);
  expect_counts(W, H, fan_triangles(c, outer, W, H, false), Topology::Triangles, want);
  EXPECT_EQ(want[static_cast<std::size_t>(50) * W + 60], 1);  // the shared centre vertex itself
}

TEST(RasterCoverage, Lattice16FanCrossingTilesCoversOnce) {
  // A 16-gon of lattice points around a pixel centre next to the 64x64 tile corner.
  constexpr int W = 128, H = 128;
  const Fx c = fx_of(63.5, 64.5);
  const int q[4][2] = {{10, 0}, {9, 4}, {7, 7}, {4, 9}};
  std::vector<Fx> outer;
  for (int quad = 0; quad < 4; ++quad)
    for (const auto& o : q) {
      int dx = o[0], dy = o[1];
      for (int r = 0; r < quad; ++r) { const int t = dx; dx = -dy; dy = t; }  // rotate by 90 degrees
      outer.push_back(Fx{c.x + 2 * dx * 256, c.y + 2 * dy * 256});
    }
  ASSERT_TRUE(convex_ccw(outer));
  expect_counts(W, H, fan_triangles(c, outer, W, H, false), Topology::Triangles, expected_convex(W, H, outer));
}

TEST(RasterCoverage, FanAroundPixelCentreCoversOnce) {
  constexpr int W = 128, H = 96;
  for (int n : {7, 9, 16, 33, 64}) {
    SCOPED_TRACE(n);
    const Fx c = fx_of(64.5, 47.5);
    const std::vector<Fx> outer = circle_outer(c, 30.0 + n * 0.1, n, 0.1 * n);
    ASSERT_TRUE(convex_ccw(outer));
    expect_counts(W, H, fan_triangles(c, outer, W, H, false), Topology::Triangles, expected_convex(W, H, outer));
  }
}

TEST(RasterCoverage, FanAroundSubPixelCentreCoversOnce) {
  constexpr int W = 128, H = 96;
  std::mt19937 g(1234);
  for (int n : {7, 8, 13, 24, 64}) {
    SCOPED_TRACE(n);
    const Fx c = fx_of(40.0 + 50.0 * uni(g), 30.0 + 30.0 * uni(g));
    const std::vector<Fx> outer = circle_outer(c, 20.0 + 10.0 * uni(g), n, uni(g) * 6.0);
    ASSERT_TRUE(convex_ccw(outer));
    expect_counts(W, H, fan_triangles(c, outer, W, H, false), Topology::Triangles, expected_convex(W, H, outer));
  }
}

TEST(RasterCoverage, FanMixedWindingsAndFanTopology) {
  // Winding does not change coverage (cull off), and Topology::TriangleFan (GL 4.6 §10.1.9)
  // gives the same union as the explicit triangle list.
  constexpr int W = 96, H = 96;
  const Fx c = fx_of(47.5, 48.5);
  const std::vector<Fx> outer = circle_outer(c, 35.0, 20, 0.3);
  ASSERT_TRUE(convex_ccw(outer));
  const Image want = expected_convex(W, H, outer);
  expect_counts(W, H, fan_triangles(c, outer, W, H, true), Topology::Triangles, want);
  std::vector<glm::vec4> fan = {clip_fx(c, W, H)};
  for (const Fx& p : outer) fan.push_back(clip_fx(p, W, H));
  fan.push_back(clip_fx(outer[0], W, H));
  expect_counts(W, H, fan, Topology::TriangleFan, want);
}

TEST(RasterCoverage, JitteredGridSquareCoversOnce) {
  // 16x16 quads over [10.5, 90.5]^2 (crossing the tile boundary at 64); interior vertices jittered
  // by up to 0.2 cell (keeps every quad convex), boundary vertices slide along the boundary only,
  // so the union is exactly the square. Diagonals and windings are random.
  constexpr int W = 100, H = 100, N = 16;
  const double L = 10.5, cell = 5.0;
  std::mt19937 g(777);
  Fx grid[N + 1][N + 1];
  for (int j = 0; j <= N; ++j)
    for (int i = 0; i <= N; ++i) {
      double x = L + i * cell, y = L + j * cell;
      if (i != 0 && i != N) x += (uni(g) - 0.5) * 0.4 * cell;
      if (j != 0 && j != N) y += (uni(g) - 0.5) * 0.4 * cell;
      grid[j][i] = fx_of(x, y);
    }
  std::vector<glm::vec4> clip;
  std::int64_t area = 0;
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) {
      const Fx a = grid[j][i], b = grid[j][i + 1], c = grid[j + 1][i + 1], d = grid[j + 1][i];
      std::array<std::array<Fx, 3>, 2> tris = g() & 1 ? std::array<std::array<Fx, 3>, 2>{{{a, b, c}, {a, c, d}}}
                                                      : std::array<std::array<Fx, 3>, 2>{{{a, b, d}, {b, c, d}}};
      for (auto& t : tris) {
        ASSERT_GT(cross(t[0], t[1], t[2]), 0) << "generator produced a folded triangle";
        area += cross(t[0], t[1], t[2]);
        if (g() & 1) std::swap(t[1], t[2]);
        push_tri(clip, t[0], t[1], t[2], W, H);
      }
    }
  const std::vector<Fx> square = {fx_of(L, L), fx_of(L + N * cell, L), fx_of(L + N * cell, L + N * cell), fx_of(L, L + N * cell)};
  ASSERT_EQ(area, cross(square[0], square[1], square[2]) * 2) << "triangles must tile the square exactly";
  const Image want = expected_convex(W, H, square);
  // Left and top boundary centres in, right and bottom out: x 10..89, y 11..90.
  EXPECT_EQ(total(want), 80 * 80);
  EXPECT_EQ(want[static_cast<std::size_t>(90) * W + 10], 1);
  EXPECT_EQ(want[static_cast<std::size_t>(10) * W + 10], 0);
  expect_counts(W, H, clip, Topology::Triangles, want);
}

TEST(RasterCoverage, LatticeMeshWithVerticesOnPixelCentres) {
  // A regular 2 px grid whose vertices are all pixel centres, with both diagonal directions:
  // every edge and vertex passes through centres.
  constexpr int W = 64, H = 48, N = 12;
  std::vector<glm::vec4> clip;
  auto P = [](int i, int j) { return fx_of(5.5 + 2 * i, 3.5 + 3 * j); };
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) {
      const Fx a = P(i, j), b = P(i + 1, j), c = P(i + 1, j + 1), d = P(i, j + 1);
      if ((i + j) % 2) { push_tri(clip, a, b, c, W, H); push_tri(clip, a, c, d, W, H); }
      else { push_tri(clip, a, b, d, W, H); push_tri(clip, b, c, d, W, H); }
    }
  const std::vector<Fx> rect = {P(0, 0), P(N, 0), P(N, N), P(0, N)};
  const Image want = expected_convex(W, H, rect);
  EXPECT_EQ(total(want), 24 * 36);  // x 5..28, y 4..39
  expect_counts(W, H, clip, Topology::Triangles, want);
}

// =======================================================================================
// The top-left rule on lone triangles with vertices on pixel centres (raster.cpp
// setup_triangle): centres on a left or top edge are covered, on a right or bottom edge not.

TEST(RasterTopLeft, LowerLeftTriangleKeepsLeftEdgeOnly) {
  // A(2.5,2.5) B(10.5,2.5) C(2.5,10.5): AB is a bottom edge (interior above), BC a right edge
  // (dy > 0), CA a left edge. Covered: x >= 2.5, y > 2.5, x + y < 13.
  constexpr int W = 16, H = 16;
  const Viewport vp = full(W, H);
  const std::vector<glm::vec4> t = {clip_of(2.5, 2.5, vp), clip_of(10.5, 2.5, vp), clip_of(2.5, 10.5, vp)};
  const Image want = predicate_image(W, H, [](double x, double y) { return x >= 2.5 && y > 2.5 && x + y < 13.0; });
  EXPECT_EQ(total(want), 7 + 21);  // 7 centres on the left edge, 21 strictly inside
  expect_counts(W, H, t, Topology::Triangles, want);
}

TEST(RasterTopLeft, UpperRightTriangleKeepsTopAndLeftEdges) {
  // A(10.5,2.5) B(10.5,10.5) C(2.5,10.5): AB is a right edge, BC a top edge (horizontal,
  // interior below), CA (going down-right) a left edge. Covered: x < 10.5, y <= 10.5, x + y >= 13.
  constexpr int W = 16, H = 16;
  const Viewport vp = full(W, H);
  const std::vector<glm::vec4> t = {clip_of(10.5, 2.5, vp), clip_of(10.5, 10.5, vp), clip_of(2.5, 10.5, vp)};
  const Image want = predicate_image(W, H, [](double x, double y) { return x < 10.5 && y <= 10.5 && x + y >= 13.0; });
  EXPECT_EQ(want[static_cast<std::size_t>(10) * W + 2], 1);  // vertex C: top and left edge meet
  EXPECT_EQ(want[static_cast<std::size_t>(10) * W + 10], 0);  // vertex B: on the right edge
  expect_counts(W, H, t, Topology::Triangles, want);
}

TEST(RasterTopLeft, SquareSplitAlongDiagonalCoversEachCentreOnce) {
  constexpr int W = 16, H = 16;
  const Viewport vp = full(W, H);
  const std::vector<glm::vec4> t = {clip_of(2.5, 2.5, vp),  clip_of(10.5, 2.5, vp),  clip_of(2.5, 10.5, vp),
                                    clip_of(10.5, 2.5, vp), clip_of(10.5, 10.5, vp), clip_of(2.5, 10.5, vp)};
  const Image want = predicate_image(W, H, [](double x, double y) { return x >= 2.5 && x < 10.5 && y > 2.5 && y <= 10.5; });
  EXPECT_EQ(total(want), 64);
  expect_counts(W, H, t, Topology::Triangles, want);
}

TEST(RasterTopLeft, ClockwiseInputCoversTheSameCentres) {
  // Setup reorients; the rule depends on the triangle, not on the order its vertices came in.
  constexpr int W = 16, H = 16;
  const Viewport vp = full(W, H);
  const std::vector<glm::vec4> ccw = {clip_of(10.5, 2.5, vp), clip_of(10.5, 10.5, vp), clip_of(2.5, 10.5, vp)};
  const std::vector<glm::vec4> cw = {clip_of(10.5, 2.5, vp), clip_of(2.5, 10.5, vp), clip_of(10.5, 10.5, vp)};
  const Image want = predicate_image(W, H, [](double x, double y) { return x < 10.5 && y <= 10.5 && x + y >= 13.0; });
  expect_counts(W, H, cw, Topology::Triangles, want);
  EXPECT_TRUE(same_image(stencil_counts(W, H, cw, Topology::Triangles), stencil_counts(W, H, ccw, Topology::Triangles), W));
}

TEST(RasterTopLeft, SlopedSharedEdgeGoesToTheTriangleWithTheLeftEdge) {
  // Edge A(1.5,1.5)-B(13.5,7.5) of slope 1/2 passes through centres (3.5,2.5), (5.5,3.5), ...
  // Upper triangle A B C(1.5,13.5): A->B has dy > 0 (a right edge), centres on it excluded.
  // Lower triangle A D(13.5,1.5) B: B->A has dy < 0 (a left edge), centres on it included.
  constexpr int W = 16, H = 16;
  const Viewport vp = full(W, H);
  // cr(P) = 2 (y - 1.5) - (x - 1.5): > 0 above the line AB.
  auto above = [](double x, double y) { return 2.0 * (y - 1.5) - (x - 1.5); };
  const std::vector<glm::vec4> upper = {clip_of(1.5, 1.5, vp), clip_of(13.5, 7.5, vp), clip_of(1.5, 13.5, vp)};
  const Image want_upper = predicate_image(W, H, [&](double x, double y) {
    // B->C: (-12, 6), dy > 0: excluded; C->A: left edge, included (x >= 1.5).
    return above(x, y) > 0 && (x - 13.5) + 2.0 * (y - 7.5) < 0 && x >= 1.5;
  });
  const std::vector<glm::vec4> lower = {clip_of(1.5, 1.5, vp), clip_of(13.5, 1.5, vp), clip_of(13.5, 7.5, vp)};
  const Image want_lower = predicate_image(W, H, [&](double x, double y) {
    // A->D: bottom edge (y > 1.5); D->B: right edge (x < 13.5); B->A: left edge, included.
    return y > 1.5 && x < 13.5 && above(x, y) <= 0;
  });
  EXPECT_EQ(want_lower[static_cast<std::size_t>(2) * W + 3], 1);  // (3.5, 2.5) lies on AB
  EXPECT_EQ(want_upper[static_cast<std::size_t>(2) * W + 3], 0);
  expect_counts(W, H, upper, Topology::Triangles, want_upper);
  expect_counts(W, H, lower, Topology::Triangles, want_lower);
  std::vector<glm::vec4> both = upper;
  both.insert(both.end(), lower.begin(), lower.end());
  Image want_both(want_upper.size());
  for (std::size_t i = 0; i < want_both.size(); ++i) want_both[i] = want_upper[i] + want_lower[i];
  EXPECT_EQ(*std::max_element(want_both.begin(), want_both.end()), 1);
  expect_counts(W, H, both, Topology::Triangles, want_both);
}

TEST(RasterTopLeft, VertexOnPixelCentre) {
  // A tiny triangle with vertex A exactly on the centre (5.5, 5.5) and no other centre inside.
  // A is covered only when both of its edges are left or top edges.
  constexpr int W = 16, H = 16;
  const Viewport vp = full(W, H);
  struct Case { const char* name; double bx, by, cx2, cy2; bool covered; };
  const Case cases[] = {
      {"A leftmost (two left edges)", 5.875, 5.25, 5.875, 5.75, true},
      {"A rightmost (two right edges)", 5.125, 5.75, 5.125, 5.25, false},
      {"A on top (left + right edge)", 5.25, 5.125, 5.75, 5.125, false},
      {"A at the bottom (right + left edge)", 5.75, 5.875, 5.25, 5.875, false},
      {"A top-left corner (top + left edge)", 5.5, 5.125, 5.875, 5.5, true},
      {"A bottom-right corner (right + bottom)", 5.5, 5.875, 5.125, 5.5, false},
      {"A top-right corner (top + right edge)", 5.125, 5.5, 5.5, 5.125, false},
      {"A bottom-left corner (bottom + left)", 5.875, 5.5, 5.5, 5.875, false},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::vector<glm::vec4> t = {clip_of(5.5, 5.5, vp), clip_of(c.bx, c.by, vp), clip_of(c.cx2, c.cy2, vp)};
    Image want(static_cast<std::size_t>(W) * H, 0);
    want[static_cast<std::size_t>(5) * W + 5] = c.covered ? 1 : 0;
    expect_counts(W, H, t, Topology::Triangles, want);
  }
}

TEST(RasterTopLeft, SnapRoundsHalfUnitsUp) {
  // A vertical edge at x = 5.5 + 1/512 snaps to 5.5 + 1/256 (floor(x * 256 + 0.5)), so the
  // centre column x = 5.5 lies strictly left of it: inside a triangle to the left, outside one
  // to the right. Rounding the tie down would put the centre on the edge and flip both results.
  constexpr int W = 16, H = 16;
  const Viewport vp = full(W, H);
  const double e = 5.5 + 1.0 / 512.0;
  const std::vector<glm::vec4> left = {clip_of(e, 1.0, vp), clip_of(e, 12.0, vp), clip_of(0.0, 6.5, vp)};
  const std::vector<glm::vec4> right = {clip_of(e, 12.0, vp), clip_of(e, 1.0, vp), clip_of(11.0, 6.5, vp)};
  const Image l = stencil_counts(W, H, left, Topology::Triangles);
  const Image r = stencil_counts(W, H, right, Topology::Triangles);
  EXPECT_EQ(l[static_cast<std::size_t>(6) * W + 5], 1);  // right edge just beyond the centre
  EXPECT_EQ(r[static_cast<std::size_t>(6) * W + 5], 0);  // left edge just beyond the centre
  EXPECT_EQ(r[static_cast<std::size_t>(6) * W + 6], 1);
}

// =======================================================================================
// Tiny, needle and huge triangles.

TEST(RasterShapes, SubPixelTriangleCoveringOneCentre) {
  constexpr int W = 16, H = 16;
  const Viewport vp = full(W, H);
  const std::vector<glm::vec4> t = {clip_of(5.3, 5.3, vp), clip_of(5.8, 5.4, vp), clip_of(5.4, 5.9, vp)};
  Image want(static_cast<std::size_t>(W) * H, 0);
  want[static_cast<std::size_t>(5) * W + 5] = 1;
  expect_counts(W, H, t, Topology::Triangles, want);
}

TEST(RasterShapes, SubPixelTrianglesCoveringNoCentre) {
  constexpr int W = 16, H = 16;
  const Viewport vp = full(W, H);
  const std::vector<glm::vec4> t = {
      clip_of(5.6, 5.6, vp), clip_of(5.9, 5.6, vp), clip_of(5.6, 5.9, vp),   // inside one pixel, off-centre
      clip_of(4.9, 4.9, vp), clip_of(5.1, 4.9, vp), clip_of(4.9, 5.1, vp),   // around a pixel corner
      clip_of(8.1, 8.4, vp), clip_of(8.9, 8.45, vp), clip_of(8.2, 8.49, vp), // just below a centre row
  };
  const Image zero(static_cast<std::size_t>(W) * H, 0);
  expect_counts(W, H, t, Topology::Triangles, zero);
}

TEST(RasterShapes, HorizontalNeedleAcrossTiles) {
  // A(2, 7.375) B(120, 7.625) C(2, 7.625): only row 7 (centre y 7.5) can be inside; the lower
  // edge reaches y = 7.5 at x = 61, so centres x + 0.5 in [2.5, 60.5]: pixels 2..60.
  constexpr int W = 128, H = 16;
  const Viewport vp = full(W, H);
  const std::vector<glm::vec4> t = {clip_of(2.0, 7.375, vp), clip_of(120.0, 7.625, vp), clip_of(2.0, 7.625, vp)};
  const Image want = predicate_image(W, H, [](double x, double y) { return y == 7.5 && x < 61.0 && x > 2.0; });
  EXPECT_EQ(total(want), 59);
  expect_counts(W, H, t, Topology::Triangles, want);
  // 0.05 px tall, between two centre rows: nothing.
  const std::vector<glm::vec4> thin = {clip_of(2.0, 7.55, vp), clip_of(120.0, 7.6, vp), clip_of(2.0, 7.6, vp)};
  expect_counts(W, H, thin, Topology::Triangles, Image(static_cast<std::size_t>(W) * H, 0));
}

TEST(RasterShapes, VerticalNeedleAcrossTiles) {
  // x in [9.375, 9.625] over y in [1, 120]: column 9 from y 1.5 to where the slanted edge
  // A(9.375, 1)-B(9.625, 120) crosses x = 9.5, at y = 60.5. Counter-clockwise the triangle is
  // A, C, B, so the slanted edge runs B->A downward: a left edge (interior toward +x), and the
  // centre (9.5, 60.5) on it is covered: rows 1..60.
  constexpr int W = 16, H = 128;
  const Viewport vp = full(W, H);
  const std::vector<glm::vec4> t = {clip_of(9.375, 1.0, vp), clip_of(9.625, 120.0, vp), clip_of(9.625, 1.0, vp)};
  const Image want = predicate_image(W, H, [](double x, double y) { return x == 9.5 && y > 1.0 && y <= 60.5; });
  EXPECT_EQ(total(want), 60);
  expect_counts(W, H, t, Topology::Triangles, want);
}

TEST(RasterShapes, DiagonalNeedleMatchesExactEdgeTest) {
  // A long needle 0.3 px wide at a 3:1 slope; expected from the exact fixed-point rule.
  constexpr int W = 128, H = 64;
  const std::vector<Fx> tri = {fx_of(3.2, 4.1), fx_of(121.7, 44.3), fx_of(121.5, 44.6)};
  ASSERT_GT(cross(tri[0], tri[1], tri[2]), 0);
  const Image want = expected_convex(W, H, tri);
  EXPECT_GT(total(want), 10);
  std::vector<glm::vec4> clip;
  push_tri(clip, tri[0], tri[1], tri[2], W, H);
  expect_counts(W, H, clip, Topology::Triangles, want);
}

TEST(RasterShapes, HugeTriangleCoversViewportOnce) {
  // Vertices far beyond the guard band (clipped in homogeneous space, GL 4.6 §13.7), some with
  // w != 1: the viewport is covered exactly once.
  constexpr int W = 80, H = 72;
  const std::vector<glm::vec4> t = {{-5000.0f, -5000.0f, 0.0f, 1.0f}, {30000.0f, -1000.0f, 0.0f, 2.0f}, {-300.0f, 900.0f, 0.0f, 0.5f}};
  expect_counts(W, H, t, Topology::Triangles, Image(static_cast<std::size_t>(W) * H, 1));
}

TEST(RasterShapes, HugeQuadSharedDiagonalIsWatertightAfterClipping) {
  // Two huge triangles sharing a slanted diagonal through the viewport; all four vertices are
  // outside the guard band, so both are clipped and the diagonal must still be shared exactly.
  constexpr int W = 96, H = 80;
  // The diagonal a-c crosses x_ndc = 0 at y_ndc = 0.2.
  const glm::vec4 a{-2000.0f, -1999.7f, 0.0f, 1.0f}, b{2100.0f, -2000.0f, 0.0f, 1.0f};
  const glm::vec4 c{2000.0f, 2000.1f, 0.0f, 1.0f}, d{-2050.0f, 2000.0f, 0.0f, 1.0f};
  const glm::vec4 b2 = b * 3.0f, d2 = d * 0.25f;  // same points, other w
  const std::vector<glm::vec4> t = {a, b, c, a, c, d, a, b2, c, a, c, d2};
  expect_counts(W, H, t, Topology::Triangles, Image(static_cast<std::size_t>(W) * H, 2));
}

TEST(RasterShapes, GroundPlaneThroughNearPlaneIsWatertight) {
  // A ground quad y = -1 in view space, from behind the camera to far away, split along a
  // diagonal: clipped by the near plane (w crossing 0) and the guard band. Rows well below the
  // horizon are covered exactly once, rows above it not at all.
  constexpr int W = 64, H = 64;
  const float n = 0.1f, f = 100.0f;
  auto proj = [&](float x, float y, float z) {
    return glm::vec4(x, y, (-(f + n) * z - 2.0f * f * n) / (f - n), -z);  // 90 degree fov, aspect 1
  };
  const glm::vec4 p0 = proj(-50.0f, -1.0f, 20.0f), p1 = proj(50.0f, -1.0f, 20.0f);
  const glm::vec4 p2 = proj(50.0f, -1.0f, -90.0f), p3 = proj(-50.0f, -1.0f, -90.0f);
  const std::vector<glm::vec4> t = {p0, p1, p2, p0, p2, p3};
  const Image s = stencil_counts(W, H, t, Topology::Triangles);
  const Image b = blend_counts(W, H, t, Topology::Triangles);
  EXPECT_TRUE(same_image(s, b, W));
  // The far edge z = -90 projects to y_ndc = -1/90: window y = 32 * (1 - 1/90) ~ 31.64.
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int v = s[static_cast<std::size_t>(y) * W + x];
      if (y <= 30) ASSERT_EQ(v, 1) << x << "," << y;
      else if (y >= 32) ASSERT_EQ(v, 0) << x << "," << y;
      else ASSERT_LE(v, 1) << x << "," << y;
    }
}

// =======================================================================================
// Facing and culling (GL 4.6 §14.6.1): counter-clockwise in y-up window space is front for CCW.

TEST(RasterCulling, CullModeAndFrontFaceTable) {
  constexpr int W = 16, H = 16;
  const Viewport vp = full(W, H);
  const std::vector<glm::vec4> ccw = {clip_of(2, 2, vp), clip_of(14, 2, vp), clip_of(2, 14, vp)};
  const std::vector<glm::vec4> cw = {clip_of(2, 2, vp), clip_of(2, 14, vp), clip_of(14, 2, vp)};
  const Image shape = predicate_image(W, H, [](double x, double y) { return x > 2 && y > 2 && x + y < 16; });
  const Image none(static_cast<std::size_t>(W) * H, 0);
  for (FrontFace ff : {FrontFace::CCW, FrontFace::CW}) {
    for (CullMode cm : {CullMode::None, CullMode::Back, CullMode::Front, CullMode::FrontAndBack}) {
      RasterState rs;
      rs.front_face = ff;
      rs.cull = cm;
      for (bool is_ccw : {true, false}) {
        SCOPED_TRACE(::testing::Message() << "front_face " << static_cast<int>(ff) << " cull " << static_cast<int>(cm)
                                          << (is_ccw ? " ccw" : " cw"));
        const bool front = (ff == FrontFace::CCW) == is_ccw;
        const bool drawn = cm == CullMode::None || (cm == CullMode::Back && front) || (cm == CullMode::Front && !front);
        expect_counts(W, H, is_ccw ? ccw : cw, Topology::Triangles, drawn ? shape : none, rs);
      }
    }
  }
}

namespace {
struct FacingFS {
  glm::vec4 operator()(const V&, const FragCoord& f) const { return f.front_facing ? glm::vec4(1, 0, 0, 1) : glm::vec4(0, 1, 0, 1); }
};
}  // namespace

TEST(RasterCulling, FrontFacingAndTwoSidedStencil) {
  // gl_FrontFacing reaches the shader, and back-facing triangles use the back stencil ops
  // (glStencilOpSeparate, GL 4.6 §17.3.5).
  constexpr int W = 32, H = 16;
  const Viewport vp = full(W, H);
  const std::vector<glm::vec4> t = {clip_of(1, 1, vp), clip_of(15, 1, vp), clip_of(1, 15, vp),     // CCW, left
                                    clip_of(17, 1, vp), clip_of(17, 15, vp), clip_of(31, 1, vp)};  // CW, right
  for (FrontFace ff : {FrontFace::CCW, FrontFace::CW}) {
    Framebuffer fb(W, H);
    DrawState st;
    st.raster.front_face = ff;
    st.stencil.test = true;
    st.stencil.front.dppass = StencilOp::Incr;
    st.stencil.back.dppass = StencilOp::Replace;
    st.stencil.back.ref = 7;
    Pipeline p = make_pipeline(2);
    MeshView<glm::vec4> m;
    m.vertices = t;
    p.draw(fb, st, m, PosVS{}, FacingFS{});
    const bool left_front = ff == FrontFace::CCW;
    EXPECT_EQ(fb.color(0).load(4, 4), left_front ? glm::vec4(1, 0, 0, 1) : glm::vec4(0, 1, 0, 1));
    EXPECT_EQ(fb.color(0).load(20, 4), left_front ? glm::vec4(0, 1, 0, 1) : glm::vec4(1, 0, 0, 1));
    EXPECT_EQ(fb.stencil(4, 4), left_front ? 1 : 7);
    EXPECT_EQ(fb.stencil(20, 4), left_front ? 7 : 1);
    EXPECT_EQ(fb.stencil(15, 12), 0);
  }
}

TEST(RasterCulling, ClippedTriangleKeepsItsFacing) {
  // A huge clockwise triangle is clipped into a polygon; its pieces keep the input's facing.
  constexpr int W = 32, H = 32;
  const std::vector<glm::vec4> cw = {{-5000.0f, -5000.0f, 0.0f, 1.0f}, {-300.0f, 9000.0f, 0.0f, 1.0f}, {9000.0f, -300.0f, 0.0f, 1.0f}};
  RasterState rs;
  rs.cull = CullMode::Back;
  expect_counts(W, H, cw, Topology::Triangles, Image(static_cast<std::size_t>(W) * H, 0), rs);
  rs.cull = CullMode::Front;
  expect_counts(W, H, cw, Topology::Triangles, Image(static_cast<std::size_t>(W) * H, 1), rs);
}

// =======================================================================================
// Interpolation (GL 4.6 §14.6.3 eq. 14.9: perspective-correct; GLSL 4.60 §4.5: flat, noperspective).

namespace {

// Perspective scene: plane z = z0 + gx x + gy y in view space, 90 degree projection (f = 1),
// near 1, far 20. A view ray through NDC (xn, yn) is t * (xn, yn, -1); it meets the plane at
// t = -z0 / (1 + gx xn + gy yn).
constexpr double kZ0 = -3.0, kGx = 0.3, kGy = 0.2, kNear = 1.0, kFar = 20.0;
double ray_t(double xn, double yn) { return -kZ0 / (1.0 + kGx * xn + kGy * yn); }
double ndc_z(double t) {  // z_clip / w_clip for view z = -t
  const double A = -(kFar + kNear) / (kFar - kNear), B = -2.0 * kFar * kNear / (kFar - kNear);
  return (A * -t + B) / t;
}

struct PV {
  glm::vec4 position;
  glm::vec3 view;     // smooth: view-space position
  float lin_x;        // noperspective copy of view x
  static constexpr std::uint64_t noperspective_mask = std::uint64_t{1} << 7;
};
static_assert(offsetof(PV, lin_x) == 7 * sizeof(float));

PV plane_vertex(double wx, double wy, int W, int H) {
  const double xn = wx * 2.0 / W - 1.0, yn = wy * 2.0 / H - 1.0;
  const double t = ray_t(xn, yn);
  PV v;
  v.position = glm::vec4(static_cast<float>(xn * t), static_cast<float>(yn * t), static_cast<float>(ndc_z(t) * t), static_cast<float>(t));
  v.view = glm::vec3(static_cast<float>(xn * t), static_cast<float>(yn * t), static_cast<float>(-t));
  v.lin_x = v.view.x;
  return v;
}

struct PerspFS {
  FragmentOutput operator()(const PV& v, const FragCoord& f) const {
    FragmentOutput o;
    o.color[0] = glm::vec4(v.view, v.lin_x);
    o.color[1] = glm::vec4(f.coord.z, f.coord.w, f.coord.x, f.coord.y);
    return o;
  }
};

}  // namespace

TEST(RasterInterpolation, PerspectiveCorrectOnViewSpacePlane) {
  constexpr int W = 64, H = 64;
  // Vertices on the 1/256 grid so snapping moves nothing; three triangles covering the viewport.
  const double pts[5][2] = {{0, 0}, {64, 0}, {64, 64}, {0, 64}, {23.25, 41.5}};
  std::vector<PV> verts;
  for (const auto& p : pts) verts.push_back(plane_vertex(p[0], p[1], W, H));
  const std::vector<std::uint32_t> idx = {0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4};
  FramebufferDesc d;
  d.width = W;
  d.height = H;
  d.color[0] = ColorFormat::RGBA32F;
  d.color[1] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  DrawState st;
  Pipeline p = make_pipeline(2);
  MeshView<PV> m;
  m.vertices = verts;
  m.indices = idx;
  p.draw(fb, st, m, IdVS{}, PerspFS{});
  double worst = 0.0, max_linear_gap = 0.0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double xn = cx(x) * 2.0 / W - 1.0, yn = cx(y) * 2.0 / H - 1.0;
      const double t = ray_t(xn, yn);
      const double want[3] = {xn * t, yn * t, -t};
      const glm::vec4 got = fb.color(0).load(x, y);
      for (int k = 0; k < 3; ++k) {
        const double err = std::abs(got[k] - want[k]) / std::max(1.0, std::abs(want[k]));
        worst = std::max(worst, err);
        ASSERT_LE(err, 1e-5) << "pixel " << x << "," << y << " component " << k << " got " << got[k] << " want " << want[k];
      }
      max_linear_gap = std::max(max_linear_gap, std::abs(static_cast<double>(got.w) - want[0]));
      // gl_FragCoord: window depth (GL 4.6 eq. 13.8 with n = 0, f = 1) and 1 / w_clip.
      const glm::vec4 fc = fb.color(1).load(x, y);
      EXPECT_NEAR(fc.x, 0.5 * ndc_z(t) + 0.5, 1e-6);
      EXPECT_NEAR(fc.y, 1.0 / t, 2e-6 / t);
      EXPECT_EQ(fc.z, static_cast<float>(cx(x)));
      EXPECT_EQ(fc.w, static_cast<float>(cx(y)));
    }
  // The scene is strongly perspective: screen-linear interpolation is far from the truth.
  EXPECT_GT(max_linear_gap, 0.05);
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(RasterInterpolation, NoPerspectiveIsLinearInScreenSpace) {
  // The noperspective float of the same triangle interpolates with screen-space barycentrics.
  constexpr int W = 64, H = 64;
  const double P[3][2] = {{2.0, 3.0}, {61.5, 9.25}, {20.75, 60.0}};
  std::vector<PV> verts;
  for (const auto& q : P) verts.push_back(plane_vertex(q[0], q[1], W, H));
  FramebufferDesc d;
  d.width = W;
  d.height = H;
  d.color[0] = ColorFormat::RGBA32F;
  d.color[1] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  fb.clear_color(0, glm::vec4(-999.0f));
  DrawState st;
  Pipeline p = make_pipeline(1);
  MeshView<PV> m;
  m.vertices = verts;
  p.draw(fb, st, m, IdVS{}, PerspFS{});
  const double area = (P[1][0] - P[0][0]) * (P[2][1] - P[0][1]) - (P[2][0] - P[0][0]) * (P[1][1] - P[0][1]);
  int checked = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const glm::vec4 got = fb.color(0).load(x, y);
      if (got.w == -999.0f) continue;
      const double px = cx(x), py = cx(y);
      double l[3];
      for (int k = 0; k < 3; ++k) {
        const auto& a = P[(k + 1) % 3];
        const auto& b = P[(k + 2) % 3];
        l[k] = ((b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0])) / area;
      }
      const double want = l[0] * verts[0].lin_x + l[1] * verts[1].lin_x + l[2] * verts[2].lin_x;
      ASSERT_NEAR(got.w, want, 1e-5 * std::max(1.0, std::abs(want))) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 1000);
}

namespace {
struct FlatV {
  glm::vec4 position;
  glm::vec4 c;
  static constexpr Interpolation interpolation = Interpolation::Flat;
};
struct FlatFS { glm::vec4 operator()(const FlatV& v, const FragCoord&) const { return v.c; } };

struct MixV {
  glm::vec4 position;
  float smooth;
  float flat;
  static constexpr std::uint64_t flat_mask = std::uint64_t{1} << 5;
};
static_assert(offsetof(MixV, flat) == 5 * sizeof(float));
struct MixFS { glm::vec4 operator()(const MixV& v, const FragCoord&) const { return glm::vec4(v.smooth, v.flat, 0, 0); } };

FramebufferDesc rgba32f(int W, int H) {
  FramebufferDesc d;
  d.width = W;
  d.height = H;
  d.color[0] = ColorFormat::RGBA32F;
  return d;
}
}  // namespace

TEST(RasterInterpolation, FlatTakesTheLastVertex) {
  // GL_LAST_VERTEX_CONVENTION (GL 4.6 §13.5, table 13.2): triangle i of a list takes vertex 3i+2.
  constexpr int W = 16, H = 16;
  const Viewport vp = full(W, H);
  std::vector<FlatV> v(3);
  const glm::vec4 pos[3] = {clip_of(1, 1, vp), clip_of(15, 1, vp), clip_of(1, 15, vp)};
  for (int i = 0; i < 3; ++i) {
    v[i].position = pos[i];
    v[i].c = glm::vec4(static_cast<float>(i + 1), 10.0f * static_cast<float>(i + 1), 0, 1);
  }
  Framebuffer fb(rgba32f(W, H));
  Pipeline p = make_pipeline(2);
  MeshView<FlatV> m;
  m.vertices = v;
  p.draw(fb, DrawState{}, m, IdVS{}, FlatFS{});
  for (int y = 1; y < 14; ++y)
    for (int x = 1; x + y < 15; ++x) ASSERT_EQ(fb.color(0).load(x, y), glm::vec4(3, 30, 0, 1)) << x << "," << y;
}

TEST(RasterInterpolation, FlatProvokingVertexOfStripsAndFans) {
  // Strip triangle i and fan triangle i both take vertex i + 2 (GL 4.6 table 13.2).
  constexpr int W = 32, H = 16;
  const Viewport vp = full(W, H);
  auto make = [&](std::initializer_list<std::array<double, 2>> pts) {
    std::vector<FlatV> out;
    float k = 1.0f;
    for (const auto& q : pts) {
      FlatV f;
      f.position = clip_of(q[0], q[1], vp);
      f.c = glm::vec4(k, 0, 0, 1);
      k += 1.0f;
      out.push_back(f);
    }
    return out;
  };
  {
    // Strip over a quad: triangles (0,1,2) left-bottom and (2,1,3) right-top.
    const std::vector<FlatV> s = make({{2, 2}, {30, 2}, {2, 14}, {30, 14}});
    Framebuffer fb(rgba32f(W, H));
    Pipeline p = make_pipeline(2);
    MeshView<FlatV> m;
    m.vertices = s;
    m.topology = Topology::TriangleStrip;
    p.draw(fb, DrawState{}, m, IdVS{}, FlatFS{});
    EXPECT_EQ(fb.color(0).load(4, 4).r, 3.0f);
    EXPECT_EQ(fb.color(0).load(27, 12).r, 4.0f);
  }
  {
    // Fan around vertex 0: triangles (0,1,2), (0,2,3), (0,3,4).
    const std::vector<FlatV> f = make({{16, 1}, {31, 8}, {16, 15}, {1, 8}, {16, 1.5}});
    Framebuffer fb(rgba32f(W, H));
    Pipeline p = make_pipeline(2);
    MeshView<FlatV> m;
    m.vertices = f;
    m.topology = Topology::TriangleFan;
    p.draw(fb, DrawState{}, m, IdVS{}, FlatFS{});
    EXPECT_EQ(fb.color(0).load(22, 8).r, 3.0f);
    EXPECT_EQ(fb.color(0).load(10, 8).r, 4.0f);
  }
}

TEST(RasterInterpolation, FlatMaskMixesWithSmoothAndSurvivesClipping) {
  // flat_mask makes one float flat while its neighbour stays smooth; a triangle that needs
  // clipping (one vertex far beyond the guard band) still takes the provoking value.
  constexpr int W = 32, H = 32;
  const Viewport vp = full(W, H);
  std::vector<MixV> v(6);
  const glm::vec4 pos[6] = {clip_of(0, 0, vp), clip_of(32, 0, vp), clip_of(0, 32, vp),
                            glm::vec4(-3.0f, -3.0f, 0, 1), glm::vec4(5000.0f, 0.5f, 0, 1), glm::vec4(-3.0f, 40.0f, 0, 1)};
  for (int i = 0; i < 6; ++i) {
    v[i].position = pos[i];
    v[i].smooth = static_cast<float>(i % 3);   // 0, 1, 2: smooth varies across the triangle
    v[i].flat = static_cast<float>(100 + i);
  }
  {
    Framebuffer fb(rgba32f(W, H));
    Pipeline p = make_pipeline(2);
    MeshView<MixV> m;
    m.vertices = v;
    m.count = 3;
    p.draw(fb, DrawState{}, m, IdVS{}, MixFS{});
    EXPECT_EQ(fb.color(0).load(3, 3).g, 102.0f);
    EXPECT_EQ(fb.color(0).load(20, 5).g, 102.0f);
    // smooth = 1 * b1 + 2 * b2 = x/32 + 2 y/32 at the centre (3.5, 20.5) (w = 1: linear).
    EXPECT_NEAR(fb.color(0).load(3, 20).r, (3.5 + 2.0 * 20.5) / 32.0, 1e-5);
  }
  {
    Framebuffer fb(rgba32f(W, H));
    DrawStats s;
    Pipeline p = make_pipeline(2);
    MeshView<MixV> m;
    m.vertices = v;
    m.first = 3;
    s = p.draw(fb, DrawState{}, m, IdVS{}, MixFS{});
    EXPECT_EQ(s.primitives_clipped, 1u);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) ASSERT_EQ(fb.color(0).load(x, y).g, 105.0f) << x << "," << y;
  }
}

// =======================================================================================
// Polygon offset (GL 4.6 §14.6.5): o = factor * max(|dz/dx|, |dz/dy|) + units * r, with
// r = 2^(e - 23) for a floating-point depth buffer, e the exponent of the largest |z|.

namespace {
struct DepthFS { void operator()(const V&, const FragCoord&) const {} };

std::vector<float> depth_image(int W, int H, const std::vector<glm::vec4>& t, const RasterState& rs) {
  Framebuffer fb(W, H);
  DrawState st;
  st.raster = rs;
  st.depth.test = true;
  st.depth.func = CompareFunc::Always;
  Pipeline p = make_pipeline(2);
  MeshView<glm::vec4> m;
  m.vertices = t;
  p.draw(fb, st, m, PosVS{}, DepthFS{});
  return fb.depth_data();
}

// A window-space triangle with exactly representable depths (z_ndc = 2 z - 1 exact in float).
std::vector<glm::vec4> depth_triangle(const double p[3][3], int W, int H) {
  std::vector<glm::vec4> t;
  for (int i = 0; i < 3; ++i) t.push_back(clip_of(p[i][0], p[i][1], full(W, H), 1.0, 2.0 * p[i][2] - 1.0));
  return t;
}

void check_offset(const double tri[3][3], float factor, float units, double want_offset) {
  constexpr int W = 96, H = 48;
  const std::vector<glm::vec4> t = depth_triangle(tri, W, H);
  RasterState off;
  const std::vector<float> d0 = depth_image(W, H, t, off);
  off.polygon_offset = true;
  off.offset_factor = factor;
  off.offset_units = units;
  const std::vector<float> d1 = depth_image(W, H, t, off);
  // The plane through the vertices, for an independent check of the base depth.
  const double ax = tri[1][0] - tri[0][0], ay = tri[1][1] - tri[0][1], az = tri[1][2] - tri[0][2];
  const double bx = tri[2][0] - tri[0][0], by = tri[2][1] - tri[0][1], bz = tri[2][2] - tri[0][2];
  const double det = ax * by - bx * ay;
  const double dzdx = (az * by - bz * ay) / det, dzdy = (ax * bz - bx * az) / det;
  int covered = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      if (d0[i] == 1.0f) { ASSERT_EQ(d1[i], 1.0f); continue; }
      ++covered;
      const double plane = tri[0][2] + dzdx * (cx(x) - tri[0][0]) + dzdy * (cx(y) - tri[0][1]);
      ASSERT_NEAR(d0[i], plane, 2e-7) << x << "," << y;
      // Float rounding of the sum: half an ulp of the result at most.
      const double ulp = std::ldexp(1.0, std::ilogb(static_cast<double>(d1[i])) - 23);
      ASSERT_NEAR(static_cast<double>(d1[i]) - d0[i], want_offset, ulp) << x << "," << y;
    }
  EXPECT_GT(covered, 500);
}
}  // namespace

TEST(RasterPolygonOffset, FactorScalesTheMaximumSlope) {
  // dz/dx = 2^-12, dz/dy = 3 * 2^-12: m = 3 * 2^-12, offset = 2 m.
  const double tri[3][3] = {{4, 4, 0.3125}, {68, 4, 0.328125}, {4, 36, 0.3359375}};
  check_offset(tri, 2.0f, 0.0f, 2.0 * 3.0 * std::ldexp(1.0, -12));
}

TEST(RasterPolygonOffset, NegativeSlopeUsesItsMagnitude) {
  // dz/dx = -5 * 2^-12 dominates dz/dy = 2^-12; all |z| in [0.25, 0.5): r = 2^-25.
  const double tri[3][3] = {{4, 4, 0.34375}, {68, 4, 0.265625}, {4, 36, 0.3515625}};
  check_offset(tri, 1.0f, 2.0f, 5.0 * std::ldexp(1.0, -12) + 2.0 * std::ldexp(1.0, -25));
  check_offset(tri, -1.5f, 0.0f, -1.5 * 5.0 * std::ldexp(1.0, -12));
}

TEST(RasterPolygonOffset, UnitsUseTheExponentOfTheLargestDepth) {
  // Largest z 0.625 in [0.5, 1): r = 2^-24; with z all in [0.25, 0.5): r = 2^-25.
  const double hi[3][3] = {{4, 4, 0.375}, {68, 4, 0.625}, {4, 36, 0.5}};
  check_offset(hi, 0.0f, 1.0f, std::ldexp(1.0, -24));
  check_offset(hi, 0.0f, -3.0f, -3.0 * std::ldexp(1.0, -24));
  const double lo[3][3] = {{4, 4, 0.3125}, {68, 4, 0.328125}, {4, 36, 0.3359375}};
  check_offset(lo, 0.0f, 4.0f, 4.0 * std::ldexp(1.0, -25));
}

TEST(RasterPolygonOffset, DisabledMeansNoOffset) {
  constexpr int W = 96, H = 48;
  const double tri[3][3] = {{4, 4, 0.3125}, {68, 4, 0.328125}, {4, 36, 0.3359375}};
  const std::vector<glm::vec4> t = depth_triangle(tri, W, H);
  RasterState rs;
  rs.offset_factor = 4.0f;
  rs.offset_units = 100.0f;  // polygon_offset stays false (GL_POLYGON_OFFSET_FILL disabled)
  EXPECT_EQ(depth_image(W, H, t, rs), depth_image(W, H, t, RasterState{}));
}

// =======================================================================================
// Scissor and viewport.

TEST(RasterScissorViewport, ScissorLimitsFragments) {
  constexpr int W = 100, H = 90;
  const Viewport vp = full(W, H);
  const std::vector<glm::vec4> quad = {clip_of(0, 0, vp), clip_of(100, 0, vp), clip_of(100, 90, vp),
                                       clip_of(0, 0, vp), clip_of(100, 90, vp), clip_of(0, 90, vp)};
  RasterState rs;
  expect_counts(W, H, quad, Topology::Triangles, Image(static_cast<std::size_t>(W) * H, 1), rs);
  rs.scissor_test = true;
  for (const Rect r : {Rect{5, 7, 10, 6}, Rect{60, 58, 10, 12}, Rect{90, 80, 40, 40}, Rect{-5, -5, 8, 9}}) {
    SCOPED_TRACE(::testing::Message() << r.x << "," << r.y << " " << r.width << "x" << r.height);
    rs.scissor = r;
    const Image want = predicate_image(W, H, [&](double x, double y) {
      return x > r.x && x < r.x + r.width && y > r.y && y < r.y + r.height;
    });
    expect_counts(W, H, quad, Topology::Triangles, want, rs);
  }
  rs.scissor = Rect{200, 200, 5, 5};  // entirely outside: nothing
  expect_counts(W, H, quad, Topology::Triangles, Image(static_cast<std::size_t>(W) * H, 0), rs);
}

TEST(RasterScissorViewport, ViewportOffsetAndSize) {
  constexpr int W = 64, H = 48;
  Viewport vp;
  vp.x = 10;
  vp.y = 6;
  vp.width = 32;
  vp.height = 20;
  // A quad covering NDC [-1.5, 1.5]^2 (within the guard band): fragments only inside the
  // viewport rectangle, since primitives are clipped to the view volume (GL 4.6 §13.7).
  const std::vector<glm::vec4> quad = {{-1.5f, -1.5f, 0, 1}, {1.5f, -1.5f, 0, 1}, {1.5f, 1.5f, 0, 1},
                                       {-1.5f, -1.5f, 0, 1}, {1.5f, 1.5f, 0, 1}, {-1.5f, 1.5f, 0, 1}};
  const Image rect = predicate_image(W, H, [](double x, double y) { return x > 10 && x < 42 && y > 6 && y < 26; });
  EXPECT_TRUE(same_image(stencil_counts(W, H, quad, Topology::Triangles, {}, 2, vp), rect, W));
  EXPECT_TRUE(same_image(blend_counts(W, H, quad, Topology::Triangles, {}, 2, vp), rect, W));
  // NDC (-1,-1), (0,-1), (-1,0) -> window (10,6), (26,6), (10,16). Left edge x = 10 has no
  // centres; the hypotenuse from (26,6) to (10,16) is a right edge: 10 (x - 10) + 16 (y - 6) < 160.
  const std::vector<glm::vec4> tri = {{-1, -1, 0, 1}, {0, -1, 0, 1}, {-1, 0, 0, 1}};
  const Image want = predicate_image(W, H, [](double x, double y) {
    return x > 10 && y > 6 && 10.0 * (x - 10) + 16.0 * (y - 6) < 160.0;
  });
  EXPECT_TRUE(same_image(stencil_counts(W, H, tri, Topology::Triangles, {}, 2, vp), want, W));
}

TEST(RasterScissorViewport, ViewportPartlyOutsideTheFramebuffer) {
  constexpr int W = 32, H = 32;
  Viewport vp;
  vp.x = -16;
  vp.y = -8;
  vp.width = 64;
  vp.height = 64;
  // NDC (0,0) -> window (16, 24); NDC (0.5, 0) -> (32, 24); NDC (0, 0.5) -> (16, 40).
  const std::vector<glm::vec4> tri = {{0, 0, 0, 1}, {0.5f, 0, 0, 1}, {0, 0.5f, 0, 1}};
  const Image want = predicate_image(W, H, [](double x, double y) { return x > 16 && y > 24 && (x - 16) + (y - 24) < 16; });
  EXPECT_TRUE(same_image(stencil_counts(W, H, tri, Topology::Triangles, {}, 2, vp), want, W));
}

TEST(RasterScissorViewport, DepthRangeMapsNdcDepth) {
  // z_w = n + (f - n) (z_ndc + 1) / 2 (GL 4.6 eq. 13.8): depth range [0.25, 0.75].
  constexpr int W = 16, H = 16;
  Framebuffer fb(W, H);
  DrawState st;
  st.depth.test = true;
  st.depth.func = CompareFunc::Always;
  st.viewport = full(W, H);
  st.viewport.near = 0.25f;
  st.viewport.far = 0.75f;
  const std::vector<glm::vec4> t = {{-1, -1, -0.5f, 1}, {3, -1, -0.5f, 1}, {-1, 3, -0.5f, 1}};
  Pipeline p = make_pipeline(1);
  MeshView<glm::vec4> m;
  m.vertices = t;
  p.draw(fb, st, m, PosVS{}, DepthFS{});
  EXPECT_NEAR(fb.depth(3, 3), 0.375f, 1e-7f);
  EXPECT_NEAR(fb.depth(15, 15), 0.375f, 1e-7f);
}

// =======================================================================================
// Derivatives and helper lanes (GLSL 4.60 §8.14.1: coarse derivatives, one per 2x2 quad).

namespace {
struct DV {
  glm::vec4 position;
  float u;
  float w2;
};
struct DerivFS {
  glm::vec4 operator()(const DV& v, const FragCoord&, const Quad<DV>& q) const {
    return glm::vec4(q.dfdx().u, q.dfdy().u, v.u, q.dfdx().w2 + q.dfdy().w2);
  }
};
struct PlainDVFS { glm::vec4 operator()(const DV& v, const FragCoord&) const { return glm::vec4(0, 0, v.u, 0); } };

// u = 0.75 x - 0.5 y + 3 and w2 = -1.25 x + 2 y in window pixels; w = 1 so interpolation is affine.
DV deriv_vertex(double x, double y, int W, int H) {
  DV v;
  v.position = clip_of(x, y, full(W, H));
  v.u = static_cast<float>(0.75 * x - 0.5 * y + 3.0);
  v.w2 = static_cast<float>(-1.25 * x + 2.0 * y);
  return v;
}
}  // namespace

TEST(RasterDerivatives, LinearVaryingHasItsAnalyticSlope) {
  constexpr int W = 80, H = 72;
  // Vertices on the 1/256 grid: snapping does not tilt the interpolated plane.
  const std::vector<DV> v = {deriv_vertex(3.25, 2.125, W, H), deriv_vertex(77.875, 20.375, W, H), deriv_vertex(30.25, 70.625, W, H)};
  Framebuffer fb(rgba32f(W, H));
  fb.clear_color(0, glm::vec4(-7.0f));
  Pipeline p = make_pipeline(3);
  MeshView<DV> m;
  m.vertices = v;
  p.draw(fb, DrawState{}, m, IdVS{}, DerivFS{});
  int n = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const glm::vec4 c = fb.color(0).load(x, y);
      if (c.x == -7.0f) continue;
      ++n;
      ASSERT_NEAR(c.x, 0.75, 2e-4) << x << "," << y;
      ASSERT_NEAR(c.y, -0.5, 2e-4) << x << "," << y;
      ASSERT_NEAR(c.w, -1.25 + 2.0, 4e-4) << x << "," << y;
      ASSERT_NEAR(c.z, 0.75 * cx(x) - 0.5 * cx(y) + 3.0, 1e-4) << x << "," << y;
    }
  EXPECT_GT(n, 1500);
}

TEST(RasterDerivatives, HelperLanesWriteNothing) {
  // A triangle covering only the centre (5.5, 5.5): its quad has three helper lanes, which
  // compute derivatives but write nothing.
  constexpr int W = 16, H = 16;
  const std::vector<DV> v = {deriv_vertex(5.3125, 5.3125, W, H), deriv_vertex(5.8125, 5.40625, W, H), deriv_vertex(5.40625, 5.90625, W, H)};
  FramebufferDesc d = rgba32f(W, H);
  Framebuffer fb(d);
  fb.clear_color(0, glm::vec4(-7.0f));
  DrawState st;
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::Incr;
  Pipeline p = make_pipeline(1);
  MeshView<DV> m;
  m.vertices = v;
  const DrawStats s = p.draw(fb, st, m, IdVS{}, DerivFS{});
  EXPECT_EQ(s.fragments_shaded, 1u);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const bool centre = x == 5 && y == 5;
      EXPECT_EQ(fb.stencil(x, y), centre ? 1 : 0) << x << "," << y;
      if (!centre) { EXPECT_EQ(fb.color(0).load(x, y), glm::vec4(-7.0f)) << x << "," << y; }
    }
  const glm::vec4 c = fb.color(0).load(5, 5);
  EXPECT_NEAR(c.x, 0.75, 1e-3);  // extrapolated helper lanes still give the plane's slope
  EXPECT_NEAR(c.y, -0.5, 1e-3);
}

TEST(RasterDerivatives, QuadShaderCoversTheSamePixelsAsAPlainShader) {
  constexpr int W = 70, H = 70;
  std::mt19937 g(99);
  std::vector<DV> v;
  for (int i = 0; i < 60; ++i) {
    const double x = 70.0 * uni(g), y = 70.0 * uni(g);
    for (int k = 0; k < 3; ++k) v.push_back(deriv_vertex(x + 8.0 * (uni(g) - 0.5), y + 8.0 * (uni(g) - 0.5), W, H));
  }
  DrawState st;
  st.stencil.test = true;
  st.stencil.front.dppass = st.stencil.back.dppass = StencilOp::Incr;
  MeshView<DV> m;
  m.vertices = v;
  Framebuffer a(rgba32f(W, H)), b(rgba32f(W, H));
  Pipeline p = make_pipeline(2);
  p.draw(a, st, m, IdVS{}, DerivFS{});
  p.draw(b, st, m, IdVS{}, PlainDVFS{});
  EXPECT_EQ(a.stencil_data(), b.stencil_data());
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) ASSERT_EQ(a.color(0).load(x, y).z, b.color(0).load(x, y).z) << x << "," << y;
}

// =======================================================================================
// DrawRecord: the fragments that reached one pixel, in submission order.

namespace {
struct IdFS {
  glm::vec4 operator()(const V&, const FragCoord& f) const { return glm::vec4(static_cast<float>(f.primitive_id), 0, 0, 1); }
};
struct DiscardOneFS {
  std::optional<glm::vec4> operator()(const V&, const FragCoord& f) const {
    if (f.primitive_id == 1) return std::nullopt;
    return glm::vec4(static_cast<float>(f.primitive_id), 0, 0, 1);
  }
};
std::vector<glm::vec4> depth_tris(int W, int H, std::initializer_list<float> depths) {
  std::vector<glm::vec4> t;
  const Viewport vp = full(W, H);
  for (float z : depths) {
    const double zn = 2.0 * z - 1.0;
    t.push_back(clip_of(-10, -10, vp, 1.0, zn));
    t.push_back(clip_of(2.0 * W + 20.0, -10, vp, 1.0, zn));
    t.push_back(clip_of(-10, 2.0 * H + 20.0, vp, 1.0, zn));
  }
  return t;
}
}  // namespace

TEST(RasterRecord, WatchedPixelSeesSubmissionOrderAndOutcomes) {
  constexpr int W = 96, H = 96;
  std::vector<glm::vec4> t = depth_tris(W, H, {0.5f, 0.75f, 0.25f});
  // A fourth triangle that misses the watched pixel.
  const Viewport vp = full(W, H);
  t.push_back(clip_of(1, 1, vp));
  t.push_back(clip_of(5, 1, vp));
  t.push_back(clip_of(1, 5, vp));
  Framebuffer fb(W, H);
  DrawState st;
  st.depth.test = true;
  Pipeline p = make_pipeline(3);
  DrawRecord rec;
  rec.pixel = glm::ivec2(70, 66);
  p.set_record(&rec);
  MeshView<glm::vec4> m;
  m.vertices = t;
  p.draw(fb, st, m, PosVS{}, IdFS{});
  p.set_record(nullptr);
  ASSERT_EQ(rec.fragments.size(), 3u);
  const TestOutcome outcome[3] = {TestOutcome::Pass, TestOutcome::DepthFail, TestOutcome::Pass};
  const float depth[3] = {0.5f, 0.75f, 0.25f};
  for (std::uint32_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    const RecordedFragment& f = rec.fragments[i];
    EXPECT_EQ(f.pixel, glm::ivec2(70, 66));
    EXPECT_EQ(f.primitive_id, i);
    EXPECT_EQ(f.outcome, outcome[i]);
    EXPECT_NEAR(f.depth, depth[i], 1e-7f);
    EXPECT_EQ(f.written, outcome[i] == TestOutcome::Pass);
    EXPECT_EQ(f.shaded, outcome[i] == TestOutcome::Pass);  // early tests: a depth fail is not shaded
    if (f.shaded) { EXPECT_EQ(f.color, glm::vec4(static_cast<float>(i), 0, 0, 1)); }
    EXPECT_NEAR(f.barycentric.x + f.barycentric.y + f.barycentric.z, 1.0f, 1e-5f);
  }
  EXPECT_EQ(fb.color(0).load(70, 66).r, 1.0f);  // primitive 2 wrote last (2.0 saturates in RGBA8)
  EXPECT_NEAR(fb.depth(70, 66), 0.25f, 1e-7f);
}

TEST(RasterRecord, LateTestsDiscardAndStencilFail) {
  // A shader that may discard runs before the tests (GL 4.6 §14.9: no early tests then).
  constexpr int W = 40, H = 40;
  const std::vector<glm::vec4> t = depth_tris(W, H, {0.5f, 0.25f, 0.375f, 0.125f});
  Framebuffer fb(W, H);
  DrawState st;
  st.depth.test = true;
  st.stencil.test = true;
  st.stencil.front.func = CompareFunc::Equal;   // passes while stencil == 0
  st.stencil.front.ref = 0;
  st.stencil.front.dppass = StencilOp::Incr;
  Pipeline p = make_pipeline(2);
  DrawRecord rec;
  rec.pixel = glm::ivec2(12, 30);
  p.set_record(&rec);
  MeshView<glm::vec4> m;
  m.vertices = t;
  p.draw(fb, st, m, PosVS{}, DiscardOneFS{});
  ASSERT_EQ(rec.fragments.size(), 4u);
  EXPECT_EQ(rec.fragments[0].outcome, TestOutcome::Pass);
  EXPECT_TRUE(rec.fragments[0].written);
  EXPECT_TRUE(rec.fragments[1].shaded);
  EXPECT_TRUE(rec.fragments[1].discarded);
  EXPECT_FALSE(rec.fragments[1].written);
  EXPECT_EQ(rec.fragments[2].outcome, TestOutcome::StencilFail);  // stencil is 1 now
  EXPECT_FALSE(rec.fragments[2].written);
  EXPECT_EQ(rec.fragments[3].outcome, TestOutcome::StencilFail);
  for (std::uint32_t i = 0; i < 4; ++i) EXPECT_EQ(rec.fragments[i].primitive_id, i);
  EXPECT_EQ(fb.stencil(12, 30), 1);
  EXPECT_NEAR(fb.depth(12, 30), 0.5f, 1e-7f);
}

// A triangle given in any of its six vertex orders (three rotations, each reversed) rasterizes
// to the same pixels with bit-identical depths, only the facing flipping with the winding:
// clipped or not, vertices at infinity (w = 0) included. This is what lets a shadow volume's two
// opposite side quads of one edge cancel in the stencil exactly (clip_triangle starts the
// polygon at its smallest vertex, setup_triangle at its smallest snapped vertex).
TEST(RasterSymmetry, EveryVertexOrderAndWindingGivesTheSameFragments) {
  std::mt19937 rng(20261225u);
  std::uniform_real_distribution<float> u(-1.5f, 1.5f);
  const Viewport vp{0, 0, 64, 48};
  RasterState rs;
  rs.depth_clamp = false;
  int compared = 0, clipped = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::array<glm::vec4, 3> p;
    for (auto& v : p) {
      const float w = trial % 3 == 0 ? 1.0f : (rng() % 4 == 0 ? 0.0f : 0.2f + std::fabs(u(rng)) * 2.0f);
      v = glm::vec4(u(rng) * (w == 0.0f ? 1.0f : w), u(rng) * (w == 0.0f ? 1.0f : w), u(rng) * (w == 0.0f ? 1.0f : w), w);
    }
    const int orders[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
    std::vector<RasterFragment> ref;
    for (int o = 0; o < 6; ++o) {
      const std::array<glm::vec4, 3> q = {p[orders[o][0]], p[orders[o][1]], p[orders[o][2]]};
      std::vector<RasterFragment> f = rasterize_triangle(q, vp, rs);
      std::sort(f.begin(), f.end(), [](const RasterFragment& a, const RasterFragment& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
      if (o == 0) {
        ref = f;
        if (!ref.empty()) ++compared;
        if (!ref.empty() && (p[0].w <= 0.0f || p[1].w <= 0.0f || p[2].w <= 0.0f)) ++clipped;
        continue;
      }
      ASSERT_EQ(f.size(), ref.size()) << "trial " << trial << " order " << o;
      for (std::size_t i = 0; i < f.size(); ++i) {
        ASSERT_EQ(f[i].x, ref[i].x) << "trial " << trial << " order " << o;
        ASSERT_EQ(f[i].y, ref[i].y) << "trial " << trial << " order " << o;
        ASSERT_EQ(std::memcmp(&f[i].depth, &ref[i].depth, sizeof(float)), 0)
            << "trial " << trial << " order " << o << " pixel " << f[i].x << "," << f[i].y << ": " << f[i].depth << " vs " << ref[i].depth;
        ASSERT_EQ(f[i].front_facing, o < 3 ? ref[i].front_facing : !ref[i].front_facing) << "trial " << trial << " order " << o;
      }
    }
  }
  EXPECT_GT(compared, 1000);
  EXPECT_GT(clipped, 200) << "triangles through the clip minimum (vertices at infinity) among them";
}
