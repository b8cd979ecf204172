// Percentage-closer soft shadows (report 3.1; Fernando 2005): blocker search, penumbra
// estimate by eq. 3.1, variable-size PCF. Options: Poisson-disk taps rotated per pixel by a
// seeded hash, and an adaptive kernel that spends taps only where the penumbra is wide
// (report 3.1.3). The two early outs are switchable skips (design contract 4).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/vec2.hpp>

#include "shaders/random.h"
#include "shaders/shadow_map.h"

namespace penumbra::shaders {

struct PcssShadow {
  const Texture2D* map = nullptr;
  // The light's view (see shadows::LightView): perspective frustum or orthographic box.
  bool perspective = true;
  float near = 0.1f, far = 100.0f;
  float extent = 1.0f;            // tan(fov/2), or half width for orthographic
  // Light size: the emitter's width in world units (perspective); for a directional light
  // the tangent of its angular diameter.
  float light_size = 0.5f;
  int blocker_grid = 6;           // G x G blocker-search taps (6 x 6: report 3.1.1)
  int filter_grid = 8;            // F x F filter taps (8 x 8: report fig. 3.4)
  bool poisson = false;
  bool adaptive = false;
  bool early_out_no_blocker = true;   // no blocker found: lit (skip the filter)
  bool early_out_umbra = true;        // every tap blocked: umbra (skip the filter)
  std::uint32_t seed = 1;

  // Statistics would race between tiles; the bench measures the saving by timing instead.

  float linear_depth(float d) const {
    const float dd = std::clamp(d, 0.0f, 1.0f);
    if (!perspective) return near + dd * (far - near);
    const float zn = 2.0f * dd - 1.0f;
    return 2.0f * far * near / (far + near - zn * (far - near));
  }
  // World length of one unit of uv at light depth z.
  float uv_world(float z) const { return perspective ? 2.0f * extent * z : 2.0f * extent; }

  static constexpr int kMaxGrid = 64;   // separable paths hold one row of taps on the stack
  // Coordinate of grid column (or row) i of g over width w: what tap() computes per axis.
  static float grid_offset(int i, int g, float w) {
    return ((static_cast<float>(i) + 0.5f) / static_cast<float>(g) - 0.5f) * w;
  }

  // Tap k of n over a square of width w (uv), grid or rotated Poisson disk.
  glm::vec2 tap(int k, int g, float w, float cs, float sn) const {
    if (!poisson) {
      const int i = k % g, j = k / g;
      return (glm::vec2((static_cast<float>(i) + 0.5f) / static_cast<float>(g), (static_cast<float>(j) + 0.5f) / static_cast<float>(g)) - 0.5f) * w;
    }
    const glm::vec2 p = poisson_disk<64>()[static_cast<std::size_t>(k % 64)];
    return glm::vec2(cs * p.x - sn * p.y, sn * p.x + cs * p.y) * (0.5f * w);
  }

  float operator()(const ShadowCoord& sc, glm::ivec2 pixel) const {
    if (!sc.inside) return 1.0f;
    const float d_r = std::max(sc.light_depth, near);
    float cs = 1.0f, sn = 0.0f;
    if (poisson) {
      const float a = 6.2831853f * random01(seed, static_cast<std::uint32_t>(pixel.x), static_cast<std::uint32_t>(pixel.y));
      cs = std::cos(a);
      sn = std::sin(a);
    }
    const int W = map->width(), H = map->height();
    // 1. Blocker search over the region of the map (at the near plane) that the light covers
    //    as seen from the receiver (report fig. 3.2): width = w_light (d_r - n) / d_r there.
    const float search_w = perspective ? light_size * (d_r - near) / d_r / uv_world(near)
                                       : light_size * (d_r - near) / uv_world(near);
    const int G = std::max(1, blocker_grid);
    const int taps = poisson ? std::min(G * G, 64) : G * G;
    float blocker_sum = 0.0f;
    int blockers = 0;
    // A grid's taps are separable (tap (i, j) = (column i, row j)): column and row
    // coordinates and texel indices are computed once each, in the same float operations as
    // tap() and in the same tap order, so the sums are bit-identical to the per-tap loop.
    const bool separable = !poisson && G <= kMaxGrid;
    if (separable) {
      float ox[kMaxGrid];
      int tx[kMaxGrid];
      for (int i = 0; i < G; ++i) {
        ox[i] = grid_offset(i, G, search_w);
        tx[i] = std::clamp(static_cast<int>(std::floor((sc.uv.x + ox[i]) * static_cast<float>(W))), -1, W);
      }
      for (int j = 0; j < G; ++j) {
        const float oy = grid_offset(j, G, search_w);
        const int y = std::clamp(static_cast<int>(std::floor((sc.uv.y + oy) * static_cast<float>(H))), -1, H);
        if (y < 0 || y >= H) continue;   // outside the map: no occluder
        const float* texels = map->data() + map->index(0, y);
        for (int i = 0; i < G; ++i) {
          const int x = tx[i];
          if (x < 0 || x >= W) continue;
          const float d = texels[x];
          if (d < sc.ref + (sc.dref_duv.x * ox[i] + sc.dref_duv.y * oy)) {
            blocker_sum += linear_depth(d);
            ++blockers;
          }
        }
      }
    } else {
      for (int k = 0; k < taps; ++k) {
        const glm::vec2 off = tap(k, G, search_w, cs, sn);
        const glm::vec2 uv = sc.uv + off;
        const int x = std::clamp(static_cast<int>(std::floor(uv.x * static_cast<float>(W))), -1, W);
        const int y = std::clamp(static_cast<int>(std::floor(uv.y * static_cast<float>(H))), -1, H);
        if (x < 0 || y < 0 || x >= W || y >= H) continue;   // outside the map: no occluder
        const float d = map->data()[map->index(x, y)];
        if (d < sc.ref + glm::dot(sc.dref_duv, off)) {
          blocker_sum += linear_depth(d);
          ++blockers;
        }
      }
    }
    if (blockers == 0 && early_out_no_blocker) return 1.0f;
    if (blockers == taps && early_out_umbra) return 0.0f;

    // 2. Penumbra width on the receiver (eq. 3.1), then in uv at the receiver's depth.
    float filter_w = 0.0f;
    if (blockers > 0) {
      const float d_b = std::max(blocker_sum / static_cast<float>(blockers), 1e-6f);
      const float w_penumbra = std::max(d_r - d_b, 0.0f) * light_size / d_b;
      filter_w = w_penumbra / uv_world(d_r);
    }
    const float texel = 1.0f / static_cast<float>(std::min(W, H));
    filter_w = std::clamp(filter_w, texel, 0.25f);   // at least one texel, at most a quarter map

    // 3. Variable-size PCF. Adaptive: about one tap per texel of penumbra, up to F x F.
    int F = std::max(1, filter_grid);
    if (adaptive) F = std::clamp(static_cast<int>(std::ceil(filter_w / texel)), 2, F);
    const int ftaps = poisson ? std::min(F * F, 64) : F * F;
    float lit = 0.0f;
    if (!poisson && F <= kMaxGrid) {
      float ox[kMaxGrid];
      ShadowAxisTap tu[kMaxGrid];
      for (int i = 0; i < F; ++i) {
        ox[i] = grid_offset(i, F, filter_w);
        tu[i] = shadow_axis_tap(sc.uv.x + ox[i], W);
      }
      for (int j = 0; j < F; ++j) {
        const float oy = grid_offset(j, F, filter_w);
        const ShadowAxisTap tv = shadow_axis_tap(sc.uv.y + oy, H);
        for (int i = 0; i < F; ++i)
          lit += compare_linear(*map, tu[i], tv, shadow_ref(sc.ref + (sc.dref_duv.x * ox[i] + sc.dref_duv.y * oy)));
      }
    } else {
      for (int k = 0; k < ftaps; ++k) {
        const glm::vec2 off = tap(k, F, filter_w, cs, sn);
        lit += compare_linear(*map, sc.uv + off, sc.ref + glm::dot(sc.dref_duv, off));
      }
    }
    return lit / static_cast<float>(ftaps);
  }
};

// PcssShadow needs the pixel (for the Poisson rotation): this adapter gives it the
// ShadowedLambertFS interface.
struct PcssFS {
  PcssShadow pcss;
  glm::vec3 light_position{0.0f, 10.0f, 0.0f};
  glm::vec3 light_color{1.0f};
  glm::vec3 albedo{0.8f};
  glm::vec3 ambient{0.1f};
  bool reject_facing_away = true;   // light-facing rejection (shadowed_lambert)

  FragmentOutput operator()(const ShadowReceiverVaryings& in, const FragCoord& f,
                            const Quad<ShadowReceiverVaryings>& q) const {
    return shadowed_lambert(in.world_position, in.world_normal, f.front_facing, light_position, light_color, albedo, ambient,
                            reject_facing_away, [&] { return pcss(shadow_coord(in, &q), f.pixel); });
  }
};

}  // namespace penumbra::shaders
