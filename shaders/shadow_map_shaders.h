// The shadow-map shader family (report 2.2): the caster pass's vertex stage, the receiver's
// varyings, and the visibility functions for hard shadows and percentage-closer filtering.
// Visibility policies are small structs with `float operator()(const ShadowCoord&) const`;
// ShadowedLambertFS<Policy> lights a fragment with one of them.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/draw.h"
#include "pipeline/sampler.h"
#include "pipeline/texture.h"
#include "shaders/basic.h"

namespace penumbra::shaders {

// Vertex stage of the shadow-map pass: positions into the light's clip space.
struct ShadowCasterVS {
  glm::mat4 light_mvp{1.0f};
  PositionVaryings operator()(const MeshVertex& v) const { return {light_mvp * glm::vec4(v.position, 1.0f)}; }
};

struct ShadowReceiverVaryings {
  glm::vec4 position;        // camera clip space
  glm::vec3 world_position;
  glm::vec3 world_normal;
  glm::vec4 light_clip;      // the same point in the light's clip space
  float light_depth;         // linear distance along the light's view axis
};

struct ShadowReceiverVS {
  glm::mat4 model{1.0f};
  glm::mat4 view_projection{1.0f};
  glm::mat3 normal_matrix{1.0f};
  glm::mat4 light_view_projection{1.0f};
  glm::mat4 light_view{1.0f};
  bool light_perspective = true;

  ShadowReceiverVaryings operator()(const MeshVertex& v) const {
    const glm::vec4 world = model * glm::vec4(v.position, 1.0f);
    const glm::vec4 lv = light_view * world;
    return {view_projection * world, glm::vec3(world), normal_matrix * v.normal, light_view_projection * world, -lv.z};
  }
};

// A fragment's position in shadow-map space: uv in [0,1]^2, ref = window depth in [0,1],
// plus the receiver plane's depth gradient d(ref)/d(uv) (Isidoro 2006, "receiver plane depth
// bias") from the quad's screen-space derivatives, so every filter tap compares against the
// receiver's own plane instead of the fragment's single depth (no acne under wide kernels).
// The gradient costs three more projections and two divisions per quad, so a policy
// that says needs_receiver_plane() == false (all its taps sit at uv itself) gets dref_duv = 0
// (receiver_plane_quad below); a policy without that member always gets the gradient.
struct ShadowCoord {
  glm::vec2 uv{0.0f};
  float ref = 0.0f;
  glm::vec2 dref_duv{0.0f};
  float light_depth = 0.0f;  // linear, for PCSS
  bool inside = false;       // false: outside the light's frustum, lit by definition
};

inline bool project_to_shadow_map(const glm::vec4& lc, glm::vec3& uvz) {
  if (!(lc.w > 1e-20f)) return false;  // behind the light (or NaN): not in its frustum
  const glm::vec3 ndc = glm::vec3(lc) / lc.w;
  uvz = ndc * 0.5f + 0.5f;
  return std::isfinite(uvz.x) && std::isfinite(uvz.y) && std::isfinite(uvz.z);
}

// Whether a policy's taps need the receiver plane (its needs_receiver_plane(), true without one).
template <class Policy>
constexpr bool policy_wants_plane(const Policy& policy) {
  if constexpr (requires { { policy.needs_receiver_plane() } -> std::convertible_to<bool>; }) return policy.needs_receiver_plane();
  else return true;
}
template <class Policy, class V>
const Quad<V>* receiver_plane_quad(const Policy& policy, const Quad<V>& quad) {
  return policy_wants_plane(policy) ? &quad : nullptr;
}

// d(ref)/d(uv) of the plane through the quad's lanes 0, 1, 2 in shadow-map space (uvz each).
inline glm::vec2 receiver_plane_gradient(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2) {
  const glm::vec3 dx = p1 - p0, dy = p2 - p0;
  // Solve [du dv] * g = dz for g = dz/duv from the two screen directions.
  const float det = dx.x * dy.y - dx.y * dy.x;
  if (std::abs(det) > 1e-20f) {
    const float gu = (dx.z * dy.y - dy.z * dx.y) / det;
    const float gv = (dy.z * dx.x - dx.z * dy.x) / det;
    // A plane nearly edge-on to the light has huge gradients: cap them (the polygon
    // offset handles that case) so far taps cannot flip to lit.
    const float cap = 64.0f;
    if (std::isfinite(gu) && std::isfinite(gv)) return glm::clamp(glm::vec2(gu, gv), -cap, cap);
  }
  return glm::vec2(0.0f);
}

// The per-fragment reference of the lane form below. `quad` null: no gradient (dref_duv = 0).
template <class V>
ShadowCoord shadow_coord(const V& in, const Quad<V>* quad) {
  ShadowCoord sc;
  glm::vec3 p;
  if (!project_to_shadow_map(in.light_clip, p)) return sc;
  sc.inside = p.x >= 0.0f && p.x <= 1.0f && p.y >= 0.0f && p.y <= 1.0f;
  sc.uv = glm::vec2(p);
  sc.ref = std::clamp(p.z, 0.0f, 1.0f);
  sc.light_depth = in.light_depth;
  if (quad) {
    glm::vec3 p1, p2, p0;
    if (project_to_shadow_map(quad->lane[0].light_clip, p0) && project_to_shadow_map(quad->lane[1].light_clip, p1) &&
        project_to_shadow_map(quad->lane[2].light_clip, p2))
      sc.dref_duv = receiver_plane_gradient(p0, p1, p2);
  }
  return sc;
}

inline Sampler shadow_sampler(Filter f) {
  Sampler s;
  s.mag_filter = s.min_filter = f;
  s.wrap_s = s.wrap_t = Wrap::ClampToBorder;
  s.border_color = glm::vec4(1.0f);   // outside the map: no occluder
  s.compare = true;
  s.compare_func = CompareFunc::LEqual;
  return s;
}

// Inline fast paths of texture_compare for what every shadow lookup here uses: a Depth32F
// map, ClampToBorder with border depth 1 (outside the map: no occluder), CompareFunc::LEqual.
// They follow the sampler's pinned rule (sampler.h) step by step in the same float
// operations and order, so they return exactly what texture_compare(map, shadow_sampler(f),
// ...) returns; test_shadow_map checks that on random coordinates.
inline float shadow_scaled_coord(float c, int size) {
  if (c != c) c = 0.0f;
  return std::clamp(c * static_cast<float>(size), -16777216.0f, 16777216.0f);
}
inline bool shadow_texel_lit(const Texture2D& m, int x, int y, float ref) {
  if (x < 0 || y < 0 || x >= m.width() || y >= m.height()) return true;  // border depth 1 >= ref
  const float d = m.data()[m.index(x, y)];
  return ref <= std::clamp(d, 0.0f, 1.0f);
}
inline float shadow_ref(float ref) { return ref != ref ? 0.0f : std::clamp(ref, 0.0f, 1.0f); }

inline float compare_nearest(const Texture2D& m, glm::vec2 uv, float ref) {
  ref = shadow_ref(ref);
  const int x = static_cast<int>(std::floor(shadow_scaled_coord(uv.x, m.width())));
  const int y = static_cast<int>(std::floor(shadow_scaled_coord(uv.y, m.height())));
  return shadow_texel_lit(m, x, y, ref) ? 1.0f : 0.0f;
}

// One axis of a bilinear compare: the lower texel index, the 8-bit weight of the upper one
// (as the sampler rule quantizes it) and whether each of the two texels is inside the map.
// A filter whose taps lie on a grid computes this once per column and once per row
// (separable), instead of once per tap: the same floats, so the same result.
struct ShadowAxisTap {
  int i0 = 0;
  float a = 0.0f, one_minus_a = 1.0f;
  bool in0 = false, in1 = false;
};
inline ShadowAxisTap shadow_axis_tap(float c, int size) {
  constexpr float kScale = 256.0f, kInv = 1.0f / 256.0f, kMaxFrac = 255.0f / 256.0f;
  const float u = shadow_scaled_coord(c, size) - 0.5f;
  const float fu = std::floor(u);
  ShadowAxisTap t;
  t.i0 = static_cast<int>(fu);
  t.a = std::min(std::floor((u - fu) * kScale) * kInv, kMaxFrac);
  t.one_minus_a = 1.0f - t.a;
  t.in0 = t.i0 >= 0 && t.i0 < size;
  t.in1 = t.i0 + 1 >= 0 && t.i0 + 1 < size;
  return t;
}
// Texel (x, y) inside the map (both axes in): the depth compare; outside: border depth 1, lit.
inline bool shadow_texel_lit(const Texture2D& m, bool in, int x, int y, float ref) {
  return !in || ref <= std::clamp(m.data()[m.index(x, y)], 0.0f, 1.0f);
}
// The bilinear compare from its two axes; `ref` already through shadow_ref.
inline float compare_linear(const Texture2D& m, const ShadowAxisTap& tu, const ShadowAxisTap& tv, float ref) {
  float sum = 0.0f;
  if (shadow_texel_lit(m, tu.in0 && tv.in0, tu.i0, tv.i0, ref)) sum += tu.one_minus_a * tv.one_minus_a;
  if (shadow_texel_lit(m, tu.in1 && tv.in0, tu.i0 + 1, tv.i0, ref)) sum += tu.a * tv.one_minus_a;
  if (shadow_texel_lit(m, tu.in0 && tv.in1, tu.i0, tv.i0 + 1, ref)) sum += tu.one_minus_a * tv.a;
  if (shadow_texel_lit(m, tu.in1 && tv.in1, tu.i0 + 1, tv.i0 + 1, ref)) sum += tu.a * tv.a;
  return sum;
}

inline float compare_linear(const Texture2D& m, glm::vec2 uv, float ref) {
  return compare_linear(m, shadow_axis_tap(uv.x, m.width()), shadow_axis_tap(uv.y, m.height()), shadow_ref(ref));
}


// ---------------------------------------------------------------------------------------
// The shadow lookups over lanes (pipeline/lanes.h, pipeline/fragment_lanes.h): the functions
// above, each lane doing their operations in their order, so every lane returns the bits the
// scalar function returns for that fragment (tests/shadows/test_shadow_lanes.cpp). A policy's
// `lanes<N>(coord, go)` answers for the lanes of `go`; the others' values are dropped.

template <int N>
struct ShadowCoordLanes {
  lanes::Vec2<N> uv;
  lanes::Float<N> ref;
  lanes::Vec2<N> dref_duv;
  lanes::Float<N> light_depth;
  lanes::Mask<N> inside;
  ShadowCoord lane(int i) const {
    ShadowCoord sc;
    sc.uv = uv.lane(i);
    sc.ref = ref[i];
    sc.dref_duv = dref_duv.lane(i);
    sc.light_depth = light_depth[i];
    sc.inside = inside[i];
    return sc;
  }
};

template <int N>
inline lanes::Mask<N> project_to_shadow_map(const lanes::Vec4<N>& lc, lanes::Vec3<N>& uvz) {
  using F = lanes::Float<N>;
  const lanes::Mask<N> front = lc.w > F(1e-20f);
  uvz = lanes::Vec3<N>(lc.x / lc.w * F(0.5f) + F(0.5f), lc.y / lc.w * F(0.5f) + F(0.5f), lc.z / lc.w * F(0.5f) + F(0.5f));
  return front & lanes::isfinite(uvz.x) & lanes::isfinite(uvz.y) & lanes::isfinite(uvz.z);
}

// shadow_coord over lanes. The receiver plane comes from quad lanes 0, 1 and 2, which every
// lane of the quad shares: computed once per invocation, in scalar code, and broadcast.
template <int N>
inline ShadowCoordLanes<N> shadow_coord(const FragmentLanes<ShadowReceiverVaryings, N>& f, bool receiver_plane) {
  using F = lanes::Float<N>;
  using V = ShadowReceiverVaryings;
  ShadowCoordLanes<N> sc;
  lanes::Vec3<N> p;
  const lanes::Mask<N> in_map = project_to_shadow_map(f.in(&V::light_clip), p);
  sc.inside = in_map & (p.x >= F(0.0f)) & (p.x <= F(1.0f)) & (p.y >= F(0.0f)) & (p.y <= F(1.0f));
  sc.uv = lanes::Vec2<N>(p.x, p.y);
  sc.ref = lanes::clamp(p.z, F(0.0f), F(1.0f));
  sc.light_depth = f.in(&V::light_depth);
  glm::vec2 g(0.0f);
  if (receiver_plane) {
    glm::vec3 p0, p1, p2;
    if (project_to_shadow_map(f.quad_value(0, &V::light_clip), p0) && project_to_shadow_map(f.quad_value(1, &V::light_clip), p1) &&
        project_to_shadow_map(f.quad_value(2, &V::light_clip), p2))
      g = receiver_plane_gradient(p0, p1, p2);
  }
  sc.dref_duv = lanes::Vec2<N>(g);
  return sc;
}

template <int N>
inline lanes::Float<N> shadow_scaled_coord(lanes::Float<N> c, int size) {
  using F = lanes::Float<N>;
  c = lanes::select(lanes::isnan(c), F(0.0f), c);
  return lanes::clamp(c * F(static_cast<float>(size)), F(-16777216.0f), F(16777216.0f));
}
template <int N>
inline lanes::Float<N> shadow_ref(lanes::Float<N> ref) {
  using F = lanes::Float<N>;
  return lanes::select(lanes::isnan(ref), F(0.0f), lanes::clamp(ref, F(0.0f), F(1.0f)));
}
// shadow_texel_lit on lanes: texel (x, y) read where `in` and `go` hold; outside the map lit.
template <int N>
inline lanes::Mask<N> shadow_texel_lit(const Texture2D& m, lanes::Mask<N> in, lanes::Int<N> x, lanes::Int<N> y,
                                       lanes::Float<N> ref, lanes::Mask<N> go) {
  using F = lanes::Float<N>;
  const F d = lanes::gather(m.data(), static_cast<std::size_t>(m.width()), x, y, in & go, 1.0f);
  return (!in) | (ref <= lanes::clamp(d, F(0.0f), F(1.0f)));
}
template <int N>
inline lanes::Mask<N> texel_inside(const Texture2D& m, lanes::Int<N> x, lanes::Int<N> y) {
  using I = lanes::Int<N>;
  return (x >= I(0)) & (y >= I(0)) & (x < I(m.width())) & (y < I(m.height()));
}

template <int N>
struct ShadowAxisTapLanes {
  lanes::Int<N> i0;
  lanes::Float<N> a, one_minus_a;
  lanes::Mask<N> in0, in1;
};
template <int N>
inline ShadowAxisTapLanes<N> shadow_axis_tap(lanes::Float<N> c, int size) {
  using F = lanes::Float<N>;
  using I = lanes::Int<N>;
  constexpr float kScale = 256.0f, kInv = 1.0f / 256.0f, kMaxFrac = 255.0f / 256.0f;
  const F u = shadow_scaled_coord(c, size) - F(0.5f);
  const F fu = lanes::floor(u);
  ShadowAxisTapLanes<N> t;
  t.i0 = lanes::to_int(fu);
  t.a = lanes::min(lanes::floor((u - fu) * F(kScale)) * F(kInv), F(kMaxFrac));
  t.one_minus_a = F(1.0f) - t.a;
  const I i1 = t.i0 + I(1);
  t.in0 = (t.i0 >= I(0)) & (t.i0 < I(size));
  t.in1 = (i1 >= I(0)) & (i1 < I(size));
  return t;
}
template <int N>
inline lanes::Float<N> compare_linear(const Texture2D& m, const ShadowAxisTapLanes<N>& tu, const ShadowAxisTapLanes<N>& tv,
                                      lanes::Float<N> ref, lanes::Mask<N> go) {
  using F = lanes::Float<N>;
  using I = lanes::Int<N>;
  const I u1 = tu.i0 + I(1), v1 = tv.i0 + I(1);
  // sum + (lit ? w : +0) is the scalar `if (lit) sum += w`: sum starts at +0 and only grows.
  F sum(0.0f);
  sum += lanes::select(shadow_texel_lit(m, tu.in0 & tv.in0, tu.i0, tv.i0, ref, go), tu.one_minus_a * tv.one_minus_a, F(0.0f));
  sum += lanes::select(shadow_texel_lit(m, tu.in1 & tv.in0, u1, tv.i0, ref, go), tu.a * tv.one_minus_a, F(0.0f));
  sum += lanes::select(shadow_texel_lit(m, tu.in0 & tv.in1, tu.i0, v1, ref, go), tu.one_minus_a * tv.a, F(0.0f));
  sum += lanes::select(shadow_texel_lit(m, tu.in1 & tv.in1, u1, v1, ref, go), tu.a * tv.a, F(0.0f));
  return sum;
}

// Memory hint: the texel rows [y - r, y + r] at both row ends around each lane of `go`, before
// the lookup needs them, so the lanes' cache misses overlap the lighting maths (a 2048^2 map
// misses on nearly every fragment). No value depends on it.
template <int N>
PENUMBRA_HOT_INLINE void prefetch_shadow_texels(const Texture2D& m, const ShadowCoordLanes<N>& sc, lanes::Mask<N> go, int r) {
#if defined(__GNUC__)
  const unsigned bits = (go & sc.inside).bits();
  if (!bits) return;
  const float* d = m.data();
  for (int i = 0; i < N; ++i) {
    if (!(bits >> i & 1u)) continue;
    const float u = sc.uv.x[i] * static_cast<float>(m.width()), v = sc.uv.y[i] * static_cast<float>(m.height());
    const int x = static_cast<int>(u), y = static_cast<int>(v);   // uv in [0, 1]: inside lanes only
    const int x0 = std::clamp(x - r, 0, m.width() - 1), x1 = std::clamp(x + r, 0, m.width() - 1);
    const int y0 = std::clamp(y - r, 0, m.height() - 1), y1 = std::clamp(y + r, 0, m.height() - 1);
    for (int yy = y0; yy <= y1; ++yy) {
      __builtin_prefetch(d + m.index(x0, yy));
      if (x1 != x0) __builtin_prefetch(d + m.index(x1, yy));
    }
  }
#else
  (void)m; (void)sc; (void)go; (void)r;
#endif
}
template <class Policy, int N>
PENUMBRA_HOT_INLINE void prefetch_lanes(const Policy& policy, const ShadowCoordLanes<N>& sc, lanes::Mask<N> go) {
  if constexpr (requires { policy.prefetch_radius(); }) prefetch_shadow_texels(*policy.map, sc, go, policy.prefetch_radius());
}

// A policy's lane lookup where it has one, else its scalar lookup lane by lane.
template <class Policy, int N>
inline lanes::Float<N> visibility_lanes(const Policy& policy, const ShadowCoordLanes<N>& sc, lanes::Mask<N> go) {
  if constexpr (requires { policy.template lanes<N>(sc, go); }) {
    return policy.template lanes<N>(sc, go);
  } else {
    lanes::Float<N> r(1.0f);
    for (int i = 0; i < N; ++i)
      if (go[i]) r.set(i, policy(sc.lane(i)));
    return r;
  }
}

// One compare per fragment (report listing 2.1): nearest texel, ref <= depth means lit.
struct HardShadow {
  const Texture2D* map = nullptr;
  static constexpr bool needs_receiver_plane() { return false; }  // one tap at uv: no plane
  static constexpr int prefetch_radius() { return 0; }
  float operator()(const ShadowCoord& sc) const {
    if (!sc.inside) return 1.0f;
    return compare_nearest(*map, sc.uv, sc.ref);
  }
  template <int N>
  lanes::Float<N> lanes(const ShadowCoordLanes<N>& sc, lanes::Mask<N> go) const {
    using F = lanes::Float<N>;
    go &= sc.inside;
    if (go.none()) return F(1.0f);
    const F ref = shadow_ref(sc.ref);
    const lanes::Int<N> x = lanes::to_int(lanes::floor(shadow_scaled_coord(sc.uv.x, map->width())));
    const lanes::Int<N> y = lanes::to_int(lanes::floor(shadow_scaled_coord(sc.uv.y, map->height())));
    const lanes::Mask<N> lit = shadow_texel_lit(*map, texel_inside(*map, x, y), x, y, ref, go);
    return lanes::select(sc.inside, lanes::select(lit, F(1.0f), F(0.0f)), F(1.0f));
  }
};

// Hardware-style PCF: one bilinear-weighted compare of the four nearest texels
// (sampler2DShadow with GL_LINEAR).
struct BilinearShadow {
  const Texture2D* map = nullptr;
  static constexpr bool needs_receiver_plane() { return false; }  // one compare at uv, ref
  static constexpr int prefetch_radius() { return 1; }
  float operator()(const ShadowCoord& sc) const {
    if (!sc.inside) return 1.0f;
    return compare_linear(*map, sc.uv, sc.ref);
  }
  template <int N>
  lanes::Float<N> lanes(const ShadowCoordLanes<N>& sc, lanes::Mask<N> go) const {
    using F = lanes::Float<N>;
    go &= sc.inside;
    if (go.none()) return F(1.0f);
    const F v = compare_linear(*map, shadow_axis_tap(sc.uv.x, map->width()), shadow_axis_tap(sc.uv.y, map->height()),
                               shadow_ref(sc.ref), go);
    return lanes::select(sc.inside, v, F(1.0f));
  }
};

// N x N box of compares at texel spacing (report 2.2.2, Reeves et al. 1987); with
// `bilinear` each tap is itself a bilinear compare (smoother, as GPUs do it).
struct PcfShadow {
  const Texture2D* map = nullptr;
  int n = 3;
  bool bilinear = false;
  // Tap (i, j) sits at uv + ((i, j) - (n-1)/2) texels. With nearest taps that is texel
  // floor(u W - (n-1)/2) + i exactly when (n-1)/2 is whole, so one floor per fragment finds
  // every tap (for even n the taps straddle texel centres: the same floor of u W - (n-1)/2).
  // n = 1 has one tap at offset (0, 0), where the plane adds dref_duv * 0 = +0 to ref (the
  // gradient is clamped finite): the same compare without it.
  bool needs_receiver_plane() const { return n > 1; }
  int prefetch_radius() const { return n / 2 + (bilinear ? 1 : 0); }
  float operator()(const ShadowCoord& sc) const {
    if (!sc.inside) return 1.0f;
    const int W = map->width(), H = map->height();
    const glm::vec2 texel(1.0f / static_cast<float>(W), 1.0f / static_cast<float>(H));
    const float half = 0.5f * static_cast<float>(n - 1);
    float sum = 0.0f;
    if (!bilinear) {
      const int x0 = static_cast<int>(std::floor(shadow_scaled_coord(sc.uv.x, W) - half));
      const int y0 = static_cast<int>(std::floor(shadow_scaled_coord(sc.uv.y, H) - half));
      for (int j = 0; j < n; ++j) {
        const float oy = (static_cast<float>(j) - half) * texel.y;
        for (int i = 0; i < n; ++i) {
          const float ox = (static_cast<float>(i) - half) * texel.x;
          const float ref = shadow_ref(sc.ref + sc.dref_duv.x * ox + sc.dref_duv.y * oy);
          if (shadow_texel_lit(*map, x0 + i, y0 + j, ref)) sum += 1.0f;
        }
      }
    } else if (n <= 64) {
      // Separable: tap (i, j) sits at uv + ((i, j) - half) * texel, so its column and row
      // coordinates (and their floors and weights) are computed once each.
      constexpr int kMax = 64;
      float ox[kMax];
      ShadowAxisTap tu[kMax];
      for (int i = 0; i < n; ++i) {
        ox[i] = (static_cast<float>(i) - half) * texel.x;
        tu[i] = shadow_axis_tap(sc.uv.x + ox[i], W);
      }
      for (int j = 0; j < n; ++j) {
        const float oy = (static_cast<float>(j) - half) * texel.y;
        const ShadowAxisTap tv = shadow_axis_tap(sc.uv.y + oy, H);
        for (int i = 0; i < n; ++i)
          sum += compare_linear(*map, tu[i], tv, shadow_ref(sc.ref + (sc.dref_duv.x * ox[i] + sc.dref_duv.y * oy)));
      }
    } else {
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const glm::vec2 off = (glm::vec2(static_cast<float>(i), static_cast<float>(j)) - half) * texel;
          sum += compare_linear(*map, sc.uv + off, sc.ref + glm::dot(sc.dref_duv, off));
        }
    }
    return sum / static_cast<float>(n * n);
  }
  // The same taps over lanes (grids up to 64 wide; wider ones run the scalar code per lane).
  template <int N>
  lanes::Float<N> lanes(const ShadowCoordLanes<N>& sc, lanes::Mask<N> go) const {
    using F = lanes::Float<N>;
    using I = lanes::Int<N>;
    go &= sc.inside;
    if (go.none()) return F(1.0f);
    if (n > 64) {
      F r(1.0f);
      for (int i = 0; i < N; ++i)
        if (go[i]) r.set(i, (*this)(sc.lane(i)));
      return r;
    }
    const int W = map->width(), H = map->height();
    const glm::vec2 texel(1.0f / static_cast<float>(W), 1.0f / static_cast<float>(H));
    const float half = 0.5f * static_cast<float>(n - 1);
    F sum(0.0f);
    if (!bilinear) {
      const I x0 = lanes::to_int(lanes::floor(shadow_scaled_coord(sc.uv.x, W) - F(half)));
      const I y0 = lanes::to_int(lanes::floor(shadow_scaled_coord(sc.uv.y, H) - F(half)));
      for (int j = 0; j < n; ++j) {
        const float oy = (static_cast<float>(j) - half) * texel.y;
        const I y = y0 + I(j);
        for (int i = 0; i < n; ++i) {
          const float ox = (static_cast<float>(i) - half) * texel.x;
          const F ref = shadow_ref(sc.ref + sc.dref_duv.x * F(ox) + sc.dref_duv.y * F(oy));
          const I x = x0 + I(i);
          sum += lanes::select(shadow_texel_lit(*map, texel_inside(*map, x, y), x, y, ref, go), F(1.0f), F(0.0f));
        }
      }
    } else {
      constexpr int kMax = 64;
      float ox[kMax];
      ShadowAxisTapLanes<N> tu[kMax];
      for (int i = 0; i < n; ++i) {
        ox[i] = (static_cast<float>(i) - half) * texel.x;
        tu[i] = shadow_axis_tap(sc.uv.x + F(ox[i]), W);
      }
      for (int j = 0; j < n; ++j) {
        const float oy = (static_cast<float>(j) - half) * texel.y;
        const ShadowAxisTapLanes<N> tv = shadow_axis_tap(sc.uv.y + F(oy), H);
        for (int i = 0; i < n; ++i)
          sum += compare_linear(*map, tu[i], tv, shadow_ref(sc.ref + (sc.dref_duv.x * F(ox[i]) + sc.dref_duv.y * F(oy))), go);
      }
    }
    return lanes::select(sc.inside, sum / F(static_cast<float>(n * n)), F(1.0f));
  }
};

// Light-facing rejection (design contract 4, "fragments facing away from the light"): where
// N.L <= 0 no direct light arrives whatever the shadow test says (attached shadow), so the
// colour is the ambient term for every visibility (lambert_from_cosine) and the visibility
// target records 0. With `reject_facing_away` the shadow lookup is not made for those
// fragments; without it the lookup runs and its value is dropped: the same bytes either way.
// `n` is the interpolated normal, flipped for back faces (two-sided lighting).
// Forced inline: out of line, its FragmentOutput went back through memory, written
// here by narrow stores and read by the pipeline as whole vec4s, a store-forwarding stall per
// fragment; inlined, the colours stay in registers up to the target stores.
template <class Lookup>
PENUMBRA_HOT_INLINE FragmentOutput shadowed_lambert(const glm::vec3& world_position, glm::vec3 n, bool front_facing, const glm::vec3& light_position,
                                const glm::vec3& light_color, const glm::vec3& albedo, const glm::vec3& ambient,
                                bool reject_facing_away, const Lookup& lookup) {
  if (!front_facing) n = -n;
  const float ndotl = lambert_cosine(world_position, n, light_position);
  const bool faces_light = ndotl > 0.0f;
  float vis = 0.0f;
  if (faces_light || !reject_facing_away) {
    const float v = std::clamp(lookup(), 0.0f, 1.0f);
    if (faces_light) vis = v;
  }
  FragmentOutput o;
  o.color[0] = glm::vec4(encode_display(lambert_from_cosine(ndotl, light_color, albedo, ambient, vis)), 1.0f);
  o.color[1] = glm::vec4(vis, 0.0f, 0.0f, 1.0f);
  return o;
}

// shadowed_lambert over lanes: `lookup(need)` answers for the lanes of `need` (the active
// lanes facing the light, or all active ones without light-facing rejection); the lookup is
// skipped when no lane needs it. Outputs 2 and 3 are 0, as FragmentOutput's are.
template <int N, class Lookup>
PENUMBRA_HOT_INLINE std::array<lanes::Vec4<N>, kMaxColorTargets> shadowed_lambert(const lanes::Vec3<N>& world_position, lanes::Vec3<N> n, bool front_facing,
                                                                   const glm::vec3& light_position, const glm::vec3& light_color,
                                                                   const glm::vec3& albedo, const glm::vec3& ambient, bool reject_facing_away,
                                                                   lanes::Mask<N> active, const Lookup& lookup) {
  using F = lanes::Float<N>;
  if (!front_facing) n = -n;
  const F ndotl = lambert_cosine(world_position, n, light_position);
  const lanes::Mask<N> faces_light = ndotl > F(0.0f);
  F vis(0.0f);
  const lanes::Mask<N> need = reject_facing_away ? faces_light & active : active;
  if (need.any()) vis = lanes::select(faces_light, lanes::clamp(lookup(need), F(0.0f), F(1.0f)), F(0.0f));
  return {lanes::Vec4<N>(encode_display(lambert_from_cosine(ndotl, light_color, albedo, ambient, vis)), F(1.0f)),
          lanes::Vec4<N>(vis, F(0.0f), F(0.0f), F(1.0f)), lanes::Vec4<N>(glm::vec4(0.0f)), lanes::Vec4<N>(glm::vec4(0.0f))};
}

// Lambert lighting scaled by a visibility policy. Output 0: display colour; output 1: the
// visibility term itself (for the R32F visibility target, written to EXR by --visibility).
template <class Visibility>
struct ShadowedLambertFS {
  Visibility visibility;
  glm::vec3 light_position{0.0f, 10.0f, 0.0f};
  glm::vec3 light_color{1.0f};
  glm::vec3 albedo{0.8f};
  glm::vec3 ambient{0.1f};
  bool reject_facing_away = true;   // light-facing rejection (shadowed_lambert)

  // Lane form (pipeline/fragment_lanes.h): the pipeline calls this one.
  template <int N>
  std::array<lanes::Vec4<N>, kMaxColorTargets> shade(const FragmentLanes<ShadowReceiverVaryings, N>& f) const {
    using V = ShadowReceiverVaryings;
    // The coordinate first, and the texels it will read requested, then the lighting maths.
    const ShadowCoordLanes<N> sc = shadow_coord(f, policy_wants_plane(visibility));
    prefetch_lanes(visibility, sc, f.active);
    return shadowed_lambert<N>(f.in(&V::world_position), f.in(&V::world_normal), f.front_facing, light_position, light_color, albedo,
                               ambient, reject_facing_away, f.active,
                               [&](lanes::Mask<N> need) { return visibility_lanes(visibility, sc, need); });
  }

  // The per-fragment form: the scalar reference the lane form is tested against.
  FragmentOutput operator()(const ShadowReceiverVaryings& in, const FragCoord& f,
                            const Quad<ShadowReceiverVaryings>& q) const {
    return shadowed_lambert(in.world_position, in.world_normal, f.front_facing, light_position, light_color, albedo, ambient,
                            reject_facing_away, [&] { return visibility(shadow_coord(in, receiver_plane_quad(visibility, q))); });
  }
};

}  // namespace penumbra::shaders
