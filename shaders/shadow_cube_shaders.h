// Omnidirectional shadows from a cube shadow map (report chapter 6, further work): six 90°
// depth views around a point light; a fragment compares against the face its direction from
// the light selects, with the reference depth computed in that face's projection. Hard, PCF
// and PCSS (report 3.1) lookups.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "pipeline/sampler.h"
#include "pipeline/texture.h"
#include "shaders/basic.h"
#include "shaders/random.h"
#include "shaders/shadow_map_shaders.h"

namespace penumbra::shaders {

// The tangent axes of the face plane perpendicular to direction d's major axis (the axis
// cube_face_coord selects, ties to X then Y), and |d| along it.
struct CubeTangent {
  glm::vec3 u{0.0f}, v{0.0f};
  float ma = 0.0f;
};
inline CubeTangent cube_tangent(const glm::vec3& d) {
  const int axis = std::abs(d.x) >= std::abs(d.y) && std::abs(d.x) >= std::abs(d.z) ? 0 : (std::abs(d.y) >= std::abs(d.z) ? 1 : 2);
  CubeTangent t;
  t.u = axis == 0 ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
  t.v = axis == 2 ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, 1);
  t.ma = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
  return t;
}

struct CubeShadow {
  const TextureCube* map = nullptr;
  glm::vec3 light_position{0.0f};
  float near = 0.05f, far = 100.0f;
  bool bilinear = true;            // each tap a bilinear compare within its face (--pcf-bilinear)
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
    // Taps in the plane perpendicular to the major axis, one texel apart at distance ma. A tap
    // past the face's edge selects the neighbouring face (its own direction picks the face), so
    // the kernel crosses seams; within a face a bilinear tap clamps to the face's edge texels
    // (sampler.h: no seamless filtering), nearest and bilinear alike.
    const CubeTangent tb = cube_tangent(d);
    const glm::vec3 u = tb.u, v = tb.v;
    const float step = 2.0f * ma / static_cast<float>(map->size());
    const float half = 0.5f * static_cast<float>(pcf - 1);
    float sum = 0.0f;
    for (int j = 0; j < pcf; ++j)
      for (int i = 0; i < pcf; ++i)
        sum += texture_compare(*map, s, glm::vec4(d + (static_cast<float>(i) - half) * step * u + (static_cast<float>(j) - half) * step * v, ref));
    return sum / static_cast<float>(pcf * pcf);
  }
};

// PCSS over the cube shadow map (report 3.1 on chapter 6's omnidirectional map). A receiver at
// d = P - L from the light lies at depth ma = |d| along its face's axis; the face is a 90°
// perspective view (tan 45° = 1), so at depth z one unit of the face's [0, 1] coordinate spans
// 2 z of the tangent plane, as PcssShadow::uv_world with extent 1. Blocker search and filter
// place their taps as PcssShadow's grid (or rotated Poisson disk) in those face units, as
// directions d + (ox u + oy v) 2 ma in the plane perpendicular to the major axis: a tap past
// the face's edge selects the neighbouring face by its own direction, as the cube PCF's taps
// do. Each tap's reference is its own point's depth in the face it selects: the point where
// the tap's ray from the light meets the receiver's plane (normal `n`; the cube's receiver-plane
// depth bias, Isidoro 2006), its distance along that face's axis through face_depth. The
// ray's parameter is clamped to [1/2, 2] of the tangent plane's (near-grazing receivers), and
// without a usable normal the tangent-plane point is used. Blocker taps read the nearest texel
// of their face (a blocker: texel depth < reference, as PcssShadow); filter taps are bilinear
// compares within their face (texture_compare, clamped to the face's edge). No early outs: the
// min/max pyramid is a 2D map's (the cube's lookups always run the filter).
struct CubePcssShadow {
  const TextureCube* map = nullptr;
  glm::vec3 light_position{0.0f};
  float near = 0.05f, far = 100.0f;
  // Where the blocker search's region is measured (PcssShadow's near plane): no blocker is
  // closer to the light along a face's axis. The cube's own near plane is far closer than the
  // casters (shadows::ShadowMapTechnique computes this bound per frame).
  float search_near = 0.05f;
  float light_size = 0.5f;        // emitter width, world units
  int blocker_grid = 6;
  int filter_grid = 8;
  bool poisson = false;
  bool adaptive = false;
  std::uint32_t seed = 1;

  float face_depth(float ma) const {
    const float zn = (far + near) / (far - near) - 2.0f * far * near / ((far - near) * ma);
    return std::clamp(zn * 0.5f + 0.5f, 0.0f, 1.0f);
  }
  // Inverse of face_depth: distance along the face's axis of a stored depth.
  float linear_depth(float dd) const {
    const float zn = 2.0f * std::clamp(dd, 0.0f, 1.0f) - 1.0f;
    return 2.0f * far * near / (far + near - zn * (far - near));
  }

  // The direction of a tap at face offset (ox, oy) from receiver direction d, and its
  // reference depth (see above).
  struct Tap {
    glm::vec3 dir{0.0f};
    float ref = 0.0f;
  };
  Tap tap_at(const glm::vec3& d, const CubeTangent& tb, const glm::vec3& n, float ox, float oy) const {
    Tap t;
    t.dir = d + (ox * 2.0f * tb.ma) * tb.u + (oy * 2.0f * tb.ma) * tb.v;
    float k = 1.0f;
    const float nd = glm::dot(n, d), nt = glm::dot(n, t.dir);
    if (nt != 0.0f) {
      const float q = nd / nt;
      if (std::isfinite(q) && q > 0.0f) k = std::clamp(q, 0.5f, 2.0f);
    }
    const glm::vec3 p = k * t.dir;
    t.ref = face_depth(std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}));
    return t;
  }
  // Depth of the nearest texel of the face `dir` selects (clamped to the face).
  float nearest_depth(const glm::vec3& dir) const {
    const CubeCoord c = cube_face_coord(dir);
    const Texture2D& f = map->face(c.face);
    const int n = f.width();
    const int x = std::clamp(static_cast<int>(std::floor(c.st.x * static_cast<float>(n))), 0, n - 1);
    const int y = std::clamp(static_cast<int>(std::floor(c.st.y * static_cast<float>(n))), 0, n - 1);
    return f.data()[f.index(x, y)];
  }

  // Face offset of tap k of g x g over width w: PcssShadow::tap.
  static glm::vec2 tap_offset(int k, int g, float w, bool poisson, float cs, float sn) {
    if (!poisson) {
      const int i = k % g, j = k / g;
      return (glm::vec2((static_cast<float>(i) + 0.5f) / static_cast<float>(g), (static_cast<float>(j) + 0.5f) / static_cast<float>(g)) - 0.5f) * w;
    }
    const glm::vec2 p = poisson_disk<64>()[static_cast<std::size_t>(k % 64)];
    return glm::vec2(cs * p.x - sn * p.y, sn * p.x + cs * p.y) * (0.5f * w);
  }

  struct Blockers {
    int taps = 0;         // search taps
    int count = 0;        // blockers found
    float depth_sum = 0.0f;   // sum of their linear depths, in tap order
    float search_w = 0.0f;    // search width, face units
  };
  // Step 1 for the receiver at d (from the light) with normal n; cs, sn: the Poisson rotation.
  Blockers blocker_search(const glm::vec3& d, const glm::vec3& n, float cs = 1.0f, float sn = 0.0f) const {
    Blockers b;
    const CubeTangent tb = cube_tangent(d);
    const float zs = std::max(search_near, near);
    const float d_r = std::max(tb.ma, zs);
    // The light's footprint at the search plane as seen from the receiver (report fig. 3.2).
    b.search_w = light_size * (d_r - zs) / d_r / (2.0f * zs);
    const int G = std::max(1, blocker_grid);
    b.taps = poisson ? std::min(G * G, 64) : G * G;
    for (int k = 0; k < b.taps; ++k) {
      const glm::vec2 o = tap_offset(k, G, b.search_w, poisson, cs, sn);
      const Tap t = tap_at(d, tb, n, o.x, o.y);
      const float z = nearest_depth(t.dir);
      if (z < t.ref) {
        b.depth_sum += linear_depth(z);
        ++b.count;
      }
    }
    return b;
  }

  // Visibility of a receiver at world position p with normal n (any length; flipped to face
  // the light is not needed: only its plane is used) in pixel `pixel` (the Poisson rotation).
  float operator()(const glm::vec3& p, const glm::vec3& n, glm::ivec2 pixel = glm::ivec2(0)) const {
    const glm::vec3 d = p - light_position;
    const CubeTangent tb = cube_tangent(d);
    if (!(tb.ma > near)) return 1.0f;   // inside the near sphere (or NaN): no occluder can be closer
    float cs = 1.0f, sn = 0.0f;
    if (poisson) {
      const float a = 6.2831853f * random01(seed, static_cast<std::uint32_t>(pixel.x), static_cast<std::uint32_t>(pixel.y));
      cs = std::cos(a);
      sn = std::sin(a);
    }
    const Blockers b = blocker_search(d, n, cs, sn);
    const float d_r = tb.ma;
    // Eq. 3.1, then in face units at the receiver's depth.
    float filter_w = 0.0f;
    if (b.count > 0) {
      const float d_b = std::max(b.depth_sum / static_cast<float>(b.count), 1e-6f);
      filter_w = std::max(d_r - d_b, 0.0f) * light_size / d_b / (2.0f * d_r);
    }
    const float texel = 1.0f / static_cast<float>(map->size());
    filter_w = std::clamp(filter_w, texel, 0.25f);
    int F = std::max(1, filter_grid);
    if (adaptive) F = std::clamp(static_cast<int>(std::ceil(filter_w / texel)), 2, F);
    const int ftaps = poisson ? std::min(F * F, 64) : F * F;
    Sampler s = shadow_sampler(Filter::Linear);
    s.wrap_s = s.wrap_t = Wrap::ClampToEdge;
    float lit = 0.0f;
    for (int k = 0; k < ftaps; ++k) {
      const glm::vec2 o = tap_offset(k, F, filter_w, poisson, cs, sn);
      const Tap t = tap_at(d, tb, n, o.x, o.y);
      lit += texture_compare(*map, s, glm::vec4(t.dir, t.ref));
    }
    return lit / static_cast<float>(ftaps);
  }
};

struct CubePcssLambertFS {
  CubePcssShadow shadow;
  glm::vec3 light_position{0.0f, 10.0f, 0.0f};
  glm::vec3 light_color{1.0f};
  glm::vec3 albedo{0.8f};
  glm::vec3 ambient{0.1f};
  bool reject_facing_away = true;   // light-facing rejection (shadowed_lambert)

  FragmentOutput operator()(const LitVaryings& in, const FragCoord& f) const {
    return shadowed_lambert(in.world_position, in.world_normal, f.front_facing, light_position, light_color, albedo, ambient,
                            reject_facing_away, [&] { return shadow(in.world_position, in.world_normal, f.pixel); });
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
