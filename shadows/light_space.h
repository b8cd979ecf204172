// The light's view: a perspective frustum fitted tightly around the shadow casters for point
// and spot lights (report 5.3), an orthographic box for directional lights (report 2.2).
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "scene/mesh.h"
#include "scene/scene.h"

namespace penumbra::shadows {

struct LightView {
  glm::mat4 view{1.0f}, projection{1.0f}, view_projection{1.0f};
  bool perspective = true;
  float near = 0.1f, far = 100.0f;
  // Perspective: tan of half the field of view (square frustum). Orthographic: half width.
  float extent = 1.0f;
  glm::vec3 position{0.0f};   // perspective: the light's centre
  glm::vec3 direction{0.0f, -1.0f, 0.0f};  // the view axis (unit)

  // World size of one unit of shadow-map uv at light-view depth z (distance along the axis).
  float uv_world_size(float z) const { return perspective ? 2.0f * extent * z : 2.0f * extent; }
  // Linear light-view depth from a shadow-map depth value (window depth in [0, 1]).
  float linear_depth(float d) const;
};

// Fits the light's view around `casters` (world-space bounds). Guards a light inside or
// touching the bounds: the field of view is capped at kMaxFovDegrees and near at 1% of the
// distance, so nothing divides by zero; such lights want a cube map (see shadow_cube.h).
inline constexpr float kMaxFovDegrees = 160.0f;
LightView fit_light_view(const scene::Light& light, const scene::Bounds& casters);

}  // namespace penumbra::shadows
