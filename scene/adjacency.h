// Triangle adjacency in the 6-index layout of Topology::TrianglesAdjacency (report 4.3, GL 4.6
// §10.1.13), with the edge classification and the boundary policy silhouette algorithms rely on.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace penumbra::scene {

// Layout. Triangle (v0, v1, v2) with v3 the far vertex of the neighbour across edge v0-v1, v4
// across v1-v2 and v5 across v2-v0 is stored as (v0, v3, v1, v4, v2, v5). Seen from the geometry
// stage the neighbour across edge i is the triangle (a[2i], a[2i+1], a[2i+2 mod 6]) in its own
// counter-clockwise order, so its facing is computed exactly like the triangle's own.
//
// Pairing policy. Only half-edges of opposite direction pair up: a->b of one triangle with b->a
// of another, so a neighbour's winding always agrees with the triangle's and the facing test on
// (a[2i], a[2i+1], a[2i+2]) is the neighbour's true facing. On an edge used by more than two
// triangles (non-manifold), the a->b half-edges and the b->a half-edges are each taken in
// increasing (triangle, edge) order and the k-th of one list pairs with the k-th of the other.
// Pairing is mutual: if A's neighbour across an edge is B, then B's neighbour across it is A.
//
// Boundary policy. A half-edge left without partner (a boundary edge, the surplus of a
// non-manifold edge, or both triangles of an edge with disagreeing windings) gets the triangle's
// own opposite vertex as its "adjacent" vertex: slot 2i+1 holds the vertex of slot 2i+4 mod 6.
// The neighbour triangle is then the triangle itself, flipped: it always faces the other way.
// Consequences a shadow-volume geometry stage can rely on:
//  - A light-facing triangle sees every unpaired edge as a silhouette edge, so the extrusion of
//    the light-facing triangles of an open mesh is closed: each edge of that set's border gets
//    exactly one side quad, emitted by the light-facing triangle (report 2.3 / 4.3 convention of
//    emitting side quads from light-facing triangles only).
//  - No sentinel index: every index stays a valid vertex, so the pipeline's vertex fetch and
//    clipping need no special case. is_open_edge() detects the marker where a technique wants to.
//  - The light-facing part alone misses the shadow of an open surface turned away from the
//    light; shadows::prepare therefore appends each triangle of an open caster reversed (with
//    reversed neighbours, the marker included), and the two sheets meet at the open edges
//    (DrawableObject::two_sided in shadows/frame.h).
// Degenerate triangles (two equal indices) should be removed first (prepare_mesh does); if one is
// given, its collapsed edge is left unpaired and it pairs on its other edges like any triangle.
struct EdgeStats {
  std::size_t edges = 0;              // distinct undirected edges
  std::size_t manifold_edges = 0;     // exactly two triangles, opposite directions
  std::size_t boundary_edges = 0;     // exactly one triangle
  std::size_t nonmanifold_edges = 0;  // more than two triangles
  std::size_t misoriented_edges = 0;  // two triangles that traverse the edge in the same direction
  std::size_t open_slots = 0;         // adjacency slots holding the boundary marker

  // A closed, consistently oriented 2-manifold (every edge has exactly two triangles of
  // opposite direction): what shadow volumes without boundary handling need.
  bool closed() const { return edges > 0 && manifold_edges == edges; }
};

struct Adjacency {
  std::vector<std::uint32_t> indices;  // 6 per triangle
  EdgeStats edges;
};

// Builds adjacency for `triangles` (3 indices per triangle). O(n) in the triangle count
// (a counting sort of the half-edges by vertex; O(n log n) at worst);
// deterministic (no hash-order dependence).
Adjacency build_adjacency(std::span<const std::uint32_t> triangles);

// The undirected edges of a triangle list and the triangles that use each, for silhouette
// extraction from an edge list (report 2.3, the CPU path: "find the silhouette edges, extrude
// them"). Built independently of build_adjacency (a sort of the undirected edges, no pairing),
// so a volume built from it cross-checks the geometry shader's construction from adjacency.
// Edge k joins ends[2k] < ends[2k+1]; its uses are uses[first_use[k] .. first_use[k+1]), each
// 2 * triangle + 1 if the triangle runs the edge from the larger end to the smaller, else
// 2 * triangle. Edges come in increasing (ends) order, uses in increasing triangle order.
// A degenerate triangle's collapsed edge is no edge.
struct EdgeList {
  std::vector<std::uint32_t> ends;
  std::vector<std::uint32_t> first_use{0};
  std::vector<std::uint32_t> uses;
  std::size_t size() const { return ends.size() / 2; }
};
EdgeList build_edge_list(std::span<const std::uint32_t> triangles);

// True when edge `e` (0: v0-v1, 1: v1-v2, 2: v2-v0) of the 6-index primitive `a` carries the
// boundary marker. Note that a genuine neighbour with the same far vertex as the triangle's own
// opposite vertex (a double-sided pair sharing its three vertices) reads as open too: it is the
// same flipped triangle, so the geometry stage's facing test gives the same answer either way.
inline bool is_open_edge(std::span<const std::uint32_t, 6> a, int e) {
  return a[static_cast<std::size_t>(2 * e + 1)] == a[static_cast<std::size_t>((2 * e + 4) % 6)];
}

}  // namespace penumbra::scene
