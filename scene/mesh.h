// Triangle meshes as the scene layer hands them to techniques: positions, normals, indices.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace penumbra::scene {

struct Mesh {
  std::string name;
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;       // one per position
  std::vector<std::uint32_t> indices;   // triangles, counter-clockwise seen from outside

  std::size_t triangle_count() const { return indices.size() / 3; }
};

struct Bounds {
  glm::vec3 min{0.0f}, max{0.0f};
  glm::vec3 centre() const { return (min + max) * 0.5f; }
  glm::vec3 extent() const { return max - min; }
};

Bounds bounds_of(const Mesh& m);
Bounds bounds_of(const Mesh& m, const glm::mat4& transform);

// Area-weighted vertex normals from the triangles (for meshes that come without normals).
void compute_normals(Mesh& m);

}  // namespace penumbra::scene
