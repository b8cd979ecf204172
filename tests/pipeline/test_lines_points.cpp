// Line and point rasterization through Pipeline::draw: the documented rules of raster.h
// (major-axis column/row rule with a half-open end, point squares), clipping and interpolation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

#include "pipeline/draw.h"

using namespace penumbra;

namespace {

struct V { glm::vec4 position; };
struct PosVS { V operator()(const glm::vec4& p) const { V v; v.position = p; return v; } };
struct IdVS { template <class T> T operator()(const T& v) const { return v; } };
struct NoColorFS { void operator()(const V&, const FragCoord&) const {} };

Pipeline make_pipeline(int threads) {
  PipelineOptions o;
  o.threads = threads;
  return Pipeline(o);
}

Viewport full(int W, int H) {
  Viewport vp;
  vp.width = W;
  vp.height = H;
  return vp;
}

// Window position (pixels, GL's y-up window space) -> clip position for viewport vp.
glm::vec4 clip_of(double x, double y, const Viewport& vp, double w = 1.0, double z_ndc = 0.0) {
  const double xn = (x - vp.x) * 2.0 / vp.width - 1.0, yn = (y - vp.y) * 2.0 / vp.height - 1.0;
  return glm::vec4(static_cast<float>(xn * w), static_cast<float>(yn * w), static_cast<float>(z_ndc * w),
                   static_cast<float>(w));
}

using Image = std::vector<int>;
using Pixels = std::vector<std::pair<int, int>>;

// Fragments per pixel, counted with StencilOp::Incr (lines and points use the front state).
Image counts(int W, int H, const std::vector<glm::vec4>& clip, Topology topo, const DrawState& base = {},
             int threads = 2) {
  FramebufferDesc d;
  d.width = W;
  d.height = H;
  d.color[0] = std::nullopt;
  d.depth = false;
  Framebuffer fb(d);
  DrawState st = base;
  st.stencil.test = true;
  st.stencil.front.func = CompareFunc::Always;
  st.stencil.front.dppass = StencilOp::Incr;
  st.stencil.back = st.stencil.front;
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

Image image_of(int W, int H, const Pixels& px) {
  Image out(static_cast<std::size_t>(W) * H, 0);
  for (const auto& [x, y] : px) out[static_cast<std::size_t>(y) * W + x] += 1;
  return out;
}

::testing::AssertionResult same_image(const Image& got, const Image& want, int W) {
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

Pixels row(int y, int x0, int x1) {  // inclusive
  Pixels p;
  for (int x = x0; x <= x1; ++x) p.push_back({x, y});
  return p;
}
Pixels column(int x, int y0, int y1) {
  Pixels p;
  for (int y = y0; y <= y1; ++y) p.push_back({x, y});
  return p;
}

constexpr int kW = 16, kH = 16;

void expect_line(double x0, double y0, double x1, double y1, const Pixels& want) {
  const Viewport vp = full(kW, kH);
  EXPECT_TRUE(same_image(counts(kW, kH, {clip_of(x0, y0, vp), clip_of(x1, y1, vp)}, Topology::Lines),
                         image_of(kW, kH, want), kW))
      << "line (" << x0 << "," << y0 << ") -> (" << x1 << "," << y1 << ")";
}

}  // namespace

// =======================================================================================
// Lines (raster.h): an x-major segment (|dx| >= |dy|) gives one fragment per column whose
// centre lies in [start, end) along the direction of travel, in the row r with y in [r, r + 1)
// at that centre; y-major likewise with the axes swapped.

TEST(RasterLines, HorizontalHalfOpenAlongTravel) {
  expect_line(2.5, 5.5, 10.5, 5.5, row(5, 2, 9));    // centres 2.5 .. 9.5; 10.5 is the end
  expect_line(10.5, 5.5, 2.5, 5.5, row(5, 3, 10));   // travelling -x: centres in (2.5, 10.5]
}

TEST(RasterLines, HorizontalEndpointsOffCentre) {
  // Snapped ends 2.19921875 and 7.69921875: centres 2.5 .. 7.5.
  expect_line(2.2, 5.3, 7.7, 5.3, row(5, 2, 7));
  expect_line(2.6, 5.3, 7.4, 5.3, row(5, 3, 6));
}

TEST(RasterLines, RowBoundaryBelongsToTheUpperRow) {
  expect_line(2.5, 6.0, 6.5, 6.0, row(6, 2, 5));              // y = 6.0 lies in [6, 7)
  expect_line(2.5, 1535.0 / 256.0, 6.5, 1535.0 / 256.0, row(5, 2, 5));  // 1/256 below: row 5
}

TEST(RasterLines, VerticalBothDirections) {
  expect_line(3.5, 1.5, 3.5, 9.5, column(3, 1, 8));
  expect_line(3.5, 9.5, 3.5, 1.5, column(3, 2, 9));
  expect_line(4.0, 1.5, 4.0, 9.5, column(4, 1, 8));  // x = 4.0 lies in column [4, 5)
}

TEST(RasterLines, DiagonalsAreXMajor) {
  // |dx| == |dy| counts as x-major.
  Pixels up, down, back;
  for (int x = 1; x <= 8; ++x) { up.push_back({x, x}); down.push_back({x, 10 - x}); }
  for (int x = 2; x <= 9; ++x) back.push_back({x, 10 - x});
  expect_line(1.5, 1.5, 9.5, 9.5, up);
  expect_line(1.0, 1.0, 9.0, 9.0, up);          // y = x + 0.5 at centre x + 0.5: row x
  expect_line(1.5, 9.5, 9.5, 1.5, down);        // y = 10.5 - x at the centres: row 10 - x
  expect_line(9.5, 1.5, 1.5, 9.5, back);        // travelling -x: centres 9.5 .. 2.5
}

TEST(RasterLines, ShallowAndSteepSlopes) {
  // y = 0.5 + x / 4 at centre x + 0.5.
  const int rows[8] = {0, 0, 1, 1, 1, 1, 2, 2};
  Pixels shallow, steep;
  for (int x = 0; x < 8; ++x) shallow.push_back({x, rows[x]});
  expect_line(0.5, 0.5, 8.5, 2.5, shallow);
  // y-major: x = 2.5 + y / 4 at centre y + 0.5.
  const int cols[8] = {2, 2, 3, 3, 3, 3, 4, 4};
  for (int y = 0; y < 8; ++y) steep.push_back({cols[y], y});
  expect_line(2.5, 0.5, 4.5, 8.5, steep);
}

TEST(RasterLines, ZeroAndTinySegmentsProduceNothing) {
  expect_line(5.5, 5.5, 5.5, 5.5, {});
  expect_line(5.6, 5.5, 6.4, 5.7, {});  // no column centre in [5.6, 6.4)
  expect_line(5.4, 5.5, 5.6, 5.5, row(5, 5, 5));
}

TEST(RasterLines, LineStripTouchesEachJointOnce) {
  // A closed square as a strip: the end pixel of each segment is the start of the next.
  const Viewport vp = full(kW, kH);
  const std::vector<glm::vec4> strip = {clip_of(2.5, 2.5, vp), clip_of(10.5, 2.5, vp), clip_of(10.5, 10.5, vp),
                                        clip_of(2.5, 10.5, vp), clip_of(2.5, 2.5, vp)};
  Pixels want = row(2, 2, 9);
  for (const auto& p : column(10, 2, 9)) want.push_back(p);
  for (const auto& p : row(10, 3, 10)) want.push_back(p);
  for (const auto& p : column(2, 3, 10)) want.push_back(p);
  const Image w = image_of(kW, kH, want);
  EXPECT_TRUE(same_image(counts(kW, kH, strip, Topology::LineStrip), w, kW));
  // The same square as a loop of four vertices, and as four separate lines.
  const std::vector<glm::vec4> loop(strip.begin(), strip.begin() + 4);
  EXPECT_TRUE(same_image(counts(kW, kH, loop, Topology::LineLoop), w, kW));
  const std::vector<glm::vec4> lines = {strip[0], strip[1], strip[1], strip[2], strip[2], strip[3], strip[3], strip[4]};
  EXPECT_TRUE(same_image(counts(kW, kH, lines, Topology::Lines), w, kW));
}

TEST(RasterLines, CollinearStripHasNoGapOrOverlap) {
  const Viewport vp = full(kW, kH);
  const std::vector<glm::vec4> strip = {clip_of(2.5, 3.5, vp), clip_of(6.25, 3.5, vp), clip_of(6.75, 3.5, vp),
                                        clip_of(12.5, 3.5, vp)};
  EXPECT_TRUE(same_image(counts(kW, kH, strip, Topology::LineStrip), image_of(kW, kH, row(3, 2, 11)), kW));
  // A strip that turns from x-major to y-major at a joint pixel centre.
  const std::vector<glm::vec4> bend = {clip_of(1.5, 1.5, vp), clip_of(9.5, 3.5, vp), clip_of(11.5, 13.5, vp)};
  const Image got = counts(kW, kH, bend, Topology::LineStrip);
  for (int v : got) ASSERT_LE(v, 1);
  EXPECT_EQ(got[static_cast<std::size_t>(3) * kW + 9], 1);  // the joint (9.5, 3.5)
}

TEST(RasterLines, ClippedAtTheViewport) {
  // Inside the guard band: fragments outside the framebuffer are dropped.
  expect_line(-20.5, 5.5, 30.5, 5.5, row(5, 0, 15));
  // Far outside the guard band: clipped in homogeneous space (GL 4.6 §13.7) first.
  const std::vector<glm::vec4> far = {{-5000.0f, static_cast<float>(5.5 / 8.0 - 1.0), 0, 1}, {5000.0f, static_cast<float>(5.5 / 8.0 - 1.0), 0, 1}};
  EXPECT_TRUE(same_image(counts(kW, kH, far, Topology::Lines), image_of(kW, kH, row(5, 0, 15)), kW));
  Pixels diag;
  for (int x = 0; x < 16; ++x) diag.push_back({x, x});
  expect_line(-10.5, -10.5, 30.5, 30.5, diag);
  expect_line(-10.5, -3.0, 30.5, -2.0, {});  // entirely below the viewport
}

TEST(RasterLines, ViewportOffsetLimitsFragments) {
  Viewport vp;
  vp.x = 4;
  vp.y = 4;
  vp.width = 8;
  vp.height = 8;
  DrawState st;
  st.viewport = vp;
  const std::vector<glm::vec4> l = {clip_of(0.5, 6.5, vp), clip_of(15.5, 6.5, vp), clip_of(6.5, 0.5, vp), clip_of(6.5, 15.5, vp)};
  Pixels want = row(6, 4, 11);
  for (const auto& p : column(6, 4, 11)) want.push_back(p);
  EXPECT_TRUE(same_image(counts(kW, kH, l, Topology::Lines, st), image_of(kW, kH, want), kW));
}

TEST(RasterLines, ScissorLimitsFragments) {
  DrawState st;
  st.raster.scissor_test = true;
  st.raster.scissor = Rect{3, 0, 4, 16};
  const Viewport vp = full(kW, kH);
  const std::vector<glm::vec4> l = {clip_of(0.5, 6.5, vp), clip_of(15.5, 6.5, vp)};
  EXPECT_TRUE(same_image(counts(kW, kH, l, Topology::Lines, st), image_of(kW, kH, row(6, 3, 6)), kW));
}

TEST(RasterLines, LongLinesAcrossTiles) {
  // 150 x 130: tiles of 64. A shallow line across three tile columns: one fragment per column,
  // in the row given by the exact y at the column centre.
  constexpr int W = 150, H = 130;
  const Viewport vp = full(W, H);
  const double x0 = 1.5, y0 = 2.25, x1 = 148.5, y1 = 120.75;  // dy / dx = 118.5 / 147
  const Image got = counts(W, H, {clip_of(x0, y0, vp), clip_of(x1, y1, vp)}, Topology::Lines, {}, 3);
  Pixels want;
  for (int x = 1; x <= 147; ++x) {
    // y at centre: y0 + (x + 0.5 - x0) * 118.5 / 147, in exact rational arithmetic (x 1/4 px).
    const std::int64_t num = 9 * 147 + (x - 1) * 474;  // 4 y * 147
    want.push_back({x, static_cast<int>(num / (4 * 147))});
  }
  EXPECT_TRUE(same_image(got, image_of(W, H, want), W));
}

namespace {
struct LV {
  glm::vec4 position;
  float s;
};
struct LVFS {
  FragmentOutput operator()(const LV& v, const FragCoord& f) const {
    FragmentOutput o;
    o.color[0] = glm::vec4(v.s, f.coord.z, f.coord.x, f.coord.y);
    return o;
  }
};
FramebufferDesc rgba32f(int W, int H) {
  FramebufferDesc d;
  d.width = W;
  d.height = H;
  d.color[0] = ColorFormat::RGBA32F;
  return d;
}
}  // namespace

TEST(RasterLines, InterpolatesAlongTheSegment) {
  // GL 4.6 §14.5.1 eq. 14.3: t is the position of the fragment centre along the segment; with
  // w = 1 the attribute and depth are linear in t. Here t = x / 8 at centre x + 0.5.
  const Viewport vp = full(kW, kH);
  std::vector<LV> v(2);
  v[0].position = clip_of(0.5, 2.5, vp, 1.0, 2.0 * 0.25 - 1.0);
  v[0].s = 10.0f;
  v[1].position = clip_of(8.5, 2.5, vp, 1.0, 2.0 * 0.75 - 1.0);
  v[1].s = 26.0f;
  Framebuffer fb(rgba32f(kW, kH));
  fb.clear_color(0, glm::vec4(-1.0f));
  Pipeline p = make_pipeline(1);
  MeshView<LV> m;
  m.vertices = v;
  m.topology = Topology::Lines;
  p.draw(fb, DrawState{}, m, IdVS{}, LVFS{});
  for (int x = 0; x < 8; ++x) {
    const glm::vec4 c = fb.color(0).load(x, 2);
    EXPECT_NEAR(c.x, 10.0 + 16.0 * x / 8.0, 1e-5) << x;
    EXPECT_NEAR(c.y, 0.25 + 0.5 * x / 8.0, 1e-6) << x;
    EXPECT_EQ(c.z, static_cast<float>(x) + 0.5f);
    EXPECT_EQ(c.w, 2.5f);
  }
  EXPECT_EQ(fb.color(0).load(8, 2).x, -1.0f);
}

TEST(RasterLines, PerspectiveCorrectAlongTheSegment) {
  // End w = 1 and w = 3: a fragment at screen parameter u takes the attribute at the
  // perspective-correct parameter (u / w1) / ((1 - u) / w0 + u / w1) (GL 4.6 eq. 14.4).
  const Viewport vp = full(kW, kH);
  std::vector<LV> v(2);
  v[0].position = clip_of(0.5, 2.5, vp, 1.0);
  v[0].s = 0.0f;
  v[1].position = clip_of(8.5, 2.5, vp, 3.0);
  v[1].s = 1.0f;
  Framebuffer fb(rgba32f(kW, kH));
  Pipeline p = make_pipeline(1);
  MeshView<LV> m;
  m.vertices = v;
  m.topology = Topology::Lines;
  p.draw(fb, DrawState{}, m, IdVS{}, LVFS{});
  for (int x = 0; x < 8; ++x) {
    const double u = x / 8.0;
    const double want = (u / 3.0) / ((1.0 - u) / 1.0 + u / 3.0);
    EXPECT_NEAR(fb.color(0).load(x, 2).x, want, 1e-5) << x;
  }
}

namespace {
struct FV {
  glm::vec4 position;
  float s;
  static constexpr Interpolation interpolation = Interpolation::Flat;
};
struct FFS { glm::vec4 operator()(const FV& v, const FragCoord&) const { return glm::vec4(v.s, 0, 0, 0); } };
}  // namespace

TEST(RasterLines, FlatTakesTheSecondVertex) {
  // Provoking vertex of a line is its last vertex (GL 4.6 table 13.2).
  const Viewport vp = full(kW, kH);
  std::vector<FV> v(3);
  v[0].position = clip_of(0.5, 2.5, vp);
  v[1].position = clip_of(8.5, 2.5, vp);
  v[2].position = clip_of(8.5, 12.5, vp);
  v[0].s = 1.0f;
  v[1].s = 2.0f;
  v[2].s = 3.0f;
  Framebuffer fb(rgba32f(kW, kH));
  Pipeline p = make_pipeline(1);
  MeshView<FV> m;
  m.vertices = v;
  m.topology = Topology::LineStrip;
  p.draw(fb, DrawState{}, m, IdVS{}, FFS{});
  EXPECT_EQ(fb.color(0).load(3, 2).x, 2.0f);
  EXPECT_EQ(fb.color(0).load(8, 7).x, 3.0f);
}

TEST(RasterLines, DepthTestAppliesToLines) {
  const Viewport vp = full(kW, kH);
  DrawState st;
  st.depth.test = true;
  FramebufferDesc d;
  d.width = kW;
  d.height = kH;
  d.color[0] = std::nullopt;
  d.depth = true;
  Framebuffer fb(d);
  fb.clear_depth(0.5f);
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::Incr;
  // A line going from depth 0.25 (passes) to depth 0.75 (fails): z_w = 0.25 + 0.5 x / 8.
  const std::vector<glm::vec4> l = {clip_of(0.5, 4.5, vp, 1.0, -0.5), clip_of(8.5, 4.5, vp, 1.0, 0.5)};
  Pipeline p = make_pipeline(1);
  MeshView<glm::vec4> m;
  m.vertices = l;
  m.topology = Topology::Lines;
  p.draw(fb, st, m, PosVS{}, NoColorFS{});
  for (int x = 0; x < 8; ++x) {
    const double z = 0.25 + 0.5 * x / 8.0;
    EXPECT_EQ(fb.stencil(x, 4), z < 0.5 ? 1 : 0) << x;
  }
}

// =======================================================================================
// Points (raster.h, GL 4.6 §14.4): a square of side `size` centred on the vertex covers the
// pixels whose centres lie in [x - size/2, x + size/2) x [y - size/2, y + size/2).

namespace {
Pixels square(int x0, int y0, int x1, int y1) {
  Pixels p;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) p.push_back({x, y});
  return p;
}
void expect_point(double x, double y, float size, const Pixels& want) {
  const Viewport vp = full(kW, kH);
  DrawState st;
  st.raster.point_size = size;
  EXPECT_TRUE(same_image(counts(kW, kH, {clip_of(x, y, vp)}, Topology::Points, st), image_of(kW, kH, want), kW))
      << "point (" << x << "," << y << ") size " << size;
}
}  // namespace

TEST(RasterPoints, SizeOne) {
  expect_point(5.5, 5.5, 1.0f, {{5, 5}});    // [5, 6)^2 holds the centre (5.5, 5.5)
  expect_point(5.0, 5.0, 1.0f, {{4, 4}});    // [4.5, 5.5)^2 holds (4.5, 4.5), not (5.5, 5.5)
  expect_point(5.5, 5.0, 1.0f, {{5, 4}});
  expect_point(5.0, 5.5, 1.0f, {{4, 5}});
  expect_point(5.25, 5.75, 1.0f, {{5, 5}});
  expect_point(5.75, 5.25, 1.0f, {{5, 5}});  // [5.25, 6.25) x [4.75, 5.75) holds (5.5, 5.5)
  expect_point(5.75, 5.0, 1.0f, {{5, 4}});   // [5.25, 6.25) x [4.5, 5.5) holds (5.5, 4.5)
}

TEST(RasterPoints, SizeThree) {
  expect_point(5.5, 5.5, 3.0f, square(4, 4, 6, 6));  // [4, 7)^2
  expect_point(5.0, 5.0, 3.0f, square(3, 3, 5, 5));  // [3.5, 6.5)^2: centres 3.5, 4.5, 5.5
  expect_point(5.5, 5.0, 3.0f, square(4, 3, 6, 5));
  expect_point(5.0, 5.5, 3.0f, square(3, 4, 5, 6));
}

TEST(RasterPoints, SizeTwoAndFractionalSizes) {
  expect_point(5.0, 5.0, 2.0f, square(4, 4, 5, 5));  // [4, 6)^2
  expect_point(5.5, 5.5, 2.0f, square(4, 4, 5, 5));  // [4.5, 6.5)^2: 6.5 is excluded
  expect_point(5.5, 5.5, 2.5f, square(4, 4, 6, 6));  // [4.25, 6.75)^2
  expect_point(5.5, 5.5, 0.25f, {{5, 5}});           // sizes below 1 draw as 1
}

TEST(RasterPoints, ManyPointsEachDrawOnce) {
  const Viewport vp = full(kW, kH);
  std::vector<glm::vec4> pts;
  Pixels want;
  for (int i = 0; i < 12; ++i) {
    pts.push_back(clip_of(1.5 + i, 2.5 + (i % 5) * 2.0, vp));
    want.push_back({1 + i, 2 + (i % 5) * 2});
  }
  pts.push_back(clip_of(1.5, 2.5, vp));  // a repeated point adds another fragment
  want.push_back({1, 2});
  EXPECT_TRUE(same_image(counts(kW, kH, pts, Topology::Points), image_of(kW, kH, want), kW));
}

TEST(RasterPoints, WidePointAtTheFramebufferCorner) {
  // The vertex is inside the view volume; the square is cut at the framebuffer edge.
  expect_point(0.5, 0.5, 3.0f, square(0, 0, 1, 1));
  expect_point(15.5, 15.5, 3.0f, square(14, 14, 15, 15));
}

TEST(RasterPoints, PointOutsideTheViewVolumeIsDiscarded) {
  // GL 4.6 §13.7: "If the primitive under consideration is a point, then clipping passes it
  // unchanged if it lies within the clip volume; otherwise, it is discarded." A wide point whose
  // centre is just outside the viewport draws nothing, even though its square would reach in.
  expect_point(-0.5, 5.5, 3.0f, {});
  expect_point(5.5, 16.25, 3.0f, {});
  expect_point(16.5, 16.5, 5.0f, {});
  // Exactly on the boundary (x_ndc = -1) is inside the clip volume.
  expect_point(0.0, 5.5, 3.0f, square(0, 4, 0, 6));
}

TEST(RasterPoints, ViewportOffsetAndScissor) {
  Viewport vp;
  vp.x = 4;
  vp.y = 6;
  vp.width = 8;
  vp.height = 10;
  DrawState st;
  st.viewport = vp;
  // NDC (0, 0) -> window (8, 11): size 1 covers [7.5, 8.5) x [10.5, 11.5): pixel (7, 10).
  EXPECT_TRUE(same_image(counts(kW, kH, {glm::vec4(0, 0, 0, 1)}, Topology::Points, st), image_of(kW, kH, {{7, 10}}), kW));
  st.raster.point_size = 4.0f;  // [6, 10) x [9, 13)
  EXPECT_TRUE(same_image(counts(kW, kH, {glm::vec4(0, 0, 0, 1)}, Topology::Points, st), image_of(kW, kH, square(6, 9, 9, 12)), kW));
  st.raster.scissor_test = true;
  st.raster.scissor = Rect{8, 0, 16, 11};
  EXPECT_TRUE(same_image(counts(kW, kH, {glm::vec4(0, 0, 0, 1)}, Topology::Points, st), image_of(kW, kH, square(8, 9, 9, 10)), kW));
}

TEST(RasterPoints, AttributesDepthAndFragCoord) {
  // Every fragment of a point gets the vertex's attributes and depth; gl_FragCoord is the
  // pixel centre of each fragment.
  const Viewport vp = full(kW, kH);
  std::vector<LV> v(1);
  v[0].position = clip_of(8.0, 8.0, vp, 2.0, 2.0 * 0.375 - 1.0);
  v[0].s = 42.0f;
  Framebuffer fb(rgba32f(kW, kH));
  fb.clear_color(0, glm::vec4(-1.0f));
  DrawState st;
  st.raster.point_size = 2.0f;
  Pipeline p = make_pipeline(1);
  MeshView<LV> m;
  m.vertices = v;
  m.topology = Topology::Points;
  p.draw(fb, st, m, IdVS{}, LVFS{});
  int n = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const glm::vec4 c = fb.color(0).load(x, y);
      if (c.x == -1.0f) continue;
      ++n;
      EXPECT_TRUE(x == 7 || x == 8);
      EXPECT_TRUE(y == 7 || y == 8);
      EXPECT_EQ(c.x, 42.0f);
      EXPECT_NEAR(c.y, 0.375f, 1e-7f);
      EXPECT_EQ(c.z, static_cast<float>(x) + 0.5f);
      EXPECT_EQ(c.w, static_cast<float>(y) + 0.5f);
    }
  EXPECT_EQ(n, 4);
}

TEST(RasterLinesPoints, PolygonOffsetDoesNotApply) {
  // GL_POLYGON_OFFSET_FILL offsets filled polygons only (GL 4.6 §14.6.5); lines and points keep
  // their interpolated depth.
  const Viewport vp = full(kW, kH);
  for (Topology topo : {Topology::Lines, Topology::Points}) {
    SCOPED_TRACE(static_cast<int>(topo));
    FramebufferDesc d;
    d.width = kW;
    d.height = kH;
    d.color[0] = std::nullopt;
    Framebuffer fb(d);
    DrawState st;
    st.depth.test = true;
    st.depth.func = CompareFunc::Always;
    st.raster.polygon_offset = true;
    st.raster.offset_factor = 10.0f;
    st.raster.offset_units = 1000.0f;
    const std::vector<glm::vec4> v = {clip_of(0.5, 4.5, vp, 1.0, -0.5), clip_of(12.5, 4.5, vp, 1.0, -0.5)};
    Pipeline p = make_pipeline(1);
    MeshView<glm::vec4> m;
    m.vertices = v;
    m.topology = topo;
    p.draw(fb, st, m, PosVS{}, NoColorFS{});
    EXPECT_NEAR(fb.depth(0, 4), 0.25f, 1e-7f);
    EXPECT_NEAR(fb.depth(topo == Topology::Lines ? 11 : 12, 4), 0.25f, 1e-7f);
    EXPECT_EQ(fb.depth(5, 5), 1.0f);
  }
}

// Found by tests/fuzz/fuzz_draw (bench/FUZZ.md): RasterState::point_size = Inf (or huge) made
// emit_point (pipeline/draw.h) convert floor(x -+ Inf) to int, undefined behaviour (UBSan: "-inf
// is outside the range of representable values of type 'int'"). GL clamps the point size to its
// implementation range (GL 4.6 §14.4): here [1, kMaxPointSize], NaN as 1. A point at the centre of
// a 17x13 framebuffer covers every pixel at the clamped size and one pixel at size 1.
TEST(PointSizeFuzz, NonFinitePointSizeIsClamped) {
  struct P { glm::vec4 position; };
  struct PassVS { P operator()(const P& v) const { return v; } };
  struct WhiteFS { glm::vec4 operator()(const P&, const FragCoord&) const { return glm::vec4(1.0f); } };
  for (float size : {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN(), 1e30f}) {
    Framebuffer fb(17, 13);
    Pipeline p({.threads = 1});
    const std::vector<P> verts = {{{0.0f, 0.0f, 0.0f, 1.0f}}};
    MeshView<P> mesh;
    mesh.vertices = verts;
    mesh.topology = Topology::Points;
    DrawState st;
    st.raster.point_size = size;
    const DrawStats s = p.draw(fb, st, mesh, PassVS{}, WhiteFS{});
    EXPECT_EQ(s.fragments, std::isnan(size) ? 1u : 17u * 13u) << size;
  }
  EXPECT_EQ(clamp_point_size(std::numeric_limits<float>::infinity()), kMaxPointSize);
  EXPECT_EQ(clamp_point_size(-std::numeric_limits<float>::infinity()), 1.0f);
  EXPECT_EQ(clamp_point_size(std::numeric_limits<float>::quiet_NaN()), 1.0f);
  EXPECT_EQ(clamp_point_size(0.0f), 1.0f);
  EXPECT_EQ(clamp_point_size(7.5f), 7.5f);
}
