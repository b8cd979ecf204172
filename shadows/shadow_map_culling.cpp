// Shadow-map caster culling: footprint of a caster's sphere in the map, the reach of the lit
// pass's reads, and the test of the receivers' region against the camera frustum.
#include "shadows/shadow_map_culling.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

namespace penumbra::shadows {

namespace {

glm::dvec4 row(const glm::dmat4& m, int i) { return {m[0][i], m[1][i], m[2][i], m[3][i]}; }

double plane_at(const glm::dvec4& pl, const glm::dvec3& p) { return glm::dot(glm::dvec3(pl), p) + pl.w; }

// Relative tolerance of a plane test: far above the float rounding of clip coordinates (a few
// float epsilons, 1.2e-7, of the magnitudes in the sum), far below anything culling needs.
constexpr double kRel = 1e-5;


}  // namespace

ReceiverVolume receiver_volume(const glm::mat4& view_projection, const glm::dvec3& box_lo, const glm::dvec3& box_hi) {
  ReceiverVolume v;
  const glm::dmat4 m(view_projection);
  if (!std::isfinite(glm::determinant(m)) || !(std::abs(glm::determinant(m)) > 0.0)) return v;
  // Gribb-Hartmann: w + x >= 0, w - x >= 0, ... as world planes (rows of the matrix), then the
  // box. The camera's clip volume is GL_ZERO_TO_ONE's (shaders/camera_depth.h): z >= 0 (the far
  // plane of its reversed Z) and w - z >= 0 (the near plane).
  const glm::dvec4 r0 = row(m, 0), r1 = row(m, 1), r2 = row(m, 2), r3 = row(m, 3);
  const std::array<glm::dvec4, 12> planes = {r3 + r0, r3 - r0, r3 + r1, r3 - r1, r2, r3 - r2,
                                              glm::dvec4(1, 0, 0, -box_lo.x), glm::dvec4(-1, 0, 0, box_hi.x),
                                              glm::dvec4(0, 1, 0, -box_lo.y), glm::dvec4(0, -1, 0, box_hi.y),
                                              glm::dvec4(0, 0, 1, -box_lo.z), glm::dvec4(0, 0, -1, box_hi.z)};
  // Vertices: every point where three planes meet and that no plane excludes. The inclusion
  // tolerance (1e-9, far above double rounding) can only add points just outside: the hull
  // then grows a little, never shrinks.
  for (std::size_t i = 0; i < planes.size(); ++i)
    for (std::size_t j = i + 1; j < planes.size(); ++j)
      for (std::size_t k = j + 1; k < planes.size(); ++k) {
        const glm::dvec3 a(planes[i]), b(planes[j]), c(planes[k]);
        const double det = glm::dot(a, glm::cross(b, c));
        if (!(std::abs(det) > 1e-12 * glm::length(a) * glm::length(b) * glm::length(c))) continue;
        const glm::dvec3 p = (-planes[i].w * glm::cross(b, c) - planes[j].w * glm::cross(c, a) - planes[k].w * glm::cross(a, b)) / det;
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
        bool inside = true;
        for (const glm::dvec4& pl : planes)
          inside = inside && plane_at(pl, p) >= -1e-9 * (glm::length(glm::dvec3(pl)) * glm::length(p) + std::abs(pl.w));
        if (inside) v.vertices.push_back(p);
      }
  for (const glm::dvec4& pl : planes) v.normals.emplace_back(pl);
  // Every edge of the polytope lies on two of the planes: its direction is their normals' cross product.
  for (std::size_t i = 0; i < planes.size(); ++i)
    for (std::size_t j = i + 1; j < planes.size(); ++j) {
      const glm::dvec3 e = glm::cross(glm::dvec3(planes[i]), glm::dvec3(planes[j]));
      if (glm::length(e) > 1e-12 * glm::length(glm::dvec3(planes[i])) * glm::length(glm::dvec3(planes[j]))) v.edges.push_back(e);
    }
  for (const glm::dvec3& p : v.vertices) v.scale = std::max(v.scale, glm::length(p));
  v.valid = true;
  return v;
}

void scene_box(const PreparedScene& s, glm::dvec3& lo, glm::dvec3& hi) {
  lo = glm::dvec3(std::numeric_limits<double>::max());
  hi = glm::dvec3(-std::numeric_limits<double>::max());
  for (const auto& o : s.objects)
    for (const auto& vx : o.vertices) {
      const glm::dvec3 w(glm::vec3(o.model * glm::vec4(vx.position, 1.0f)));   // as the lit pass's vertex stage
      lo = glm::min(lo, w);
      hi = glm::max(hi, w);
    }
  if (!(lo.x <= hi.x)) { lo = hi = glm::dvec3(0.0); }
  // Interpolated positions stay within the triangles' vertices up to float rounding (~1e-7 of
  // the magnitudes): grow by 1e-5 of the box's size and distance from the origin.
  const double grow = 1e-5 * (glm::length(hi - lo) + glm::length(lo) + glm::length(hi)) + 1e-6;
  lo -= glm::dvec3(grow);
  hi += glm::dvec3(grow);
}

double shadow_map_read_reach(const ShadowMapSettings& cfg, const LightView& light, const ReceiverVolume& cam) {
  const double W = cfg.resolution;
  double reach = 0.0;   // texels, from the receiver's own position to the centre of a texel it reads
  switch (cfg.filter) {
    case ShadowFilter::Hard:
      reach = 0.5;   // floor(u W): the texel whose centre is within half a texel
      break;
    case ShadowFilter::Bilinear:
      reach = 1.0;   // floor(u W - 1/2) and the next: centres within one texel
      break;
    case ShadowFilter::Pcf:
      // Taps at u + (i - (n-1)/2) texels; each nearest (1/2) or bilinear (1) around its tap.
      reach = 0.5 * (cfg.pcf - 1) + 1.0;
      break;
    case ShadowFilter::Pcss: {
      // shaders/pcss_shaders.h, with d_r = max(receiver light depth, n) and n, e the view's near plane and
      // extent. Blocker search: taps within half the search width w (grid offsets
      // ((i + 1/2) / G - 1/2) w, Poisson points of the unit disk times w / 2), each the nearest
      // texel. Perspective: w = size (d_r - n) / d_r / (2 e n) < size / (2 e n). Orthographic:
      // w = size (d_r - n) / (2 e), and d_r, an affine function of position, is largest over the
      // receivers' volume at one of its vertices.
      // Filter: taps within half of its width f (the same offsets), each bilinear. f is clamped
      // to [1 texel, 1/4 of the map], and below that it is w_p / (uv size at d_r) with the
      // penumbra w_p = (d_r - d_b) size / d_b, d_b the mean linear depth of blockers, each at
      // least n (linear_depth maps [0, 1] onto [n, far]). Perspective: f = (d_r - d_b) size /
      // (d_b 2 e d_r) < size / (2 e n). Orthographic: f <= (d_r - n) size / (n 2 e).
      // Float rounding of these (a few ulps) is covered by 1 % more.
      const double size = cfg.light_size, e = light.extent, n = light.near;
      double search = 0.0, filter = 0.0;
      if (light.perspective) {
        search = size / (2.0 * e * n);
        filter = search;
      } else {
        if (!cam.valid) return std::numeric_limits<double>::infinity();
        const glm::dmat4 view(light.view);
        double d_max = n;
        for (const glm::dvec3& c : cam.vertices) d_max = std::max(d_max, -(view * glm::dvec4(c, 1.0)).z);
        d_max = d_max * (1.0 + 1e-4) + 1e-4;
        search = size * (d_max - n) / (2.0 * e);
        filter = size * (d_max - n) / (n * 2.0 * e);
      }
      search *= 1.01;
      filter = std::clamp(filter * 1.01, 1.0 / W, 0.25);
      reach = std::max(0.5 * search * W + 0.5, 0.5 * filter * W + 1.0);
      break;
    }
  }
  if (!std::isfinite(reach)) return std::numeric_limits<double>::infinity();
  // Margin: float rounding of the tap offsets and of the receivers' interpolated light-space
  // position (relative errors of ~1e-6 of the scene's magnitudes, well under a texel).
  return reach * (1.0 + 1e-3) + 2.0;
}

bool map_caster_can_matter(const BoundingSphere& b, const glm::mat4& light_view_projection, int resolution, double reach,
                           const ReceiverVolume& cam) {
  if (!cam.valid || !std::isfinite(reach) || !(b.radius >= 0.0)) return true;
  const glm::dmat4 m(light_view_projection);
  const glm::dvec4 r[4] = {row(m, 0), row(m, 1), row(m, 2), row(m, 3)};
  const glm::dvec3 C = b.centre;
  const double rad = b.radius;
  // 1a. Entirely outside one plane of the light's clip volume: the caster writes no texel.
  const glm::dvec4 light_planes[6] = {r[3] + r[0], r[3] - r[0], r[3] + r[1], r[3] - r[1], r[3] + r[2], r[3] - r[2]};
  for (const glm::dvec4& pl : light_planes) {
    const double nl = glm::length(glm::dvec3(pl));
    if (plane_at(pl, C) + rad * nl < -kRel * (nl * (glm::length(C) + rad) + std::abs(pl.w))) return false;
  }
  // 1b. The sphere's range of clip x, y and w (each an affine function of position: centre value
  // plus or minus radius times the gradient's length), and its magnitude for rounding bounds.
  double v[4], s[4], mag[4];
  for (int k = 0; k < 4; ++k) {
    const double nl = glm::length(glm::dvec3(r[k]));
    v[k] = plane_at(r[k], C);
    s[k] = rad * nl;
    mag[k] = nl * (glm::length(C) + rad) + std::abs(r[k].w);
  }
  const double w_lo = v[3] - s[3], w_hi = v[3] + s[3];
  if (!(w_lo > 1e-4 * mag[3])) return true;   // reaches the light's plane: no bounded footprint
  // NDC range of x / w and y / w over the sphere, grown by the reach (2 NDC units = the map)
  // and by the rounding of the float clip coordinates the caster pass computes.
  const double grow = 2.0 * reach / static_cast<double>(resolution);
  double lo[2], hi[2];
  for (int k = 0; k < 2; ++k) {
    const double a = v[k] - s[k], z = v[k] + s[k];
    lo[k] = a / (a >= 0.0 ? w_hi : w_lo);
    hi[k] = z / (z >= 0.0 ? w_lo : w_hi);
    const double err = kRel * (mag[k] + std::max(std::abs(lo[k]), std::abs(hi[k])) * mag[3]) / w_lo;
    lo[k] -= grow + err;
    hi[k] += grow + err;
    // Receivers outside the map (uv outside [0, 1], i.e. NDC outside [-1, 1]) read nothing.
    lo[k] = std::max(lo[k], -1.0 - 1e-4);
    hi[k] = std::min(hi[k], 1.0 + 1e-4);
    if (!(lo[k] < hi[k])) return false;   // no receiver inside the map can reach the footprint
  }
  // 2. The receivers that can read the footprint: lo <= x / w <= hi, same for y (w > 0).
  const glm::dvec4 region[4] = {r[0] - lo[0] * r[3], hi[0] * r[3] - r[0], r[1] - lo[1] * r[3], hi[1] * r[3] - r[1]};
  // 3. Separating axes (the region against the frustum, both convex, the frustum bounded): they
  // are disjoint exactly when their projections on one of these axes are: the face normals of
  // either, and the cross products of an edge direction of each. The region as points and
  // rays: perspective, the apex (clip x = y = w = 0) and the four edge rays where neighbouring
  // planes meet, oriented toward growing w; orthographic, a point on each of the four edge
  // lines, which all run along the view axis, both ways.
  const int pairs[4][2] = {{0, 2}, {0, 3}, {1, 2}, {1, 3}};
  std::array<glm::dvec3, 4> points{}, rays{};
  int npoints = 0, nrays = 0;
  const glm::dvec3 n3(r[3]);
  if (glm::length(n3) > 0.0) {
    const glm::dvec3 a(r[0]), bb(r[1]);
    const double det = glm::dot(a, glm::cross(bb, n3));
    if (!(std::abs(det) > 1e-12 * glm::length(a) * glm::length(bb) * glm::length(n3))) return true;
    // a.p = -r0.w, b.p = -r1.w, n3.p = -r3.w (Cramer, in triple-product form).
    points[npoints++] = (-r[0].w * glm::cross(bb, n3) - r[1].w * glm::cross(n3, a) - r[3].w * glm::cross(a, bb)) / det;
    for (const auto& pr : pairs) {
      const glm::dvec3 d = glm::cross(glm::dvec3(region[pr[0]]), glm::dvec3(region[pr[1]]));
      const double wd = glm::dot(n3, d);
      if (!(std::abs(wd) > 0.0)) return true;
      rays[nrays++] = wd > 0.0 ? d : -d;
    }
  } else {
    const glm::dvec3 axis = glm::cross(glm::dvec3(r[0]), glm::dvec3(r[1]));   // the view axis
    if (!(glm::length(axis) > 0.0)) return true;
    for (const auto& pr : pairs) {
      const glm::dvec4 &pa = region[pr[0]], &pb = region[pr[1]];
      const glm::dvec3 na(pa), nb(pb), u = glm::cross(na, nb);
      const double uu = glm::dot(u, u);
      if (!(uu > 0.0)) return true;
      points[npoints++] = -(pa.w * glm::cross(nb, u) + pb.w * glm::cross(u, na)) / uu;   // on both planes
    }
    rays[nrays++] = axis;
    rays[nrays++] = -axis;
  }
  std::vector<glm::dvec3> axes;
  axes.reserve(4 + cam.normals.size() + cam.edges.size() * static_cast<std::size_t>(nrays));
  for (const glm::dvec4& pl : region) axes.emplace_back(pl);
  for (const glm::dvec3& n : cam.normals) axes.push_back(n);
  for (const glm::dvec3& e : cam.edges)
    for (int k = 0; k < nrays; ++k) axes.push_back(glm::cross(e, rays[static_cast<std::size_t>(k)]));
  const auto& c = cam.vertices;
  if (c.empty()) return false;   // nothing of the scene is in view: no fragment reads anything
  double scale = cam.scale;
  for (int k = 0; k < npoints; ++k) scale = std::max(scale, glm::length(points[static_cast<std::size_t>(k)]));
  for (const glm::dvec3& ax : axes) {
    const double al = glm::length(ax);
    if (!(al > 0.0) || !std::isfinite(al)) continue;
    double fmin = std::numeric_limits<double>::infinity(), fmax = -fmin;
    for (const glm::dvec3& q : c) {
      fmin = std::min(fmin, glm::dot(ax, q));
      fmax = std::max(fmax, glm::dot(ax, q));
    }
    double rmin = std::numeric_limits<double>::infinity(), rmax = -rmin;
    for (int k = 0; k < npoints; ++k) {
      rmin = std::min(rmin, glm::dot(ax, points[static_cast<std::size_t>(k)]));
      rmax = std::max(rmax, glm::dot(ax, points[static_cast<std::size_t>(k)]));
    }
    // A ray makes the region unbounded on the side it turns to. Rays perpendicular to the axis
    // by construction (the region's own faces, the cross products) come out of the double
    // arithmetic with |dot| at most ~1e-15 of |axis| |ray|; below 1e-9 they count as
    // perpendicular. That misjudges a region point p = apex + sum t_k d_k by at most
    // 1e-9 |axis| sum t_k |d_k|; for p inside the receivers' volume, sum t_k |d_k| is at most
    // 8.2 |p - apex| (every ray is within 83 degrees of the light's axis: the NDC bounds are
    // clamped to the map of at most 160 degrees, so w(d_k) >= cos 83 |n_w| |d_k|, while
    // w(p) <= |n_w| |p - apex|), and |p - apex| is under twice `scale`; an orthographic prism
    // likewise moves only along its axis by under twice `scale`: far below the tolerance.
    for (int k = 0; k < nrays; ++k) {
      const glm::dvec3& d = rays[static_cast<std::size_t>(k)];
      const double dd = glm::dot(ax, d), eps = 1e-9 * al * glm::length(d);
      if (dd > eps) rmax = std::numeric_limits<double>::infinity();
      if (dd < -eps) rmin = -std::numeric_limits<double>::infinity();
    }
    const double tol = kRel * al * scale;
    if (fmax < rmin - tol || rmax < fmin - tol) return false;
  }
  return true;
}

}  // namespace penumbra::shadows
