// Triangle and line setup, and the standalone triangle rasterizer.
#include "pipeline/raster.h"

#include <algorithm>
#include <cmath>

#include "pipeline/framebuffer.h"

namespace penumbra {

WindowVertex to_window(const glm::vec4& p, const Viewport& vp) {
  // Double precision: window coordinates reach 2^16 px and must keep 8 fractional bits.
  const double inv_w = 1.0 / static_cast<double>(p.w);
  const double xn = p.x * inv_w, yn = p.y * inv_w, zn = p.z * inv_w;
  WindowVertex w;
  w.x = vp.x + (xn + 1.0) * 0.5 * vp.width;
  w.y = vp.y + (yn + 1.0) * 0.5 * vp.height;
  // Depth range transform (GL 4.6 eq. 13.8; with GL_ZERO_TO_ONE z_ndc itself). Under depth
  // clamp z_ndc is unbounded; keep it finite so interpolation stays finite, the fragment's
  // depth is clamped later anyway.
  const double zr = vp.clip_depth == ClipDepth::ZeroToOne ? zn : (zn + 1.0) * 0.5;
  double z = vp.near + (static_cast<double>(vp.far) - vp.near) * zr;
  z = std::clamp(z, -1e30, 1e30);
  w.z = static_cast<float>(z);
  w.inv_w = static_cast<float>(std::min(inv_w, 1e30));
  return w;
}

// Saturating: guard-band clipping keeps |v| < 2^16 px up to the rounding of the clip's float
// arithmetic, which at coordinates of 1e33 leaves 1e20 px (found by tests/fuzz/fuzz_draw).
// Such a vertex is clamped to 2^18 px (2^26 in fixed point; NaN to 0), so the conversion is
// defined and edge-function products stay below 2^55. Legitimate input never reaches the clamp.
std::int64_t snap(double v) {
  constexpr double kMax = 67108864.0;   // 2^26
  const double f = std::floor(v * kSubPixelScale + 0.5);
  return static_cast<std::int64_t>(f > -kMax ? (f < kMax ? f : kMax) : (f == f ? -kMax : 0.0));
}

std::int64_t signed_area2(const WindowVertex w[3]) {
  const std::int64_t x0 = snap(w[0].x), y0 = snap(w[0].y);
  const std::int64_t x1 = snap(w[1].x), y1 = snap(w[1].y);
  const std::int64_t x2 = snap(w[2].x), y2 = snap(w[2].y);
  return (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
}

SetupResult setup_triangle(const WindowVertex w[3], std::int64_t facing_area2, const RasterState& rs,
                           const Rect& rect, TriangleSetup& t) {
  std::int64_t X[3], Y[3];
  for (int i = 0; i < 3; ++i) { X[i] = snap(w[i].x); Y[i] = snap(w[i].y); }
  const std::int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
  if (area == 0 || facing_area2 == 0) return SetupResult::Degenerate;
  if ((area > 0) != (facing_area2 > 0)) return SetupResult::Degenerate;

  // Facing (GL 4.6 §14.6.1): counter-clockwise in window coordinates is front for GL_CCW.
  const bool ccw = facing_area2 > 0;
  t.front_facing = rs.front_face == FrontFace::CCW ? ccw : !ccw;
  switch (rs.cull) {
    case CullMode::None: break;
    case CullMode::Back: if (!t.front_facing) return SetupResult::Culled; break;
    case CullMode::Front: if (t.front_facing) return SetupResult::Culled; break;
    case CullMode::FrontAndBack: return SetupResult::Culled;
  }

  // Orient counter-clockwise so that the inside is E > 0 for every edge, starting at the vertex
  // with the smallest snapped (X, Y): the setup (and so every edge value, depth and weight the
  // walk computes) is then a function of the three vertices alone, the same for any order they
  // came in and for the reversed triangle (only the facing differs). Two copies of a triangle
  // with opposite windings rasterize to bit-identical fragments, so a shadow volume's opposite
  // side quads cancel in the stencil exactly.
  std::uint8_t ord[3] = {0, static_cast<std::uint8_t>(area > 0 ? 1 : 2), static_cast<std::uint8_t>(area > 0 ? 2 : 1)};
  int first = 0;
  for (int k = 1; k < 3; ++k) {
    const int a = ord[k], b = ord[first];
    if (X[a] < X[b] || (X[a] == X[b] && Y[a] < Y[b])) first = k;
  }
  if (first != 0) {
    const std::uint8_t r[3] = {ord[first], ord[(first + 1) % 3], ord[(first + 2) % 3]};
    ord[0] = r[0];
    ord[1] = r[1];
    ord[2] = r[2];
  }
  for (int k = 0; k < 3; ++k) {
    t.order[k] = ord[k];
    t.X[k] = X[ord[k]];
    t.Y[k] = Y[ord[k]];
    t.z[k] = w[ord[k]].z;
    t.inv_w[k] = w[ord[k]].inv_w;
  }
  t.area2 = area > 0 ? area : -area;
  t.inv_area2 = 1.0 / static_cast<double>(t.area2);

  for (int i = 0; i < 3; ++i) {
    const int p = (i + 1) % 3, q = (i + 2) % 3;
    const std::int64_t dx = t.X[q] - t.X[p], dy = t.Y[q] - t.Y[p];
    t.a[i] = -dy;
    t.b[i] = dx;
    t.c[i] = -(t.a[i] * t.X[p] + t.b[i] * t.Y[p]);
    // Top-left rule (D3D's, in GL's y-up window space): with the inside on the left of
    // p->q, an edge going down (dy < 0) is a left edge, a horizontal edge going toward -x
    // (dy == 0, dx < 0) is a top edge. A shared edge runs the other way in the neighbour, so
    // exactly one of the two triangles owns the pixel centres on it.
    const bool top_left = dy < 0 || (dy == 0 && dx < 0);
    t.bias[i] = top_left ? 0 : -1;
  }

  // Pixel bounds: centres c with min <= c <= max, clipped to the raster rect.
  const std::int64_t minx = std::min({t.X[0], t.X[1], t.X[2]}), maxx = std::max({t.X[0], t.X[1], t.X[2]});
  const std::int64_t miny = std::min({t.Y[0], t.Y[1], t.Y[2]}), maxy = std::max({t.Y[0], t.Y[1], t.Y[2]});
  auto first_centre = [](std::int64_t v) {  // smallest p with p*256+128 >= v
    const std::int64_t n = v - kHalfPixel;
    return n >= 0 ? (n + kSubPixelScale - 1) / kSubPixelScale : -((-n) / kSubPixelScale);
  };
  auto last_centre = [](std::int64_t v) {  // largest p with p*256+128 <= v
    const std::int64_t n = v - kHalfPixel;
    return n >= 0 ? n / kSubPixelScale : -((-n + kSubPixelScale - 1) / kSubPixelScale);
  };
  const std::int64_t bx0 = std::max<std::int64_t>(first_centre(minx), rect.x);
  const std::int64_t by0 = std::max<std::int64_t>(first_centre(miny), rect.y);
  const std::int64_t bx1 = std::min<std::int64_t>(last_centre(maxx), rect.x + rect.width - 1);
  const std::int64_t by1 = std::min<std::int64_t>(last_centre(maxy), rect.y + rect.height - 1);
  if (bx0 > bx1 || by0 > by1) return SetupResult::Empty;
  t.x0 = static_cast<int>(bx0); t.y0 = static_cast<int>(by0);
  t.x1 = static_cast<int>(bx1); t.y1 = static_cast<int>(by1);

  // Polygon offset (GL 4.6 §14.6.5): factor * m + units * r, with m the maximum depth slope
  // and, for a floating-point depth buffer, r = 2^(e - 23) for e the exponent of the
  // primitive's largest |z|.
  t.depth_offset = 0.0f;
  if (rs.polygon_offset && (rs.offset_factor != 0.0f || rs.offset_units != 0.0f)) {
    const double s = 1.0 / kSubPixelScale;
    auto d = [](std::int64_t v) { return static_cast<double>(v); };
    const double x1 = d(t.X[1] - t.X[0]) * s, y1 = d(t.Y[1] - t.Y[0]) * s;
    const double x2 = d(t.X[2] - t.X[0]) * s, y2 = d(t.Y[2] - t.Y[0]) * s;
    const double z1 = static_cast<double>(t.z[1]) - t.z[0], z2 = static_cast<double>(t.z[2]) - t.z[0];
    const double det = x1 * y2 - x2 * y1;  // > 0
    const double dzdx = (z1 * y2 - z2 * y1) / det, dzdy = (x1 * z2 - x2 * z1) / det;
    const double m = std::max(std::abs(dzdx), std::abs(dzdy));
    const float zmax = std::max({std::abs(t.z[0]), std::abs(t.z[1]), std::abs(t.z[2])});
    int e = 0;
    std::frexp(zmax, &e);  // zmax = f * 2^e, f in [0.5, 1): IEEE exponent is e - 1
    const double r = zmax > 0.0f ? std::ldexp(1.0, e - 1 - 23) : std::ldexp(1.0, -149);
    const double off = rs.offset_factor * m + rs.offset_units * r;
    t.depth_offset = std::isfinite(off) ? static_cast<float>(off) : 0.0f;
  }
  return SetupResult::Ok;
}

bool setup_line(const WindowVertex& a, const WindowVertex& b, const Rect& rect, LineSetup& l) {
  // The ends must be snappable: clip_line keeps them within the guard band (2^16 px) up to the
  // rounding of its float t, which times a coordinate of 1e33 is still 1e24 px (found by
  // tests/fuzz/fuzz_draw). Past 2^24 px (or NaN) the end is not where the line is, and
  // snapping it would overflow int64: drop the line (counted as degenerate).
  constexpr double kMaxWindow = 16777216.0;
  for (const WindowVertex* v : {&a, &b})
    if (!(std::abs(v->x) <= kMaxWindow && std::abs(v->y) <= kMaxWindow)) return false;
  l.X[0] = snap(a.x); l.Y[0] = snap(a.y);
  l.X[1] = snap(b.x); l.Y[1] = snap(b.y);
  l.z[0] = a.z; l.z[1] = b.z;
  l.inv_w[0] = a.inv_w; l.inv_w[1] = b.inv_w;
  const std::int64_t dx = l.X[1] - l.X[0], dy = l.Y[1] - l.Y[0];
  if (dx == 0 && dy == 0) return false;
  l.x_major = (dx < 0 ? -dx : dx) >= (dy < 0 ? -dy : dy);
  l.x0 = std::max(rect.x, static_cast<int>((std::min(l.X[0], l.X[1]) >> kSubPixelBits) - 1));
  l.y0 = std::max(rect.y, static_cast<int>((std::min(l.Y[0], l.Y[1]) >> kSubPixelBits) - 1));
  l.x1 = std::min(rect.x + rect.width - 1, static_cast<int>((std::max(l.X[0], l.X[1]) >> kSubPixelBits) + 1));
  l.y1 = std::min(rect.y + rect.height - 1, static_cast<int>((std::max(l.Y[0], l.Y[1]) >> kSubPixelBits) + 1));
  return l.x0 <= l.x1 && l.y0 <= l.y1;
}

std::vector<RasterFragment> rasterize_triangle(const std::array<glm::vec4, 3>& clip, const Viewport& vp_in,
                                               const RasterState& rs) {
  Viewport vp = vp_in;
  std::vector<RasterFragment> out;
  const ClipConfig cc = make_clip_config(vp, rs.depth_clamp);
  Rect rect{vp.x, vp.y, vp.width, vp.height};
  if (rs.scissor_test) rect = intersect(rect, rs.scissor);
  if (rect.empty()) return out;

  ClippedPolygon poly;
  clip_triangle(clip, cc, poly);
  if (poly.count < 3) return out;
  WindowVertex wv[ClippedPolygon::kMaxVertices];
  for (int i = 0; i < poly.count; ++i) wv[i] = to_window(poly.v[i].position, vp);
  std::int64_t poly_area = 0;
  for (int i = 1; i + 1 < poly.count; ++i) {
    const WindowVertex tri[3] = {wv[0], wv[i], wv[i + 1]};
    poly_area += signed_area2(tri);
  }
  for (int i = 1; i + 1 < poly.count; ++i) {
    const WindowVertex tri[3] = {wv[0], wv[i], wv[i + 1]};
    const glm::vec3 wts[3] = {poly.v[0].weights, poly.v[i].weights, poly.v[i + 1].weights};
    TriangleSetup t;
    if (setup_triangle(tri, poly.clipped ? poly_area : signed_area2(tri), rs, rect, t) != SetupResult::Ok) continue;
    for (int y = t.y0; y <= t.y1; ++y) {
      for (int x = t.x0; x <= t.x1; ++x) {
        const std::int64_t px = centre_fixed(x), py = centre_fixed(y);
        std::int64_t e[3];
        bool in = true;
        for (int k = 0; k < 3; ++k) {
          e[k] = t.edge(k, px, py);
          in = in && (e[k] + t.bias[k] >= 0);
        }
        if (!in) continue;
        float lin[3], persp[3];
        linear_barycentrics(t, e, lin);
        perspective_weights(lin, t.inv_w, persp);
        RasterFragment f;
        f.x = x; f.y = y;
        f.depth = interpolate_depth(t, lin);
        f.front_facing = t.front_facing;
        for (int k = 0; k < 3; ++k) {
          const glm::vec3& wk = wts[t.order[k]];
          f.barycentric += persp[k] * wk;
          f.linear_barycentric += lin[k] * wk;
        }
        out.push_back(f);
      }
    }
  }
  std::sort(out.begin(), out.end(), [](const RasterFragment& a, const RasterFragment& b) {
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  });
  return out;
}

}  // namespace penumbra
