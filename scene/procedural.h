// Procedural meshes: plane, box, sphere, torus. Closed shapes are 2-manifold with shared
// vertices along seams welded, so silhouette algorithms see through them.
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
Mesh make_torus(float R, float r, int major_segments, int minor_segments);

}  // namespace penumbra::scene
