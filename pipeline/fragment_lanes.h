// The lane interface of the fragment stage: a shader written once as a template over the lane
// count N, called once per 2x2 quad (N = 4) or once per fragment (N = 1, the scalar reference):
//
//   struct MyFS {
//     template <int N>
//     std::array<lanes::Vec4<N>, 1> shade(const FragmentLanes<MyVaryings, N>& f) const {
//       const lanes::Vec3<N> n = f.in(&MyVaryings::normal);   // this invocation's lanes
//       ...
//     }
//   };
//
// The result holds one Vec4 per colour output (output t goes to target t). A lane shader never
// discards and never writes gl_FragDepth (shaders that do keep the per-fragment interface of
// pipeline/draw.h). Lanes outside `active` (not covered, failed an early test, or helper lanes
// kept for derivatives) are computed and dropped: the shader may skip work where
// `active.none()`, and must not let an inactive lane's value change an active one's.
//
// Exactness: the pipeline interpolates each lane exactly as it does for a per-fragment shader
// (interpolate_varyings), and lanes.h does each lane's operations as the scalar code does, so
// shade<1> on each fragment and shade<4> on its quad give the same bits; the tests compare the
// two widths on every shader.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/lanes.h"
#include "pipeline/varyings.h"

namespace penumbra {

namespace detail {
template <class T, int N> struct LaneOf;
template <int N> struct LaneOf<float, N> { using type = lanes::Float<N>; };
template <int N> struct LaneOf<glm::vec2, N> { using type = lanes::Vec2<N>; };
template <int N> struct LaneOf<glm::vec3, N> { using type = lanes::Vec3<N>; };
template <int N> struct LaneOf<glm::vec4, N> { using type = lanes::Vec4<N>; };

}  // namespace detail

// A member of a varyings struct as lanes: float -> Float<N>, glm::vecK -> VecK<N>.
template <class T, int N>
using lane_of_t = typename detail::LaneOf<T, N>::type;

// The interpolated inputs of a 2x2 quad, float by float of V, four lanes each (lane order
// (x, y), (x+1, y), (x, y+1), (x+1, y+1)); helper lanes included.
template <Varyings V>
struct QuadInputs {
  lanes::Float<4> f[VaryingLayout<V>::floats];
  // Lane l as a V (what interpolate_varyings returned for it).
  V lane(int l) const {
    FloatView<V> fv;
    for (int k = 0; k < VaryingLayout<V>::floats; ++k) fv.f[k] = f[k][l];
    return from_floats<V>(fv);
  }
  // Every lane = v (lines and points: a quad of copies, derivatives 0).
  static QuadInputs broadcast(const V& v) {
    QuadInputs q;
    const auto fv = as_floats(v);
    for (int k = 0; k < VaryingLayout<V>::floats; ++k) q.f[k] = lanes::Float<4>(fv.f[k]);
    return q;
  }
};

namespace detail {
// Index of the first float of member m in V (V is standard-layout and made of floats; the
// compiler folds this to a constant).
template <class V, class T>
inline int float_index_of_member(T V::*m) {
  const V probe{};
  return static_cast<int>((reinterpret_cast<const char*>(&(probe.*m)) - reinterpret_cast<const char*>(&probe)) /
                          static_cast<std::ptrdiff_t>(sizeof(float)));
}
template <class T> constexpr int floats_of() { return static_cast<int>(sizeof(T) / sizeof(float)); }
}  // namespace detail

// One fragment-shader invocation over N lanes of a 2x2 quad: lanes first .. first + N - 1.
template <Varyings V, int N>
struct FragmentLanes {
  static_assert(N == 1 || N == 4, "a fragment invocation covers one fragment or one 2x2 quad");
  const QuadInputs<V>* quad = nullptr;      // all four lanes, helper lanes included
  int first = 0;                            // quad lane of this invocation's lane 0
  lanes::Mask<N> active;                    // lanes whose results are used
  lanes::Vec4<N> frag_coord;                // gl_FragCoord: (x + 0.5, y + 0.5, window z, 1 / w_clip)
  lanes::Int<N> pixel_x, pixel_y;
  bool front_facing = true;                 // per primitive: the same for every lane
  std::uint32_t primitive_id = 0;

  // The member across this invocation's lanes.
  template <class T>
  lane_of_t<T, N> in(T V::*member) const {
    const int k = detail::float_index_of_member(member);
    if constexpr (std::is_same_v<T, float>) return lane(k);
    else if constexpr (std::is_same_v<T, glm::vec2>) return {lane(k), lane(k + 1)};
    else if constexpr (std::is_same_v<T, glm::vec3>) return {lane(k), lane(k + 1), lane(k + 2)};
    else return {lane(k), lane(k + 1), lane(k + 2), lane(k + 3)};
  }
  // The member of quad lane l: a value the quad shares (GLSL's quad operations).
  template <class T>
  T quad_value(int l, T V::*member) const {
    const int k = detail::float_index_of_member(member);
    if constexpr (std::is_same_v<T, float>) return quad->f[k][l];
    else if constexpr (std::is_same_v<T, glm::vec2>) return {quad->f[k][l], quad->f[k + 1][l]};
    else if constexpr (std::is_same_v<T, glm::vec3>) return {quad->f[k][l], quad->f[k + 1][l], quad->f[k + 2][l]};
    else return {quad->f[k][l], quad->f[k + 1][l], quad->f[k + 2][l], quad->f[k + 3][l]};
  }
  // The same, broadcast to every lane.
  template <class T>
  lane_of_t<T, N> quad_lane(int l, T V::*member) const { return lane_of_t<T, N>(quad_value(l, member)); }

 private:
  // Float k of V in this invocation's lanes.
  lanes::Float<N> lane(int k) const {
    if constexpr (N == 4) return quad->f[k];
    else return lanes::Float<N>(quad->f[k][first]);
  }
};

// interpolate_varyings for the four lanes of a quad at once: `persp` and `lin` hold each
// lane's weights; every float is the same sum in the same order as in interpolate_varyings.
template <Varyings V>
inline void interpolate_quad(const V& a, const V& b, const V& c, const lanes::Float<4> persp[3], const lanes::Float<4> lin[3],
                             QuadInputs<V>& q) {
  using L = VaryingLayout<V>;
  using F = lanes::Float<4>;
  const auto fa = as_floats(a), fb = as_floats(b), fc = as_floats(c);
  for (int k = 0; k < L::floats; ++k) {
    if constexpr (L::uniform && L::base == Interpolation::Smooth) {
      q.f[k] = persp[0] * F(fa.f[k]) + persp[1] * F(fb.f[k]) + persp[2] * F(fc.f[k]);
    } else if constexpr (L::uniform && L::base == Interpolation::NoPerspective) {
      q.f[k] = lin[0] * F(fa.f[k]) + lin[1] * F(fb.f[k]) + lin[2] * F(fc.f[k]);
    } else if constexpr (L::uniform && L::base == Interpolation::Flat) {
      q.f[k] = F(fa.f[k]);
    } else {
      switch (L::mode(k)) {
        case Interpolation::Smooth: q.f[k] = persp[0] * F(fa.f[k]) + persp[1] * F(fb.f[k]) + persp[2] * F(fc.f[k]); break;
        case Interpolation::NoPerspective: q.f[k] = lin[0] * F(fa.f[k]) + lin[1] * F(fb.f[k]) + lin[2] * F(fc.f[k]); break;
        case Interpolation::Flat: q.f[k] = F(fa.f[k]); break;
      }
    }
  }
}

namespace detail {
// A lane shader: `template <int N> std::array<lanes::Vec4<N>, T> shade(const FragmentLanes<V, N>&) const`.
template <class FS, class V>
constexpr bool fs_has_lanes = requires(const FS& fs, const FragmentLanes<V, 4>& q, const FragmentLanes<V, 1>& one) {
  fs.template shade<4>(q);
  fs.template shade<1>(one);
};
template <class FS, class V>
constexpr int lane_outputs_of() {
  using R = std::decay_t<decltype(std::declval<const FS&>().template shade<1>(std::declval<const FragmentLanes<V, 1>&>()))>;
  return static_cast<int>(std::tuple_size_v<R>);
}
}  // namespace detail

}  // namespace penumbra
