// Triangle adjacency in the 6-index layout (scene/adjacency.h, report 4.3; GL 4.6 §10.1.13
// vertex order): known meshes checked slot by slot, the pairing and boundary policies, and the
// property the policy exists for: shadow volumes built from it are closed, even on open meshes.
#include <gtest/gtest.h>

#include <map>
#include <tuple>

#include <glm/geometric.hpp>

#include "scene/adjacency.h"
#include "scene/bunny.h"
#include "scene/prepare.h"
#include "scene/procedural.h"

using namespace penumbra::scene;
using Idx = std::vector<std::uint32_t>;

namespace {

// Reference neighbours of a consistently oriented 2-manifold: the unique triangle holding the
// reverse directed edge, and its far vertex. Built independently of build_adjacency.
Idx reference_adjacency(const Idx& tri) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> far;  // directed edge -> far vertex
  for (std::size_t t = 0; t < tri.size(); t += 3)
    for (std::size_t e = 0; e < 3; ++e) {
      const auto key = std::make_pair(tri[t + e], tri[t + (e + 1) % 3]);
      EXPECT_EQ(far.count(key), 0u) << "directed edge used twice";
      far[key] = tri[t + (e + 2) % 3];
    }
  Idx out;
  for (std::size_t t = 0; t < tri.size(); t += 3)
    for (std::size_t e = 0; e < 3; ++e) {
      out.push_back(tri[t + e]);
      const auto it = far.find({tri[t + (e + 1) % 3], tri[t + e]});
      out.push_back(it == far.end() ? tri[t + (e + 2) % 3] : it->second);
    }
  return out;
}

void expect_matches_reference(const Mesh& m) {
  const PreparedMesh p = prepare_mesh(m);
  EXPECT_EQ(p.degenerate_triangles, 0u);
  EXPECT_EQ(p.adjacency, reference_adjacency(p.triangles));
  EXPECT_TRUE(p.edges.closed());
  EXPECT_EQ(p.edges.open_slots, 0u);
  EXPECT_EQ(p.edges.edges * 2, p.triangles.size());  // E = 3F/2 on a closed mesh
}

// Light-facing: the triangle's geometric normal points toward the light.
bool faces(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 light) {
  return glm::dot(glm::cross(b - a, c - a), light - a) > 0.0f;
}

// The shadow volume's closure condition. Caps are the light-facing triangles; a geometry stage
// emits a side quad on edge (a[2i], a[2i+2]) of a light-facing triangle whose neighbour
// (a[2i], a[2i+1], a[2i+2]) is not light-facing. The volume is closed when, on every undirected
// edge, the sides' net direction count equals the net count of the caps' edges (the chain
// boundary of the front cap), so the sides exactly seal the caps.
bool volume_closed(const std::vector<glm::vec3>& pos, const Idx& tri, const Idx& adj, glm::vec3 light) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> cap, sides;
  auto add = [](auto& m, std::uint32_t a, std::uint32_t b) {
    if (a < b) ++m[{a, b}];
    else --m[{b, a}];
  };
  for (std::size_t t = 0; t < tri.size() / 3; ++t) {
    const std::uint32_t* v = &tri[t * 3];
    if (!faces(pos[v[0]], pos[v[1]], pos[v[2]], light)) continue;
    const std::uint32_t* a = &adj[t * 6];
    for (int e = 0; e < 3; ++e) {
      add(cap, v[e], v[(e + 1) % 3]);
      const std::uint32_t p = a[2 * e], q = a[2 * e + 1], r = a[(2 * e + 2) % 6];
      if (!faces(pos[p], pos[q], pos[r], light)) add(sides, p, r);
    }
  }
  bool ok = true;
  for (auto& [k, n] : cap) ok = ok && (n == 0 || sides[k] == n);
  for (auto& [k, n] : sides) ok = ok && (n == 0 || cap[k] == n);
  return ok;
}

void expect_volume_closed(const std::vector<glm::vec3>& pos, const Idx& tri, const Idx& adj, glm::vec3 light) {
  EXPECT_TRUE(volume_closed(pos, tri, adj, light)) << "light " << light.x << ", " << light.y << ", " << light.z;
}

const std::vector<glm::vec3> kLights = {{0.3f, 5.0f, 0.2f},  {4.0f, 1.0f, -3.0f}, {-2.0f, -6.0f, 1.0f},
                                        {0.1f, 0.2f, 0.05f}, {7.0f, 0.1f, 0.0f},  {0.0f, 0.0f, -9.0f}};

}  // namespace

TEST(Adjacency, ClosedCubeFindsAll36Neighbours) {
  const Mesh cube = make_box(glm::vec3(1.0f));
  const Adjacency a = build_adjacency(cube.indices);
  ASSERT_EQ(a.indices.size(), 72u);
  EXPECT_EQ(a.indices, reference_adjacency(cube.indices));
  EXPECT_EQ(a.edges.edges, 18u);
  EXPECT_EQ(a.edges.manifold_edges, 18u);
  EXPECT_EQ(a.edges.open_slots, 0u);
  EXPECT_TRUE(a.edges.closed());
  // Every one of the 36 neighbour slots holds a real neighbour, never the boundary marker.
  for (std::size_t t = 0; t < 12; ++t)
    for (int e = 0; e < 3; ++e)
      EXPECT_FALSE(is_open_edge(std::span<const std::uint32_t, 6>(&a.indices[t * 6], 6), e)) << t << " " << e;
}

TEST(Adjacency, CubeSlotsByHand) {
  // -x face of make_box: (0, 4, 6), (0, 6, 2). Triangle (0, 4, 6): across 0-4 lies the -y face's
  // (0, 5, 4), far vertex 5; across 4-6 the +z face's (4, 7, 6), far vertex 7; across 6-0 its
  // partner (0, 6, 2), far vertex 2.
  const Adjacency a = build_adjacency(make_box(glm::vec3(1.0f)).indices);
  EXPECT_EQ(Idx(a.indices.begin(), a.indices.begin() + 6), (Idx{0, 5, 4, 7, 6, 2}));
}

TEST(Adjacency, OpenQuadHasFourBoundaryEdges) {
  const Idx quad = {0, 1, 2, 0, 2, 3};
  const Adjacency a = build_adjacency(quad);
  // Boundary slots hold the triangle's own opposite vertex; the diagonal pairs the two.
  EXPECT_EQ(a.indices, (Idx{0, 2, 1, 0, 2, 3,  /**/ 0, 1, 2, 0, 3, 2}));
  EXPECT_EQ(a.edges.edges, 5u);
  EXPECT_EQ(a.edges.boundary_edges, 4u);
  EXPECT_EQ(a.edges.manifold_edges, 1u);
  EXPECT_EQ(a.edges.open_slots, 4u);
  EXPECT_FALSE(a.edges.closed());
  const std::span<const std::uint32_t, 6> t0(&a.indices[0], 6);
  EXPECT_TRUE(is_open_edge(t0, 0));
  EXPECT_TRUE(is_open_edge(t0, 1));
  EXPECT_FALSE(is_open_edge(t0, 2));
}

TEST(Adjacency, SingleTriangleIsAllBoundary) {
  const Adjacency a = build_adjacency(Idx{0, 1, 2});
  EXPECT_EQ(a.indices, (Idx{0, 2, 1, 0, 2, 1}));
  EXPECT_EQ(a.edges.boundary_edges, 3u);
  EXPECT_EQ(a.edges.open_slots, 3u);
}

TEST(Adjacency, NonManifoldEdgePairsFirstOppositeHalfEdges) {
  // Three triangles on edge 0-1: A = (0,1,2) and C = (0,1,4) run 0->1, B = (1,0,3) runs 1->0.
  // Policy: the first 0->1 (A) pairs with the first 1->0 (B); C is left open.
  const Idx tri = {0, 1, 2, /**/ 1, 0, 3, /**/ 0, 1, 4};
  const Adjacency a = build_adjacency(tri);
  EXPECT_EQ(a.indices, (Idx{0, 3, 1, 0, 2, 1,  /**/ 1, 2, 0, 1, 3, 0,  /**/ 0, 4, 1, 0, 4, 1}));
  EXPECT_EQ(a.edges.edges, 7u);
  EXPECT_EQ(a.edges.nonmanifold_edges, 1u);
  EXPECT_EQ(a.edges.boundary_edges, 6u);
  EXPECT_EQ(a.edges.open_slots, 7u);
}

TEST(Adjacency, NonManifoldPairingFollowsTriangleOrder) {
  // Four triangles on edge 0-1, directions +, -, +, -: pairs are (first +, first -) and
  // (second +, second -), i.e. triangles 0-1 and 2-3.
  const Idx tri = {0, 1, 2, /**/ 1, 0, 3, /**/ 0, 1, 4, /**/ 1, 0, 5};
  const Adjacency a = build_adjacency(tri);
  EXPECT_EQ(a.indices[0 * 6 + 1], 3u);
  EXPECT_EQ(a.indices[1 * 6 + 1], 2u);
  EXPECT_EQ(a.indices[2 * 6 + 1], 5u);
  EXPECT_EQ(a.indices[3 * 6 + 1], 4u);
  EXPECT_EQ(a.edges.nonmanifold_edges, 1u);
  EXPECT_EQ(a.edges.open_slots, 8u);  // the 8 outer edges; edge 0-1 is fully paired
}

TEST(Adjacency, SameDirectionHalfEdgesNeverPair) {
  // (0,1,2) and (0,1,3) both run 0->1: inconsistent winding, so neither is the other's
  // neighbour (a facing test on the pair would be wrong); both slots stay open.
  const Adjacency a = build_adjacency(Idx{0, 1, 2, 0, 1, 3});
  EXPECT_EQ(a.indices[1], 2u);
  EXPECT_EQ(a.indices[6 + 1], 3u);
  EXPECT_EQ(a.edges.misoriented_edges, 1u);
  EXPECT_EQ(a.edges.boundary_edges, 4u);
  EXPECT_EQ(a.edges.open_slots, 6u);
  EXPECT_FALSE(a.edges.closed());
}

TEST(Adjacency, PairingIsMutualOnClosedMeshes) {
  expect_matches_reference(make_sphere(1.0f, 16, 8));
  expect_matches_reference(make_torus(2.0f, 0.5f, 24, 12));
  expect_matches_reference(make_torus_knot(1.0f, 0.3f, 2, 3, 64, 8));
  expect_matches_reference(make_bunny_mesh());
  expect_matches_reference(make_fence(5, 2, 4.0f, 2.0f, 0.1f));
}

TEST(Adjacency, SeamSplitCubeIsClosedAfterWelding) {
  const Mesh m = make_box_faceted(glm::vec3(0.5f));
  // Unwelded, every face is an island: all 24 outer edges are boundary.
  EXPECT_EQ(build_adjacency(m.indices).edges.boundary_edges, 24u);
  const PreparedMesh p = prepare_mesh(m);
  EXPECT_EQ(p.positions.size(), 8u);
  EXPECT_EQ(p.triangle_count(), 12u);
  EXPECT_TRUE(p.edges.closed());
  EXPECT_EQ(p.edges.open_slots, 0u);
  EXPECT_EQ(p.adjacency, reference_adjacency(p.triangles));
}

TEST(Adjacency, DegenerateInputLeavesCollapsedEdgeOpen) {
  // (0, 0, 1) has a collapsed edge 0-0 and the edges 0->1 and 1->0, which pair with each other.
  const Adjacency a = build_adjacency(Idx{0, 0, 1});
  EXPECT_EQ(a.edges.edges, 1u);
  EXPECT_EQ(a.edges.open_slots, 1u);
}

// The edge list (the CPU silhouette path's input): every undirected edge once, with the
// triangles that use it and their direction; checked against a map built here.
TEST(EdgeList, EveryEdgeOnceWithItsUsesAndDirections) {
  Mesh open_box = make_box(glm::vec3(1.0f));
  open_box.indices.erase(open_box.indices.begin() + 18, open_box.indices.begin() + 24);
  const Idx fin = {0, 1, 2, 1, 0, 3, 0, 1, 4, 3, 3, 5};   // three triangles on edge 0-1, one degenerate
  std::vector<Idx> inputs = {prepare_mesh(make_box(glm::vec3(1.0f))).triangles, prepare_mesh(open_box).triangles,
                             prepare_mesh(make_torus(1.0f, 0.4f, 16, 8)).triangles, fin};
  for (const Idx& tri : inputs) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> want;
    for (std::uint32_t t = 0; t * 3 < tri.size(); ++t)
      for (std::uint32_t e = 0; e < 3; ++e) {
        const std::uint32_t a = tri[t * 3 + e], b = tri[t * 3 + (e + 1) % 3];
        if (a != b) want[{std::min(a, b), std::max(a, b)}].push_back(2 * t + (a > b ? 1u : 0u));
      }
    const EdgeList l = build_edge_list(tri);
    ASSERT_EQ(l.size(), want.size());
    ASSERT_EQ(l.first_use.size(), l.size() + 1);
    std::size_t k = 0;
    for (const auto& [ends, uses] : want) {
      EXPECT_EQ(l.ends[2 * k], ends.first);
      EXPECT_EQ(l.ends[2 * k + 1], ends.second);
      const Idx got(l.uses.begin() + l.first_use[k], l.uses.begin() + l.first_use[k + 1]);
      EXPECT_EQ(got, uses);
      ++k;
    }
  }
  // Known counts: a closed cube of 12 triangles has 18 edges of two opposite uses each.
  const EdgeList cube = build_edge_list(prepare_mesh(make_box(glm::vec3(1.0f))).triangles);
  ASSERT_EQ(cube.size(), 18u);
  for (std::size_t k = 0; k < cube.size(); ++k) {
    ASSERT_EQ(cube.first_use[k + 1] - cube.first_use[k], 2u);
    EXPECT_NE(cube.uses[cube.first_use[k]] & 1u, cube.uses[cube.first_use[k] + 1] & 1u);
  }
  const EdgeList f = build_edge_list(fin);
  EXPECT_EQ(f.first_use[1] - f.first_use[0], 3u);   // edge 0-1: the fin's three triangles
  EXPECT_THROW(build_edge_list(Idx{0, 1}), std::invalid_argument);
}

TEST(ShadowVolume, ClosedMeshesGiveClosedVolumes) {
  for (const Mesh& m : {make_box(glm::vec3(1.0f)), make_sphere(1.0f, 12, 6), make_torus(1.0f, 0.4f, 16, 8)}) {
    const PreparedMesh p = prepare_mesh(m);
    for (const glm::vec3& l : kLights) expect_volume_closed(p.positions, p.triangles, p.adjacency, l * 3.0f);
  }
}

TEST(ShadowVolume, OpenMeshesGiveClosedVolumesThroughTheBoundaryPolicy) {
  // An open box (cube without its +y face), a lone quad, a hemisphere, the non-manifold fin and
  // the misoriented pair: without the policy, boundary edges would leave holes in the sides.
  Mesh open_box = make_box(glm::vec3(1.0f));
  open_box.indices.erase(open_box.indices.begin() + 18, open_box.indices.begin() + 24);
  Mesh hemi = make_sphere(1.0f, 12, 6);
  hemi.indices.resize(hemi.indices.size() / 2);  // the northern triangles come first
  Mesh bunny = make_bunny_mesh();
  bunny.indices.erase(bunny.indices.begin() + 300, bunny.indices.begin() + 330);  // punch a hole
  for (const Mesh* m : {&open_box, &hemi, &bunny}) {
    const PreparedMesh p = prepare_mesh(*m);
    EXPECT_GT(p.edges.boundary_edges, 0u);
    for (const glm::vec3& l : kLights) expect_volume_closed(p.positions, p.triangles, p.adjacency, l * 4.0f);
  }
  const std::vector<glm::vec3> pos = {{0, 0, 0}, {1, 0, 0}, {0.5f, 1, 0}, {0.5f, -1, 0.2f}, {0.5f, 0.3f, 1}, {0.5f, 0.3f, -1}};
  // Negative control: a boundary slot holding a vertex that makes the "neighbour" face the
  // light too (what a careless policy could produce) loses that side quad, and the check sees it.
  EXPECT_FALSE(volume_closed(pos, Idx{0, 1, 2}, Idx{0, 3, 1, 0, 2, 1}, glm::vec3(0.3f, 0.2f, 5.0f)));
  for (const Idx& tri : {Idx{0, 1, 2}, Idx{0, 1, 2, 0, 2, 4}, Idx{0, 1, 2, 1, 0, 3, 0, 1, 4}, Idx{0, 1, 2, 0, 1, 3},
                         Idx{0, 1, 2, 1, 0, 3, 0, 1, 4, 1, 0, 5}}) {
    const Adjacency a = build_adjacency(tri);
    for (const glm::vec3& l : kLights) expect_volume_closed(pos, tri, a.indices, l);
  }
}

TEST(Prepare, RemovesDegenerateTrianglesAndCountsZeroArea) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {2, 0, 0}};
  m.indices = {0, 1, 2,   // kept
               0, 0, 1,   // repeated index: degenerate
               0, 3, 2,   // 0 and 3 weld: degenerate
               0, 1, 4};  // collinear, distinct corners: kept, zero area
  const PreparedMesh p = prepare_mesh(m);
  EXPECT_EQ(p.degenerate_triangles, 2u);
  EXPECT_EQ(p.zero_area_triangles, 1u);
  EXPECT_EQ(p.source_triangle, (Idx{0, 3}));
  // Vertex 3 welds onto vertex 0, so vertex 4 becomes welded vertex 3.
  EXPECT_EQ(p.triangles, (Idx{0, 1, 2, 0, 1, 3}));
  EXPECT_EQ(p.positions.size(), 4u);
}

TEST(Prepare, AdjacencyInMeshVerticesKeepsOwnCornersAndPositions) {
  const Mesh m = make_box_faceted(glm::vec3(1.0f));
  const PreparedMesh p = prepare_mesh(m);
  const Idx a = adjacency_in_mesh_vertices(p, m);
  ASSERT_EQ(a.size(), p.adjacency.size());
  for (std::size_t t = 0; t < p.triangle_count(); ++t)
    for (std::size_t k = 0; k < 6; ++k) {
      if (k % 2 == 0) {
        EXPECT_EQ(a[t * 6 + k], m.indices[p.source_triangle[t] * 3 + k / 2]);
      }
      EXPECT_EQ(m.positions[a[t * 6 + k]], p.positions[p.adjacency[t * 6 + k]]) << t << " " << k;
    }
  // On an open mesh the marker survives the mapping: slot 2i+1 names the same vertex as 2i+4.
  Mesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.indices = {0, 1, 2, 0, 2, 3};
  const PreparedMesh q = prepare_mesh(quad);
  EXPECT_EQ(adjacency_in_mesh_vertices(q, quad), q.adjacency);
}

TEST(Prepare, LargeTorusIsClosedWithEulerCharacteristicZero) {
  const int n = 128;
  const PreparedMesh p = prepare_mesh(make_torus(2.0f, 0.5f, 2 * n, n));
  const std::size_t F = p.triangle_count(), V = p.positions.size();
  EXPECT_EQ(F, 4u * n * n);
  EXPECT_EQ(V, 2u * n * n);
  EXPECT_EQ(p.edges.edges, 6u * n * n);
  EXPECT_TRUE(p.edges.closed());
  EXPECT_EQ(static_cast<long>(V) - static_cast<long>(p.edges.edges) + static_cast<long>(F), 0);
}

TEST(Prepare, DescribeReportsWorldBoundsAndEdges) {
  Object o;
  o.mesh = make_box_faceted(glm::vec3(1.0f, 2.0f, 3.0f));
  o.transform = glm::mat4(1.0f);
  o.transform[3] = glm::vec4(10.0f, 0.0f, 0.0f, 1.0f);
  const MeshInfo info = describe(o);
  EXPECT_EQ(info.triangles, 12u);
  EXPECT_EQ(info.vertices, 24u);
  EXPECT_EQ(info.welded_vertices, 8u);
  EXPECT_EQ(info.bounds.min, glm::vec3(9.0f, -2.0f, -3.0f));
  EXPECT_EQ(info.bounds.max, glm::vec3(11.0f, 2.0f, 3.0f));
  EXPECT_EQ(info.edges.boundary_edges, 0u);
  EXPECT_EQ(info.edges.nonmanifold_edges, 0u);
  EXPECT_TRUE(info.closed());
}
