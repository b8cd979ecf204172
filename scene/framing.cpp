// Default camera, light and floor from scene bounds.
#include "scene/framing.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "scene/procedural.h"

namespace penumbra::scene {

namespace {
float radius_of(const Bounds& b) { return std::max(0.5f * glm::length(b.extent()), 1e-3f); }
}  // namespace

Bounds scene_bounds(const Scene& s, bool casters_only) {
  Bounds all;
  bool any = false;
  for (const auto& o : s.objects) {
    if ((casters_only && !o.casts_shadow) || o.mesh.positions.empty()) continue;
    const Bounds b = bounds_of(o.mesh, o.transform);
    if (!any) all = b;
    all.min = glm::min(all.min, b.min);
    all.max = glm::max(all.max, b.max);
    any = true;
  }
  if (!any) {
    all.min = glm::vec3(-0.5f);
    all.max = glm::vec3(0.5f);
  }
  return all;
}

Camera frame_camera(const Bounds& b, float fov_y_degrees, float reach) {
  Camera c;
  const float r = radius_of(b);
  reach = std::max(reach, r);
  c.fov_y_degrees = fov_y_degrees;
  const float half = glm::radians(fov_y_degrees) * 0.5f;
  const float distance = 1.15f * r / std::sin(half);
  const float elevation = glm::radians(25.0f);
  c.target = b.centre();
  c.eye = c.target + distance * glm::vec3(0.0f, std::sin(elevation), std::cos(elevation));
  c.up = {0.0f, 1.0f, 0.0f};
  c.near = std::max(distance - reach, distance * 0.01f);
  c.far = distance + reach;
  return c;
}

Light default_light(const Bounds& b) {
  Light l;
  const float r = radius_of(b);
  l.type = LightType::Point;
  l.position = b.centre() + 3.0f * r * glm::normalize(glm::vec3(-0.5f, 1.0f, 0.45f));
  l.direction = glm::normalize(b.centre() - l.position);
  l.right = perpendicular_right(l.direction);
  l.radius = 0.04f * r;
  l.size = glm::vec2(0.08f * r);
  return l;
}

glm::vec3 perpendicular_right(glm::vec3 direction) {
  const float len = glm::length(direction);
  if (!(len > 0.0f) || !std::isfinite(len)) return {1.0f, 0.0f, 0.0f};
  const glm::vec3 d = direction / len;
  glm::vec3 r = glm::cross(d, glm::vec3(0.0f, 1.0f, 0.0f));
  if (glm::length(r) < 1e-4f) r = glm::cross(d, glm::vec3(0.0f, 0.0f, -1.0f));  // pointing straight up or down
  return glm::normalize(r);
}

Object make_floor(const Bounds& b) {
  const float r = radius_of(b);
  Object f;
  f.mesh = make_plane(8.0f * r, 8);
  f.mesh.name = "floor";
  f.transform = glm::translate(glm::mat4(1.0f), glm::vec3(b.centre().x, b.min.y, b.centre().z));
  f.albedo = glm::vec3(0.75f, 0.75f, 0.72f);
  f.casts_shadow = false;
  return f;
}

}  // namespace penumbra::scene
