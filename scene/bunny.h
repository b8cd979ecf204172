// The report's test model: the Stanford bunny (Stanford 3D Scanning Repository, via the npm
// package `bunny`: 1839 vertices, 3674 triangles, closed), embedded in the library.
#pragma once

#include "scene/mesh.h"

namespace penumbra::scene {

inline constexpr float bunny_height = 5.0f;

// The bunny scaled uniformly so its bounding box is exactly bunny_height tall, resting on y = 0
// (its lowest vertex at y = 0 exactly), centred on x = z = 0, y up; smooth normals.
Mesh make_bunny_mesh();

}  // namespace penumbra::scene
