// Triangle coverage against an independent, deliberately simple reference rasterizer on thousands
// of seeded random triangles; and byte-identical frames for any thread count (design contract 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/draw.h"
#include "tests/support/frame_bytes.h"

using namespace penumbra;

namespace {

// ---------------------------------------------------------------------------------------
// The reference rasterizer. Vertices are given in 8-bit fixed point (1/256 px) in GL window
// space (y up). A pixel (x, y) has its centre at (256 x + 128, 256 y + 128).
//
// Written from the rule, not from raster.cpp: make the triangle counter-clockwise; a centre is
// covered when it lies strictly to the left of every directed edge, or exactly on an edge whose
// inward normal (-dy, dx) points toward +x (a left edge) or, for a horizontal edge, toward -y
// (a top edge: the interior lies below it in y-up terms). Evaluated exactly in 64-bit integers
// at every pixel centre of the raster rectangle, no bounding box, no tiles, no stepping.
// Magnitudes: |coordinates| < 2^18 units here, so each product is below 2^37.

struct Tri {
  std::int64_t x[3], y[3];   // fixed point
  float z_ndc[3];
  float w[3];
  int category;
};

std::int64_t snap_ref(double v) { return static_cast<std::int64_t>(std::floor(v * 256.0 + 0.5)); }

std::vector<int> reference_coverage(const Tri& t, const Rect& rect, int fb_width) {
  std::int64_t X[3] = {t.x[0], t.x[1], t.x[2]}, Y[3] = {t.y[0], t.y[1], t.y[2]};
  const std::int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
  std::vector<int> out;
  if (area == 0) return out;
  if (area < 0) { std::swap(X[1], X[2]); std::swap(Y[1], Y[2]); }
  for (int py = rect.y; py < rect.y + rect.height; ++py)
    for (int px = rect.x; px < rect.x + rect.width; ++px) {
      const std::int64_t Px = 256 * static_cast<std::int64_t>(px) + 128, Py = 256 * static_cast<std::int64_t>(py) + 128;
      bool in = true;
      for (int i = 0; i < 3 && in; ++i) {
        const std::int64_t ax = X[i], ay = Y[i], bx = X[(i + 1) % 3], by = Y[(i + 1) % 3];
        const std::int64_t side = (bx - ax) * (Py - ay) - (by - ay) * (Px - ax);  // > 0: left of a->b
        if (side > 0) continue;
        if (side < 0) { in = false; continue; }
        const std::int64_t nx = -(by - ay), ny = bx - ax;  // inward normal
        in = nx > 0 || (nx == 0 && ny < 0);
      }
      if (in) out.push_back(py * fb_width + px);
    }
  return out;
}

// Linear barycentric of input vertex i at pixel centre P, in double from the exact integers.
double ref_barycentric(const Tri& t, int i, int px, int py) {
  const double Px = 256.0 * px + 128.0, Py = 256.0 * py + 128.0;
  auto cr = [](double ax, double ay, double bx, double by, double cx, double cy) {
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
  };
  const int a = (i + 1) % 3, b = (i + 2) % 3;
  const double full = cr(static_cast<double>(t.x[0]), static_cast<double>(t.y[0]), static_cast<double>(t.x[1]),
                         static_cast<double>(t.y[1]), static_cast<double>(t.x[2]), static_cast<double>(t.y[2]));
  return cr(static_cast<double>(t.x[a]), static_cast<double>(t.y[a]), static_cast<double>(t.x[b]),
            static_cast<double>(t.y[b]), Px, Py) / full;
}

// ---------------------------------------------------------------------------------------
// Seeded random triangles (std::mt19937, raw outputs only: portable across standard libraries).

struct Rng {
  std::mt19937 g;
  explicit Rng(std::uint32_t seed) : g(seed) {}
  std::int64_t range(std::int64_t lo, std::int64_t hi) {  // inclusive
    return lo + static_cast<std::int64_t>(g() % static_cast<std::uint32_t>(hi - lo + 1));
  }
  double unit() { return static_cast<double>(g()) / 4294967296.0; }
};

constexpr int kCategories = 9;
const char* const kCategoryName[kCategories] = {"sub-pixel", "small",   "medium",       "large",      "lattice",
                                                "degenerate", "needle", "axis-aligned", "off-screen"};

Tri random_triangle(Rng& r, int W, int H, bool random_w) {
  Tri t{};
  t.category = static_cast<int>(r.range(0, kCategories - 1));
  const std::int64_t w256 = 256 * static_cast<std::int64_t>(W), h256 = 256 * static_cast<std::int64_t>(H);
  auto around = [&](std::int64_t spread) {
    const std::int64_t cx = r.range(-4 * 256, w256 + 4 * 256), cy = r.range(-4 * 256, h256 + 4 * 256);
    for (int k = 0; k < 3; ++k) { t.x[k] = cx + r.range(-spread, spread); t.y[k] = cy + r.range(-spread, spread); }
  };
  switch (t.category) {
    case 0: around(256); break;
    case 1: around(6 * 256); break;
    case 2: around(40 * 256); break;
    case 3:
      for (int k = 0; k < 3; ++k) { t.x[k] = r.range(-w256, 2 * w256); t.y[k] = r.range(-h256, 2 * h256); }
      break;
    case 4: {  // on the half-pixel lattice: centres and corners, so centres fall on edges and vertices
      const std::int64_t cx = r.range(0, 2 * W), cy = r.range(0, 2 * H);
      for (int k = 0; k < 3; ++k) { t.x[k] = 128 * (cx + r.range(-24, 24)); t.y[k] = 128 * (cy + r.range(-24, 24)); }
      break;
    }
    case 5: {  // exactly collinear in fixed point, or with a repeated vertex
      around(30 * 256);
      const std::int64_t k = r.range(-2, 2);
      t.x[2] = t.x[0] + k * (t.x[1] - t.x[0]);
      t.y[2] = t.y[0] + k * (t.y[1] - t.y[0]);
      break;
    }
    case 6: {  // long and a few units thin
      t.x[0] = r.range(-w256 / 4, w256 + w256 / 4); t.y[0] = r.range(-h256 / 4, h256 + h256 / 4);
      t.x[1] = r.range(-w256 / 4, w256 + w256 / 4); t.y[1] = r.range(-h256 / 4, h256 + h256 / 4);
      const std::int64_t f = r.range(1, 4), s = r.range(0, 1) ? 1 : -1;
      const std::int64_t dx = t.x[1] - t.x[0], dy = t.y[1] - t.y[0];
      const std::int64_t m = r.range(0, 255);
      // A point near the segment, off it by a fraction of a unit-normal step.
      t.x[2] = t.x[0] + dx * m / 256 - s * f * (dy > 0 ? 1 : dy < 0 ? -1 : 0);
      t.y[2] = t.y[0] + dy * m / 256 + s * f * (dx > 0 ? 1 : dx < 0 ? -1 : 0);
      break;
    }
    case 7: {  // right triangles with axis-aligned legs through pixel centres
      const std::int64_t x0 = 256 * r.range(-2, W + 2) + 128, y0 = 256 * r.range(-2, H + 2) + 128;
      const std::int64_t ex = 256 * r.range(-20, 20), ey = 256 * r.range(-20, 20);
      t.x[0] = x0; t.y[0] = y0; t.x[1] = x0 + ex; t.y[1] = y0; t.x[2] = x0; t.y[2] = y0 + ey;
      break;
    }
    case 8: {  // straddling the viewport border
      around(20 * 256);
      // Move vertex 0 onto one of the four borders (the other two follow).
      const std::int64_t side = r.range(0, 3);
      const std::int64_t dx = side == 0 ? -t.x[0] : side == 2 ? w256 - t.x[0] : 0;
      const std::int64_t dy = side == 1 ? -t.y[0] : side == 3 ? h256 - t.y[0] : 0;
      for (int k = 0; k < 3; ++k) { t.x[k] += dx; t.y[k] += dy; }
      break;
    }
  }
  if (r.range(0, 1)) { std::swap(t.x[1], t.x[2]); std::swap(t.y[1], t.y[2]); }  // both windings
  for (int k = 0; k < 3; ++k) {
    t.z_ndc[k] = static_cast<float>(r.unit() * 1.8 - 0.9);
    t.w[k] = random_w ? static_cast<float>(0.5 + 3.5 * r.unit()) : 1.0f;
  }
  return t;
}

// Window (fixed point) -> clip with the vertex's w: the divide and viewport transform bring back
// the same fixed-point value (error < 0.01 unit, far from a rounding tie at half a unit).
glm::vec4 to_clip(const Tri& t, int k, const Viewport& vp) {
  const double xn = (static_cast<double>(t.x[k]) / 256.0 - vp.x) * 2.0 / vp.width - 1.0;
  const double yn = (static_cast<double>(t.y[k]) / 256.0 - vp.y) * 2.0 / vp.height - 1.0;
  const double w = t.w[k];
  return glm::vec4(static_cast<float>(xn * w), static_cast<float>(yn * w), static_cast<float>(t.z_ndc[k] * w),
                   static_cast<float>(w));
}

struct V { glm::vec4 position; };
struct PosVS { V operator()(const glm::vec4& p) const { V v; v.position = p; return v; } };
struct OneFS { glm::vec4 operator()(const V&, const FragCoord&) const { return glm::vec4(1.0f); } };

Pipeline make_pipeline(int threads) {
  PipelineOptions o;
  o.threads = threads;
  return Pipeline(o);
}

std::string describe(const Tri& t) {
  std::ostringstream os;
  os << kCategoryName[t.category] << " (";
  for (int k = 0; k < 3; ++k)
    os << t.x[k] << "/256," << t.y[k] << "/256 w=" << t.w[k] << (k < 2 ? "; " : ")");
  return os.str();
}

// Draws each triangle alone (additive R32F count) and through rasterize_triangle, and compares
// both with the reference, pixel for pixel over the whole framebuffer.
struct BatchResult {
  int draw_mismatches = 0, standalone_mismatches = 0, attribute_mismatches = 0;
  int covered_total = 0, empty_triangles = 0;
  std::array<int, kCategories> per_category{};
  std::string first_failures;
};

BatchResult run_batch(std::uint32_t seed, int count, bool random_w, const Viewport& vp, const RasterState& rs, int W, int H) {
  Rng rng(seed);
  FramebufferDesc d;
  d.width = W;
  d.height = H;
  d.color[0] = ColorFormat::R32F;
  d.depth = false;
  d.stencil = false;
  Framebuffer fb(d);
  DrawState st;
  st.viewport = vp;
  st.raster = rs;
  BlendState& b = st.blend[0];
  b.enable = true;
  b.src_rgb = b.dst_rgb = b.src_alpha = b.dst_alpha = BlendFactor::One;
  // One thread: a draw per triangle, so the pool's hand-off would dominate; threads are
  // covered by the single-draw and determinism tests.
  Pipeline p = make_pipeline(1);
  Rect rect = intersect(Rect{vp.x, vp.y, vp.width, vp.height}, fb.bounds());
  if (rs.scissor_test) rect = intersect(rect, rs.scissor);
  BatchResult res;
  std::ostringstream fails;
  int reported = 0;
  std::vector<std::uint8_t> want(static_cast<std::size_t>(W) * H, 0);
  for (int i = 0; i < count; ++i) {
    const Tri t = random_triangle(rng, W, H, random_w);
    ++res.per_category[t.category];
    const std::vector<int> ref = reference_coverage(t, rect, W);
    res.covered_total += static_cast<int>(ref.size());
    if (ref.empty()) ++res.empty_triangles;
    for (int idx : ref) want[idx] = 1;

    // 1. Pipeline::draw.
    const std::vector<glm::vec4> clip = {to_clip(t, 0, vp), to_clip(t, 1, vp), to_clip(t, 2, vp)};
    MeshView<glm::vec4> m;
    m.vertices = clip;
    p.draw(fb, st, m, PosVS{}, OneFS{});
    int bad = 0;
    std::ostringstream pix;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const std::size_t idx = static_cast<std::size_t>(y) * W + x;
        const float got = fb.color(0).load(x, y).r;
        if (got != static_cast<float>(want[idx])) {
          if (bad < 6) pix << " (" << x << "," << y << ") got " << got << " want " << int{want[idx]};
          ++bad;
        }
        if (got != 0.0f) fb.color(0).store(x, y, glm::vec4(0.0f));
      }
    if (bad) {
      ++res.draw_mismatches;
      if (reported++ < 8) fails << "\n  draw #" << i << " " << describe(t) << ": " << bad << " px:" << pix.str();
    }

    // 2. The standalone rasterizer, with its barycentrics and depth.
    const std::vector<RasterFragment> frags = rasterize_triangle({clip[0], clip[1], clip[2]}, vp, rs);
    std::vector<int> got;
    for (const RasterFragment& f : frags) got.push_back(f.y * W + f.x);
    std::vector<int> sorted = got;
    std::sort(sorted.begin(), sorted.end());
    if (sorted != ref) {
      ++res.standalone_mismatches;
      if (reported++ < 8)
        fails << "\n  rasterize_triangle #" << i << " " << describe(t) << ": " << sorted.size() << " fragments, reference "
              << ref.size();
    }
    for (const RasterFragment& f : frags) {
      double lam[3], q[3], qs = 0.0;
      for (int k = 0; k < 3; ++k) { lam[k] = ref_barycentric(t, k, f.x, f.y); q[k] = lam[k] / t.w[k]; qs += q[k]; }
      double z = 0.0;
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        z += lam[k] * (0.5 * t.z_ndc[k] + 0.5);
        ok = ok && std::abs(f.linear_barycentric[k] - lam[k]) <= 2e-6 && std::abs(f.barycentric[k] - q[k] / qs) <= 4e-6;
      }
      ok = ok && std::abs(f.depth - z) <= 2e-6;
      if (!ok) {
        if (res.attribute_mismatches++ == 0)
          fails << "\n  barycentric/depth #" << i << " " << describe(t) << " at " << f.x << "," << f.y << ": lin ("
                << f.linear_barycentric.x << "," << f.linear_barycentric.y << "," << f.linear_barycentric.z << ") want ("
                << lam[0] << "," << lam[1] << "," << lam[2] << ") depth " << f.depth << " want " << z;
        break;
      }
    }
    for (int idx : ref) want[idx] = 0;
  }
  res.first_failures = fails.str();
  return res;
}

void expect_batch(const BatchResult& r, int count) {
  EXPECT_EQ(r.draw_mismatches, 0) << r.first_failures;
  EXPECT_EQ(r.standalone_mismatches, 0) << r.first_failures;
  EXPECT_EQ(r.attribute_mismatches, 0) << r.first_failures;
  // The generator really produced the mix it claims: every category, empty and non-empty results.
  for (int c = 0; c < kCategories; ++c) EXPECT_GT(r.per_category[c], count / (3 * kCategories)) << kCategoryName[c];
  EXPECT_GT(r.empty_triangles, count / 20);
  EXPECT_GT(r.covered_total, count * 10);
}

constexpr int kW = 128, kH = 96;

Viewport full(int W, int H) {
  Viewport vp;
  vp.width = W;
  vp.height = H;
  return vp;
}

}  // namespace

TEST(RasterOracle, SnapIsRoundToNearestTiesUp) {
  // snap = floor(x * 256 + 0.5), as raster.h documents.
  EXPECT_EQ(snap(0.0), 0);
  EXPECT_EQ(snap(10.0), 2560);
  EXPECT_EQ(snap(0.5 / 256.0), 1);
  EXPECT_EQ(snap(1.5 / 256.0), 2);
  EXPECT_EQ(snap(-0.5 / 256.0), 0);
  EXPECT_EQ(snap(-1.5 / 256.0), -1);
  EXPECT_EQ(snap(0.49 / 256.0), 0);
  EXPECT_EQ(snap(-0.51 / 256.0), -1);
  EXPECT_EQ(snap(5.5), 1408);
  for (double v : {-1000.3, -3.7, 0.123, 77.777, 16000.01}) EXPECT_EQ(snap(v), snap_ref(v)) << v;
}

TEST(RasterOracle, SignedAreaIsPositiveCounterClockwise) {
  WindowVertex w[3];
  w[0].x = 1.0; w[0].y = 1.0;
  w[1].x = 5.0; w[1].y = 1.0;
  w[2].x = 1.0; w[2].y = 3.0;
  EXPECT_EQ(signed_area2(w), 4 * 256 * 2 * 256);
  std::swap(w[1], w[2]);
  EXPECT_EQ(signed_area2(w), -4 * 256 * 2 * 256);
}

TEST(RasterOracle, RandomTrianglesUnitW) {
  constexpr int kCount = 5000;
  const BatchResult r = run_batch(20240601u, kCount, false, full(kW, kH), RasterState{}, kW, kH);
  expect_batch(r, kCount);
}

TEST(RasterOracle, RandomTrianglesRandomW) {
  // Same window-space shapes with w in [0.5, 4] and clip positions scaled by w: the divide must
  // land on the same fixed-point vertices, so coverage is unchanged.
  constexpr int kCount = 5000;
  const BatchResult r = run_batch(777001u, kCount, true, full(kW, kH), RasterState{}, kW, kH);
  expect_batch(r, kCount);
}

TEST(RasterOracle, RandomTrianglesViewportOffsetAndScissor) {
  constexpr int kCount = 1500;
  Viewport vp;
  vp.x = 13;
  vp.y = 7;
  vp.width = 100;
  vp.height = 80;
  RasterState rs;
  rs.scissor_test = true;
  rs.scissor = Rect{20, 3, 90, 70};
  const BatchResult r = run_batch(4242u, kCount, true, vp, rs, kW, kH);
  EXPECT_EQ(r.draw_mismatches, 0) << r.first_failures;
  EXPECT_EQ(r.standalone_mismatches, 0) << r.first_failures;
  EXPECT_EQ(r.attribute_mismatches, 0) << r.first_failures;
  EXPECT_GT(r.covered_total, kCount * 5);
}

TEST(RasterOracle, AllTrianglesInOneDrawSumToTheReference) {
  // One draw of 5000 triangles (binning, many tiles, both windings): the additive count image
  // equals the sum of the reference coverages.
  constexpr int kCount = 5000;
  constexpr int W = 200, H = 136;  // 4 x 3 tiles, partial at the right and top
  Rng rng(99u);
  std::vector<glm::vec4> clip;
  std::vector<float> want(static_cast<std::size_t>(W) * H, 0.0f);
  const Viewport vp = full(W, H);
  for (int i = 0; i < kCount; ++i) {
    const Tri t = random_triangle(rng, W, H, i % 2 == 1);
    for (int k = 0; k < 3; ++k) clip.push_back(to_clip(t, k, vp));
    for (int idx : reference_coverage(t, Rect{0, 0, W, H}, W)) want[idx] += 1.0f;
  }
  FramebufferDesc d;
  d.width = W;
  d.height = H;
  d.color[0] = ColorFormat::R32F;
  Framebuffer fb(d);
  DrawState st;
  BlendState& b = st.blend[0];
  b.enable = true;
  b.src_rgb = b.dst_rgb = b.src_alpha = b.dst_alpha = BlendFactor::One;
  Pipeline p = make_pipeline(3);
  MeshView<glm::vec4> m;
  m.vertices = clip;
  const DrawStats s = p.draw(fb, st, m, PosVS{}, OneFS{});
  int bad = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float got = fb.color(0).load(x, y).r, w = want[static_cast<std::size_t>(y) * W + x];
      if (got != w && bad++ < 10) ADD_FAILURE() << "pixel " << x << "," << y << " got " << got << " want " << w;
    }
  EXPECT_EQ(bad, 0);
  double sum = 0;
  for (float v : want) sum += v;
  EXPECT_EQ(static_cast<double>(s.fragments), sum);
}

TEST(RasterOracle, RecordedSetupsWalkedByCoveredSpanAreTheReferenceCoverage) {
  // The overdraw pictures of `render --dump-passes` count each pixel from the draw's recorded
  // setups (DrawRecord::rasterized) by covered_span: the count image must be the sum of the
  // reference coverages, row by row as covers() says pixel by pixel, and its total the draw's
  // fragment statistic. Both windings, back faces culled, a scissor.
  constexpr int kCount = 3000;
  constexpr int W = 200, H = 136;
  Rng rng(2026u);
  std::vector<glm::vec4> clip;
  const Viewport vp = full(W, H);
  const Rect scissor{7, 5, 181, 120};
  std::vector<std::uint32_t> want(static_cast<std::size_t>(W) * H, 0);
  for (int i = 0; i < kCount; ++i) {
    const Tri t = random_triangle(rng, W, H, i % 2 == 1);
    for (int k = 0; k < 3; ++k) clip.push_back(to_clip(t, k, vp));
    const std::int64_t area = (t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - (t.x[2] - t.x[0]) * (t.y[1] - t.y[0]);
    if (area <= 0) continue;   // culled: clockwise in y-up window space is a back face
    for (int idx : reference_coverage(t, scissor, W)) ++want[static_cast<std::size_t>(idx)];
  }
  FramebufferDesc d;
  d.width = W;
  d.height = H;
  d.color[0] = ColorFormat::R32F;
  Framebuffer fb(d);
  DrawState st;
  st.raster.cull = CullMode::Back;
  st.raster.scissor_test = true;
  st.raster.scissor = scissor;
  Pipeline p = make_pipeline(2);
  DrawRecord rec;
  p.set_record(&rec);
  MeshView<glm::vec4> m;
  m.vertices = clip;
  const DrawStats s = p.draw(fb, st, m, PosVS{}, OneFS{});
  std::vector<std::uint32_t> spans(want.size(), 0), pixels(want.size(), 0);
  for (const TriangleSetup& t : rec.rasterized) {
    for (int y = 0; y < H; ++y) {
      int x0 = 0, x1 = -1;
      if (covered_span(t, y, x0, x1))
        for (int x = x0; x <= x1; ++x) ++spans[static_cast<std::size_t>(y) * W + x];
      for (int x = 0; x < W; ++x) pixels[static_cast<std::size_t>(y) * W + x] += covers(t, x, y) ? 1u : 0u;
    }
  }
  int bad = 0;
  std::uint64_t total = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      total += spans[i];
      if ((spans[i] != want[i] || pixels[i] != want[i]) && bad++ < 10)
        ADD_FAILURE() << "pixel " << x << "," << y << ": spans " << spans[i] << ", covers " << pixels[i] << ", reference " << want[i];
    }
  EXPECT_EQ(bad, 0);
  EXPECT_EQ(total, s.fragments);
  EXPECT_GT(s.triangles_culled, 0u);
}

// =======================================================================================
// Determinism (design contract 1): the same frame for 1, 2, 3 and 8 threads, byte for byte.

namespace {

struct CV {
  glm::vec4 position;
  glm::vec4 color;
};
struct CVS { CV operator()(const CV& v) const { return v; } };
struct SceneFS {
  FragmentOutput operator()(const CV& v, const FragCoord& f, const Quad<CV>& q) const {
    FragmentOutput o;
    o.color[0] = v.color;
    o.color[1] = glm::vec4(v.color.r * 0.37f + 0.01f, q.dfdx().color.g, q.dfdy().color.b, f.coord.z);
    return o;
  }
};

struct Scene {
  std::vector<CV> triangles, lines, points;
};

Scene make_scene(int W, int H) {
  Rng r(31337u);
  Scene s;
  const Viewport vp = full(W, H);
  auto color = [&] {
    return glm::vec4(static_cast<float>(r.unit()), static_cast<float>(r.unit()), static_cast<float>(r.unit()),
                     static_cast<float>(0.2 + 0.8 * r.unit()));
  };
  for (int i = 0; i < 3000; ++i) {
    const Tri t = random_triangle(r, W, H, i % 3 == 0);
    for (int k = 0; k < 3; ++k) {
      CV v;
      v.position = to_clip(t, k, vp);
      v.color = color();
      s.triangles.push_back(v);
    }
  }
  for (int i = 0; i < 600; ++i) {
    CV v;
    v.position = glm::vec4(static_cast<float>(r.unit() * 2.4 - 1.2), static_cast<float>(r.unit() * 2.4 - 1.2),
                           static_cast<float>(r.unit() * 1.8 - 0.9), 1.0f);
    v.color = color();
    s.lines.push_back(v);
    v.position.x *= 0.9f;
    s.points.push_back(v);
  }
  return s;
}

struct Frame {
  testing_support::FrameBytes bytes;   // colour 0 is RGBA8, colour 1 RGBA32F
  std::uint64_t fragments = 0, passed = 0, depth_failed = 0;
};

Frame render(const Scene& sc, int W, int H, const PipelineOptions& opt) {
  Framebuffer fb = testing_support::make_mrt_frame(W, H);
  DrawState st;
  st.depth.test = true;
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::IncrWrap;
  st.stencil.front.dpfail = StencilOp::DecrWrap;
  st.stencil.back.dppass = StencilOp::Invert;
  st.stencil.back.dpfail = StencilOp::Incr;
  st.blend[0].enable = true;
  st.blend[0].src_rgb = BlendFactor::SrcAlpha;
  st.blend[0].dst_rgb = BlendFactor::OneMinusSrcAlpha;
  st.blend[1].enable = true;
  st.blend[1].src_rgb = st.blend[1].dst_rgb = st.blend[1].src_alpha = st.blend[1].dst_alpha = BlendFactor::One;
  st.depth.func = CompareFunc::LEqual;
  Pipeline p(opt);
  Frame f;
  auto draw = [&](const std::vector<CV>& v, Topology topo) {
    MeshView<CV> m;
    m.vertices = v;
    m.topology = topo;
    const DrawStats s = p.draw(fb, st, m, CVS{}, SceneFS{});
    f.fragments += s.fragments;
    f.passed += s.fragments_passed;
    f.depth_failed += s.depth_failed;
  };
  draw(sc.triangles, Topology::Triangles);
  st.raster.point_size = 3.0f;
  draw(sc.lines, Topology::LineStrip);
  draw(sc.points, Topology::Points);
  st.raster.polygon_offset = true;
  st.raster.offset_factor = -1.0f;
  st.raster.offset_units = -2.0f;
  st.raster.cull = CullMode::Back;
  draw(sc.triangles, Topology::Triangles);
  f.bytes = testing_support::FrameBytes::of(fb);
  return f;
}

::testing::AssertionResult same_frame(const Frame& a, const Frame& b) { return testing_support::same_bytes(a.bytes, b.bytes); }

}  // namespace

TEST(RasterDeterminism, SameBytesForAnyThreadCount) {
  constexpr int W = 200, H = 150;
  const Scene sc = make_scene(W, H);
  PipelineOptions o;
  o.threads = 1;
  const Frame ref = render(sc, W, H, o);
  // The scene is not trivial: many fragments pass, many fail depth, blending accumulates.
  EXPECT_GT(ref.passed, 100000u);
  EXPECT_GT(ref.depth_failed, 10000u);
  for (int threads : {2, 3, 8}) {
    SCOPED_TRACE(threads);
    o.threads = threads;
    const Frame f = render(sc, W, H, o);
    EXPECT_TRUE(same_frame(f, ref));
    EXPECT_EQ(f.fragments, ref.fragments);
    EXPECT_EQ(f.passed, ref.passed);
    EXPECT_EQ(f.depth_failed, ref.depth_failed);
  }
}

TEST(RasterDeterminism, SkipsDoNotChangeTheFrame) {
  // Design contract 4: early depth/stencil tests and empty-tile skipping are invisible.
  constexpr int W = 200, H = 150;
  const Scene sc = make_scene(W, H);
  PipelineOptions o;
  o.threads = 3;
  const Frame ref = render(sc, W, H, o);
  o.early_tests = false;
  EXPECT_TRUE(same_frame(render(sc, W, H, o), ref));
  o.early_tests = true;
  o.skip_empty_tiles = false;
  EXPECT_TRUE(same_frame(render(sc, W, H, o), ref));
}
