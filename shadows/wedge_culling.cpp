// Penumbra-wedge caster culling: a caster's umbra and wedge primitives against the view's side planes.
#include "shadows/wedge_culling.h"

#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace penumbra::shadows {

bool outside_view_side(std::span<const glm::vec4> v, const glm::dmat4& m) {
  if (v.empty()) return true;
  // Clip coordinate i of a homogeneous point p is row i of m dotted with p; the side planes are
  // w + x, w - x, w + y, w - y. The float product VP * p the vertex stage computes errs by at
  // most a few float epsilons (1.2e-7) of sum_j |m_ij p_j| per coordinate; the margin is 1e-5 of
  // that sum, so a vertex counted outside here is outside in float too, and clipping (linear
  // interpolation between such vertices, in float) keeps its output outside as well.
  constexpr double kRel = 1e-5;
  for (int axis = 0; axis < 2; ++axis)
    for (double sign : {1.0, -1.0}) {
      bool all_out = true;
      for (const glm::vec4& p : v) {
        double value = 0.0, bound = 0.0;
        for (int j = 0; j < 4; ++j) {
          const double pj = p[j];
          value += (m[j][3] + sign * m[j][axis]) * pj;
          bound += (std::abs(m[j][3]) + std::abs(m[j][axis])) * std::abs(pj);
        }
        if (!(value < -kRel * bound)) { all_out = false; break; }
      }
      if (all_out) return true;
    }
  return false;
}

bool wedge_caster_can_reach_view(const DrawableObject& o, const WedgeCasterDraws& draws, const glm::mat4& view_projection) {
  if (o.adjacency.empty()) return true;   // draws nothing anyway: not a cull
  // The filter on when to try (see the header): the hard volume of the light centre.
  if (volume_can_reach_view(world_bounding_sphere(o), glm::vec4(draws.umbra.centre, 1.0f), view_projection, true)) return true;
  const glm::dmat4 m(view_projection);
  std::array<glm::vec3, 6> w;
  std::vector<glm::vec4> strip;
  strip.reserve(8);
  shaders::WedgeSetup all_passes = draws.wedges;
  all_passes.eye_margin = -std::numeric_limits<float>::infinity();
  bool reach = false;
  for (std::size_t t = 0; t + 5 < o.adjacency.size() && !reach; t += 6) {
    // World positions exactly as VolumeVS and extrude_*_cpu compute them.
    for (std::size_t k = 0; k < 6; ++k) w[k] = glm::vec3(o.model * glm::vec4(o.caster_vertices()[o.adjacency[t + k]].position, 1.0f));
    const std::span<const glm::vec3, 6> tri(w);
    for (const shaders::UmbraPart part : {shaders::UmbraPart::Caps, shaders::UmbraPart::Quads}) {
      if (part == shaders::UmbraPart::Caps && !draws.caps) continue;
      shaders::UmbraSetup u = draws.umbra;
      u.part = part;
      strip.clear();
      shaders::umbra_volume_of_triangle(
          tri, u, [&](const glm::vec4& p, const glm::vec3&) { strip.push_back(p); },
          [&] {
            reach = reach || !outside_view_side(strip, m);
            strip.clear();
          });
    }
    // Both passes at once: wedge_pass only sorts a wedge into a pass (eye and eye_margin are read
    // nowhere else), and with an infinite negative margin every wedge counts as Outside.
    shaders::wedges_of_triangle(tri, all_passes, shaders::WedgePass::Outside,
                                [&](const shaders::WedgeGeometry& g, const shaders::WedgeData&) {
                                  reach = reach || !outside_view_side(g.v, m);
                                });
  }
  return reach;
}

}  // namespace penumbra::shadows
