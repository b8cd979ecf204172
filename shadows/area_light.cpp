// Area-light shapes, their uniform-by-area sample maps, and the stratified sample sets.
#include "shadows/area_light.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

#include "shaders/random.h"

namespace penumbra::shadows {

namespace {

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Unit vector or nullopt when v is zero, tiny or not finite.
std::optional<glm::vec3> unit(glm::vec3 v) {
  if (!finite(v)) return std::nullopt;
  const float l = glm::length(v);
  if (!(l > 1e-20f) || !std::isfinite(l)) return std::nullopt;
  return v / l;
}

std::uint32_t reverse_bits(std::uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}

// Burley 2020, "Practical hash-based Owen scrambling": in bit-reversed order every output bit
// depends only on the input bits that were more significant, which is a nested uniform
// (Owen) scramble; it permutes each dyadic level, so nets stay nets.
std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed) {
  x = reverse_bits(x);
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return reverse_bits(x);
}

// The first two Sobol' dimensions as 32-bit fractions: van der Corput, and the generator
// with direction numbers v_k = v_{k-1} ^ (v_{k-1} >> 1) (Kollig & Keller 2002).
std::uint32_t sobol0(std::uint32_t i) { return reverse_bits(i); }
std::uint32_t sobol1(std::uint32_t i) {
  std::uint32_t r = 0;
  for (std::uint32_t v = 1u << 31; i != 0; i >>= 1, v ^= v >> 1)
    if (i & 1u) r ^= v;
  return r;
}

// 24 high bits of a 32-bit fraction, exactly representable and < 1.
float fraction24(std::uint32_t x) { return static_cast<float>(x >> 8) * (1.0f / 16777216.0f); }

// The float nearest to lo + t (hi - lo) that still lies in [lo, hi) (hi - lo >= 2^-20, so a
// float always exists there).
float in_stratum(double lo, double hi, double t) {
  float f = static_cast<float>(lo + t * (hi - lo));
  while (static_cast<double>(f) >= hi) f = std::nextafter(f, 0.0f);
  while (static_cast<double>(f) < lo) f = std::nextafter(f, 1.0f);
  return f;
}

// cos and sin on [-pi/4, pi/4] by their Taylor polynomials to x^10 and x^9 (truncation below
// 2e-9, under float rounding). Only + and * (and -ffp-contract=off), so the emitter points are
// the same bits with every C library, unlike std::cos / std::sin (whose last bit may differ
// between libm versions).
float cos_quarter(float x) {
  const float x2 = x * x;
  return 1.0f + x2 * (-1.0f / 2.0f + x2 * (1.0f / 24.0f + x2 * (-1.0f / 720.0f + x2 * (1.0f / 40320.0f + x2 * (-1.0f / 3628800.0f)))));
}
float sin_quarter(float x) {
  const float x2 = x * x;
  return x * (1.0f + x2 * (-1.0f / 6.0f + x2 * (1.0f / 120.0f + x2 * (-1.0f / 5040.0f + x2 * (1.0f / 362880.0f)))));
}

}  // namespace

glm::vec3 AreaLight::bitangent() const { return glm::cross(tangent, normal); }

float AreaLight::area() const {
  return shape == LightShape::Sphere ? 3.14159265358979f * radius * radius : size.x * size.y;
}

void orthonormal_basis(const glm::vec3& n, glm::vec3& b1, glm::vec3& b2) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float b = n.x * n.y * a;
  b1 = glm::vec3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
  b2 = glm::vec3(b, sign + n.y * n.y * a, -n.y);
}

AreaLight area_light_from(const scene::Light& light, LightShape shape, float radius, glm::vec2 rect_size,
                          std::optional<glm::vec3> aim) {
  if (!(radius >= 0.0f) || !std::isfinite(radius))
    throw std::invalid_argument("area light radius must be finite and >= 0, got " + std::to_string(radius));
  if (!(rect_size.x >= 0.0f) || !(rect_size.y >= 0.0f) || !std::isfinite(rect_size.x) || !std::isfinite(rect_size.y))
    throw std::invalid_argument("area light size must be finite and >= 0, got " + std::to_string(rect_size.x) + " x " +
                                std::to_string(rect_size.y));
  if (!finite(light.position)) throw std::invalid_argument("area light position must be finite");
  AreaLight a;
  a.shape = shape;
  a.centre = light.position;
  a.radius = radius;
  a.size = rect_size;
  std::optional<glm::vec3> n;
  if (aim) n = unit(*aim - light.position);
  if (!n) n = unit(light.direction);
  a.normal = n.value_or(glm::vec3(0.0f, -1.0f, 0.0f));
  std::optional<glm::vec3> t;
  if (finite(light.right)) t = unit(light.right - glm::dot(light.right, a.normal) * a.normal);
  if (!t || std::fabs(glm::dot(*t, a.normal)) > 1e-3f) {
    glm::vec3 b1, b2;
    orthonormal_basis(a.normal, b1, b2);
    t = b1;
  }
  a.tangent = *t;
  return a;
}

AreaLight area_light_from(const scene::Light& light, std::optional<glm::vec3> aim) {
  return area_light_from(light, light.shape, light.radius, light.size, aim);
}

glm::vec2 concentric_disk(glm::vec2 u) {
  const float a = 2.0f * u.x - 1.0f, b = 2.0f * u.y - 1.0f;
  if (a == 0.0f && b == 0.0f) return glm::vec2(0.0f);
  constexpr float kQuarterPi = 0.785398163397448f;
  // phi = pi/4 (b/a) in the left and right quarters, pi/2 - pi/4 (a/b) in the others; both
  // cases need cos and sin of x in [-pi/4, pi/4] only.
  const bool horizontal = std::fabs(a) > std::fabs(b);
  const float r = horizontal ? a : b;
  const float x = kQuarterPi * (horizontal ? b / a : a / b);
  const float c = cos_quarter(x), s = sin_quarter(x);
  return horizontal ? glm::vec2(r * c, r * s) : glm::vec2(r * s, r * c);
}

EmitterFrame emitter_frame(const AreaLight& light, const glm::vec3& p) {
  EmitterFrame f;
  f.centre = light.centre;
  if (light.shape == LightShape::Rect) {
    f.disk = false;
    f.a = light.size.x * light.tangent;
    f.b = light.size.y * light.bitangent();
    return f;
  }
  const glm::vec3 w = unit(p - light.centre).value_or(glm::vec3(0.0f, 0.0f, 1.0f));
  glm::vec3 b1, b2;
  orthonormal_basis(w, b1, b2);
  f.a = light.radius * b1;
  f.b = light.radius * b2;
  return f;
}

glm::vec3 EmitterFrame::point(glm::vec2 u) const {
  if (!disk) return centre + (u.x - 0.5f) * a + (u.y - 0.5f) * b;
  const glm::vec2 d = concentric_disk(u);
  return centre + d.x * a + d.y * b;
}

glm::vec3 sample_point(const AreaLight& light, const glm::vec3& p, glm::vec2 u) { return emitter_frame(light, p).point(u); }

std::vector<glm::vec2> stratified_samples(int n, std::uint32_t seed) {
  if (n < 0 || n > kMaxSamples)
    throw std::invalid_argument("sample count must be in 0.." + std::to_string(kMaxSamples) + ", got " +
                                std::to_string(n));
  std::vector<glm::vec2> out(static_cast<std::size_t>(n));
  int m = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
  if (m * m == n) {
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k) {
        const auto i = static_cast<std::uint32_t>(j * m + k);
        const double tx = shaders::random01(seed, i, 0), ty = shaders::random01(seed, i, 1);
        out[i] = glm::vec2(in_stratum(static_cast<double>(k) / m, static_cast<double>(k + 1) / m, tx),
                           in_stratum(static_cast<double>(j) / m, static_cast<double>(j + 1) / m, ty));
      }
    return out;
  }
  const std::uint32_t s0 = shaders::hash_combine(shaders::hash32(seed), 0x50b01u);
  const std::uint32_t s1 = shaders::hash_combine(shaders::hash32(seed), 0x50b02u);
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::uint32_t>(i);
    out[static_cast<std::size_t>(i)] =
        glm::vec2(fraction24(owen_scramble(sobol0(ui), s0)), fraction24(owen_scramble(sobol1(ui), s1)));
  }
  return out;
}

glm::vec2 cranley_patterson_offset(std::uint32_t seed, std::uint32_t x, std::uint32_t y) {
  const std::uint32_t s = shaders::hash_combine(seed, 0xc9a7u);
  return glm::vec2(shaders::random01(s, x, y, 0), shaders::random01(s, x, y, 1));
}

glm::vec2 cranley_patterson(glm::vec2 u, glm::vec2 offset) {
  glm::vec2 r = u + offset;  // < 2 - 2^-23, so the subtraction below lands in [0, 1)
  if (r.x >= 1.0f) r.x -= 1.0f;
  if (r.y >= 1.0f) r.y -= 1.0f;
  return r;
}

}  // namespace penumbra::shadows
