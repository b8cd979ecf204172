// The built-in scenes: the report's bunny scene, procedural scenes for cost-growth studies, the
// box over a plane for analytic penumbrae, the fence worst case, and the shapes scene.
#pragma once

#include <span>
#include <string_view>

#include <glm/vec3.hpp>

#include "scene/scene.h"

namespace penumbra::scene {

// bunny, sphere, torus, knot, fence, boxes, shapes.
std::span<const std::string_view> builtin_scene_names();
bool is_builtin_scene(std::string_view name);

// Builds a built-in scene. `resolution` scales the procedural scenes (0 = the scene's default);
// triangle counts of the shape, exactly:
//   sphere n (2..2048, default 32):  segments 2n, rings n        -> 4n(n-1) triangles
//   torus  n (3..2048, default 32):  2n major x n minor segments -> 4n^2    (n = 16: 1024, n = 512: 1048576)
//   knot   n (3..2048, default 16):  (2,3) knot, 8n x n segments -> 16n^2   (n = 8: 1024, n = 256: 1048576)
//   fence  n (1..100000, default 16): n pickets, max(2, n/4) rails -> 12(n + rails)
// bunny takes a target triangle count (meshoptimizer simplification, 64 .. the full 3674);
// boxes and shapes have no resolution and refuse one. Every scene has a floor (y = 0,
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

}  // namespace penumbra::scene
