// Procedural mesh generators.
#include "scene/procedural.h"

#include <cmath>
#include <numeric>
#include <numbers>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

namespace penumbra::scene {

namespace {
void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}
}  // namespace

Mesh make_plane(float size, int cells) {
  check(cells >= 1 && cells <= 4096, "plane: cells must be in 1..4096, got " + std::to_string(cells));
  Mesh m;
  m.name = "plane";
  const int n = cells + 1;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float x = (static_cast<float>(i) / static_cast<float>(cells) - 0.5f) * size;
      const float z = (static_cast<float>(j) / static_cast<float>(cells) - 0.5f) * size;
      m.positions.emplace_back(x, 0.0f, z);
      m.normals.emplace_back(0.0f, 1.0f, 0.0f);
    }
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      const auto a = static_cast<std::uint32_t>(j * n + i), b = a + 1, c = a + static_cast<std::uint32_t>(n), d = c + 1;
      // Counter-clockwise seen from +y: (a, c, b), (b, c, d) with z growing toward the viewer.
      m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
    }
  return m;
}

Mesh make_box(glm::vec3 h) {
  Mesh m;
  m.name = "box";
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 s((i & 1) ? 1.0f : -1.0f, (i & 2) ? 1.0f : -1.0f, (i & 4) ? 1.0f : -1.0f);
    m.positions.push_back(s * h);
    m.normals.push_back(glm::normalize(s));
  }
  // Faces counter-clockwise seen from outside.
  m.indices = {0, 4, 6, 0, 6, 2,   // -x
               1, 3, 7, 1, 7, 5,   // +x
               0, 1, 5, 0, 5, 4,   // -y
               2, 6, 7, 2, 7, 3,   // +y
               0, 2, 3, 0, 3, 1,   // -z
               4, 5, 7, 4, 7, 6};  // +z
  return m;
}

Mesh make_box_faceted(glm::vec3 h) {
  const Mesh box = make_box(h);
  Mesh m;
  m.name = "box";
  for (std::size_t f = 0; f < 6; ++f) {
    const std::uint32_t* t = &box.indices[f * 6];
    const glm::vec3 a = box.positions[t[0]], b = box.positions[t[1]], c = box.positions[t[2]];
    const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    const std::uint32_t corners[4] = {t[0], t[1], t[2], t[5]};
    for (std::uint32_t k : corners) { m.positions.push_back(box.positions[k]); m.normals.push_back(n); }
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return m;
}

Mesh make_sphere(float radius, int segments, int rings) {
  check(segments >= 3 && rings >= 2 && segments <= 8192 && rings <= 8192,
        "sphere: needs segments >= 3 and rings >= 2, got " + std::to_string(segments) + "x" + std::to_string(rings));
  Mesh m;
  m.name = "sphere";
  const float pi = std::numbers::pi_v<float>;
  m.positions.emplace_back(0.0f, radius, 0.0f);
  m.normals.emplace_back(0.0f, 1.0f, 0.0f);
  for (int r = 1; r < rings; ++r) {
    const float theta = pi * static_cast<float>(r) / static_cast<float>(rings);
    for (int s = 0; s < segments; ++s) {
      const float phi = 2.0f * pi * static_cast<float>(s) / static_cast<float>(segments);
      const glm::vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi));
      m.positions.push_back(n * radius);
      m.normals.push_back(n);
    }
  }
  m.positions.emplace_back(0.0f, -radius, 0.0f);
  m.normals.emplace_back(0.0f, -1.0f, 0.0f);
  const auto S = static_cast<std::uint32_t>(segments);
  const auto south = static_cast<std::uint32_t>(m.positions.size() - 1);
  auto ring = [&](int r, std::uint32_t s) { return 1 + static_cast<std::uint32_t>(r - 1) * S + s % S; };
  for (std::uint32_t s = 0; s < S; ++s) m.indices.insert(m.indices.end(), {0, ring(1, s), ring(1, s + 1)});
  for (int r = 1; r + 1 < rings; ++r)
    for (std::uint32_t s = 0; s < S; ++s) {
      const std::uint32_t a = ring(r, s), b = ring(r, s + 1), c = ring(r + 1, s), d = ring(r + 1, s + 1);
      m.indices.insert(m.indices.end(), {a, c, d, a, d, b});
    }
  for (std::uint32_t s = 0; s < S; ++s) m.indices.insert(m.indices.end(), {south, ring(rings - 1, s + 1), ring(rings - 1, s)});
  return m;
}

Mesh make_torus(float R, float r, int major_segments, int minor_segments) {
  check(major_segments >= 3 && minor_segments >= 3 && major_segments <= 8192 && minor_segments <= 8192,
        "torus: needs at least 3x3 segments, got " + std::to_string(major_segments) + "x" + std::to_string(minor_segments));
  Mesh m;
  m.name = "torus";
  const float pi = std::numbers::pi_v<float>;
  for (int i = 0; i < major_segments; ++i) {
    const float u = 2.0f * pi * static_cast<float>(i) / static_cast<float>(major_segments);
    const glm::vec3 c(std::cos(u), 0.0f, -std::sin(u));
    for (int j = 0; j < minor_segments; ++j) {
      const float v = 2.0f * pi * static_cast<float>(j) / static_cast<float>(minor_segments);
      const glm::vec3 n = c * std::cos(v) + glm::vec3(0.0f, std::sin(v), 0.0f);
      m.positions.push_back(c * R + n * r);
      m.normals.push_back(n);
    }
  }
  const auto M = static_cast<std::uint32_t>(major_segments), N = static_cast<std::uint32_t>(minor_segments);
  for (std::uint32_t i = 0; i < M; ++i)
    for (std::uint32_t j = 0; j < N; ++j) {
      const std::uint32_t a = i * N + j, b = i * N + (j + 1) % N, c = ((i + 1) % M) * N + j, d = ((i + 1) % M) * N + (j + 1) % N;
      m.indices.insert(m.indices.end(), {a, c, d, a, d, b});
    }
  return m;
}

Mesh make_torus_knot(float radius, float tube, int p, int q, int tubular_segments, int radial_segments) {
  check(tubular_segments >= 3 && radial_segments >= 3 && tubular_segments <= 1 << 16 && radial_segments <= 8192,
        "torus knot: needs at least 3x3 segments, got " + std::to_string(tubular_segments) + "x" +
            std::to_string(radial_segments));
  check(p >= 1 && q >= 1 && std::gcd(p, q) == 1, "torus knot: p and q must be coprime and positive");
  Mesh m;
  m.name = "torus_knot";
  const double pi = std::numbers::pi;
  const double P = p, Q = q, Rd = radius;
  auto curve = [&](double u) {
    const double cs = std::cos(Q / P * u);
    return glm::dvec3(Rd * (2.0 + cs) * 0.5 * std::cos(u), Rd * (2.0 + cs) * 0.5 * std::sin(u),
                      Rd * std::sin(Q / P * u) * 0.5);
  };
  for (int i = 0; i < tubular_segments; ++i) {
    const double u = 2.0 * pi * P * static_cast<double>(i) / static_cast<double>(tubular_segments);
    // A frame from the curve alone (tangent, and the position vector as a reference "normal"), so
    // ring i = tubular_segments would equal ring 0 and the seam closes without a twist.
    const glm::dvec3 c = curve(u);
    const glm::dvec3 t = glm::normalize(curve(u + 1e-4) - curve(u - 1e-4));
    const glm::dvec3 b = glm::normalize(glm::cross(t, c));
    const glm::dvec3 n = glm::cross(b, t);
    for (int j = 0; j < radial_segments; ++j) {
      const double v = 2.0 * pi * static_cast<double>(j) / static_cast<double>(radial_segments);
      const glm::dvec3 dir = n * std::cos(v) + b * std::sin(v);
      m.positions.emplace_back(c + dir * static_cast<double>(tube));
      m.normals.emplace_back(dir);
    }
  }
  const auto M = static_cast<std::uint32_t>(tubular_segments), N = static_cast<std::uint32_t>(radial_segments);
  for (std::uint32_t i = 0; i < M; ++i)
    for (std::uint32_t j = 0; j < N; ++j) {
      const std::uint32_t a = i * N + j, b = i * N + (j + 1) % N, c = ((i + 1) % M) * N + j, d = ((i + 1) % M) * N + (j + 1) % N;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  return m;
}

Mesh make_fence(int pickets, int rails, float width, float height, float bar) {
  check(pickets >= 1 && rails >= 0 && pickets <= 100000 && rails <= 100000,
        "fence: needs 1..100000 pickets and 0..100000 rails, got " + std::to_string(pickets) + " and " +
            std::to_string(rails));
  check(width > 0.0f && height > 0.0f && bar > 0.0f, "fence: width, height and bar must be positive");
  Mesh m;
  m.name = "fence";
  auto add_box = [&m](glm::vec3 centre, glm::vec3 half) {
    const Mesh b = make_box(half);
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    for (std::size_t i = 0; i < b.positions.size(); ++i) {
      m.positions.push_back(centre + b.positions[i]);
      m.normals.push_back(b.normals[i]);
    }
    for (std::uint32_t i : b.indices) m.indices.push_back(base + i);
  };
  for (int i = 0; i < pickets; ++i) {
    const float x = pickets == 1 ? 0.0f : (static_cast<float>(i) / static_cast<float>(pickets - 1) - 0.5f) * width;
    add_box({x, 0.5f * height, 0.0f}, {0.5f * bar, 0.5f * height, 0.5f * bar});
  }
  for (int k = 0; k < rails; ++k) {
    const float y = (static_cast<float>(k) + 0.5f) / static_cast<float>(rails) * height;
    add_box({0.0f, y, 0.0f}, {0.5f * width + bar, 0.5f * bar, 0.3f * bar});
  }
  return m;
}

}  // namespace penumbra::scene
