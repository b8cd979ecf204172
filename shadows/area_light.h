// Area lights as soft-shadow techniques and the ground truth see them: the emitting shape, a
// map from the unit square onto it that is uniform by area, and a deterministic stratified
// point set in the unit square.
//
// The definition we hold ourselves to (SEED-NOTES.md): the visibility of an area light at a
// point p is the fraction of the light's emitting shape, sampled uniformly by area, that is
// visible from p. The shape is
//   - Sphere: the disk of the light's radius through its centre, perpendicular to p - centre
//     (the sphere's outline as seen from p, taken at the centre; exact in the limit of a light
//     small against its distance, and the shape PCSS and penumbra wedges assume);
//   - Rect:   the rectangle itself (size.x along `tangent`, size.y along bitangent()).
// Every consumer of that definition uses the functions below and nothing else, so the numbers
// agree sample for sample:
//   - the ground truth (ground_truth.h) casts a ray from p to sample_point(light, p, u) for
//     each u of stratified_samples(n, seed) (optionally rotated per pixel, see
//     cranley_patterson);
//   - accumulated hard shadows (jittered shadow volumes, report 2.3.3, and N accumulated
//     shadow maps; another issue) place their N point lights at
//     sample_point(light, reference, u_i) for the same u_i = stratified_samples(N, seed), with
//     one fixed `reference` (the scene or receiver centre) because a point light cannot move
//     with the receiver. For a rect light this is exactly the ground truth's point set; for a
//     sphere the disk is then perpendicular to reference - centre for every receiver, which
//     differs from the definition off that axis by the disk's tilt (second order in the
//     angle). Run the ground truth with per-pixel rotation off to compare such a technique
//     against the very same points.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "scene/scene.h"

namespace penumbra::shadows {

// The same enumeration as the scene's light shape, so the two can never disagree.
using scene::LightShape;

struct AreaLight {
  LightShape shape = LightShape::Sphere;
  glm::vec3 centre{0.0f};
  float radius = 0.2f;                   // Sphere
  glm::vec2 size{0.4f, 0.4f};            // Rect: width along tangent, height along bitangent()
  glm::vec3 normal{0.0f, -1.0f, 0.0f};   // Rect: unit; the emitting side faces along normal
  glm::vec3 tangent{1.0f, 0.0f, 0.0f};   // Rect: unit, perpendicular to normal (width axis)

  // cross(tangent, normal): the height axis, as scene::Light documents it.
  glm::vec3 bitangent() const;
  // Area of the emitting shape (pi r^2 or w h).
  float area() const;
};

// The area light for a scene light. centre = light.position (for a directional light its
// stand-in position). Orientation of a Rect: normal = normalize(aim - centre) when `aim` is
// given (e.g. the scene centre), else normalize(light.direction), else -y when that is zero
// or not finite; tangent = light.right made perpendicular to the normal, or any perpendicular
// when light.right is parallel to it. Throws std::invalid_argument for a negative or
// non-finite radius or size.
AreaLight area_light_from(const scene::Light& light, LightShape shape, float radius, glm::vec2 rect_size,
                          std::optional<glm::vec3> aim = std::nullopt);
// Shape, radius and size from the light itself.
AreaLight area_light_from(const scene::Light& light, std::optional<glm::vec3> aim = std::nullopt);

// An orthonormal pair (b1, b2) perpendicular to the unit vector n, continuous except at
// n.z = 0 crossings of the sign (Duff et al. 2017, "Building an orthonormal basis, revisited").
void orthonormal_basis(const glm::vec3& n, glm::vec3& b1, glm::vec3& b2);

// Uniform-by-area map of [0,1)^2 onto the unit disk (Shirley & Chiu 1997 concentric map: it
// keeps strata compact, so stratification in u carries over to the disk). Its cos and sin are
// polynomials (within 2e-7 of std::cos / std::sin), so the result is the same on every libm.
glm::vec2 concentric_disk(glm::vec2 u);

// The emitter point for u in [0,1)^2, uniform by area over the shape as seen from p (see the
// definition above). Sphere: centre + radius * (d.x b1 + d.y b2) with d = concentric_disk(u)
// and (b1, b2) = orthonormal_basis(normalize(p - centre)); when p == centre the disk faces +z.
// Rect: centre + (u.x - 1/2) size.x tangent + (u.y - 1/2) size.y bitangent().
glm::vec3 sample_point(const AreaLight& light, const glm::vec3& p, glm::vec2 u);

// sample_point with the per-p work (the disk's basis) done once: point(u) is exactly
// sample_point(light, p, u) for the light and p it was made for.
struct EmitterFrame {
  bool disk = true;
  glm::vec3 centre{0.0f}, a{0.0f}, b{0.0f};  // disk: radius * (b1, b2); rect: size.x tangent, size.y bitangent
  glm::vec3 point(glm::vec2 u) const;
};
EmitterFrame emitter_frame(const AreaLight& light, const glm::vec3& p);

// n points in [0,1)^2, a pure function of (n, seed) built from shaders::random01 / hash32
// (never std:: distributions, whose output is implementation-defined):
//   - n a perfect square m^2: a jittered grid; point i = j*m + k lies in stratum
//     [k/m, (k+1)/m) x [j/m, (j+1)/m), exactly one point per stratum;
//   - otherwise: the first n points of the two-dimensional Sobol' (0,2)-sequence with
//     hash-based Owen scrambling (Burley 2020), one seed per dimension; for n = 2^k it is a
//     (0,k,2)-net: every dyadic box of area 1/n holds exactly one point.
// n = 0 gives an empty set. Throws std::invalid_argument for n < 0 or n > kMaxSamples.
inline constexpr int kMaxSamples = 1 << 20;
std::vector<glm::vec2> stratified_samples(int n, std::uint32_t seed);

// A per-pixel Cranley-Patterson rotation: the offset for pixel (x, y), in [0,1)^2, and the
// toroidal shift of a sample by it. A rotated jittered grid is still one point per (shifted)
// stratum, so each pixel keeps the stratification while neighbouring pixels decorrelate
// (noise instead of banding).
glm::vec2 cranley_patterson_offset(std::uint32_t seed, std::uint32_t x, std::uint32_t y);
glm::vec2 cranley_patterson(glm::vec2 u, glm::vec2 offset);

}  // namespace penumbra::shadows
