// Culling of casters whose shadow cannot reach the view (design contract 4: a skip
// with the image unchanged). A caster's shadow volume is the region its mesh sweeps away from
// the light to infinity; when that region lies strictly outside one of the camera frustum's
// finite planes (near, left, right, bottom, top), none of its volume triangles can produce a
// fragment in the viewport, so not drawing them leaves the stencil, and so the image, exactly
// as it was. The test is conservative and in double: the mesh is bounded by a sphere around its
// world positions (computed in float exactly as the volume's vertex stage does), and a caster
// is culled only when the swept sphere clears the plane by a margin far above float rounding.
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "shadows/frame.h"

namespace penumbra::shadows {

struct BoundingSphere {
  glm::dvec3 centre{0.0};
  double radius = 0.0;
};

// A sphere holding every world position model * (position, 1) of the object (as float),
// slightly inflated. Empty objects get radius 0 at the origin.
BoundingSphere world_bounding_sphere(const DrawableObject& o);

// Whether the shadow volume of a caster bounded by `b`, extruded from the homogeneous light
// `light` (w = 1: a point, w = 0: the direction towards the light), can reach the view of
// `view_projection` (GL clip space). `depth_clamp`: the volume pass does not clip at the near
// plane, so only the four side planes are used. false = the volume certainly produces no
// fragment in the viewport.
bool volume_can_reach_view(const BoundingSphere& b, const glm::vec4& light, const glm::mat4& view_projection,
                           bool depth_clamp);

}  // namespace penumbra::shadows

