// Varyings: the plain structs of floats that flow from vertex to fragment stage, and how
// the pipeline interpolates them (smooth, flat, noperspective; GLSL 4.60 §4.5).
//
// A Varyings type is a trivially copyable, standard-layout struct made only of floats
// (float, glm::vec2/3/4, arrays of them) with a member `glm::vec4 position` (gl_Position).
// The pipeline treats it as an array of floats. A struct may declare
//   static constexpr Interpolation interpolation = Interpolation::Flat;   // all members
//   static constexpr std::uint64_t flat_mask = ...;           // per float index (first 64)
//   static constexpr std::uint64_t noperspective_mask = ...;  // per float index (first 64)
// Float indices count from the start of the struct; `float_index_of` helps build masks.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include <glm/vec4.hpp>

namespace penumbra {

enum class Interpolation : std::uint8_t { Smooth, Flat, NoPerspective };

template <class V>
concept Varyings = std::is_trivially_copyable_v<V> && std::is_standard_layout_v<V> &&
                   (sizeof(V) % sizeof(float) == 0) && requires(const V& v) {
                     { v.position } -> std::convertible_to<glm::vec4>;
                   };

// Index of the first float of a member, for building masks: float_index_of(offsetof(V, uv)).
constexpr int float_index_of(std::size_t byte_offset) { return static_cast<int>(byte_offset / sizeof(float)); }
constexpr std::uint64_t float_mask(int first, int count) {
  std::uint64_t m = 0;
  for (int i = first; i < first + count && i < 64; ++i) m |= std::uint64_t{1} << i;
  return m;
}

template <class V>
struct VaryingLayout {
  static constexpr int floats = static_cast<int>(sizeof(V) / sizeof(float));
  static constexpr Interpolation base = [] {
    if constexpr (requires { V::interpolation; }) return V::interpolation;
    else return Interpolation::Smooth;
  }();
  static constexpr std::uint64_t flat = [] {
    if constexpr (requires { V::flat_mask; }) return std::uint64_t{V::flat_mask};
    else return std::uint64_t{0};
  }();
  static constexpr std::uint64_t noperspective = [] {
    if constexpr (requires { V::noperspective_mask; }) return std::uint64_t{V::noperspective_mask};
    else return std::uint64_t{0};
  }();
  // True when every float interpolates the same way, so the hot loop needs no per-float test.
  static constexpr bool uniform = flat == 0 && noperspective == 0;
  static constexpr bool any_flat = base == Interpolation::Flat || flat != 0;

  static constexpr Interpolation mode(int k) {
    if (k < 64 && ((flat >> k) & 1u)) return Interpolation::Flat;
    if (k < 64 && ((noperspective >> k) & 1u)) return Interpolation::NoPerspective;
    return base;
  }
};

template <class V>
struct FloatView {
  float f[VaryingLayout<V>::floats];
};

template <class V>
inline FloatView<V> as_floats(const V& v) {
  FloatView<V> out;
  std::memcpy(out.f, &v, sizeof(V));
  return out;
}

template <class V>
inline V from_floats(const FloatView<V>& fv) {
  V v;
  std::memcpy(&v, fv.f, sizeof(V));
  return v;
}

// a + t (b - a) for every float: clipping happens in clip space, where attributes are
// affine in the clip-space position (GL 4.6 §13.7.1, eq. 13.4).
template <Varyings V>
inline V lerp_varyings(const V& a, const V& b, float t) {
  const auto fa = as_floats(a), fb = as_floats(b);
  FloatView<V> o;
  for (int k = 0; k < VaryingLayout<V>::floats; ++k) o.f[k] = fa.f[k] + t * (fb.f[k] - fa.f[k]);
  return from_floats<V>(o);
}

// Weighted sum of three vertices, weights applied in a fixed order (determinism).
template <Varyings V>
inline V combine_varyings(const V& a, const V& b, const V& c, float wa, float wb, float wc) {
  const auto fa = as_floats(a), fb = as_floats(b), fc = as_floats(c);
  FloatView<V> o;
  for (int k = 0; k < VaryingLayout<V>::floats; ++k) o.f[k] = wa * fa.f[k] + wb * fb.f[k] + wc * fc.f[k];
  return from_floats<V>(o);
}

// Copies the flat-qualified floats of `provoking` into v (flat shading, GL 4.6 §13.5).
template <Varyings V>
inline void apply_flat(V& v, const V& provoking) {
  using L = VaryingLayout<V>;
  if constexpr (L::any_flat) {
    auto fv = as_floats(v);
    const auto fp = as_floats(provoking);
    for (int k = 0; k < L::floats; ++k)
      if (L::mode(k) == Interpolation::Flat) fv.f[k] = fp.f[k];
    v = from_floats<V>(fv);
  }
}

// Fragment interpolation. `persp` are perspective-correct weights, `lin` screen-space
// (noperspective) weights; flat floats are read from vertex a, which setup made the
// provoking vertex's copy.
template <Varyings V>
inline V interpolate_varyings(const V& a, const V& b, const V& c, const float persp[3], const float lin[3]) {
  using L = VaryingLayout<V>;
  if constexpr (L::uniform && L::base == Interpolation::Smooth) {
    return combine_varyings(a, b, c, persp[0], persp[1], persp[2]);
  } else if constexpr (L::uniform && L::base == Interpolation::NoPerspective) {
    return combine_varyings(a, b, c, lin[0], lin[1], lin[2]);
  } else if constexpr (L::uniform && L::base == Interpolation::Flat) {
    return a;
  } else {
    const auto fa = as_floats(a), fb = as_floats(b), fc = as_floats(c);
    FloatView<V> o;
    for (int k = 0; k < L::floats; ++k) {
      switch (L::mode(k)) {
        case Interpolation::Smooth: o.f[k] = persp[0] * fa.f[k] + persp[1] * fb.f[k] + persp[2] * fc.f[k]; break;
        case Interpolation::NoPerspective: o.f[k] = lin[0] * fa.f[k] + lin[1] * fb.f[k] + lin[2] * fc.f[k]; break;
        case Interpolation::Flat: o.f[k] = fa.f[k]; break;
      }
    }
    return from_floats<V>(o);
  }
}

}  // namespace penumbra
