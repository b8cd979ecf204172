// Lane types for shaders written once and run on N fragments at a time: Float<N>, Int<N>,
// Mask<N> and the GLM-like Vec2/3/4<N>. N = 1 is the scalar reference; N = 4 is a 2x2 quad.
//
// Exactness across widths (design contract 1): every operation here is, lane by lane, the
// IEEE operation the scalar code does, in the same order, with nothing fused or approximated:
// - + - * / and sqrt are correctly rounded (vector operators are not contracted into FMA:
//   the build has -ffp-contract=off, and GCC and Clang apply it to vector types too);
// - min / max / clamp follow libstdc++ and GLM: min(a, b) = b < a ? b : a, max(a, b) =
//   a < b ? b : a, clamp(x, lo, hi) = min(max(x, lo), hi) (so NaN and -0.0 come out as the
//   scalar code's do; SSE's minps, which returns its second operand on NaN, is not used);
// - floor is exact for every float (no roundps at baseline x86-64: a truncation and a fix-up,
//   proven below);
// - comparisons are C++'s (ordered <, <=, >, >=, ==; unordered !=).
// No rcpps / rsqrtps: their bits differ between CPU vendors.
//
// Why a thin type of our own over GCC vector extensions (rather than std::experimental::simd
// or Highway): the shaders need only this small set, each operation must be pinned to the
// scalar code's rounding, and vector_size types compile with GCC 12 and Clang 14 to SSE2 at
// baseline and to AVX under a target attribute, with lane access (v[i]) for the gathers a
// shader's texel fetches need. Highway's run-time dispatch would need every shader compiled
// through its foreach_target machinery; std::experimental::simd's min/max and where()
// semantics are not the ones above and Clang 14's libc++ lacks it.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

// GCC warns that passing a vector wider than the enabled ISA changes the ABI; these are
// inline templates instantiated and inlined within one target, so no call crosses that ABI.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace penumbra::lanes {

// Vector-extension storage of N 32-bit lanes, spelled per width: GCC drops a vector_size
// attribute whose size depends on a template parameter.
namespace detail {
template <int N> struct RawLanes;
#define PENUMBRA_RAW_LANES(n)                                                   \
  template <> struct RawLanes<n> {                                              \
    typedef float f __attribute__((vector_size(4 * (n))));                      \
    typedef std::int32_t i __attribute__((vector_size(4 * (n))));               \
  };
PENUMBRA_RAW_LANES(1)
PENUMBRA_RAW_LANES(2)
PENUMBRA_RAW_LANES(4)
PENUMBRA_RAW_LANES(8)
PENUMBRA_RAW_LANES(16)
#undef PENUMBRA_RAW_LANES
}  // namespace detail

template <int N>
struct Mask;
template <int N>
struct Int;

template <int N>
struct Float {
  static_assert(N == 1 || N == 2 || N == 4 || N == 8 || N == 16, "lane counts are powers of two");
  using raw = typename detail::RawLanes<N>::f;
  using raw_int = typename detail::RawLanes<N>::i;
  raw v;

  // Uninitialized, like a float (zeroing every Float of a quad's inputs and outputs was a
  // memset per quad).
  Float() = default;
  // Broadcast, as GLSL's float -> vec: a move of s's bits into every lane (0 + s would turn
  // -0 into +0). Spelled as a splat: GCC 12 compiled the element loop into one insert per lane
  // through memory, a large share of the PCF lit pass's instructions (bench/RESULTS.md).
  Float(float s) {   // NOLINT
#if defined(__SSE2__)
    if constexpr (N % 4 == 0) {
      const __m128 q = _mm_set1_ps(s);
      for (int i = 0; i < N; i += 4) std::memcpy(reinterpret_cast<float*>(&v) + i, &q, sizeof q);
    } else {
      for (int i = 0; i < N; ++i) v[i] = s;
    }
#else
    for (int i = 0; i < N; ++i) v[i] = s;
#endif
  }
  explicit Float(raw r) : v(r) {}
  // N consecutive floats.
  static Float load(const float* p) {
    Float f;
    std::memcpy(&f.v, p, sizeof f.v);
    return f;
  }

  float operator[](int i) const { return v[i]; }
  void set(int i, float x) { v[i] = x; }

  friend Float operator+(Float a, Float b) { return Float(a.v + b.v); }
  friend Float operator-(Float a, Float b) { return Float(a.v - b.v); }
  friend Float operator*(Float a, Float b) { return Float(a.v * b.v); }
  friend Float operator/(Float a, Float b) { return Float(a.v / b.v); }
  friend Float operator-(Float a) { return Float(-a.v); }
  Float& operator+=(Float b) { v = v + b.v; return *this; }
  Float& operator-=(Float b) { v = v - b.v; return *this; }
  Float& operator*=(Float b) { v = v * b.v; return *this; }
  Float& operator/=(Float b) { v = v / b.v; return *this; }

  friend Mask<N> operator<(Float a, Float b) { return Mask<N>(a.v < b.v); }
  friend Mask<N> operator<=(Float a, Float b) { return Mask<N>(a.v <= b.v); }
  friend Mask<N> operator>(Float a, Float b) { return Mask<N>(a.v > b.v); }
  friend Mask<N> operator>=(Float a, Float b) { return Mask<N>(a.v >= b.v); }
  friend Mask<N> operator==(Float a, Float b) { return Mask<N>(a.v == b.v); }
  friend Mask<N> operator!=(Float a, Float b) { return Mask<N>(a.v != b.v); }

  // Bit casts between same-size vector types (a C-style vector cast reinterprets the bits).
  raw_int bits() const { return (raw_int)v; }
  static Float from_bits(raw_int b) { return Float((raw)b); }
};

// Lane i true = all bits set (what vector comparisons produce).
template <int N>
struct Mask {
  using raw = typename detail::RawLanes<N>::i;
  raw v;

  Mask() : v(raw{}) {}
  Mask(bool b) : v(raw{} + (b ? -1 : 0)) {}   // NOLINT: broadcast
  explicit Mask(raw r) : v(r) {}
  // From bits: lane i is bit i of `bits`.
  static Mask from_bits(unsigned bits) {
    Mask m;
    for (int i = 0; i < N; ++i) m.v[i] = (bits >> i & 1u) ? -1 : 0;
    return m;
  }

  bool operator[](int i) const { return v[i] != 0; }
  friend Mask operator&(Mask a, Mask b) { return Mask(a.v & b.v); }
  friend Mask operator|(Mask a, Mask b) { return Mask(a.v | b.v); }
  friend Mask operator^(Mask a, Mask b) { return Mask(a.v ^ b.v); }
  friend Mask operator!(Mask a) { return Mask(~a.v); }
  Mask& operator&=(Mask b) { v = v & b.v; return *this; }
  Mask& operator|=(Mask b) { v = v | b.v; return *this; }

  // Bit i = lane i.
  unsigned bits() const {
#if defined(__SSE2__)
    if constexpr (N == 4) {
      __m128 q;
      std::memcpy(&q, &v, sizeof q);
      return static_cast<unsigned>(_mm_movemask_ps(q));
    }
#endif
    unsigned b = 0;
    for (int i = 0; i < N; ++i) b |= static_cast<unsigned>(v[i] != 0) << i;
    return b;
  }
  bool any() const { return bits() != 0; }
  bool all() const { return bits() == (N == 32 ? ~0u : (1u << N) - 1u); }
  bool none() const { return !any(); }
};

template <int N>
struct Int {
  using raw = typename detail::RawLanes<N>::i;
  raw v;

  Int() = default;
  static Int load(const std::int32_t* p) {
    Int r;
    std::memcpy(&r.v, p, sizeof r.v);
    return r;
  }
  Int(std::int32_t s) : v(raw{} + s) {}   // NOLINT: broadcast
  explicit Int(raw r) : v(r) {}

  std::int32_t operator[](int i) const { return v[i]; }
  void set(int i, std::int32_t x) { v[i] = x; }

  friend Int operator+(Int a, Int b) { return Int(a.v + b.v); }
  friend Int operator-(Int a, Int b) { return Int(a.v - b.v); }
  friend Int operator*(Int a, Int b) { return Int(a.v * b.v); }
  friend Mask<N> operator<(Int a, Int b) { return Mask<N>(a.v < b.v); }
  friend Mask<N> operator<=(Int a, Int b) { return Mask<N>(a.v <= b.v); }
  friend Mask<N> operator>(Int a, Int b) { return Mask<N>(a.v > b.v); }
  friend Mask<N> operator>=(Int a, Int b) { return Mask<N>(a.v >= b.v); }
  friend Mask<N> operator==(Int a, Int b) { return Mask<N>(a.v == b.v); }
  friend Mask<N> operator!=(Int a, Int b) { return Mask<N>(a.v != b.v); }
};

// ---- Selection and the comparison-defined functions (one definition for every width).

template <int N>
inline Float<N> select(Mask<N> m, Float<N> a, Float<N> b) {
  return Float<N>::from_bits((a.bits() & m.v) | (b.bits() & ~m.v));
}
template <int N>
inline Int<N> select(Mask<N> m, Int<N> a, Int<N> b) {
  return Int<N>((a.v & m.v) | (b.v & ~m.v));
}
template <int N>
inline Mask<N> select(Mask<N> m, Mask<N> a, Mask<N> b) {
  return Mask<N>((a.v & m.v) | (b.v & ~m.v));
}

// std::min / glm::min: b < a ? b : a.
template <int N>
inline Float<N> min(Float<N> a, Float<N> b) { return select(b < a, b, a); }
// std::max / glm::max: a < b ? b : a.
template <int N>
inline Float<N> max(Float<N> a, Float<N> b) { return select(a < b, b, a); }
// libstdc++'s std::clamp: min(max(x, lo), hi).
template <int N>
inline Float<N> clamp(Float<N> x, Float<N> lo, Float<N> hi) { return min(max(x, lo), hi); }
template <int N>
inline Int<N> min(Int<N> a, Int<N> b) { return select(b < a, b, a); }
template <int N>
inline Int<N> max(Int<N> a, Int<N> b) { return select(a < b, b, a); }
template <int N>
inline Int<N> clamp(Int<N> x, Int<N> lo, Int<N> hi) { return min(max(x, lo), hi); }

template <int N>
inline Mask<N> isnan(Float<N> x) { return x != x; }
// std::isfinite: not NaN and not +-Inf.
template <int N>
inline Mask<N> isfinite(Float<N> x) {
  return Mask<N>((x.bits() & 0x7F800000) != 0x7F800000);
}

// std::abs / fabs: the sign bit cleared (also of NaN, as fabs does).
template <int N>
inline Float<N> abs(Float<N> x) { return Float<N>::from_bits(x.bits() & 0x7FFFFFFF); }

// Correctly rounded square root, lane by lane (sqrtps / sqrtss; never rsqrtps).
template <int N>
inline Float<N> sqrt(Float<N> x) {
#if defined(__SSE2__)
  if constexpr (N % 4 == 0) {
    Float<N> r;
    for (int i = 0; i < N; i += 4) {
      __m128 q;
      std::memcpy(&q, reinterpret_cast<const float*>(&x.v) + i, sizeof q);
      q = _mm_sqrt_ps(q);
      std::memcpy(reinterpret_cast<float*>(&r.v) + i, &q, sizeof q);
    }
    return r;
  }
#endif
  Float<N> r;
  for (int i = 0; i < N; ++i) r.v[i] = std::sqrt(x.v[i]);
  return r;
}

// std::floor for every float. For |x| < 2^23 (and not NaN) t = trunc(x) is exact (a 32-bit
// integer), and floor(x) = t - (t > x); both steps are exact in float. The sign of a zero
// result is x's (floor(-0.0) = -0.0; a negative x below 0 floors to -1 or less, so OR-ing
// x's sign bit into the result changes nothing else). Larger magnitudes, Inf and NaN are
// already integral (or NaN) and pass through unchanged, as std::floor returns them.
template <int N>
inline Float<N> floor(Float<N> x) {
  using raw_int = typename Float<N>::raw_int;
  using raw = typename Float<N>::raw;
  const Mask<N> small = abs(x) < Float<N>(8388608.0f);
  const raw xs = select(small, x, Float<N>(0.0f)).v;   // no out-of-range conversion
  Float<N> t(__builtin_convertvector(__builtin_convertvector(xs, raw_int), raw));
  t = t - select(t > x, Float<N>(1.0f), Float<N>(0.0f));
  t = Float<N>::from_bits(t.bits() | (x.bits() & static_cast<std::int32_t>(0x80000000u)));
  // A signalling NaN comes back quiet, as from std::floor (x + x: the compiler may not fold it).
  return select(small, t, select(isnan(x), x + x, x));
}

// static_cast<int>(float) (truncation) on lanes the caller has put in int range; lanes out of
// range give an unspecified value (the caller masks them), never undefined behaviour.
template <int N>
inline Int<N> to_int(Float<N> x) {
  const Mask<N> ok = abs(x) < Float<N>(2147483520.0f);
  return Int<N>(__builtin_convertvector(select(ok, x, Float<N>(0.0f)).v, typename Int<N>::raw));
}
template <int N>
inline Float<N> to_float(Int<N> x) {
  return Float<N>(__builtin_convertvector(x.v, typename Float<N>::raw));
}

// base[y * width + x] lane by lane where `m` is set, `fallback` elsewhere: the gather of a
// texel fetch (the index in size_t, as Texture2D::index computes it).
// Branch-free: a lane outside `m` reads element 0 instead (always valid), then takes `fallback`.
template <int N>
inline Float<N> gather(const float* base, std::size_t width, Int<N> x, Int<N> y, Mask<N> m, float fallback) {
  const Int<N> xs = select(m, x, Int<N>(0)), ys = select(m, y, Int<N>(0));
  Float<N> r;
  for (int i = 0; i < N; ++i) r.v[i] = base[static_cast<std::size_t>(ys.v[i]) * width + static_cast<std::size_t>(xs.v[i])];
  return select(m, r, Float<N>(fallback));
}

// ---- GLM-like vectors of lanes. Operations are glm's, component by component, in glm's
// order (glm::dot of vec3 is (x x' + y y') + z z').

template <int N>
struct Vec2 {
  Float<N> x, y;
  Vec2() = default;
  Vec2(Float<N> a, Float<N> b) : x(a), y(b) {}
  Vec2(const glm::vec2& s) : x(s.x), y(s.y) {}   // NOLINT: broadcast
  glm::vec2 lane(int i) const { return {x[i], y[i]}; }
};

template <int N>
struct Vec3 {
  Float<N> x, y, z;
  Vec3() = default;
  Vec3(Float<N> a, Float<N> b, Float<N> c) : x(a), y(b), z(c) {}
  Vec3(const glm::vec3& s) : x(s.x), y(s.y), z(s.z) {}   // NOLINT: broadcast
  glm::vec3 lane(int i) const { return {x[i], y[i], z[i]}; }
};

template <int N>
struct Vec4 {
  Float<N> x, y, z, w;
  Vec4() = default;
  Vec4(Float<N> a, Float<N> b, Float<N> c, Float<N> d) : x(a), y(b), z(c), w(d) {}
  Vec4(const Vec3<N>& v, Float<N> d) : x(v.x), y(v.y), z(v.z), w(d) {}
  Vec4(const glm::vec4& s) : x(s.x), y(s.y), z(s.z), w(s.w) {}   // NOLINT: broadcast
  glm::vec4 lane(int i) const { return {x[i], y[i], z[i], w[i]}; }
  Vec3<N> xyz() const { return {x, y, z}; }
};

template <int N> inline Vec2<N> operator+(const Vec2<N>& a, const Vec2<N>& b) { return {a.x + b.x, a.y + b.y}; }
template <int N> inline Vec2<N> operator-(const Vec2<N>& a, const Vec2<N>& b) { return {a.x - b.x, a.y - b.y}; }
template <int N> inline Vec2<N> operator*(const Vec2<N>& a, const Vec2<N>& b) { return {a.x * b.x, a.y * b.y}; }
template <int N> inline Vec2<N> operator*(const Vec2<N>& a, Float<N> s) { return {a.x * s, a.y * s}; }

template <int N> inline Vec3<N> operator+(const Vec3<N>& a, const Vec3<N>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <int N> inline Vec3<N> operator-(const Vec3<N>& a, const Vec3<N>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <int N> inline Vec3<N> operator*(const Vec3<N>& a, const Vec3<N>& b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
template <int N> inline Vec3<N> operator*(const Vec3<N>& a, Float<N> s) { return {a.x * s, a.y * s, a.z * s}; }
template <int N> inline Vec3<N> operator*(Float<N> s, const Vec3<N>& a) { return {s * a.x, s * a.y, s * a.z}; }
template <int N> inline Vec3<N> operator/(const Vec3<N>& a, Float<N> s) { return {a.x / s, a.y / s, a.z / s}; }
template <int N> inline Vec3<N> operator-(const Vec3<N>& a) { return {-a.x, -a.y, -a.z}; }

template <int N> inline Float<N> dot(const Vec3<N>& a, const Vec3<N>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <int N> inline Float<N> dot(const Vec2<N>& a, const Vec2<N>& b) { return a.x * b.x + a.y * b.y; }

template <int N> inline Vec3<N> select(Mask<N> m, const Vec3<N>& a, const Vec3<N>& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}
template <int N> inline Vec4<N> select(Mask<N> m, const Vec4<N>& a, const Vec4<N>& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z), select(m, a.w, b.w)};
}
template <int N> inline Vec3<N> clamp(const Vec3<N>& v, Float<N> lo, Float<N> hi) {
  return {clamp(v.x, lo, hi), clamp(v.y, lo, hi), clamp(v.z, lo, hi)};
}
template <int N> inline Vec2<N> clamp(const Vec2<N>& v, Float<N> lo, Float<N> hi) {
  return {clamp(v.x, lo, hi), clamp(v.y, lo, hi)};
}

// The four lanes of a Vec4<4> as four glm::vec4 (a 4x4 transpose; moves bits only).
inline void transpose(const Vec4<4>& v, glm::vec4 out[4]) {
#if defined(__SSE2__)
  __m128 r0, r1, r2, r3;
  std::memcpy(&r0, &v.x.v, 16);
  std::memcpy(&r1, &v.y.v, 16);
  std::memcpy(&r2, &v.z.v, 16);
  std::memcpy(&r3, &v.w.v, 16);
  _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
  std::memcpy(&out[0], &r0, 16);
  std::memcpy(&out[1], &r1, 16);
  std::memcpy(&out[2], &r2, 16);
  std::memcpy(&out[3], &r3, 16);
#else
  for (int i = 0; i < 4; ++i) out[i] = v.lane(i);
#endif
}

// Lane i of a quad-uniform value, broadcast to every lane.
template <int N> inline Float<N> broadcast(Float<N> a, int i) { return Float<N>(a[i]); }
template <int N> inline Vec3<N> broadcast(const Vec3<N>& a, int i) { return Vec3<N>(a.lane(i)); }

}  // namespace penumbra::lanes

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
