// Caster culling for penumbra wedges (design contract 4): a caster's umbra
// volumes and wedges are not drawn when none of their primitives can produce a fragment in the
// viewport. The proof is about the geometry, not the shadow: the sum of a caster's wedge terms is
// not exactly zero in float away from its penumbra, so "its shadow misses the view" would change
// bits; a primitive that rasterizes no fragment adds nothing at all.
//
// The primitives are the ones the passes draw, built by the same functions with the same setups
// (shaders::umbra_volume_of_triangle, shaders::wedges_of_triangle: the CPU and GS paths emit
// exactly these vertices): the moved top edges, the far vertices at infinity or cut at the
// scene's box, clamped side planes and all. Every umbra and wedge draw runs under depth clamp,
// so only the four side planes of the camera's clip volume clip (w + x >= 0, w - x >= 0, w + y,
// w - y; together they imply w >= 0). A primitive all of whose homogeneous vertices lie strictly
// outside one of them (by a margin far above the float rounding of VP * v and of clipping) lies
// outside it entirely: its points are non-negative combinations of its vertices. Clipping at
// w >= kMinW and at the guard band keeps it outside, so its window coordinates are beyond the
// viewport's edge and no pixel centre of the viewport is covered.
//
// Enumerating a caster's primitives costs about one CPU extrusion, so it is only tried for
// casters whose bounding sphere is itself outside one side plane (a caster inside the view has
// its caps and silhouette edges there) and whose hard volume from the light centre cannot reach
// the view (volume_can_reach_view): the umbra quads lie in that volume, the wedges around it.
// Both are only filters on when to try; the enumeration alone decides.
#pragma once

#include <span>

#include <glm/mat4x4.hpp>

#include "shaders/penumbra_wedge_shaders.h"
#include "shadows/caster_culling.h"
#include "shadows/frame.h"

namespace penumbra::shadows {

// What one caster draws in a frame: its umbra volumes (caps when `caps`, quads always) from
// `umbra`, its wedges of both passes from `wedges`.
struct WedgeCasterDraws {
  shaders::UmbraSetup umbra;
  bool caps = true;
  shaders::WedgeSetup wedges;
};

// Whether all homogeneous world points `v` lie strictly outside one side plane of the clip
// volume of `view_projection` (with the rounding margin above).
bool outside_view_side(std::span<const glm::vec4> v, const glm::dmat4& view_projection);

// false = no umbra or wedge primitive of `o` can produce a fragment in the viewport of
// `view_projection` (infinite far plane, depth clamp): the caster can be skipped.
bool wedge_caster_can_reach_view(const DrawableObject& o, const WedgeCasterDraws& draws, const glm::mat4& view_projection);

}  // namespace penumbra::shadows
