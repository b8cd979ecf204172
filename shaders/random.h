// Counter-based random numbers for shaders (design contract 1): a value is a pure function
// of (seed, pixel, sample index), so any thread order gives the same image.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include <glm/vec2.hpp>

namespace penumbra::shaders {

// A 32-bit integer hash with full avalanche (the "lowbias32" finalizer, C. Wellons 2018).
constexpr std::uint32_t hash32(std::uint32_t x) {
  x ^= x >> 16; x *= 0x7feb352du;
  x ^= x >> 15; x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

constexpr std::uint32_t hash_combine(std::uint32_t seed, std::uint32_t v) { return hash32(seed ^ (v + 0x9e3779b9u + (seed << 6) + (seed >> 2))); }

// Uniform float in [0, 1) from (seed, a, b, c): 24 random bits, exact in float.
constexpr float random01(std::uint32_t seed, std::uint32_t a, std::uint32_t b = 0, std::uint32_t c = 0) {
  const std::uint32_t h = hash_combine(hash_combine(hash_combine(hash32(seed), a), b), c);
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

// A deterministic Poisson-disk set of N points in the unit disk (best-candidate sampling,
// Mitchell 1991, with the hash above), computed once per N.
template <int N>
const std::array<glm::vec2, N>& poisson_disk() {
  static const std::array<glm::vec2, N> pts = [] {
    std::array<glm::vec2, N> p{};
    for (int i = 0; i < N; ++i) {
      glm::vec2 best(0.0f);
      float best_d = -1.0f;
      const int candidates = 8 * (i + 1);
      for (int c = 0; c < candidates; ++c) {
        // Uniform in the disk: r = sqrt(u), theta = 2 pi v.
        const float u = random01(0x5eedu, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(c), 0);
        const float v = random01(0x5eedu, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(c), 1);
        const float r = std::sqrt(u), t = 6.2831853f * v;
        const glm::vec2 q(r * std::cos(t), r * std::sin(t));
        float d = 1e30f;
        for (int k = 0; k < i; ++k) {
          const glm::vec2 e = q - p[static_cast<std::size_t>(k)];
          d = std::min(d, e.x * e.x + e.y * e.y);
        }
        if (d > best_d) { best_d = d; best = q; }
      }
      p[static_cast<std::size_t>(i)] = best;
    }
    return p;
  }();
  return pts;
}

}  // namespace penumbra::shaders
