// Light frustum fitting.
#include "shadows/light_space.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace penumbra::shadows {

float LightView::linear_depth(float d) const {
  const float dd = std::clamp(d, 0.0f, 1.0f);
  if (!perspective) return near + dd * (far - near);
  // Inverse of GL's perspective depth: z_ndc = 2d - 1, z = 2fn / (f + n - z_ndc (f - n)).
  const float zn = 2.0f * dd - 1.0f;
  return 2.0f * far * near / (far + near - zn * (far - near));
}

namespace {
glm::vec3 stable_up(const glm::vec3& dir) {
  return std::abs(dir.y) > 0.99f ? glm::vec3(0.0f, 0.0f, 1.0f) : glm::vec3(0.0f, 1.0f, 0.0f);
}
}  // namespace

LightView fit_light_view(const scene::Light& light, const scene::Bounds& casters) {
  LightView lv;
  const glm::vec3 c = casters.centre();
  const float r = std::max(0.5f * glm::length(casters.extent()), 1e-4f);
  if (light.type == scene::LightType::Directional) {
    lv.perspective = false;
    const float dl = glm::length(light.direction);
    lv.direction = dl > 0.0f ? light.direction / dl : glm::vec3(0.0f, -1.0f, 0.0f);
    const glm::vec3 eye = c - lv.direction * (2.0f * r);
    lv.view = glm::lookAt(eye, c, stable_up(lv.direction));
    lv.near = r;          // the bounding sphere spans [r, 3r] along the axis
    lv.far = 3.0f * r;
    lv.extent = r;
    lv.projection = glm::ortho(-r, r, -r, r, lv.near, lv.far);
    lv.position = eye;
  } else {
    lv.perspective = true;
    lv.position = light.position;
    glm::vec3 to = c - light.position;
    float d = glm::length(to);
    if (d < 1e-6f) { to = glm::vec3(0.0f, -1.0f, 0.0f); d = 1e-6f; }
    lv.direction = to / d;
    const float max_half = glm::radians(kMaxFovDegrees * 0.5f);
    const float half = d > r ? std::min(std::asin(std::min(r / d, 1.0f)), max_half) : max_half;
    lv.extent = std::tan(half);
    lv.near = std::max(d - r, 0.01f * d);
    lv.far = std::max(d + r, lv.near * 1.001f);
    lv.view = glm::lookAt(light.position, c, stable_up(lv.direction));
    lv.projection = glm::perspective(2.0f * half, 1.0f, lv.near, lv.far);
  }
  lv.view_projection = lv.projection * lv.view;
  return lv;
}

}  // namespace penumbra::shadows
