// Default staging for scenes that bring no camera or light of their own (glTF files without
// them): a camera that frames the bounds, a light that casts a visible shadow, a floor to catch it.
#pragma once

#include "scene/mesh.h"
#include "scene/scene.h"

namespace penumbra::scene {

// World bounds of the objects; only shadow casters when `casters_only` (so an added floor does
// not change the framing). Empty scenes give a unit box around the origin.
Bounds scene_bounds(const Scene& s, bool casters_only = false);

// Looks at the bounds' centre from the front (+z), 25 degrees above the horizon, far enough that
// the bounding sphere fits the vertical field of view with a margin; near and far bracket the
// sphere of `reach` (>= the bounds' radius; pass a larger one to keep a floor inside the far plane).
Camera frame_camera(const Bounds& b, float fov_y_degrees = 45.0f, float reach = 0.0f);

// A point light with a sphere of radius 4% of the bounds' radius, above the bounds and to the
// upper left of the default camera, at 3 radii from the centre: the shadow falls back and right
// of the objects, on the floor in view.
Light default_light(const Bounds& b);

// A unit vector perpendicular to `direction`, horizontal where it can be: the default width axis
// of a rect light (Light::right).
glm::vec3 perpendicular_right(glm::vec3 direction);

// A floor plane (not a caster) at the bounds' lowest y, 8 radii wide.
Object make_floor(const Bounds& b);

}  // namespace penumbra::scene
