// Coverage of an area light by one silhouette edge's hard-shadow quad as seen from a receiver
// point (report 3.2.3): the exact area by clipping, and the report's lookup-table version
// (3.2.4: sector area from a precomputed table, minus a triangle computed directly).
//
// The 2D problem. Seen from p and projected onto the light's plane, the quad Q of edge (e0, e1)
// (the edge and its extrusion away from the light centre c) covers the part of the light that
// lies beyond the projected edge line and inside the angle, at c, between the two ends of the
// projected edge. It is given in the light's normalized coordinates (origin at c; the disk of
// radius r becomes the unit disk, a w x h rectangle the square [-1, 1]^2: an affine map, so area
// fractions are unchanged) by
//   - the edge line: normal `edge` and `offset` >= 0, the covered side dot(edge, y) >= offset
//     (the centre is never strictly on it: c lies on the side of Q's own plane);
//   - the projected edge ends in homogeneous form (x, y, w): the point (x, y) / w when w > 0.
//     w <= 0 means the end is not in front of p: the projected edge then runs from the other end
//     out through infinity. This is the report's near-plane clipping (3.2.3), done exactly.
// shaders/penumbra_wedge_shaders.h builds it from the 3D edge.
//
// The exact area, by Green's theorem on the boundary of (region ∩ light): radial pieces
// contribute nothing, so the area is the light's sector area between the directions of the two
// ends of the chord [Y, X] (the projected edge clipped to the light) minus the triangle (0, Y, X)
// = h |X - Y| / 2, h the line's distance from the centre. This is the report's "sector area
// minus triangle" (3.2.4, fig. 3.8 right), and it is exact. The sector area is
//   disk:   angle / 2                      (exact: one atan2; table: atan replaced by a lookup)
//   square: (square-angle difference) / 2  (linear in the face coordinate: the table is exact
//                                           up to rounding)
// where the "square angle" of a direction d is a 2D cube map: the face of the square the ray
// along d meets (+x, +y, -x, -y, counter-clockwise) and the coordinate s in [-1, 1] on it. The
// report looks the sector area up in a cube-map texture indexed by direction; a direction in the
// light plane needs only the four side faces, each a 1D table over s: that is this table.
//
// Conditioning. The chord's ends come from the projected edge ends, not from intersecting lines
// through c: when p is (nearly) on Q's plane all those lines (nearly) coincide, while the
// projected ends stay well defined; so the coverage is continuous up to Q's plane from either
// side, where the two sides' values sum to the light's part beyond the line.
//
// Robustness: every function returns a value in [0, 1], 0 for non-finite input, exactly 0 when
// the chord is empty (the edge's projection misses the light: p is outside the penumbra), and
// never divides by zero.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace penumbra::shadows {

enum class CoverageShape : std::uint8_t { Disk, Square };

struct EdgeRegion {
  glm::vec2 edge{0.0f};    // the projected edge line: covered side dot(edge, y) >= offset
  float offset = 0.0f;     // >= 0 (a negative value counts as 0)
  glm::vec3 end0{0.0f};    // projected edge ends, homogeneous (x, y, w)
  glm::vec3 end1{0.0f};
};

// The projected edge clipped to the light: the points foot + t dir, t in [t0, t1], with dir the
// line's counter-clockwise direction around the origin and h its distance from the origin; d0 and
// d1 are the directions (not unit) of the chord's ends seen from the origin.
struct Chord {
  float h = 0.0f, t0 = 0.0f, t1 = 0.0f;
  glm::vec2 d0{0.0f}, d1{0.0f};
};

namespace coverage_detail {

inline bool finite2(glm::vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }
inline bool finite3(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
inline glm::vec2 rot90(glm::vec2 v) { return glm::vec2(-v.y, v.x); }
inline float cross2(glm::vec2 a, glm::vec2 b) { return a.x * b.y - a.y * b.x; }

// Square angle of a direction: face and s (see the file comment); the zero vector gives face 0, s = -1.
inline void square_angle(glm::vec2 d, int& face, float& s) {
  const float ax = std::fabs(d.x), ay = std::fabs(d.y);
  if (ax >= ay) {
    if (ax == 0.0f) { face = 0; s = -1.0f; return; }
    face = d.x > 0.0f ? 0 : 2;
    s = d.y / d.x;
  } else {
    face = d.y > 0.0f ? 1 : 3;
    s = -d.x / d.y;
  }
  s = s < -1.0f ? -1.0f : (s > 1.0f ? 1.0f : s);
}

// Keeps the counter-clockwise sector measure between the chord's ends in [0, half]: the true
// angle is at most pi (both ends on one line, the origin not beyond it), so a wrap past half is
// rounding at an angle of ~0 (both ends in one direction) or ~pi.
inline float unwrap_sector(float diff, float full, glm::vec2 d0, glm::vec2 d1) {
  if (diff < 0.0f) diff += full;
  if (diff > 0.5f * full) diff = glm::dot(d0, d1) > 0.0f ? 0.0f : 0.5f * full;
  return diff;
}

}  // namespace coverage_detail

// Clips the projected edge of r to the light. False when nothing is left (the coverage is then
// exactly 0).
inline bool clip_chord(CoverageShape shape, const EdgeRegion& r, Chord& c) {
  using namespace coverage_detail;
  if (!finite2(r.edge) || !std::isfinite(r.offset) || !finite3(r.end0) || !finite3(r.end1)) return false;
  const float len = std::sqrt(glm::dot(r.edge, r.edge));
  // A zero edge normal: the plane through p and the edge is parallel to the light's plane, so
  // the edge does not lie between p and the light.
  if (!(len > 0.0f) || !std::isfinite(len)) return false;
  const glm::vec2 n = r.edge / len;
  const float h = r.offset > 0.0f ? r.offset / len : 0.0f;
  const glm::vec2 foot = h * n, dir = rot90(n);
  // The light's interval on the line.
  float lo, hi;
  if (shape == CoverageShape::Disk) {
    if (!(h < 1.0f)) return false;
    const float w = std::sqrt((1.0f - h) * (1.0f + h));
    lo = -w;
    hi = w;
  } else {
    lo = -3.0e38f;
    hi = 3.0e38f;
    for (int k = 0; k < 2; ++k) {   // Liang-Barsky against |y_k| <= 1
      const float f = foot[k], g = dir[k];
      if (g == 0.0f) {
        if (std::fabs(f) > 1.0f) return false;
        continue;
      }
      float a = (-1.0f - f) / g, b = (1.0f - f) / g;
      if (a > b) std::swap(a, b);
      lo = a > lo ? a : lo;
      hi = b < hi ? b : hi;
    }
    if (!(lo < hi)) return false;
  }
  // The projected edge's interval: t = dot(end.xy, dir) / w for an end in front; an end behind
  // leaves the side toward which the edge's projection leaves through infinity open. That side
  // is the sign of the numerator where w(s) along the edge reaches 0, which is
  // sign(t_behind * w_front - t_front * w_behind) for the front end's t_front = dot(xy, dir).
  const glm::vec2 x0(r.end0), x1(r.end1);
  const float w0 = r.end0.z, w1 = r.end1.z;
  const float n0 = glm::dot(x0, dir), n1 = glm::dot(x1, dir);
  float e_lo, e_hi;
  glm::vec2 p_lo{0.0f}, p_hi{0.0f};   // directions of the projected ends bounding the interval
  bool has_lo = true, has_hi = true;
  if (w0 > 0.0f && w1 > 0.0f) {
    const float t0 = n0 / w0, t1 = n1 / w1;
    if (t0 <= t1) { e_lo = t0; e_hi = t1; p_lo = x0; p_hi = x1; }
    else { e_lo = t1; e_hi = t0; p_lo = x1; p_hi = x0; }
  } else if (w0 > 0.0f || w1 > 0.0f) {
    const bool first = w0 > 0.0f;
    const float wf = first ? w0 : w1, wb = first ? w1 : w0, nf = first ? n0 : n1, nb = first ? n1 : n0;
    const float t = nf / wf;
    const glm::vec2 pf = first ? x0 : x1;
    if (nb * wf - nf * wb > 0.0f) { e_lo = t; p_lo = pf; e_hi = 3.0e38f; has_hi = false; }
    else { e_hi = t; p_hi = pf; e_lo = -3.0e38f; has_lo = false; }
  } else {
    return false;
  }
  float t0 = lo, t1 = hi;
  bool end_lo = false, end_hi = false;   // the projected edge's end (not the light) bounds the chord
  if (has_lo && e_lo > t0) { t0 = e_lo; end_lo = true; }
  if (has_hi && e_hi < t1) { t1 = e_hi; end_hi = true; }
  if (!(t0 < t1)) return false;
  c.h = h;
  c.t0 = t0;
  c.t1 = t1;
  c.d0 = end_lo ? p_lo : foot + t0 * dir;
  c.d1 = end_hi ? p_hi : foot + t1 * dir;
  // An end exactly at the centre has no direction of its own: the chord's leaves it along the line.
  if (c.d0.x == 0.0f && c.d0.y == 0.0f) c.d0 = -dir;
  if (c.d1.x == 0.0f && c.d1.y == 0.0f) c.d1 = dir;
  return true;
}

// Fraction of the light covered, exactly (up to float rounding), in [0, 1].
inline float coverage_exact(CoverageShape shape, const EdgeRegion& r) {
  using namespace coverage_detail;
  Chord c;
  if (!clip_chord(shape, r, c)) return 0.0f;
  const float triangle = 0.5f * c.h * (c.t1 - c.t0);
  float area, total;
  if (shape == CoverageShape::Disk) {
    // The ends are at most pi apart counter-clockwise; a cross product of -0 or a rounding
    // negative means "no turn", never -pi.
    const float cr = cross2(c.d0, c.d1);
    const float angle = std::atan2(cr > 0.0f ? cr : 0.0f, glm::dot(c.d0, c.d1));
    area = 0.5f * angle - triangle;
    total = 3.14159265358979f;
  } else {
    int f0, f1;
    float s0, s1;
    square_angle(c.d0, f0, s0);
    square_angle(c.d1, f1, s1);
    const float diff = static_cast<float>(2 * (f1 - f0)) + (s1 - s0);
    area = 0.5f * unwrap_sector(diff, 8.0f, c.d0, c.d1) - triangle;
    total = 4.0f;
  }
  const float cov = area / total;
  return cov > 0.0f ? (cov < 1.0f ? cov : 1.0f) : 0.0f;
}

// The lookup-table version (report 3.2.4): the light's cumulative sector area as a function of
// the square angle, one face (the four are equal by symmetry) of `texels` + 1 samples read with
// linear interpolation; the triangle is computed directly as in coverage_exact. For the square
// the tabulated function is linear in s, so the table is exact up to rounding; for the disk it
// replaces atan, with an error falling as 1 / texels^2 (see measure_table_error and
// tests/shadows/test_wedge_coverage.cpp).
class CoverageTable {
 public:
  // texels in 1..4096; throws std::invalid_argument otherwise.
  explicit CoverageTable(CoverageShape shape, int texels = 32);

  CoverageShape shape() const { return shape_; }
  int texels() const { return texels_; }

  // Fraction of one face's sector area (a quarter of the light) from s = -1 to s.
  float face_fraction(float s) const {
    const float u = (s + 1.0f) * 0.5f * static_cast<float>(texels_);
    int i = static_cast<int>(u);
    i = i < 0 ? 0 : (i >= texels_ ? texels_ - 1 : i);
    const float f = u - static_cast<float>(i);
    const std::size_t k = static_cast<std::size_t>(i);
    return table_[k] + f * (table_[k + 1] - table_[k]);
  }

  // Fraction of the light covered, in [0, 1].
  float coverage(const EdgeRegion& r) const {
    using namespace coverage_detail;
    Chord c;
    if (!clip_chord(shape_, r, c)) return 0.0f;
    int f0, f1;
    float s0, s1;
    square_angle(c.d0, f0, s0);
    square_angle(c.d1, f1, s1);
    // Cumulative fractions of the whole light, in [0, 1).
    const float a0 = 0.25f * (static_cast<float>(f0) + face_fraction(s0));
    const float a1 = 0.25f * (static_cast<float>(f1) + face_fraction(s1));
    const float sector = unwrap_sector(a1 - a0, 1.0f, c.d0, c.d1);
    const float triangle = 0.5f * c.h * (c.t1 - c.t0) / (shape_ == CoverageShape::Disk ? 3.14159265358979f : 4.0f);
    const float cov = sector - triangle;
    return cov > 0.0f ? (cov < 1.0f ? cov : 1.0f) : 0.0f;
  }

 private:
  CoverageShape shape_;
  int texels_;
  std::vector<float> table_;   // texels + 1 samples of face_fraction
};

// A random region with a non-empty chord, a pure function of (shape, seed, index): the edge's
// ends uniform in [-2, 2]^2 (w = 1), or with probability 1/4 one end behind (w = -1).
EdgeRegion random_region(CoverageShape shape, std::uint32_t seed, std::uint32_t index);

// The table's error against coverage_exact over `samples` regions random_region(shape, seed, i):
// absolute errors of the covered fraction.
struct CoverageError {
  double max_abs = 0.0;
  double mean_abs = 0.0;
  int samples = 0;
};
CoverageError measure_table_error(const CoverageTable& table, int samples, std::uint32_t seed);

}  // namespace penumbra::shadows
