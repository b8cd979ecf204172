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

template <int N> inline void set_lane(lanes::Float<N>& d, int i, float s) { d.set(i, s); }
template <int N> inline void set_lane(lanes::Vec2<N>& d, int i, const glm::vec2& s) { d.x.set(i, s.x); d.y.set(i, s.y); }
template <int N> inline void set_lane(lanes::Vec3<N>& d, int i, const glm::vec3& s) {
  d.x.set(i, s.x); d.y.set(i, s.y); d.z.set(i, s.z);
}
template <int N> inline void set_lane(lanes::Vec4<N>& d, int i, const glm::vec4& s) {
  d.x.set(i, s.x); d.y.set(i, s.y); d.z.set(i, s.z); d.w.set(i, s.w);
}
}  // namespace detail

// A member of a varyings struct as lanes: float -> Float<N>, glm::vecK -> VecK<N>.
template <class T, int N>
using lane_of_t = typename detail::LaneOf<T, N>::type;

// One fragment-shader invocation over N lanes of a 2x2 quad: lanes first .. first + N - 1 of
// `quad` (lane order (x, y), (x+1, y), (x, y+1), (x+1, y+1)).
template <Varyings V, int N>
struct FragmentLanes {
  static_assert(N == 1 || N == 4, "a fragment invocation covers one fragment or one 2x2 quad");
  const std::array<V, 4>* quad = nullptr;   // all four lanes, helper lanes included
  int first = 0;                            // quad lane of this invocation's lane 0
  lanes::Mask<N> active;                    // lanes whose results are used
  lanes::Vec4<N> frag_coord;                // gl_FragCoord: (x + 0.5, y + 0.5, window z, 1 / w_clip)
  lanes::Int<N> pixel_x, pixel_y;
  bool front_facing = true;                 // per primitive: the same for every lane
  std::uint32_t primitive_id = 0;

  // The member across this invocation's lanes.
  template <class T>
  lane_of_t<T, N> in(T V::*member) const {
    lane_of_t<T, N> r;
    for (int i = 0; i < N; ++i) detail::set_lane(r, i, (*quad)[static_cast<std::size_t>(first + i)].*member);
    return r;
  }
  // The member of quad lane k, in every lane: a value the quad shares (GLSL's quad operations).
  template <class T>
  lane_of_t<T, N> quad_lane(int k, T V::*member) const {
    return lane_of_t<T, N>((*quad)[static_cast<std::size_t>(k)].*member);
  }
  template <class T>
  const T& quad_value(int k, T V::*member) const { return (*quad)[static_cast<std::size_t>(k)].*member; }
};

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
