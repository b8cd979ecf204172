// Caster culling: bounding spheres and the swept-sphere test against the frustum planes.
#include "shadows/caster_culling.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace penumbra::shadows {

BoundingSphere world_bounding_sphere(const DrawableObject& o) {
  BoundingSphere b;
  if (o.vertices.empty()) return b;
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (const auto& v : o.vertices) {
    const glm::dvec3 w(glm::vec3(o.model * glm::vec4(v.position, 1.0f)));  // as the volume's vertex stage computes it
    lo = glm::min(lo, w);
    hi = glm::max(hi, w);
  }
  b.centre = 0.5 * (lo + hi);
  double r2 = 0.0;
  for (const auto& v : o.vertices) {
    const glm::dvec3 w(glm::vec3(o.model * glm::vec4(v.position, 1.0f)));
    const glm::dvec3 d = w - b.centre;
    r2 = std::max(r2, glm::dot(d, d));
  }
  // Inflate by a relative 1e-6 of the sphere's size and distance from the origin: far above
  // the rounding of the sums above, far below anything that matters to culling.
  b.radius = std::sqrt(r2) * (1.0 + 1e-6) + 1e-6 * (glm::length(b.centre) + 1.0);
  return b;
}

bool volume_can_reach_view(const BoundingSphere& b, const glm::vec4& light, const glm::mat4& view_projection,
                           bool depth_clamp) {
  // Gribb-Hartmann: clip-space plane k of the clip volume (w + x >= 0, w - x >= 0, w + y,
  // w - y, and the near plane w - z >= 0 of the camera's reversed Z in GL_ZERO_TO_ONE,
  // shaders/camera_depth.h) in world space is row 3 +- row i of the view-projection matrix.
  const glm::dmat4 m(view_projection);
  auto row = [&](int i) { return glm::dvec4(m[0][i], m[1][i], m[2][i], m[3][i]); };
  const glm::dvec4 planes[5] = {row(3) + row(0), row(3) - row(0), row(3) + row(1), row(3) - row(1), row(3) - row(2)};
  const glm::dvec3 l(light);
  const double lw = light.w;
  // Extrusion direction of a point q: q w - l (shaders/shadow_volume_shaders.h extrude_to_infinity).
  // Over the sphere: e = (c w - l) + w u, |u| <= r.
  const glm::dvec3 e_centre = b.centre * lw - l;
  const double e_radius = lw * b.radius;
  // Relative margin: a thousand times float epsilon of the magnitudes involved.
  constexpr double kRel = 1e-4;
  const int count = depth_clamp ? 4 : 5;
  for (int k = 0; k < count; ++k) {
    const glm::dvec3 n(planes[k]);
    const double d0 = planes[k].w;
    const double nl = glm::length(n);
    if (!(nl > 0.0)) continue;
    // Finite part (s = 0): the sphere itself.
    const double finite_max = glm::dot(n, b.centre) + d0 + b.radius * nl;
    const double finite_tol = kRel * (nl * (glm::length(b.centre) + b.radius) + std::abs(d0));
    // Direction part: the volume moves away from the plane (or stays parallel) as s grows,
    // and its points at infinity (e, 0) are outside the plane too.
    const double dir_max = glm::dot(n, e_centre) + e_radius * nl;
    const double dir_tol = kRel * nl * (glm::length(e_centre) + e_radius);
    if (finite_max < -finite_tol && dir_max < -dir_tol) return false;
  }
  return true;
}

}  // namespace penumbra::shadows
