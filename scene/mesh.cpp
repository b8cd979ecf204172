// Mesh bounds and normal generation.
#include "scene/mesh.h"

#include <algorithm>
#include <limits>

#include <glm/geometric.hpp>
#include <glm/vec4.hpp>

namespace penumbra::scene {

Bounds bounds_of(const Mesh& m) { return bounds_of(m, glm::mat4(1.0f)); }

Bounds bounds_of(const Mesh& m, const glm::mat4& t) {
  Bounds b;
  if (m.positions.empty()) return b;
  b.min = glm::vec3(std::numeric_limits<float>::max());
  b.max = glm::vec3(-std::numeric_limits<float>::max());
  for (const auto& p : m.positions) {
    const glm::vec3 q = glm::vec3(t * glm::vec4(p, 1.0f));
    b.min = glm::min(b.min, q);
    b.max = glm::max(b.max, q);
  }
  return b;
}

void compute_normals(Mesh& m) {
  m.normals.assign(m.positions.size(), glm::vec3(0.0f));
  for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3) {
    const glm::vec3 a = m.positions[m.indices[i]], b = m.positions[m.indices[i + 1]], c = m.positions[m.indices[i + 2]];
    const glm::vec3 n = glm::cross(b - a, c - a);  // length = 2 * area: area weighting
    for (int k = 0; k < 3; ++k) m.normals[m.indices[i + k]] += n;
  }
  for (auto& n : m.normals) {
    const float l = glm::length(n);
    n = l > 0.0f ? n / l : glm::vec3(0.0f, 1.0f, 0.0f);
  }
}

}  // namespace penumbra::scene
