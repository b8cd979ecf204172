// Weld, degenerate removal, adjacency; and the per-object summary of `penumbra info`.
#include "scene/prepare.h"

#include <stdexcept>

#include "scene/weld.h"

namespace penumbra::scene {

namespace {

// Exact collinearity: products of floats are exact in double, so a zero cross product here is a
// true zero, not rounding.
bool zero_area(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
  const double ux = double(b.x) - a.x, uy = double(b.y) - a.y, uz = double(b.z) - a.z;
  const double vx = double(c.x) - a.x, vy = double(c.y) - a.y, vz = double(c.z) - a.z;
  return uy * vz - uz * vy == 0.0 && uz * vx - ux * vz == 0.0 && ux * vy - uy * vx == 0.0;
}

}  // namespace

PreparedMesh prepare_mesh(const Mesh& m) {
  PreparedMesh p;
  Weld w = weld_by_position(m.positions);
  p.positions = std::move(w.positions);
  p.remap = std::move(w.remap);
  p.first = std::move(w.first);
  const std::size_t n = m.indices.size() / 3;
  p.triangles.reserve(n * 3);
  p.source_triangle.reserve(n);
  for (std::size_t t = 0; t < n; ++t) {
    std::uint32_t v[3];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = m.indices[t * 3 + static_cast<std::size_t>(k)];
      if (i >= p.remap.size()) throw std::out_of_range("prepare_mesh: " + m.name + ": index out of range");
      v[k] = p.remap[i];
    }
    if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) { ++p.degenerate_triangles; continue; }
    if (zero_area(p.positions[v[0]], p.positions[v[1]], p.positions[v[2]])) ++p.zero_area_triangles;
    p.triangles.insert(p.triangles.end(), {v[0], v[1], v[2]});
    p.source_triangle.push_back(static_cast<std::uint32_t>(t));
  }
  Adjacency a = build_adjacency(p.triangles);
  p.adjacency = std::move(a.indices);
  p.edges = a.edges;
  return p;
}

std::vector<std::uint32_t> adjacency_in_mesh_vertices(const PreparedMesh& p, const Mesh& m) {
  std::vector<std::uint32_t> out(p.adjacency.size());
  for (std::size_t t = 0; t < p.source_triangle.size(); ++t) {
    const std::size_t src = p.source_triangle[t];
    for (std::size_t e = 0; e < 3; ++e) {
      out[t * 6 + 2 * e] = m.indices[src * 3 + e];
      out[t * 6 + 2 * e + 1] = p.first[p.adjacency[t * 6 + 2 * e + 1]];
    }
    // Keep the boundary marker a marker: it must name the same mesh vertex as the opposite corner.
    for (std::size_t e = 0; e < 3; ++e)
      if (p.adjacency[t * 6 + 2 * e + 1] == p.adjacency[t * 6 + (2 * e + 4) % 6])
        out[t * 6 + 2 * e + 1] = out[t * 6 + (2 * e + 4) % 6];
  }
  return out;
}

MeshInfo describe(const Object& o) {
  MeshInfo info;
  info.name = o.mesh.name;
  info.triangles = o.mesh.triangle_count();
  info.vertices = o.mesh.positions.size();
  info.bounds = bounds_of(o.mesh, o.transform);
  info.casts_shadow = o.casts_shadow;
  const PreparedMesh p = prepare_mesh(o.mesh);
  info.welded_vertices = p.positions.size();
  info.edges = p.edges;
  info.degenerate_triangles = p.degenerate_triangles;
  info.zero_area_triangles = p.zero_area_triangles;
  return info;
}

}  // namespace penumbra::scene
