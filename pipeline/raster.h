// Rasterization: the perspective divide and viewport transform, triangle setup in 8-bit
// sub-pixel fixed point with integer edge functions and the top-left rule, and the
// documented rules for lines and points.
//
// Window coordinates are GL's: origin at the bottom-left, y up, pixel centres at +0.5.
// Precision argument: after guard-band clipping |x|, |y| < 2^16 px, so snapped coordinates
// are below 2^24 in magnitude and an edge function a*x + b*y + c (|a|, |b| < 2^25,
// |x|, |y| < 2^24, |c| < 2^50) is below 2^52: exact in int64 and exact as a double.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/clip.h"
#include "pipeline/state.h"

namespace penumbra {

inline constexpr int kSubPixelBits = 8;
inline constexpr std::int64_t kSubPixelScale = 1 << kSubPixelBits;
inline constexpr std::int64_t kHalfPixel = kSubPixelScale / 2;

// A vertex after the divide and the viewport / depth-range transform (GL 4.6 §13.8).
struct WindowVertex {
  double x = 0, y = 0;   // window coordinates in pixels
  float z = 0;           // window depth
  float inv_w = 1;       // 1 / w_clip, for perspective-correct interpolation
};

// Requires p.w >= kMinW (guaranteed after clipping).
WindowVertex to_window(const glm::vec4& p, const Viewport& vp);

// Round to the nearest 1/256 pixel, ties away from -inf (floor(x * 256 + 0.5)).
std::int64_t snap(double window_coord);

struct TriangleSetup {
  std::int64_t X[3], Y[3];       // snapped, oriented so that area2 > 0
  float z[3];
  float inv_w[3];
  // Edge i is opposite vertex i: E_i(P) = a[i] * Px + b[i] * Py + c[i] (fixed point), > 0 inside.
  std::int64_t a[3], b[3], c[3];
  // 0 for top-left edges, -1 otherwise: a pixel centre is covered iff E_i + bias[i] >= 0 for all i.
  std::int64_t bias[3];
  std::int64_t area2;            // twice the signed area, > 0
  double inv_area2;
  int x0, y0, x1, y1;            // pixel bounds, inclusive, already clipped to the raster rect
  std::uint8_t order[3];         // setup vertex k came from input vertex order[k]
  bool front_facing;
  float depth_offset;            // polygon offset, added to every fragment's depth

  std::int64_t edge(int i, std::int64_t px, std::int64_t py) const { return a[i] * px + b[i] * py + c[i]; }
};

enum class SetupResult : std::uint8_t { Ok, Degenerate, Culled, Empty };

// Twice the signed area of the snapped triangle (positive = counter-clockwise, y up).
std::int64_t signed_area2(const WindowVertex w[3]);

// Sets up a triangle for rasterization inside `rect` (viewport ∩ scissor ∩ framebuffer).
// `facing_area2` is the signed area that decides facing: the triangle's own, or for a
// sub-triangle of a clipped polygon the polygon's; a sub-triangle whose own sign disagrees
// is an artefact of snapping and covers nothing.
SetupResult setup_triangle(const WindowVertex w[3], std::int64_t facing_area2, const RasterState& rs,
                           const Rect& rect, TriangleSetup& out);

// Pixel centre of pixel (x, y) in fixed point.
inline std::int64_t centre_fixed(int p) { return static_cast<std::int64_t>(p) * kSubPixelScale + kHalfPixel; }

// Whether the triangle covers pixel (x, y): inside its bounds and E_i + bias_i >= 0 at the
// pixel centre for every edge (the top-left rule), the test every triangle walk makes.
inline bool covers(const TriangleSetup& t, int x, int y) {
  if (x < t.x0 || x > t.x1 || y < t.y0 || y > t.y1) return false;
  const std::int64_t px = centre_fixed(x), py = centre_fixed(y);
  for (int k = 0; k < 3; ++k)
    if (t.edge(k, px, py) + t.bias[k] < 0) return false;
  return true;
}

// The pixels of row y the triangle covers, x0 <= x <= x1 (false: none): the same pixels as
// covers(), from each edge's inequality solved for x in exact integer arithmetic.
inline bool covered_span(const TriangleSetup& t, int y, int& x0, int& x1) {
  if (y < t.y0 || y > t.y1) return false;
  std::int64_t lo = t.x0, hi = t.x1;
  const std::int64_t py = centre_fixed(y);
  auto floor_div = [](std::int64_t n, std::int64_t d) {   // d > 0
    return n >= 0 ? n / d : -((-n + d - 1) / d);
  };
  for (int k = 0; k < 3; ++k) {
    // a (256 x + 128) + b py + c + bias >= 0  <=>  256 a x >= r.
    const std::int64_t r = -(t.a[k] * kHalfPixel + t.b[k] * py + t.c[k] + t.bias[k]);
    const std::int64_t d = t.a[k] * kSubPixelScale;
    if (d > 0) lo = std::max(lo, -floor_div(-r, d));      // x >= ceil(r / d)
    else if (d < 0) hi = std::min(hi, floor_div(-r, -d));  // x <= floor(r / d), d < 0
    else if (r > 0) return false;
  }
  if (lo > hi) return false;
  x0 = static_cast<int>(lo);
  x1 = static_cast<int>(hi);
  return true;
}

// Screen-space (linear) barycentrics of a covered pixel from its edge values, in setup order.
inline void linear_barycentrics(const TriangleSetup& t, const std::int64_t e[3], float lin[3]) {
  lin[0] = static_cast<float>(static_cast<double>(e[0]) * t.inv_area2);
  lin[1] = static_cast<float>(static_cast<double>(e[1]) * t.inv_area2);
  lin[2] = static_cast<float>(static_cast<double>(e[2]) * t.inv_area2);
}

// Perspective-correct weights (GL 4.6 eq. 14.9) from linear ones; falls back to the linear
// weights where the denominator is not positive (helper lanes outside the triangle).
inline void perspective_weights(const float lin[3], const float inv_w[3], float persp[3]) {
  const float p0 = lin[0] * inv_w[0], p1 = lin[1] * inv_w[1], p2 = lin[2] * inv_w[2];
  const float s = p0 + p1 + p2;
  if (s > 0.0f && s < 3.0e38f) {
    const float r = 1.0f / s;
    persp[0] = p0 * r; persp[1] = p1 * r; persp[2] = p2 * r;
  } else {
    persp[0] = lin[0]; persp[1] = lin[1]; persp[2] = lin[2];
  }
}

inline float interpolate_depth(const TriangleSetup& t, const float lin[3]) {
  return lin[0] * t.z[0] + lin[1] * t.z[1] + lin[2] * t.z[2] + t.depth_offset;
}

// Lines (documented rule, a form of GL's diamond-exit that GL 4.6 §14.5.1 permits): an
// x-major segment (|dx| >= |dy|) produces one fragment in each pixel column whose centre
// lies in the half-open span [start, end) along its direction of travel, in the row whose
// span [r, r + 1) contains the segment's y at that centre; y-major segments likewise with
// the axes swapped. The end pixel is excluded, so line strips touch each joint once.
struct LineSetup {
  std::int64_t X[2], Y[2];       // snapped
  float z[2], inv_w[2];
  bool x_major;
  int x0, y0, x1, y1;            // pixel bounds, inclusive, clipped to the raster rect
};

bool setup_line(const WindowVertex& a, const WindowVertex& b, const Rect& rect, LineSetup& out);

// Calls f(x, y, t) for each fragment inside `rect`, t in [0, 1) the linear parameter along
// the segment from vertex 0, in order of travel.
template <class F>
void rasterize_line(const LineSetup& l, const Rect& rect, F&& f) {
  const int major = l.x_major ? 0 : 1;
  const std::int64_t M0 = major == 0 ? l.X[0] : l.Y[0], M1 = major == 0 ? l.X[1] : l.Y[1];
  const std::int64_t m0 = major == 0 ? l.Y[0] : l.X[0], m1 = major == 0 ? l.Y[1] : l.X[1];
  const std::int64_t dM = M1 - M0, dm = m1 - m0;
  if (dM == 0) return;
  const int step = dM > 0 ? 1 : -1;
  // First and last pixel index along the major axis whose centre is in [M0, M1) (or (M1, M0]).
  auto ceil_div = [](std::int64_t n, std::int64_t d) { return n >= 0 ? (n + d - 1) / d : -((-n) / d); };
  auto floor_div = [](std::int64_t n, std::int64_t d) { return n >= 0 ? n / d : -((-n + d - 1) / d); };
  std::int64_t first, last;
  if (step > 0) {
    first = ceil_div(M0 - kHalfPixel, kSubPixelScale);      // centre >= M0
    last = ceil_div(M1 - kHalfPixel, kSubPixelScale) - 1;   // centre < M1
  } else {
    first = floor_div(M0 - kHalfPixel, kSubPixelScale);     // centre <= M0
    last = floor_div(M1 - kHalfPixel, kSubPixelScale) + 1;  // centre > M1
  }
  const int lo_major = major == 0 ? rect.x : rect.y, hi_major = (major == 0 ? rect.x + rect.width : rect.y + rect.height) - 1;
  const int lo_minor = major == 0 ? rect.y : rect.x, hi_minor = (major == 0 ? rect.y + rect.height : rect.x + rect.width) - 1;
  for (std::int64_t p = first; step > 0 ? p <= last : p >= last; p += step) {
    if (p < lo_major || p > hi_major) continue;
    const std::int64_t C = p * kSubPixelScale + kHalfPixel;
    // Minor coordinate at the centre: m0 + (C - M0) * dm / dM, floored to a pixel row, in exact
    // integer arithmetic (numerator < 2^50).
    const std::int64_t num = m0 * dM + (C - M0) * dm;   // = m(C) * dM
    const std::int64_t den = dM * kSubPixelScale;
    const std::int64_t q = den > 0 ? floor_div(num, den) : floor_div(-num, -den);
    if (q < lo_minor || q > hi_minor) continue;
    const float t = static_cast<float>(static_cast<double>(C - M0) / static_cast<double>(dM));
    if (major == 0) f(static_cast<int>(p), static_cast<int>(q), t);
    else f(static_cast<int>(q), static_cast<int>(p), t);
  }
}

// The widest point drawn (GL_POINT_SIZE_RANGE's upper end; GL 4.6 §14.4 clamps to the range).
inline constexpr float kMaxPointSize = 2048.0f;

// A point size as rasterized: clamped to [1, kMaxPointSize]; NaN is 1. Without the upper end an
// infinite or 1e30 size made the point's pixel bounds overflow int (a fuzz finding, bench/FUZZ.md).
constexpr float clamp_point_size(float size) { return size > 1.0f ? (size < kMaxPointSize ? size : kMaxPointSize) : 1.0f; }

// Points: a square of side `size` pixels centred on the vertex; a pixel is covered when its
// centre lies in [x - size/2, x + size/2) x [y - size/2, y + size/2) (GL 4.6 §14.4).
template <class F>
void rasterize_point(const WindowVertex& v, float size, const Rect& rect, F&& f) {
  const double h = 0.5 * static_cast<double>(clamp_point_size(size));
  const std::int64_t lo_x = snap(v.x - h), hi_x = snap(v.x + h), lo_y = snap(v.y - h), hi_y = snap(v.y + h);
  const std::int64_t px0 = (lo_x - kHalfPixel + kSubPixelScale - 1) >> kSubPixelBits;  // first centre >= lo
  const std::int64_t py0 = (lo_y - kHalfPixel + kSubPixelScale - 1) >> kSubPixelBits;
  for (std::int64_t y = std::max<std::int64_t>(py0, rect.y); y < rect.y + rect.height; ++y) {
    if (centre_fixed(static_cast<int>(y)) >= hi_y) break;
    for (std::int64_t x = std::max<std::int64_t>(px0, rect.x); x < rect.x + rect.width; ++x) {
      if (centre_fixed(static_cast<int>(x)) >= hi_x) break;
      f(static_cast<int>(x), static_cast<int>(y));
    }
  }
}

// One fragment produced by the standalone rasterizer.
struct RasterFragment {
  int x = 0, y = 0;
  glm::vec3 barycentric{0};        // perspective-correct, relative to the input vertices
  glm::vec3 linear_barycentric{0}; // screen-space, relative to the input vertices
  float depth = 0;                 // window depth with polygon offset, not yet clamped
  bool front_facing = true;
};

// The rasterizer on its own, for tests and teaching: clips a clip-space triangle, sets it up
// and returns every covered pixel of the viewport (scissored when enabled), in row order.
std::vector<RasterFragment> rasterize_triangle(const std::array<glm::vec4, 3>& clip, const Viewport& vp,
                                               const RasterState& rs = {});

}  // namespace penumbra
