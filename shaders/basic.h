// The basic shader family: transform-and-light vertex stage, Lambert fragment stage, and a
// depth-only vertex stage for pre-passes and shadow maps.
#pragma once

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/draw.h"

namespace penumbra::shaders {

// Vertex layout of scene meshes as drawn.
struct MeshVertex {
  glm::vec3 position;
  glm::vec3 normal;
};

struct LitVaryings {
  glm::vec4 position;      // clip space
  glm::vec3 world_position;
  glm::vec3 world_normal;
};

struct LitVS {
  glm::mat4 model{1.0f};
  glm::mat4 view_projection{1.0f};
  glm::mat3 normal_matrix{1.0f};   // inverse transpose of model's upper 3x3

  LitVaryings operator()(const MeshVertex& v) const {
    const glm::vec4 world = model * glm::vec4(v.position, 1.0f);
    return {view_projection * world, glm::vec3(world), normal_matrix * v.normal};
  }
};

// Display encoding: sqrt as a gamma-2 approximation of sRGB. sqrt is correctly rounded in
// IEEE 754, so the bytes are the same for every compiler and library (std::pow is not).
inline glm::vec3 encode_display(glm::vec3 linear) {
  const glm::vec3 c = glm::clamp(linear, glm::vec3(0.0f), glm::vec3(1.0f));
  return {std::sqrt(c.x), std::sqrt(c.y), std::sqrt(c.z)};
}

// The cosine N.L between a surface normal and the direction to a point light (0 when either
// vector is degenerate). N.L <= 0: the light is behind the surface (attached shadow).
inline float lambert_cosine(const glm::vec3& world_pos, const glm::vec3& normal, const glm::vec3& light_pos) {
  const glm::vec3 to_light = light_pos - world_pos;
  const float d2 = glm::dot(to_light, to_light);
  const float nl2 = glm::dot(normal, normal);
  float ndotl = 0.0f;
  if (d2 > 0.0f && nl2 > 0.0f) ndotl = glm::dot(normal, to_light) / std::sqrt(d2 * nl2);
  return ndotl;
}

// Lambert diffuse from the cosine above plus a constant ambient term. `visibility` scales the
// direct light (1 = lit): shadow techniques feed it. Where ndotl <= 0 the result is the
// ambient term exactly, whatever the (finite, non-negative) visibility: visibility * 0 = +0.
inline glm::vec3 lambert_from_cosine(float ndotl, const glm::vec3& light_color, const glm::vec3& albedo,
                                     const glm::vec3& ambient, float visibility) {
  return albedo * (ambient + light_color * (visibility * std::max(ndotl, 0.0f)));
}

inline glm::vec3 lambert(const glm::vec3& world_pos, const glm::vec3& normal, const glm::vec3& light_pos,
                         const glm::vec3& light_color, const glm::vec3& albedo, const glm::vec3& ambient, float visibility) {
  return lambert_from_cosine(lambert_cosine(world_pos, normal, light_pos), light_color, albedo, ambient, visibility);
}

// The same functions over lanes (pipeline/lanes.h): each lane does the scalar version's
// operations in its order, so every lane's bits are the scalar call's.
template <int N>
inline lanes::Vec3<N> encode_display(const lanes::Vec3<N>& linear) {
  const lanes::Vec3<N> c = lanes::clamp(linear, lanes::Float<N>(0.0f), lanes::Float<N>(1.0f));
  return {lanes::sqrt(c.x), lanes::sqrt(c.y), lanes::sqrt(c.z)};
}
template <int N>
inline lanes::Float<N> lambert_cosine(const lanes::Vec3<N>& world_pos, const lanes::Vec3<N>& normal, const glm::vec3& light_pos) {
  using F = lanes::Float<N>;
  const lanes::Vec3<N> to_light = lanes::Vec3<N>(light_pos) - world_pos;
  const F d2 = lanes::dot(to_light, to_light);
  const F nl2 = lanes::dot(normal, normal);
  // The division runs in every lane; lanes where the scalar code skips it take 0.
  return lanes::select((d2 > F(0.0f)) & (nl2 > F(0.0f)), lanes::dot(normal, to_light) / lanes::sqrt(d2 * nl2), F(0.0f));
}
template <int N>
inline lanes::Vec3<N> lambert_from_cosine(lanes::Float<N> ndotl, const glm::vec3& light_color, const glm::vec3& albedo,
                                          const glm::vec3& ambient, lanes::Float<N> visibility) {
  const lanes::Float<N> k = visibility * lanes::max(ndotl, lanes::Float<N>(0.0f));
  return lanes::Vec3<N>(albedo) * (lanes::Vec3<N>(ambient) + lanes::Vec3<N>(light_color) * k);
}

struct LambertFS {
  glm::vec3 light_position{0.0f, 10.0f, 0.0f};
  glm::vec3 light_color{1.0f};
  glm::vec3 albedo{0.8f};
  glm::vec3 ambient{0.1f};

  // Lane form (pipeline/fragment_lanes.h): the pipeline calls this one.
  template <int N>
  std::array<lanes::Vec4<N>, 1> shade(const FragmentLanes<LitVaryings, N>& f) const {
    lanes::Vec3<N> n = f.in(&LitVaryings::world_normal);
    if (!f.front_facing) n = -n;   // two-sided lighting
    const lanes::Float<N> ndotl = lambert_cosine(f.in(&LitVaryings::world_position), n, light_position);
    return {lanes::Vec4<N>(encode_display(lambert_from_cosine(ndotl, light_color, albedo, ambient, lanes::Float<N>(1.0f))),
                           lanes::Float<N>(1.0f))};
  }
  // Per-fragment form: the scalar reference the lane form is tested against.
  glm::vec4 operator()(const LitVaryings& in, const FragCoord& f) const {
    glm::vec3 n = in.world_normal;
    if (!f.front_facing) n = -n;  // two-sided lighting
    return glm::vec4(encode_display(lambert(in.world_position, n, light_position, light_color, albedo, ambient, 1.0f)), 1.0f);
  }
};

struct PositionVaryings {
  glm::vec4 position;
};

struct DepthVS {
  glm::mat4 model_view_projection{1.0f};
  PositionVaryings operator()(const MeshVertex& v) const {
    return {model_view_projection * glm::vec4(v.position, 1.0f)};
  }
};

// No colour output: depth and stencil only.
struct DepthOnlyFS {
  void operator()(const PositionVaryings&, const FragCoord&) const {}
};

}  // namespace penumbra::shaders
