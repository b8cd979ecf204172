// Procedural meshes: plane, box, sphere, torus, torus knot, fence. Closed shapes are 2-manifold
// with shared vertices along seams welded, so silhouette algorithms see through them; all wind
// counter-clockwise seen from outside.
#pragma once

#include "scene/mesh.h"

namespace penumbra::scene {

// A square in the y = 0 plane, facing +y, `size` units wide, split into `cells` x `cells` quads.
Mesh make_plane(float size, int cells = 1);
// An axis-aligned box centred at the origin with half extents `half`; 8 shared corners, flat
// normals are not representable with shared corners, so normals point along the corner diagonal
// (use make_box_faceted for lighting-quality normals).
Mesh make_box(glm::vec3 half);
// 24-vertex box with per-face normals (seams split: not closed as an indexed mesh).
Mesh make_box_faceted(glm::vec3 half);
// UV sphere: `segments` around, `rings` from pole to pole; poles are single vertices.
Mesh make_sphere(float radius, int segments, int rings);
// Torus around the y axis: major radius R, minor radius r.
// Triangles: 2 * major_segments * minor_segments.
Mesh make_torus(float R, float r, int major_segments, int minor_segments);
// Torus knot: the (p, q) torus knot curve (p turns around the z axis, q through the hole; p and q
// coprime), c(u) = radius * ((2 + cos(qu/p)) cos(u) / 2, (2 + cos(qu/p)) sin(u) / 2, sin(qu/p) / 2)
// for u in [0, 2 pi p), swept by a tube of radius `tube` with `tubular_segments` rings of
// `radial_segments` vertices. Triangles: 2 * tubular_segments * radial_segments.
Mesh make_torus_knot(float radius, float tube, int p, int q, int tubular_segments, int radial_segments);
// A fence in the x-y plane standing on y = 0, centred on x = 0: `pickets` vertical bars of
// square section `bar` and height `height` spread across `width`, crossed by `rails`
// horizontal bars (thinner in z, so no faces are coplanar) spread over the height. Every bar is
// a separate closed 8-vertex box; bars interpenetrate. Triangles: 12 * (pickets + rails).
// The report's worst case for shadow volumes (2.3.1): many long thin silhouettes.
Mesh make_fence(int pickets, int rails, float width, float height, float bar);

}  // namespace penumbra::scene
