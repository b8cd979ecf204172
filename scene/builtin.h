// The built-in scenes: the report's bunny scene, procedural scenes for cost-growth studies, the
// box over a plane for analytic penumbrae, the fence worst case, two slabs whose penumbrae
// overlap on the floor, and the shapes scene.
#pragma once

#include <span>
#include <string_view>

#include <glm/vec3.hpp>

#include "scene/scene.h"

namespace penumbra::scene {

// bunny, sphere, torus, knot, fence, boxes, slabs, shapes.
std::span<const std::string_view> builtin_scene_names();
bool is_builtin_scene(std::string_view name);

// Builds a built-in scene. `resolution` scales the procedural scenes (0 = the scene's default);
// triangle counts of the shape, exactly:
//   sphere n (2..2048, default 32):  segments 2n, rings n        -> 4n(n-1) triangles
//   torus  n (3..2048, default 32):  2n major x n minor segments -> 4n^2    (n = 16: 1024, n = 512: 1048576)
//   knot   n (3..2048, default 16):  (2,3) knot, 8n x n segments -> 16n^2   (n = 8: 1024, n = 256: 1048576)
//   fence  n (1..100000, default 16): n pickets, max(2, n/4) rails -> 12(n + rails)
// bunny takes a target triangle count (meshoptimizer simplification, 64 .. the full 3674);
// boxes, slabs and shapes have no resolution and refuse one. Every scene has a floor (y = 0,
// not a caster), a camera and a point light that shows the casters' shadows on the floor.
// Unknown names and bad resolutions throw SceneError.
Scene make_builtin_scene(std::string_view name, int resolution = 0);

// The box-over-plane scene's geometry, for analytic penumbra checks: an axis-aligned box centred
// at `centre` with half extents `half`, over the floor y = 0, lit by a sphere light of radius
// `light_radius` at `light_position` straight above the box's centre.
struct BoxesLayout {
  static constexpr glm::vec3 centre{0.0f, 2.5f, 0.0f};
  static constexpr glm::vec3 half{1.0f, 0.25f, 1.0f};
  static constexpr glm::vec3 light_position{0.0f, 10.0f, 0.0f};
  static constexpr float light_radius = 0.5f;
};

// The two-slab scene (issue 23): two thin square slabs, one above the other, over the floor
// y = 0, under a sphere light above them. Seen from the light's centre, the slabs' +x edges (at
// their mid-planes) project onto one line of the floor (lower.x + half.x = (upper.x + half.x) * (L - upper.y) /
// (L - lower.y) with L = light_position.y, the light at x = 0) while the slabs are offset in z:
// along that line the two penumbrae lie on top of each other (one penumbra inside the other),
// and where the upper slab's +z edge crosses the lower slab's x edges they cross. That is where
// adding penumbrae as if they never overlapped (penumbra wedges) darkens more than the truth.
struct SlabsLayout {
  static constexpr glm::vec3 half{1.0f, 0.05f, 1.0f};
  static constexpr glm::vec3 upper_centre{-0.45f, 3.0f, -0.5f};
  static constexpr glm::vec3 lower_centre{-0.3125f, 1.5f, 0.5f};
  static constexpr glm::vec3 light_position{0.0f, 9.0f, 0.0f};
  static constexpr float light_radius = 1.0f;
};

}  // namespace penumbra::scene
