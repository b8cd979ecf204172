// Percentage-closer soft shadows (report 3.1; Fernando 2005): blocker search, penumbra
// estimate by eq. 3.1, variable-size PCF. Options: Poisson-disk taps rotated per pixel by a
// seeded hash, and an adaptive kernel that spends taps only where the penumbra is wide
// (report 3.1.3).
//
// The two early outs are exact skips (design contract 4): they return what the filter would
// return, bit for bit, and only skip its work. After the blocker search has sized the filter,
// they bound the texels every filter tap reads and the reference depths it compares with,
// and return 1 when every tap's four texels are surely lit (early_out_lit, tried when the
// search found no blocker) or 0 when all are surely blocked (early_out_umbra, tried when
// every search tap was a blocker). The precision argument is at footprint_decision(); the
// lit test for small grid footprints is refined per texel run (grid_surely_lit()). Poisson
// taps (and grids over kMaxGrid) use the coarse test only: extremes over all taps.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <glm/vec2.hpp>

#include "shaders/depth_range_pyramid.h"
#include "shaders/random.h"
#include "shaders/shadow_map_shaders.h"

namespace penumbra::shaders {

// What one PCSS lookup found, for pixel histories (`penumbra explain`): the blocker search, the
// penumbra estimate, the filter and which early out, if any, decided.
struct PcssTrace {
  int search_taps = 0, blockers = 0;
  float receiver_depth = 0.0f, mean_blocker_depth = 0.0f;   // linear depths from the light
  float penumbra_width = 0.0f;   // on the receiver, eq. 3.1 (0 without blockers)
  float filter_width = 0.0f;     // in uv, clamped to [one texel, a quarter map]
  int filter_taps = 0;
  const char* decided_by = "";   // "", "lit footprint", "blocked footprint", "lit grid"
};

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
  bool early_out_lit = true;     // no blocker found and the footprint surely lit: 1 (skip the filter)
  bool early_out_umbra = true;   // every search tap blocked and the footprint surely blocked: 0
  // Optional min/max pyramid of `map` (built after the map is rendered): answers the early
  // outs' range query for wide footprints. Without it (or built for another size) only
  // footprints of at most DepthRangePyramid::kSpan texels per axis are tried.
  const DepthRangePyramid* pyramid = nullptr;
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

  float operator()(const ShadowCoord& sc, glm::ivec2 pixel, PcssTrace* trace = nullptr) const {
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
    // The early outs are tried only where they are likely to fire (a search without
    // blockers is mostly lit, one of only blockers mostly umbra); where they are tried they
    // are exact, so this choice changes the time only, never the value.
    if (trace) {
      trace->search_taps = taps;
      trace->blockers = blockers;
      trace->receiver_depth = d_r;
      trace->mean_blocker_depth = blockers ? blocker_sum / static_cast<float>(blockers) : 0.0f;
    }
    const bool try_lit = early_out_lit && blockers == 0;
    const bool try_umbra = early_out_umbra && blockers == taps;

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
    if (trace) {
      trace->penumbra_width = blockers > 0 ? filter_w * uv_world(d_r) : 0.0f;
      trace->filter_width = filter_w;
      trace->filter_taps = ftaps;
    }
    auto decided = [&](float v) {
      if (trace) trace->decided_by = v == 1.0f ? "lit footprint" : "blocked footprint";
      return v;
    };
    float lit = 0.0f;
    if (!poisson && F <= kMaxGrid) {
      // Tap (i, j) compares with tap_ref(ox[i], oy[j]); rows use the columns' offsets
      // (grid_offset(j, F, filter_w) is the same float as ox[j]).
      auto tap_ref = [&](float ox_i, float oy_j) { return sc.ref + (sc.dref_duv.x * ox_i + sc.dref_duv.y * oy_j); };
      if (try_lit || try_umbra) {
        // Every step of a tap's coordinate, grid_offset(i) then uv + offset, is a rounded
        // monotone function of i (w > 0), so the first and last column (row) hold the
        // smallest and largest coordinates. The reference is a rounded sum of a monotone
        // function of column i and one of row j, so it is largest and smallest at corners.
        // (lo and hi are the floats ox[0] and ox[F - 1] below.)
        const float lo = grid_offset(0, F, filter_w), hi = grid_offset(F - 1, F, filter_w);
        const float r00 = tap_ref(lo, lo), r10 = tap_ref(hi, lo), r01 = tap_ref(lo, hi), r11 = tap_ref(hi, hi);
        const float v = footprint_decision(sc.uv.x + lo, sc.uv.x + hi, sc.uv.y + lo, sc.uv.y + hi,
                                           std::min(std::min(r00, r10), std::min(r01, r11)),
                                           std::max(std::max(r00, r10), std::max(r01, r11)),
                                           r00 != r00 || r10 != r10 || r01 != r01 || r11 != r11, try_lit, try_umbra);
        if (v >= 0.0f) return decided(v);
      }
      float ox[kMaxGrid];
      ShadowAxisTap tu[kMaxGrid];
      for (int i = 0; i < F; ++i) {
        ox[i] = grid_offset(i, F, filter_w);
        tu[i] = shadow_axis_tap(sc.uv.x + ox[i], W);
      }
      if (try_lit && tu[F - 1].i0 - tu[0].i0 <= 2) {
        ShadowAxisTap tv[kMaxGrid];
        for (int j = 0; j < F; ++j) tv[j] = shadow_axis_tap(sc.uv.y + ox[j], H);
        if (tv[F - 1].i0 - tv[0].i0 <= 2 && grid_surely_lit(ox, tu, tv, F, tap_ref)) {
          if (trace) trace->decided_by = "lit grid";
          return 1.0f;
        }
      }
      for (int j = 0; j < F; ++j) {
        const float oy = grid_offset(j, F, filter_w);
        const ShadowAxisTap tv = shadow_axis_tap(sc.uv.y + oy, H);
        for (int i = 0; i < F; ++i) lit += compare_linear(*map, tu[i], tv, shadow_ref(tap_ref(ox[i], oy)));
      }
    } else {
      // (A sum of more than 2^24 ones would not be exact in float: no early outs there.)
      if ((try_lit || try_umbra) && ftaps <= (1 << 24)) {
        // Per-tap offsets (rotated Poisson disk, or a grid wider than kMaxGrid) have no
        // order to exploit: one pass computes each tap's coordinates and reference in the
        // same float operations as the filter below and keeps their extremes (a NaN, which
        // min and max would drop, disables the early outs).
        constexpr float kInf = std::numeric_limits<float>::infinity();
        float u_lo = kInf, u_hi = -kInf, v_lo = kInf, v_hi = -kInf, r_lo = kInf, r_hi = -kInf;
        bool nan = false;
        for (int k = 0; k < ftaps; ++k) {
          const glm::vec2 off = tap(k, F, filter_w, cs, sn);
          const glm::vec2 uv = sc.uv + off;
          const float r = sc.ref + glm::dot(sc.dref_duv, off);
          nan = nan || uv.x != uv.x || uv.y != uv.y || r != r;
          u_lo = std::min(u_lo, uv.x), u_hi = std::max(u_hi, uv.x);
          v_lo = std::min(v_lo, uv.y), v_hi = std::max(v_hi, uv.y);
          r_lo = std::min(r_lo, r), r_hi = std::max(r_hi, r);
        }
        const float v = footprint_decision(u_lo, u_hi, v_lo, v_hi, r_lo, r_hi, nan, try_lit, try_umbra);
        if (v >= 0.0f) return decided(v);
      }
      for (int k = 0; k < ftaps; ++k) {
        const glm::vec2 off = tap(k, F, filter_w, cs, sn);
        lit += compare_linear(*map, sc.uv + off, sc.ref + glm::dot(sc.dref_duv, off));
      }
    }
    return lit / static_cast<float>(ftaps);
  }

  // The lit early out, finer, for a small grid footprint that footprint_decision() could not
  // decide (on a receiver sloped in depth, the largest reference of the whole footprint can
  // exceed the smallest depth of its texels although no tap sees a blocker). Taps whose
  // columns share i0 form a run [ia, ib] (i0 is nondecreasing in i), rows likewise; taps of
  // one run pair read the same four texels, and their references peak at a corner of the
  // pair (the monotone argument of operator(), on a sub-grid). So every tap's four texels are
  // lit when each run pair's four texels pass shadow_texel_lit (the filter's own predicate)
  // at that corner maximum, and the filter then returns exactly 1 (footprint_decision()).
  template <class TapRef>
  bool grid_surely_lit(const float* ox, const ShadowAxisTap* tu, const ShadowAxisTap* tv, int F, const TapRef& tap_ref) const {
    for (int ia = 0, ib = 0; ia < F; ia = ib + 1) {
      for (ib = ia; ib + 1 < F && tu[ib + 1].i0 == tu[ia].i0;) ++ib;
      for (int ja = 0, jb = 0; ja < F; ja = jb + 1) {
        for (jb = ja; jb + 1 < F && tv[jb + 1].i0 == tv[ja].i0;) ++jb;
        const float r00 = tap_ref(ox[ia], ox[ja]), r10 = tap_ref(ox[ib], ox[ja]);
        const float r01 = tap_ref(ox[ia], ox[jb]), r11 = tap_ref(ox[ib], ox[jb]);
        if (r00 != r00 || r10 != r10 || r01 != r01 || r11 != r11) return false;
        const float r = shadow_ref(std::max(std::max(r00, r10), std::max(r01, r11)));
        const ShadowAxisTap &u = tu[ia], &v = tv[ja];
        if (!shadow_texel_lit(*map, u.in0 && v.in0, u.i0, v.i0, r) || !shadow_texel_lit(*map, u.in1 && v.in0, u.i0 + 1, v.i0, r) ||
            !shadow_texel_lit(*map, u.in0 && v.in1, u.i0, v.i0 + 1, r) || !shadow_texel_lit(*map, u.in1 && v.in1, u.i0 + 1, v.i0 + 1, r))
          return false;
      }
    }
    return true;
  }

  // The early outs' decision: 1 when the filter surely returns exactly 1, 0 when it surely
  // returns exactly 0, -1 when undecided (run the filter). Inputs: the smallest and largest
  // tap coordinates u (uv.x + offset) and v, and the smallest and largest per-tap reference
  // before shadow_ref (`nan`: some coordinate or reference was NaN: undecided).
  //
  // Why the answers are exact:
  // - Texels. A tap at coordinate u reads columns i0 and i0 + 1 of shadow_axis_tap(u, W),
  //   and i0 (a clamp, a product, a subtraction and a floor, each rounded monotonically) is
  //   nondecreasing in u: every tap reads columns within [i0(u_lo), i0(u_hi) + 1], rows
  //   likewise. Texels outside the map are lit (border depth 1).
  // - References. A texel is lit when shadow_ref(r) <= clamp(d, 0, 1); shadow_ref is a clamp
  //   (nondecreasing; NaN excluded above), so every tap's reference lies in
  //   [shadow_ref(r_lo), shadow_ref(r_hi)].
  // - Lit: shadow_ref(r_hi) <= the smallest depth of the in-map texels of the rectangle (or
  //   none is in the map): each tap's four texels are lit, so compare_linear sums
  //   (1-a)(1-b) + a(1-b) + (1-a)b + ab with a, b multiples of 1/256 in [0, 255/256]. Each
  //   product and partial sum is a multiple of 2^-16 in [0, 1], exact in a float's 24 bits,
  //   so the sum is exactly ((1-a) + a)((1-b) + b) = 1; the ftaps (<= 2^24) ones add up to
  //   ftaps exactly, and ftaps / ftaps = 1.
  // - Umbra: the rectangle lies inside the map and shadow_ref(r_lo) > its largest depth:
  //   no texel is lit, every compare adds nothing, lit = 0 and 0 / ftaps = 0.
  // A range from the pyramid covers a superset of the rectangle (min <= true min, max >=
  // true max), which makes both tests only stricter.
  float footprint_decision(float u_lo, float u_hi, float v_lo, float v_hi, float r_lo, float r_hi, bool nan,
                           bool try_lit, bool try_umbra) const {
    constexpr float kUndecided = -1.0f;
    if (nan || u_lo != u_lo || u_hi != u_hi || v_lo != v_lo || v_hi != v_hi) return kUndecided;
    const int W = map->width(), H = map->height();
    const int x0 = shadow_axis_tap(u_lo, W).i0, x1 = shadow_axis_tap(u_hi, W).i0 + 1;
    const int y0 = shadow_axis_tap(v_lo, H).i0, y1 = shadow_axis_tap(v_hi, H).i0 + 1;
    const int cx0 = std::max(x0, 0), cx1 = std::min(x1, W - 1), cy0 = std::max(y0, 0), cy1 = std::min(y1, H - 1);
    if (cx0 > cx1 || cy0 > cy1) return try_lit ? 1.0f : kUndecided;   // every texel read is the border
    try_umbra = try_umbra && x0 == cx0 && x1 == cx1 && y0 == cy0 && y1 == cy1;
    if (!try_lit && !try_umbra) return kUndecided;
    DepthRange range;
    constexpr int kSpan = DepthRangePyramid::kSpan;
    if (cx1 - cx0 < kSpan && cy1 - cy0 < kSpan) range = DepthRangePyramid::texel_range(*map, cx0, cy0, cx1, cy1);
    else if (pyramid && pyramid->built_for(*map)) range = pyramid->range(*map, cx0, cy0, cx1, cy1);
    else return kUndecided;
    if (try_lit && shadow_ref(r_hi) <= range.min) return 1.0f;
    if (try_umbra && shadow_ref(r_lo) > range.max) return 0.0f;
    return kUndecided;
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

  // Lane form (pipeline/fragment_lanes.h): projection, receiver plane and lighting over the
  // lanes; the blocker search and filter (whose tap counts and early outs differ per lane)
  // per lane, in scalar code.
  template <int N>
  std::array<lanes::Vec4<N>, kMaxColorTargets> shade(const FragmentLanes<ShadowReceiverVaryings, N>& f) const {
    using V = ShadowReceiverVaryings;
    return shadowed_lambert<N>(f.in(&V::world_position), f.in(&V::world_normal), f.front_facing, light_position, light_color, albedo,
                               ambient, reject_facing_away, f.active, [&](lanes::Mask<N> need) {
                                 const ShadowCoordLanes<N> sc = shadow_coord(f, true);
                                 lanes::Float<N> r(1.0f);
                                 for (int i = 0; i < N; ++i)
                                   if (need[i]) r.set(i, pcss(sc.lane(i), glm::ivec2(f.pixel_x[i], f.pixel_y[i])));
                                 return r;
                               });
  }

  // The per-fragment form: the scalar reference the lane form is tested against.
  FragmentOutput operator()(const ShadowReceiverVaryings& in, const FragCoord& f,
                            const Quad<ShadowReceiverVaryings>& q) const {
    return shadowed_lambert(in.world_position, in.world_normal, f.front_facing, light_position, light_color, albedo, ambient,
                            reject_facing_away, [&] { return pcss(shadow_coord(in, &q), f.pixel); });
  }
};

}  // namespace penumbra::shaders
