// The penumbra wedge shader family (report 3.2, 4.5): wedge construction for one silhouette edge,
// shared by the CPU path and the geometry shader so both emit bit-identical wedges; the wedge
// geometry shader over triangles with adjacency; and the wedge fragment shader, which adds one
// edge's signed light coverage into the visibility buffer.
//
// Conventions. c is the light centre, (e0, e1) a silhouette edge in the winding of its
// light-facing triangle (the same edges and orientation as the hard volumes of
// shaders/shadow_volume_shaders.h). Q is the edge's hard-shadow quad: the edge and its extrusion away
// from c, in the plane through c, e0, e1 with normal n_Q = cross(e0 - c, e1 - c). A point p
// with dot(n_Q, p - c) > 0 lies on the outer side of Q (outside the hard shadow the edge
// bounds), < 0 on the inner side (the light-facing triangle's other vertex is there).
//
// The visibility buffer (report 3.2.3). V starts as the umbra estimate 1 - n, n the z-fail count
// of the light centre's shadow volumes at the pixel (1 lit, 0 in a hard shadow; see the umbra
// section at the end); each wedge adds, for the points p inside it,
//     -s(p) * coverage(p),   s = +1 on the outer side of Q, -1 on the inner side,
// where coverage is the fraction of the light that Q covers seen from p (shadows/wedge_coverage.h):
// subtracted outside the umbra, added inside it. Why this sums to the visible fraction: seen from
// p the light's plane holds the projected silhouette loop P; the region of Q is the sector
// between the rays from c through the ends of the projected edge, beyond that edge. Summed over
// the loop with signs, the sectors give area(light) times the loop's winding number around c
// (= the count n of the hard volumes, 1 in the hard shadow) and the "beyond the edge" cuts
// remove the fan triangles from c, i.e. the covered area; so 1 - n - sum s c = 1 - area(P ∩
// light) / area(light). Edges whose wedge misses p contribute exactly 0, which is why only
// wedges need to be rasterized. Where two loops overlap the sum counts the light twice (the
// method's own approximation); the final resolve clamps to [0, 1].
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <span>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/draw.h"
#include "shaders/camera_depth.h"
#include "shaders/shadow_volume_shaders.h"
#include "shadows/wedge_coverage.h"

namespace penumbra::shaders {

using shadows::CoverageShape;

// ---------------------------------------------------------------------------------------------
// Wedge construction (report 3.2.2, 4.5.1).

// Largest sine of a wedge's half-angle: at 1 the tangent planes would meet the light (the light
// touching or crossing the edge's line); beyond it the true penumbra is not convex. Wedges that
// need more are clamped (and counted): finite and convex, no longer conservative.
inline constexpr float kMaxWedgeSine = 0.9999f;
// The wedge planes are built for a light of bound * (1 + kWedgeMargin): float rounding in the
// rasterized faces and in the plane test then only ever cuts off points whose coverage is
// exactly zero, and the plane rejection stays a pure skip.
inline constexpr float kWedgeMargin = 1.0f / 1024.0f;

// A wedge (report fig. 4.3): 10 vertices as homogeneous world positions. The wedge is the convex
// intersection of four half-spaces; make_wedge gives top[2] finite and the rest as directions at
// infinity (w = 0), the unbounded wedge; truncate_wedge then cuts it where the scene ends (no
// extrusion "range" has to be guessed). Index order:
//   0 top0, 1 top1, 2 front0, 3 front1, 4 back0, 5 back1, 6 middle0, 7 middle1, 8 middle2, 9 middle3
// front = the plane on Q's outer side, back = the inner side; 0 = the e0 end (left), 1 = e1
// (right). middle1 / middle2 are Q's own extrusions of top0 / top1, middle0 / middle3 the
// lines where Q's plane meets the left / right planes.
struct WedgeGeometry {
  std::array<glm::vec4, 10> v{};
  // Inward planes (unit normal, offset): p is inside when dot(n, p) + d >= 0 for all four.
  std::array<glm::vec4, 4> planes{};   // front, back, left, right
  glm::vec3 quad_normal{0.0f};         // unit n_Q
  bool clamped = false;                // kMaxWedgeSine or the side-plane limit was hit
};

enum WedgeVertex : int { kTop0 = 0, kTop1, kFront0, kFront1, kBack0, kBack1, kMiddle0, kMiddle1, kMiddle2, kMiddle3 };

namespace wedge_detail {

inline bool finite3(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

inline glm::vec4 plane_through(const glm::vec3& n, const glm::vec3& point) { return glm::vec4(n, -glm::dot(n, point)); }

// Unit direction of the line where two planes meet, pointing away from the light (along `away`).
inline glm::vec3 meet(const glm::vec3& a, const glm::vec3& b, const glm::vec3& away) {
  glm::vec3 d = glm::cross(a, b);
  const float l = std::sqrt(glm::dot(d, d));
  d = l > 0.0f ? d / l : away;
  return glm::dot(d, away) < 0.0f ? -d : d;
}

// Any unit vector perpendicular to the unit n (Duff et al. 2017).
inline glm::vec3 perpendicular(const glm::vec3& n) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  return glm::vec3(1.0f + sign * n.x * n.x * a, sign * n.x * n.y * a, -sign * n.x);
}

// The side plane at an end t of the top edge (report 3.2.2): it contains t and the direction
// perpendicular to Q's plane, and is turned about that line until it touches the light from
// outside: inward normal n = -sin(b) g + cos(b) h, with g the unit vector from t to c, h the unit
// vector perpendicular to g in Q's plane toward the other end, sin(b) = rho / |c - t|. Every
// plane with the light on its negative side and the whole edge on its positive side bounds the
// edge's penumbra (a penumbra point is (1 + s) x_edge - s x_light, s >= 0), so the plane must
// also keep the other end inside: when the light is large against the edge that fails and the
// angle is clamped (the plane then cuts a little of a huge penumbra; counted as clamped).
inline glm::vec3 side_normal(const glm::vec3& t, const glm::vec3& toward_other, const glm::vec3& c, float rho,
                             bool& clamped) {
  const glm::vec3 tc = c - t;
  const float dist = std::sqrt(glm::dot(tc, tc));
  const glm::vec3 g = tc / dist;
  glm::vec3 h = toward_other - glm::dot(toward_other, g) * g;
  const float hl = std::sqrt(glm::dot(h, h));
  h = hl > 0.0f ? h / hl : perpendicular(g);
  float sb = rho / dist;
  if (sb > kMaxWedgeSine) { sb = kMaxWedgeSine; clamped = true; }
  float cb = std::sqrt((1.0f - sb) * (1.0f + sb));
  // Keep the other end on the inside: dot(n, toward_other) = -sb (g.o) + cb (h.o) >= 0.
  const float go = glm::dot(g, toward_other), ho = glm::dot(h, toward_other);
  if (-sb * go + cb * ho < 0.0f) {
    // Largest angle with -sb go + cb ho >= 0: tan(b) = ho / go, with a little slack.
    const float r = std::sqrt(go * go + ho * ho);
    sb = 0.999f * ho / r;
    cb = std::sqrt((1.0f - sb) * (1.0f + sb));
    clamped = true;
  }
  return -sb * g + cb * h;
}

}  // namespace wedge_detail

// Q's unit normal, cross(e0 - c, e1 - c) normalized (outer side positive), or `fallback` for an
// edge in line with c. The umbra count and the wedges call this one function, so both see the
// same bits.
inline glm::vec3 quad_normal(const glm::vec3& e0, const glm::vec3& e1, const glm::vec3& c, const glm::vec3& fallback) {
  const glm::vec3 nq = glm::cross(e0 - c, e1 - c);
  const float l = std::sqrt(glm::dot(nq, nq));
  return l > 0.0f && std::isfinite(l) ? nq / l : fallback;
}

// The side of Q for p: +1 outer, -1 inner (a point on the plane counts as inner). The umbra
// count decides "is p in front of this quad" with exactly this test (UmbraQuadFS), so where the
// hard term jumps the wedge term jumps too, bit for bit, and no pixel along a hard edge is off
// by one: a rasterized depth test against the quad could decide otherwise near Q's plane (its
// vertices are snapped to 1/256 pixel).
inline float quad_side(const glm::vec3& unit_normal, const glm::vec3& c, const glm::vec3& p) {
  return glm::dot(unit_normal, p - c) > 0.0f ? 1.0f : -1.0f;
}

// Builds the wedge of edge (e0, e1) for a light inside the sphere (c, bound) (report 3.2.2):
//  1. the farther end moves toward c until both ends are equally far from it (the top edge
//     (top0, top1); the cones of light through the moved edge contain those through the
//     original one, because each moved point lies between c and its original point);
//  2. front and back planes contain the top edge and touch the light sphere on either side;
//  3. left and right planes through top0 / top1 as in side_normal;
//  4. the vertices from the plane intersections (at infinity except the top edge).
// rho is the plane radius: bound * (1 + kWedgeMargin). Returns false (no wedge) for non-finite
// input or an end at the light centre. Degenerate edges (pointing at the light, or very short,
// where the top edge collapses to a point) get a wedge around the top point whose axes are
// taken from the original edge direction, or any axis when that fails too: a pyramid around
// the cone of the point, still conservative.
inline bool make_wedge(const glm::vec3& e0, const glm::vec3& e1, const glm::vec3& c, float rho, WedgeGeometry& g) {
  using namespace wedge_detail;
  if (!finite3(e0) || !finite3(e1) || !finite3(c) || !(rho >= 0.0f) || !std::isfinite(rho)) return false;
  g.clamped = false;
  const glm::vec3 r0 = e0 - c, r1 = e1 - c;
  const float d0 = std::sqrt(glm::dot(r0, r0)), d1 = std::sqrt(glm::dot(r1, r1));
  if (!(d0 > 0.0f) || !(d1 > 0.0f) || !std::isfinite(d0) || !std::isfinite(d1)) return false;
  // 1. Top edge at equal distance (report listing 4.4).
  glm::vec3 t0 = e0, t1 = e1;
  if (d0 > d1) t0 = c + r0 * (d1 / d0);
  else if (d1 > d0) t1 = c + r1 * (d0 / d1);
  // Frame: x along the top edge, w from the top line toward c, y = x cross w (Q's outer normal).
  glm::vec3 x = t1 - t0;
  const float len = std::sqrt(glm::dot(x, x));
  const glm::vec3 tc = c - t0;
  const float dist = std::sqrt(glm::dot(tc, tc));
  const glm::vec3 g0 = tc / dist;
  if (len > 1e-6f * dist) {
    x = x / len;
  } else {
    // The top edge is (nearly) a point: take the edge's own direction across the line to c.
    glm::vec3 e = e1 - e0;
    e = e - glm::dot(e, g0) * g0;
    const float el = std::sqrt(glm::dot(e, e));
    x = el > 1e-6f * std::max(d0, d1) ? e / el : perpendicular(g0);
  }
  glm::vec3 w = tc - glm::dot(tc, x) * x;
  const float wl = std::sqrt(glm::dot(w, w));
  if (!(wl > 0.0f)) return false;
  w = w / wl;
  const glm::vec3 y = glm::cross(x, w);
  // 2. Front and back planes: tangent from the top line to the sphere, sin(a) = rho / distance.
  float sa = rho / wl;
  if (sa > kMaxWedgeSine) { sa = kMaxWedgeSine; g.clamped = true; }
  const float ca = std::sqrt((1.0f - sa) * (1.0f + sa));
  const glm::vec3 nf = -ca * y - sa * w;   // outer side (+y), inward normal
  const glm::vec3 nb = ca * y - sa * w;    // inner side (-y)
  // 3. Side planes.
  const glm::vec3 nl = side_normal(t0, x, c, rho, g.clamped);
  const glm::vec3 nr = side_normal(t1, -x, c, rho, g.clamped);
  g.planes = {plane_through(nf, t0), plane_through(nb, t0), plane_through(nl, t0), plane_through(nr, t1)};
  g.quad_normal = quad_normal(e0, e1, c, glm::vec3(0.0f));   // as the umbra quad's
  // 4. Vertices: the top edge, and the edge lines of the wedge as points at infinity, oriented
  // away from the light (the recession directions of the convex wedge).
  const glm::vec3 away0 = -g0, away1 = glm::normalize(t1 - c);
  g.v[kTop0] = glm::vec4(t0, 1.0f);
  g.v[kTop1] = glm::vec4(t1, 1.0f);
  g.v[kFront0] = glm::vec4(meet(nf, nl, away0), 0.0f);
  g.v[kFront1] = glm::vec4(meet(nf, nr, away1), 0.0f);
  g.v[kBack0] = glm::vec4(meet(nb, nl, away0), 0.0f);
  g.v[kBack1] = glm::vec4(meet(nb, nr, away1), 0.0f);
  g.v[kMiddle0] = glm::vec4(meet(y, nl, away0), 0.0f);
  g.v[kMiddle1] = glm::vec4(away0, 0.0f);
  g.v[kMiddle2] = glm::vec4(away1, 0.0f);
  g.v[kMiddle3] = glm::vec4(meet(y, nr, away1), 0.0f);
  for (const glm::vec4& p : g.planes)
    if (!finite3(glm::vec3(p)) || !std::isfinite(p.w)) return false;
  for (const glm::vec4& p : g.v)
    if (!finite3(glm::vec3(p))) return false;
  return true;
}

inline bool inside_wedge(const std::array<glm::vec4, 4>& planes, const glm::vec3& p) {
  for (const glm::vec4& pl : planes)
    if (glm::dot(glm::vec3(pl), p) + pl.w < 0.0f) return false;
  return true;
}

// The largest value of dot(x - c, m) over the points x inside the box [lo, hi] and on the
// inner side of every plane (dot(n, x) + d >= 0): a linear function over a convex polytope
// peaks at a vertex, and each vertex of (planes ∩ box) has three active planes: three of the box
// (a corner), two of the box and one plane (a box edge meeting a plane), one of the box and two
// planes (their line meeting a box face), or three planes (`extra` lists those: the caller's
// known polytope vertices). Candidates are kept with a small tolerance, so the result can only
// err high. False when the planes' region misses the box.
inline bool polytope_extent_in_box(std::span<const glm::vec4> planes, std::span<const glm::vec3> extra, const glm::vec3& c,
                                   const glm::vec3& m, const glm::vec3& lo, const glm::vec3& hi, float& extent) {
  const glm::vec3 size = hi - lo;
  const float tol = 1e-5f * (std::fabs(size.x) + std::fabs(size.y) + std::fabs(size.z) + glm::length(lo - c) + glm::length(hi - c));
  bool hit = false;
  extent = -3.0e38f;
  auto consider = [&](const glm::vec3& x) {
    for (int k = 0; k < 3; ++k)
      if (!(x[k] >= lo[k] - tol && x[k] <= hi[k] + tol)) return;
    for (const glm::vec4& pl : planes)
      if (!(glm::dot(glm::vec3(pl), x) + pl.w >= -tol)) return;
    hit = true;
    extent = std::max(extent, glm::dot(x - c, m));
  };
  for (int k = 0; k < 8; ++k) consider(glm::vec3(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z));
  // Box edges (along axis a, the other two coordinates at their bounds) meeting a plane.
  for (int a = 0; a < 3; ++a) {
    const int b1 = (a + 1) % 3, b2 = (a + 2) % 3;
    for (int k = 0; k < 4; ++k) {
      glm::vec3 base(0.0f);
      base[b1] = k & 1 ? hi[b1] : lo[b1];
      base[b2] = k & 2 ? hi[b2] : lo[b2];
      for (const glm::vec4& pl : planes) {
        if (pl[a] == 0.0f) continue;
        glm::vec3 x = base;
        x[a] = -(pl[b1] * base[b1] + pl[b2] * base[b2] + pl.w) / pl[a];
        if (x[a] >= lo[a] - tol && x[a] <= hi[a] + tol) consider(x);
      }
    }
  }
  // Lines of two planes meeting a box face.
  for (std::size_t i = 0; i < planes.size(); ++i)
    for (std::size_t j = i + 1; j < planes.size(); ++j) {
      const glm::vec3 ni(planes[i]), nj(planes[j]);
      const glm::vec3 u = glm::cross(ni, nj);
      const float uu = glm::dot(u, u);
      if (!(uu > 1e-12f)) continue;
      // The line's point nearest the origin, for planes n.x + d = 0: n_i.x0 = -d_i because
      // n_i.(n_j x u) = u.u, and likewise for n_j.
      const glm::vec3 x0 = -(planes[i].w * glm::cross(nj, u) + planes[j].w * glm::cross(u, ni)) / uu;
      for (int a = 0; a < 3; ++a) {
        if (u[a] == 0.0f) continue;
        for (int side = 0; side < 2; ++side) consider(x0 + (((side ? hi[a] : lo[a]) - x0[a]) / u[a]) * u);
      }
    }
  for (const glm::vec3& x : extra) consider(x);
  return hit;
}

// Cuts the wedge with one more plane, beyond which the box [lo, hi] (every receiver) has no
// point: the far vertices become the corner lines' points on that plane. The cut wedge is still
// convex and still contains every receiver point the full wedge contains, so it covers the same
// pixels with the same single entry (or exit) face while no longer rasterizing beyond the scene.
// The plane is the box face the wedge leaves through (the face whose outward normal is closest
// to the wedge's mean direction m, when every corner line crosses it and the top edge lies
// inside), pushed out by `margin`; else the plane perpendicular to m just beyond the wedge's
// extent inside the box (polytope_extent_in_box). A wedge so wide that its corner lines cross
// neither keeps its vertices at infinity. Returns false when the wedge misses the box (it
// cannot contain a receiver).
inline bool truncate_wedge(WedgeGeometry& g, const glm::vec3& c, const glm::vec3& lo, const glm::vec3& hi, float margin) {
  glm::vec3 m = glm::vec3(g.v[kFront0]) + glm::vec3(g.v[kFront1]) + glm::vec3(g.v[kBack0]) + glm::vec3(g.v[kBack1]);
  const float ml = std::sqrt(glm::dot(m, m));
  if (!(ml > 0.0f)) return true;
  m = m / ml;
  const glm::vec3 tops[2] = {glm::vec3(g.v[kTop0]), glm::vec3(g.v[kTop1])};
  // The plane n.x = offset to cut at.
  glm::vec3 n(0.0f);
  float offset = 0.0f;
  bool have = false;
  {
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::fabs(m[k]) > std::fabs(m[axis])) axis = k;
    n[axis] = m[axis] > 0.0f ? 1.0f : -1.0f;
    offset = (m[axis] > 0.0f ? hi[axis] : -lo[axis]) + margin;
    have = glm::dot(n, tops[0]) < offset - margin && glm::dot(n, tops[1]) < offset - margin;
    for (int i = kFront0; i <= kMiddle3 && have; ++i) have = glm::dot(glm::vec3(g.v[static_cast<std::size_t>(i)]), n) > 0.1f;
  }
  if (!have) {
    float extent = 0.0f;
    if (!polytope_extent_in_box(g.planes, tops, c, m, lo, hi, extent)) return false;
    for (int i = kFront0; i <= kMiddle3; ++i)
      if (!(glm::dot(glm::vec3(g.v[static_cast<std::size_t>(i)]), m) > 0.1f)) return true;
    n = m;
    offset = std::max(extent, std::max(glm::dot(tops[0] - c, m), glm::dot(tops[1] - c, m))) + margin + glm::dot(c, m);
  }
  for (int i = kFront0; i <= kMiddle3; ++i) {
    const bool left = i == kFront0 || i == kBack0 || i == kMiddle0 || i == kMiddle1;
    const glm::vec3 t = tops[left ? 0 : 1];
    const glm::vec3 d(g.v[static_cast<std::size_t>(i)]);
    const float lambda = (offset - glm::dot(t, n)) / glm::dot(d, n);
    g.v[static_cast<std::size_t>(i)] = glm::vec4(t + lambda * d, 1.0f);
  }
  return true;
}

// The wedge's triangles as 8 strips, 32 vertices (report 4.5.2: 16 triangles = 48 vertices as a
// list), each triangle counter-clockwise seen from outside. The front (outer) half first:
// front plane, its left and right triangles, its part of the bottom; then the back half
// likewise. The four middle vertices lie on one line (Q's plane meets the bottom there), so each
// bottom triangle takes a front (back) vertex: none is degenerate. Entries index
// WedgeGeometry::v, -1 pads; emit_wedge_strips calls emit(index) per vertex, end() per strip.
inline constexpr std::array<std::array<int, 6>, 8> kWedgeStrips = {{
    {kTop0, kFront0, kTop1, kFront1, -1, -1},
    {kTop0, kMiddle0, kFront0, -1, -1, -1},
    {kTop1, kFront1, kMiddle3, -1, -1, -1},
    {kMiddle0, kMiddle1, kFront0, kMiddle2, kFront1, kMiddle3},
    {kTop1, kBack1, kTop0, kBack0, -1, -1},
    {kTop0, kBack0, kMiddle0, -1, -1, -1},
    {kTop1, kMiddle3, kBack1, -1, -1, -1},
    {kMiddle0, kBack0, kMiddle1, kBack1, kMiddle2, kMiddle3},
}};
inline constexpr int kWedgeStripVertices = 32;
inline constexpr int kWedgeTriangles = 16;

template <class Emit, class End>
void emit_wedge_strips(Emit&& emit, End&& end) {
  for (const auto& s : kWedgeStrips) {
    for (int i : s)
      if (i >= 0) emit(i);
    end();
  }
}

// Which of the two wedge passes draws a wedge. Outside: the eye is clearly outside, so the
// wedge's front faces (entries) in front of the scene point cover every pixel whose point lies
// inside, once (a convex volume, top-left rule). NearEye: the eye may be inside (within
// eye_margin of it, the near-plane rectangle's reach, to be safe), where a pixel's ray can start
// inside with no entry face at all; the back faces (exits) behind the scene point are drawn
// instead, which is right for any eye position.
enum class WedgePass : std::uint8_t { Outside, NearEye };

inline WedgePass wedge_pass(const WedgeGeometry& g, const glm::vec3& eye, float eye_margin) {
  for (const glm::vec4& pl : g.planes)
    if (glm::dot(glm::vec3(pl), eye) + pl.w < -eye_margin) return WedgePass::Outside;
  return WedgePass::NearEye;
}

// What the fragment stage needs of a wedge, flat over all its vertices.
struct WedgeData {
  std::array<glm::vec4, 4> planes;   // inward planes (with the margin)
  glm::vec3 e0, e1;                  // the silhouette edge
  glm::vec3 quad_normal;             // unit n_Q
};

struct WedgeVaryings {
  glm::vec4 position;
  WedgeData wedge;
  // Every float is constant over a wedge: no interpolation work per fragment. gl_Position is
  // still used for rasterization (setup reads it before flat copying).
  static constexpr Interpolation interpolation = Interpolation::Flat;
};

// Uniforms of wedge generation.
struct WedgeSetup {
  glm::vec3 light_centre{0.0f};
  float plane_radius = 0.0f;      // bound * (1 + kWedgeMargin)
  glm::vec3 eye{0.0f};
  float eye_margin = 0.0f;        // distance from the eye to the near-plane rectangle's corners
  bool bounded = false;           // truncate_wedge to the receivers' box [box_lo, box_hi]
  glm::vec3 box_lo{0.0f}, box_hi{0.0f};
  float box_margin = 0.0f;
};

// The wedges of one triangle with adjacency (world positions, order (v0, a01, v1, a12, v2, a20)):
// nothing unless it faces the light centre; else, for each silhouette edge (the neighbour faces
// away; open edges always, see scene/adjacency.h), in edge order, on_wedge(geometry, data) for
// its wedge when that belongs to `pass`. The same rule and order as extrude_triangle, so wedges
// and hard volumes share their edges. Returns the silhouette edges seen (whatever the pass);
// `clamped` counts the wedges passed on that were clamped.
template <class OnWedge>
int wedges_of_triangle(std::span<const glm::vec3, 6> w, const WedgeSetup& u, WedgePass pass, OnWedge&& on_wedge,
                       int* clamped = nullptr) {
  const glm::vec4 light(u.light_centre, 1.0f);
  if (!faces_light(w[0], w[2], w[4], light)) return 0;
  int edges = 0;
  for (int e = 0; e < 3; ++e) {
    const glm::vec3& e0 = w[static_cast<std::size_t>(2 * e)];
    const glm::vec3& adj = w[static_cast<std::size_t>(2 * e + 1)];
    const glm::vec3& e1 = w[static_cast<std::size_t>((2 * e + 2) % 6)];
    if (faces_light(e0, adj, e1, light)) continue;
    ++edges;
    WedgeGeometry g;
    if (!make_wedge(e0, e1, u.light_centre, u.plane_radius, g)) continue;
    if (wedge_pass(g, u.eye, u.eye_margin) != pass) continue;
    if (u.bounded && !truncate_wedge(g, u.light_centre, u.box_lo, u.box_hi, u.box_margin)) continue;
    if (clamped && g.clamped) ++*clamped;
    on_wedge(g, WedgeData{g.planes, e0, e1, g.quad_normal});
  }
  return edges;
}

// The geometry-shader path (report 4.5): silhouette detection as in ShadowVolumeGS, one wedge
// per silhouette edge as 8 strips; up to three wedges per triangle.
struct PenumbraWedgeGS {
  static constexpr Topology input = Topology::TrianglesAdjacency;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 3 * kWedgeStripVertices;
  using Output = WedgeVaryings;

  glm::mat4 view_projection{1.0f};
  WedgeSetup setup;
  WedgePass pass = WedgePass::Outside;
  // Optional: counts the wedges whose side planes were clamped (the CPU path's `clamped`). The
  // geometry stage runs on several threads; a relaxed atomic sum is the same for any order.
  std::atomic<std::uint64_t>* clamped = nullptr;

  void operator()(std::span<const VolumeVaryings, 6> in, Emitter<WedgeVaryings>& out) const {
    std::array<glm::vec3, 6> w;
    for (std::size_t i = 0; i < 6; ++i) w[i] = glm::vec3(in[i].world);
    wedges_of_triangle(std::span<const glm::vec3, 6>(w), setup, pass, [&](const WedgeGeometry& g, const WedgeData& d) {
      if (g.clamped && clamped) clamped->fetch_add(1, std::memory_order_relaxed);
      emit_wedge_strips([&](int i) { out.emit({view_projection * g.v[static_cast<std::size_t>(i)], d}); },
                        [&] { out.end_primitive(); });
    });
  }
};

// The CPU path's vertex: a wedge vertex and its wedge's data.
struct WedgeMeshVertex {
  glm::vec4 world;
  WedgeData wedge;
};

struct WedgeVS {
  glm::mat4 view_projection{1.0f};
  WedgeVaryings operator()(const WedgeMeshVertex& v) const { return {view_projection * v.world, v.wedge}; }
};

// ---------------------------------------------------------------------------------------------
// Coverage at a point (report 3.2.3).

// The light as the fragment stage sees it. Disk: the sphere's disk through c perpendicular to
// p - c, radius `radius` (shadows/area_light.h). Square: the rectangle, half_u / half_v its half
// axes (size.x / 2 along the tangent, size.y / 2 along the bitangent), emitting along `normal`;
// dual_u / dual_v = half_u / |half_u|^2, half_v / |half_v|^2 give its normalized coordinates.
struct WedgeLight {
  CoverageShape shape = CoverageShape::Disk;
  glm::vec3 centre{0.0f};
  float radius = 0.0f;
  glm::vec3 normal{0.0f, -1.0f, 0.0f};
  glm::vec3 half_u{0.0f}, half_v{0.0f};
  glm::vec3 dual_u{0.0f}, dual_v{0.0f};
};

// The 2D region of the light that Q covers seen from p (shadows/wedge_coverage.h), for p on side
// `side` of Q (+1 outer, -1 inner). The edge line is the light plane's intersection with the
// plane through p and the edge, its covered side the one away from c (the tetrahedron
// (p, c, e0, e1) has sign -side); the ends are the edge's ends projected from p, homogeneous, so
// an end behind p (w <= 0) needs no near plane. Only the part of the edge in front of the light's
// plane can cover it, so the edge is clipped to that first. Returns false when p sees nothing.
inline bool edge_region(const glm::vec3& p, glm::vec3 e0, glm::vec3 e1, float side, const WedgeLight& light,
                        shadows::EdgeRegion& r) {
  const glm::vec3 c = light.centre;
  const glm::vec3 pc = p - c;
  glm::vec3 n, u, v, du, dv;
  float height;   // p's distance from the light's plane
  if (light.shape == CoverageShape::Disk) {
    const float l2 = glm::dot(pc, pc);
    if (!(l2 > 0.0f) || !(light.radius > 0.0f)) return false;
    height = std::sqrt(l2);
    n = pc / height;
    const glm::vec3 b1 = wedge_detail::perpendicular(n), b2 = glm::cross(n, b1);
    u = light.radius * b1;
    v = light.radius * b2;
    du = b1 / light.radius;
    dv = b2 / light.radius;
  } else {
    n = light.normal;
    height = glm::dot(pc, n);
    if (!(height > 0.0f)) return false;   // behind the emitting side: no light
    u = light.half_u;
    v = light.half_v;
    du = light.dual_u;
    dv = light.dual_v;
  }
  float h0 = glm::dot(e0 - c, n), h1 = glm::dot(e1 - c, n);
  if (!(h0 > 0.0f) && !(h1 > 0.0f)) return false;
  if (h0 < 0.0f) { e0 = e0 + (e1 - e0) * (h0 / (h0 - h1)); h0 = 0.0f; }
  else if (h1 < 0.0f) { e1 = e1 + (e0 - e1) * (h1 / (h1 - h0)); h1 = 0.0f; }
  const glm::vec3 a0 = e0 - p, a1 = e1 - p;
  const glm::vec3 ne = glm::cross(a0, a1);
  const float det = glm::dot(ne, c - p);
  r.edge = side * glm::vec2(glm::dot(ne, u), glm::dot(ne, v));
  const float off = -side * det;
  r.offset = off > 0.0f ? off : 0.0f;   // a rounding sign slip next to Q's plane: the line through c
  // End i projects to c + pc + (height / w_i) a_i with w_i = height - h_i; times w_i:
  const float w0 = height - h0, w1 = height - h1;
  const glm::vec3 q0 = w0 * pc + height * a0, q1 = w1 * pc + height * a1;
  r.end0 = glm::vec3(glm::dot(q0, du), glm::dot(q0, dv), w0);
  r.end1 = glm::vec3(glm::dot(q1, du), glm::dot(q1, dv), w1);
  return true;
}

// The wedge's term for the visibility buffer at p: -side * coverage, in [-1, 1].
inline float wedge_contribution(const glm::vec3& p, const WedgeData& w, const WedgeLight& light,
                                const shadows::CoverageTable* table) {
  const float side = quad_side(w.quad_normal, light.centre, p);
  shadows::EdgeRegion r;
  if (!edge_region(p, w.e0, w.e1, side, light, r)) return 0.0f;
  const float cov = table ? table->coverage(r) : shadows::coverage_exact(light.shape, r);
  return -side * cov;
}

// The scene point of a pixel (report 3.2.4: "read from a depth buffer of the scene"): window
// depth d at the pixel centre through the inverse view-projection (viewport = the whole buffer,
// depth range [0, 1]). The umbra quads and the wedges both read it through this one function,
// so the side tests of the same pixel see the same bits. False for background (camera_depth::is_surface).
struct ScenePoints {
  const float* depth = nullptr;   // the depth buffer, width per row, row 0 at the bottom
  int width = 0;
  glm::mat4 inverse_view_projection{1.0f};
  float sx = 1.0f, sy = 1.0f;     // 2 / width, 2 / height

  bool point(const FragCoord& f, glm::vec3& p) const {
    const float d = depth[static_cast<std::size_t>(f.pixel.y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(f.pixel.x)];
    if (!camera_depth::is_surface(d)) return false;
    const glm::vec4 ndc(f.coord.x * sx - 1.0f, f.coord.y * sy - 1.0f, camera_depth::ndc_z(d), 1.0f);
    const glm::vec4 w = inverse_view_projection * ndc;
    if (!(w.w != 0.0f)) return false;
    p = glm::vec3(w) / w.w;
    return true;
  }
};

// The wedge fragment stage (report 3.2.4): the scene point of the pixel, the wedge-plane test
// (a switchable skip: outside the wedge the coverage is exactly zero), and the signed coverage
// added into target 1 (blended ONE + ONE). It never discards, so early depth tests apply; a
// rejected fragment adds +0 or -0, which leaves every value unchanged.
struct WedgeFS {
  ScenePoints scene;
  WedgeLight light;
  const shadows::CoverageTable* table = nullptr;   // null: exact coverage
  bool plane_rejection = true;

  FragmentOutput operator()(const WedgeVaryings& in, const FragCoord& f) const {
    FragmentOutput o;
    glm::vec3 p;
    if (!scene.point(f, p)) return o;
    if (plane_rejection && !inside_wedge(in.wedge.planes, p)) return o;
    o.color[1].x = wedge_contribution(p, in.wedge, light, table);
    return o;
  }
};

// ---------------------------------------------------------------------------------------------
// The umbra estimate (report 3.2.1): z-fail volumes of the light centre counted into the float
// visibility buffer, V = 1 - count, as blended +-1 (small integers: exact in float, in any
// order). A z-fail count is the number of back faces behind the scene point minus the front
// faces behind it. Caps are decided by the depth test (camera_depth::kFartherOrEqual: where kNearer fails), quads by the float
// side test quad_side (see there): a quad covering the pixel lies behind p exactly when p is on
// the eye's side of its plane, i.e. on the outer side of a front-facing quad, the inner side of a
// back-facing one.
//
// Why the count and not "V = 0 where the count is non-zero": the wedge terms of one silhouette
// loop jump by 1 across that loop's quads, so the hard term must jump there too. Where loops
// overlap (the bunny's ears over its body) the count goes 1 -> 2 and "non-zero" does not change,
// which leaves bright arcs inside the umbra. With the count the sum is exact per loop, and the
// overlap shows only as values below 0, which the final clamp removes.

enum class UmbraPart : std::uint8_t { Caps, Quads };

struct UmbraVaryings {
  glm::vec4 position;
  glm::vec3 quad_normal;   // quads: unit n_Q of the quad's edge; caps: unused
  // Constant over a primitive: no interpolation work (setup reads gl_Position before flat copying).
  static constexpr Interpolation interpolation = Interpolation::Flat;
};

// Uniforms of the umbra volumes. finite: each vertex v is extruded along its light ray to the
// point where the ray leaves the box [lo, hi], plus `margin`, plus 4 `chord` when that exit point
// lies within `chord` of the edge of its box face (or to v + margin when the ray has left the box
// already). The distance depends on v alone, so the quads of neighbouring edges share their
// extruded vertices and the volume stays watertight. The caller's box holds every receiver and
// the eye. Neighbouring far vertices (of a far cap or a quad's far edge) are at most `chord`
// apart; on one face of the box their chord lies on that face, so nothing of the box is beyond
// it and `margin` only keeps receivers off the far edges; on two faces both exits lie within a
// chord of the box edge between them (the faces are perpendicular) and get the extra push, more
// than the boundary can bulge past the chord. So no point of the box inside the infinite volume
// is cut off, and a z-fail count (faces behind a receiver) and a z-pass count (faces between the
// eye and the receiver) are unchanged. Not finite: to infinity (w = 0).
struct UmbraSetup {
  glm::vec3 centre{0.0f};
  bool finite = false;
  glm::vec3 lo{0.0f}, hi{0.0f};
  float margin = 0.0f;
  float chord = 0.0f;
  UmbraPart part = UmbraPart::Quads;
};

inline glm::vec4 extrude_point(const glm::vec3& v, const UmbraSetup& u) {
  const glm::vec3 d = v - u.centre;
  if (u.finite) {
    const float l = std::sqrt(glm::dot(d, d));
    if (l > 0.0f) {
      const glm::vec3 dir = d / l;
      // Slab test: the ray c + t dir leaves the box at the smallest far-slab distance.
      float t = 3.0e38f;
      int face = -1;
      for (int k = 0; k < 3; ++k) {
        if (dir[k] == 0.0f) continue;
        const float a = (u.lo[k] - u.centre[k]) / dir[k], b = (u.hi[k] - u.centre[k]) / dir[k];
        const float far = std::max(a, b);
        if (far < t) { t = far; face = k; }
      }
      if (face >= 0) {
        float push = u.margin;
        if (t > l) {
          const glm::vec3 x = u.centre + t * dir;
          float edge = 3.0e38f;
          for (int k = 0; k < 3; ++k)
            if (k != face) edge = std::min(edge, std::min(x[k] - u.lo[k], u.hi[k] - x[k]));
          if (edge < u.chord) push += 4.0f * u.chord;
        } else {
          t = l;
          push += 4.0f * u.chord;
        }
        return glm::vec4(u.centre + (t + push) * dir, 1.0f);
      }
    }
  }
  return glm::vec4(d, 0.0f);
}

// The z-fail volume of one triangle with adjacency, as extrude_triangle builds it, split into
// its caps (front cap, then the far cap, reversed) and its quads (one per silhouette edge, strip
// e0, e0 extruded, e1, e1 extruded): emit(world_h, n_Q), end(). Returns the silhouette edges.
template <class Emit, class End>
int umbra_volume_of_triangle(std::span<const glm::vec3, 6> w, const UmbraSetup& u, Emit&& emit, End&& end) {
  const glm::vec4 light(u.centre, 1.0f);
  if (!faces_light(w[0], w[2], w[4], light)) return 0;
  const glm::vec3 none(0.0f);
  if (u.part == UmbraPart::Caps) {
    emit(glm::vec4(w[0], 1.0f), none); emit(glm::vec4(w[2], 1.0f), none); emit(glm::vec4(w[4], 1.0f), none);
    end();
    emit(extrude_point(w[0], u), none); emit(extrude_point(w[4], u), none); emit(extrude_point(w[2], u), none);
    end();
    return 0;
  }
  int edges = 0;
  for (int e = 0; e < 3; ++e) {
    const glm::vec3& e0 = w[static_cast<std::size_t>(2 * e)];
    const glm::vec3& adj = w[static_cast<std::size_t>(2 * e + 1)];
    const glm::vec3& e1 = w[static_cast<std::size_t>((2 * e + 2) % 6)];
    if (faces_light(e0, adj, e1, light)) continue;
    ++edges;
    const glm::vec3 n = quad_normal(e0, e1, u.centre, glm::vec3(0.0f));
    emit(glm::vec4(e0, 1.0f), n); emit(extrude_point(e0, u), n);
    emit(glm::vec4(e1, 1.0f), n); emit(extrude_point(e1, u), n);
    end();
  }
  return edges;
}

struct UmbraVolumeGS {
  static constexpr Topology input = Topology::TrianglesAdjacency;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 12;   // caps: 3 + 3; quads: 3 x 4
  using Output = UmbraVaryings;

  glm::mat4 view_projection{1.0f};
  UmbraSetup setup;

  void operator()(std::span<const VolumeVaryings, 6> in, Emitter<UmbraVaryings>& out) const {
    std::array<glm::vec3, 6> w;
    for (std::size_t i = 0; i < 6; ++i) w[i] = glm::vec3(in[i].world);
    umbra_volume_of_triangle(
        std::span<const glm::vec3, 6>(w), setup,
        [&](const glm::vec4& p, const glm::vec3& n) { out.emit({view_projection * p, n}); }, [&] { out.end_primitive(); });
  }
};

struct UmbraMeshVertex {
  glm::vec4 world;
  glm::vec3 quad_normal;
};

struct UmbraVS {
  glm::mat4 view_projection{1.0f};
  UmbraVaryings operator()(const UmbraMeshVertex& v) const { return {view_projection * v.world, v.quad_normal}; }
};

// Caps behind the scene point (drawn with camera_depth::kFartherOrEqual): +1 front, -1 back.
// Background pixels (depth 0, which a far cap clamped to depth 0 would pass) are not counted.
struct UmbraCapFS {
  const float* depth = nullptr;   // the depth buffer, `width` per row
  int width = 0;
  FragmentOutput operator()(const UmbraVaryings&, const FragCoord& f) const {
    FragmentOutput o;
    const float d = depth[static_cast<std::size_t>(f.pixel.y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(f.pixel.x)];
    if (camera_depth::is_surface(d)) o.color[1].x = f.front_facing ? 1.0f : -1.0f;
    return o;
  }
};

// Quads. z-fail: a quad is behind the scene point when the point is on the eye's side of its
// plane (the outer side of a front-facing quad): +1 front, -1 back. z-pass (valid when the eye
// is outside every volume, which the technique proves before choosing it; it gives the same
// count): a quad in front of the point, i.e. the point on the far side: -1 front, +1 back.
struct UmbraQuadFS {
  ScenePoints scene;
  glm::vec3 centre{0.0f};
  bool zpass = false;
  FragmentOutput operator()(const UmbraVaryings& in, const FragCoord& f) const {
    FragmentOutput o;
    glm::vec3 p;
    if (!scene.point(f, p)) return o;
    const float side = quad_side(in.quad_normal, centre, p);
    if (zpass) {
      if (f.front_facing) o.color[1].x = side < 0.0f ? -1.0f : 0.0f;
      else o.color[1].x = side > 0.0f ? 1.0f : 0.0f;
    } else {
      if (f.front_facing) o.color[1].x = side > 0.0f ? 1.0f : 0.0f;
      else o.color[1].x = side < 0.0f ? -1.0f : 0.0f;
    }
    return o;
  }
};

}  // namespace penumbra::shaders
