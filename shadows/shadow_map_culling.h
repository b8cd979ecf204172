// Caster culling for the shadow-map pass (design contract 4): a caster is left
// out of the map only when no texel it could write is ever read by a fragment of the lit pass in
// the viewport, so every texel that is read holds the same depth and the image is unchanged.
//
// The argument, in three steps (each conservative, in double, with margins):
//  1. Footprint. The caster's triangles lie in its bounding sphere; the texels the depth pass
//     writes are those whose centres the rasterizer finds inside a triangle, so their centres lie
//     in the window-space rectangle of the sphere's projection by the light's view-projection
//     (the same matrix the caster pass uses), grown by vertex snapping (1/256 texel) and float
//     rounding. A sphere that reaches the light's plane (w <= 0) has no such rectangle: it is
//     kept, unless it lies entirely outside one plane of the light's clip volume (the map pass
//     clips at all six, no depth clamp; polygon offset only moves depth after clipping): then
//     it writes nothing at all.
//  2. Reach. A receiver at window position u of the map reads only texels whose centres lie
//     within R texels of u (shadow_map_read_reach: nearest 1/2, bilinear 1, PCF (n-1)/2 + 1,
//     PCSS the blocker search and the widest filter), so only receivers whose light-space
//     position falls in the footprint grown by R can see the caster's texels.
//  3. Region against view. Those receivers lie in the region of space bounded by four planes
//     (x_ndc and y_ndc of the light's clip space between the grown bounds; a pyramid from the
//     light for a perspective view, a prism for an orthographic one). A fragment of the lit
//     pass in the viewport is a point of the camera frustum (near and far clip, no depth
//     clamp) and of some object, so of the ReceiverVolume below. The two convex sets are
//     tested by separating axes (face normals of both, cross products of their edge
//     directions; the region as apex or edge points plus rays); a separation by a margin means
//     no such fragment reads the caster's texels.
// Removing a caster can only raise texel depths, and the reads in step 2 are the only way a
// texel reaches the image, so the frame is bit-identical.
#pragma once

#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "shadows/caster_culling.h"
#include "shadows/light_space.h"
#include "shadows/shadow_map.h"

namespace penumbra::shadows {

// Where every fragment of the lit pass in the viewport lies: the camera's clip volume (GL cube,
// finite near and far; the lit pass clips at both) intersected with the world box of every
// object it draws (a fragment is a point of a triangle), in double, as a convex polytope: its
// vertices, face normals and the directions its edges can take.
struct ReceiverVolume {
  std::vector<glm::dvec3> vertices;
  std::vector<glm::dvec3> normals;
  std::vector<glm::dvec3> edges;
  double scale = 1.0;    // the largest |vertex|, for tolerances
  bool valid = false;    // false: the camera could not be inverted (never cull)
};
ReceiverVolume receiver_volume(const glm::mat4& view_projection, const glm::dvec3& box_lo, const glm::dvec3& box_hi);
// The world box of every object of the scene (receivers and casters), slightly inflated.
void scene_box(const PreparedScene& s, glm::dvec3& lo, glm::dvec3& hi);

// The farthest (in map texels, per axis) a receiver's reads reach from its own position in the
// map for these settings, including a safety margin. `light`: the fitted view (PCSS's blocker
// search width depends on its near plane and extent); `cam`: the receivers' volume (for an
// orthographic PCSS, whose search width grows with the receiver's light depth).
double shadow_map_read_reach(const ShadowMapSettings& cfg, const LightView& light, const ReceiverVolume& cam);

// Whether the caster bounded by `b` may change what a receiver in `cam` reads from the map of
// `light_view_projection` (resolution x resolution texels) with reads reaching `reach` texels.
// false = the caster can be left out of the map pass with the image unchanged.
bool map_caster_can_matter(const BoundingSphere& b, const glm::mat4& light_view_projection, int resolution, double reach,
                           const ReceiverVolume& cam);

}  // namespace penumbra::shadows
