// Omnidirectional shadows from a cube shadow map (report chapter 6, further work): six 90°
// depth views around a point light; a fragment compares against the face its direction from
// the light selects, with the reference depth computed in that face's projection.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "pipeline/sampler.h"
#include "pipeline/texture.h"
#include "shaders/basic.h"
#include "shaders/shadow_map.h"

namespace penumbra::shaders {

struct CubeShadow {
  const TextureCube* map = nullptr;
  glm::vec3 light_position{0.0f};
  float near = 0.05f, far = 100.0f;
  bool bilinear = true;
  int pcf = 1;                     // N x N taps in the face's tangent plane, texel spaced

  // Window depth of a point at distance `ma` along a face's axis (GL perspective, eq. 13.8).
  float face_depth(float ma) const {
    const float zn = (far + near) / (far - near) - 2.0f * far * near / ((far - near) * ma);
    return std::clamp(zn * 0.5f + 0.5f, 0.0f, 1.0f);
  }

  float operator()(const glm::vec3& world_position) const {
    const glm::vec3 d = world_position - light_position;
    const float ma = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
    if (!(ma > near)) return 1.0f;   // inside the near sphere (or NaN): no occluder can be closer
    const float ref = face_depth(ma);
    Sampler s = shadow_sampler(bilinear ? Filter::Linear : Filter::Nearest);
    s.wrap_s = s.wrap_t = Wrap::ClampToEdge;
    if (pcf <= 1) return texture_compare(*map, s, glm::vec4(d, ref));
    // Taps in the plane perpendicular to the major axis, one texel apart at distance ma.
    const int axis = std::abs(d.x) >= std::abs(d.y) && std::abs(d.x) >= std::abs(d.z) ? 0 : (std::abs(d.y) >= std::abs(d.z) ? 1 : 2);
    const glm::vec3 u = axis == 0 ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    const glm::vec3 v = axis == 2 ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, 1);
    const float step = 2.0f * ma / static_cast<float>(map->size());
    const float half = 0.5f * static_cast<float>(pcf - 1);
    float sum = 0.0f;
    for (int j = 0; j < pcf; ++j)
      for (int i = 0; i < pcf; ++i)
        sum += texture_compare(*map, s, glm::vec4(d + (static_cast<float>(i) - half) * step * u + (static_cast<float>(j) - half) * step * v, ref));
    return sum / static_cast<float>(pcf * pcf);
  }
};

struct CubeShadowedLambertFS {
  CubeShadow shadow;
  glm::vec3 light_position{0.0f, 10.0f, 0.0f};
  glm::vec3 light_color{1.0f};
  glm::vec3 albedo{0.8f};
  glm::vec3 ambient{0.1f};
  bool reject_facing_away = true;   // light-facing rejection (shadowed_lambert)

  FragmentOutput operator()(const LitVaryings& in, const FragCoord& f) const {
    return shadowed_lambert(in.world_position, in.world_normal, f.front_facing, light_position, light_color, albedo, ambient,
                            reject_facing_away, [&] { return shadow(in.world_position); });
  }
};

}  // namespace penumbra::shaders
