// Mesh preparation for silhouette-based shadow algorithms: weld by position, drop degenerate
// triangles, build 6-index adjacency, classify edges (report 4.3). Also the per-mesh facts that
// `penumbra info` prints.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "scene/adjacency.h"
#include "scene/mesh.h"
#include "scene/scene.h"

namespace penumbra::scene {

struct PreparedMesh {
  std::vector<glm::vec3> positions;           // welded vertex buffer (positions only)
  std::vector<std::uint32_t> remap;           // mesh vertex -> welded vertex
  std::vector<std::uint32_t> first;           // welded vertex -> first mesh vertex there
  std::vector<std::uint32_t> triangles;       // welded, 3 per kept triangle, in mesh order
  std::vector<std::uint32_t> source_triangle; // kept triangle -> triangle number in the mesh
  std::vector<std::uint32_t> adjacency;       // 6 per kept triangle, into `positions`
  EdgeStats edges;
  // Triangles with two equal welded corners: no area and no edge to share; removed.
  std::size_t degenerate_triangles = 0;
  // Kept triangles with three distinct corners but exactly zero area (collinear corners). They
  // stay, since they often fill T-junctions of otherwise closed meshes; their geometric normal is
  // zero, so a facing test must decide what zero means (treat as not light-facing).
  std::size_t zero_area_triangles = 0;

  std::size_t triangle_count() const { return triangles.size() / 3; }
};

// Welds, removes degenerate triangles, and builds adjacency over the welded mesh.
PreparedMesh prepare_mesh(const Mesh& m);

// The adjacency buffer re-expressed in the mesh's own vertex buffer, so one vertex buffer feeds
// both the lit pass and a TrianglesAdjacency pass: the triangle's own corners keep the mesh's
// indices, adjacent vertices map to the first mesh vertex at that position. (Positions agree
// exactly, which is all a silhouette test reads.)
std::vector<std::uint32_t> adjacency_in_mesh_vertices(const PreparedMesh& p, const Mesh& m);

// What `penumbra info` reports for one scene object.
struct MeshInfo {
  std::string name;
  std::size_t triangles = 0;          // as drawn (mesh index count / 3)
  std::size_t vertices = 0;           // mesh vertices, before welding
  std::size_t welded_vertices = 0;
  Bounds bounds;                      // world space (object transform applied)
  EdgeStats edges;
  std::size_t degenerate_triangles = 0;
  std::size_t zero_area_triangles = 0;
  bool casts_shadow = true;
  bool closed() const { return edges.closed(); }
};

MeshInfo describe(const Object& o);

}  // namespace penumbra::scene
