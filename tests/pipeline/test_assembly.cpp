// Primitive assembly (pipeline/assembly.h): vertex order and provoking vertex of every GL
// topology, primitive restart, adjacency stripping, and the draw-level index validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "pipeline/assembly.h"
#include "pipeline/draw.h"

using namespace penumbra;

namespace {

using Ids = std::vector<std::uint32_t>;

// The vertex ids of each primitive, in the order the geometry stage sees them.
std::vector<Ids> ids_of(const std::vector<Primitive>& prims) {
  std::vector<Ids> out;
  for (const auto& p : prims) out.emplace_back(p.v.begin(), p.v.begin() + p.count);
  return out;
}

std::vector<int> provoking_of(const std::vector<Primitive>& prims) {
  std::vector<int> out;
  for (const auto& p : prims) out.push_back(p.provoking);
  return out;
}

std::vector<Primitive> run(Topology t, const Ids& idx, std::optional<std::uint32_t> restart = std::nullopt) {
  AssemblyOptions o;
  o.restart_index = restart;
  return assemble(t, idx, o);
}

Ids iota_ids(std::uint32_t n, std::uint32_t first = 0) {
  Ids v(n);
  for (std::uint32_t i = 0; i < n; ++i) v[i] = first + i;
  return v;
}

// Twice the signed area of a 2D triangle (positive = counter-clockwise).
double area2(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
  return (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
}

}  // namespace

// GL 4.6 §10.1 (points): each vertex is a point; the only vertex provokes.
TEST(Assembly, PointsOnePerIndex) {
  const auto p = run(Topology::Points, {5, 7, 9, 7});
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{5}, {7}, {9}, {7}}));
  EXPECT_EQ(provoking_of(p), (std::vector<int>{0, 0, 0, 0}));
}

// GL 4.6 §10.1 (separate lines): vertices 2i-1, 2i form line i; an odd trailing vertex is ignored.
// Last-vertex convention (table 13.2): vertex 2i provokes.
TEST(Assembly, LinesDropOddTrailingIndex) {
  const auto p = run(Topology::Lines, {10, 11, 12, 13, 14});
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{10, 11}, {12, 13}}));
  EXPECT_EQ(provoking_of(p), (std::vector<int>{1, 1}));
  EXPECT_TRUE(run(Topology::Lines, {3}).empty());
  EXPECT_TRUE(run(Topology::Lines, {}).empty());
}

// GL 4.6 §10.1 (line strips): segment i joins vertices i and i+1; vertex i+1 provokes.
TEST(Assembly, LineStripConsecutivePairs) {
  const auto p = run(Topology::LineStrip, {4, 8, 2, 6});
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{4, 8}, {8, 2}, {2, 6}}));
  EXPECT_EQ(provoking_of(p), (std::vector<int>{1, 1, 1}));
  EXPECT_TRUE(run(Topology::LineStrip, {4}).empty());
}

// GL 4.6 §10.1 (line loops): a loop adds a final segment from the last vertex back to the first; in
// table 13.2 the closing segment's provoking vertex is vertex 1, i.e. its second vertex.
TEST(Assembly, LineLoopAddsClosingSegment) {
  const auto p = run(Topology::LineLoop, {4, 8, 2, 6});
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{4, 8}, {8, 2}, {2, 6}, {6, 4}}));
  EXPECT_EQ(provoking_of(p), (std::vector<int>{1, 1, 1, 1}));
  EXPECT_EQ(ids_of(run(Topology::LineLoop, {1, 2})), (std::vector<Ids>{{1, 2}, {2, 1}}));
  EXPECT_TRUE(run(Topology::LineLoop, {1}).empty());
}

// GL 4.6 §10.1 (separate triangles): vertices 3i-2, 3i-1, 3i; an incomplete trailing triangle is dropped.
TEST(Assembly, TrianglesDropIncompleteTrailing) {
  const auto p = run(Topology::Triangles, iota_ids(8));
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{0, 1, 2}, {3, 4, 5}}));
  EXPECT_EQ(provoking_of(p), (std::vector<int>{2, 2}));
  EXPECT_TRUE(run(Topology::Triangles, {0, 1}).empty());
}

// GL 4.6 §10.1 (triangle strips) and §11.3: triangle i of a strip is (i, i+1, i+2) for even i and
// (i+1, i, i+2) for odd i; vertex i+2 provokes (table 13.2).
TEST(Assembly, TriangleStripSwapsOddTriangles) {
  const auto p = run(Topology::TriangleStrip, {10, 11, 12, 13, 14, 15});
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{10, 11, 12}, {12, 11, 13}, {12, 13, 14}, {14, 13, 15}}));
  EXPECT_EQ(provoking_of(p), (std::vector<int>{2, 2, 2, 2}));
  EXPECT_TRUE(run(Topology::TriangleStrip, {0, 1}).empty());
}

// The point of the swap: over a planar zig-zag every triangle of the strip has the same
// winding (so the same facing). Signed areas are computed from real 2D positions.
TEST(Assembly, TriangleStripKeepsWindingOnZigZag) {
  for (bool top_first : {false, true}) {
    std::vector<glm::dvec2> pos;
    for (int k = 0; k < 11; ++k)
      pos.push_back({0.7 * (k / 2) + (k % 2 ? 0.2 : 0.0), ((k % 2 == 1) != top_first) ? 1.0 : 0.0});
    const auto p = assemble_arrays(Topology::TriangleStrip, 0, static_cast<std::uint32_t>(pos.size()));
    ASSERT_EQ(p.size(), pos.size() - 2);
    const double first = area2(pos[p[0].v[0]], pos[p[0].v[1]], pos[p[0].v[2]]);
    ASSERT_NE(first, 0.0);
    for (const auto& t : p) {
      const double a = area2(pos[t.v[0]], pos[t.v[1]], pos[t.v[2]]);
      EXPECT_GT(a * first, 0.0) << "strip triangle " << t.v[0] << "," << t.v[1] << "," << t.v[2];
    }
  }
}

// GL 4.6 §10.1 (triangle fans): triangle i is (v0, v_{i+1}, v_{i+2}); v_{i+2} provokes (table 13.2).
TEST(Assembly, TriangleFanSharesFirstVertex) {
  const auto p = run(Topology::TriangleFan, {7, 1, 2, 3, 4});
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{7, 1, 2}, {7, 2, 3}, {7, 3, 4}}));
  EXPECT_EQ(provoking_of(p), (std::vector<int>{2, 2, 2}));
  // A convex polygon drawn as a fan keeps one winding.
  const std::vector<glm::dvec2> pos = {{0, 0}, {1, 0}, {1.5, 0.8}, {0.9, 1.6}, {-0.2, 1.1}, {-0.5, 0.4}};
  const auto f = assemble_arrays(Topology::TriangleFan, 0, 6);
  ASSERT_EQ(f.size(), 4u);
  for (const auto& t : f) EXPECT_GT(area2(pos[t.v[0]], pos[t.v[1]], pos[t.v[2]]), 0.0);
}

// GL 4.6 §10.1 (lines with adjacency): (a0, v0, v1, a1) per 4 vertices; the line is v0-v1 and v1 (position 2)
// provokes. Incomplete groups are dropped.
TEST(Assembly, LinesAdjacencyGroupsOfFour) {
  const auto p = run(Topology::LinesAdjacency, iota_ids(11));
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{0, 1, 2, 3}, {4, 5, 6, 7}}));
  EXPECT_EQ(provoking_of(p), (std::vector<int>{2, 2}));
}

// GL 4.6 §10.1 (line strips with adjacency): segment i uses vertices i..i+3, the line being i+1 - i+2.
TEST(Assembly, LineStripAdjacencySlidingWindow) {
  const auto p = run(Topology::LineStripAdjacency, {9, 8, 7, 6, 5, 4});
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{9, 8, 7, 6}, {8, 7, 6, 5}, {7, 6, 5, 4}}));
  EXPECT_EQ(provoking_of(p), (std::vector<int>{2, 2, 2}));
  EXPECT_TRUE(run(Topology::LineStripAdjacency, {0, 1, 2}).empty());
}

// GL 4.6 §10.1 (triangles with adjacency): (v0, a01, v1, a12, v2, a20) per 6 vertices; v2 (position 4) provokes.
// The report's layout: triangle vertices 0, 1, 2 with neighbours 3, 4, 5 -> (0,3,1,4,2,5).
TEST(Assembly, TrianglesAdjacencyReportLayout) {
  const auto p = run(Topology::TrianglesAdjacency, {0, 3, 1, 4, 2, 5, 6, 9, 7, 10, 8, 11, 12, 13, 14, 15, 16});
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{0, 3, 1, 4, 2, 5}, {6, 9, 7, 10, 8, 11}}));
  EXPECT_EQ(provoking_of(p), (std::vector<int>{4, 4}));
  EXPECT_EQ(strip_adjacency(p[0], Topology::TrianglesAdjacency).v[2], 2u);
}

// GL 4.6 §10.1 (triangle strips with adjacency), table 10.1, written out by hand with 1-based vertex numbers and then
// converted to 0-based ids. The geometry stage sees (1st, adj12, 2nd, adj23, 3rd, adj31).
//   only:        1 3 5 | 2 6 4
//   first:       1 3 5 | 2 7 4
//   middle odd:  2i+3 2i+1 2i+5 | 2i-1 2i+4 2i+7
//   middle even: 2i+1 2i+3 2i+5 | 2i-1 2i+7 2i+4
//   last odd:    2i+3 2i+1 2i+5 | 2i-1 2i+4 2i+6
//   last even:   2i+1 2i+3 2i+5 | 2i-1 2i+6 2i+4
TEST(Assembly, TriangleStripAdjacencySixVertices) {
  // only: 1 3 5 | 2 6 4 -> (1,2,3,6,5,4) -> 0-based (0,1,2,5,4,3)
  const auto p = assemble_arrays(Topology::TriangleStripAdjacency, 0, 6);
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{0, 1, 2, 5, 4, 3}}));
  EXPECT_EQ(provoking_of(p), (std::vector<int>{4}));
}

TEST(Assembly, TriangleStripAdjacencyEightVertices) {
  // i=0 first:    1 3 5 | 2 7 4  -> (1,2,3,7,5,4)
  // i=1 last odd: 5 3 7 | 1 6 8  -> (5,1,3,6,7,8)
  const auto p = assemble_arrays(Topology::TriangleStripAdjacency, 0, 8);
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{0, 1, 2, 6, 4, 3}, {4, 0, 2, 5, 6, 7}}));
  EXPECT_EQ(provoking_of(p), (std::vector<int>{4, 4}));
}

TEST(Assembly, TriangleStripAdjacencyTenVertices) {
  // i=0 first:      1 3 5 | 2 7 4   -> (1,2,3,7,5,4)
  // i=1 middle odd: 5 3 7 | 1 6 9   -> (5,1,3,6,7,9)
  // i=2 last even:  5 7 9 | 3 10 8  -> (5,3,7,10,9,8)
  const auto p = assemble_arrays(Topology::TriangleStripAdjacency, 0, 10);
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{0, 1, 2, 6, 4, 3}, {4, 0, 2, 5, 6, 8}, {4, 2, 6, 9, 8, 7}}));
}

TEST(Assembly, TriangleStripAdjacencyTwelveVertices) {
  // i=0 first:       1 3 5  | 2 7 4    -> (1,2,3,7,5,4)
  // i=1 middle odd:  5 3 7  | 1 6 9    -> (5,1,3,6,7,9)
  // i=2 middle even: 5 7 9  | 3 11 8   -> (5,3,7,11,9,8)
  // i=3 last odd:    9 7 11 | 5 10 12  -> (9,5,7,10,11,12)
  const auto p = assemble_arrays(Topology::TriangleStripAdjacency, 0, 12);
  EXPECT_EQ(ids_of(p), (std::vector<Ids>{{0, 1, 2, 6, 4, 3},
                                         {4, 0, 2, 5, 6, 8},
                                         {4, 2, 6, 10, 8, 7},
                                         {8, 4, 6, 9, 10, 11}}));
  EXPECT_EQ(provoking_of(p), (std::vector<int>{4, 4, 4, 4}));
}

// An odd vertex count ignores the last vertex; fewer than 6 make nothing (GL 4.6 §10.1).
TEST(Assembly, TriangleStripAdjacencyOddAndShortCounts) {
  EXPECT_TRUE(assemble_arrays(Topology::TriangleStripAdjacency, 0, 5).empty());
  EXPECT_EQ(ids_of(assemble_arrays(Topology::TriangleStripAdjacency, 0, 7)),
            ids_of(assemble_arrays(Topology::TriangleStripAdjacency, 0, 6)));
  EXPECT_EQ(ids_of(assemble_arrays(Topology::TriangleStripAdjacency, 0, 9)),
            ids_of(assemble_arrays(Topology::TriangleStripAdjacency, 0, 8)));
  EXPECT_EQ(ids_of(assemble_arrays(Topology::TriangleStripAdjacency, 0, 13)),
            ids_of(assemble_arrays(Topology::TriangleStripAdjacency, 0, 12)));
}

// Geometric meaning of table 10.1 on a real mesh: a row of quads as a zig-zag strip, with an
// outside vertex mirrored across each boundary edge. Each primitive's adjacent vertex across
// an edge must be the third vertex of the strip triangle on the other side of that edge, or
// the outside vertex across it where the edge is on the boundary.
TEST(Assembly, TriangleStripAdjacencyMatchesMeshNeighbours) {
  for (int m = 3; m <= 9; ++m) {  // m strip vertices, m - 2 triangles
    // Strip vertex k: bottom row for even k, top row for odd k.
    std::vector<glm::dvec2> pos;
    for (int k = 0; k < m; ++k) pos.push_back({static_cast<double>(k / 2) + (k % 2 ? 0.25 : 0.0), k % 2 ? 1.0 : 0.0});
    // Boundary edges in the order the strip walks them: the start edge (s0, s1), then
    // (s_{j-1}, s_{j+1}) alternately along the bottom and top rows, then the end edge.
    struct Edge { int p, q, r; };  // r: the strip's own vertex on the inner side
    std::vector<Edge> boundary;
    boundary.push_back({0, 1, 2});
    for (int j = 1; j <= m - 2; ++j) boundary.push_back({j - 1, j + 1, j});
    boundary.push_back({m - 2, m - 1, m - 3});
    ASSERT_EQ(static_cast<int>(boundary.size()), m);
    // Vertex array: strip vertices first, then one mirrored outside vertex per boundary edge.
    std::vector<std::uint32_t> outside_id;
    for (const auto& e : boundary) {
      outside_id.push_back(static_cast<std::uint32_t>(pos.size()));
      pos.push_back(pos[e.p] + pos[e.q] - pos[e.r]);
    }
    // Index buffer: strip vertices at even 0-based positions, outside vertices between them.
    Ids idx;
    for (int k = 0; k < m; ++k) {
      idx.push_back(static_cast<std::uint32_t>(k));
      idx.push_back(outside_id[k]);
    }
    const auto prims = assemble(Topology::TriangleStripAdjacency, idx);
    ASSERT_EQ(static_cast<int>(prims.size()), m - 2) << "m=" << m;

    double winding = 0.0;
    for (std::size_t t = 0; t < prims.size(); ++t) {
      const auto& p = prims[t];
      const std::uint32_t tri[3] = {p.v[0], p.v[2], p.v[4]};
      const std::uint32_t adj[3] = {p.v[1], p.v[3], p.v[5]};
      // The triangle itself is strip triangle t, with one winding for the whole strip.
      Ids sorted(tri, tri + 3);
      std::sort(sorted.begin(), sorted.end());
      EXPECT_EQ(sorted, (Ids{static_cast<std::uint32_t>(t), static_cast<std::uint32_t>(t + 1),
                             static_cast<std::uint32_t>(t + 2)}));
      const double a = area2(pos[tri[0]], pos[tri[1]], pos[tri[2]]);
      if (t == 0) winding = a;
      EXPECT_GT(a * winding, 0.0) << "triangle " << t << " flips winding";
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t P = tri[e], Q = tri[(e + 1) % 3], R = tri[(e + 2) % 3];
        // The neighbour across P-Q inside the strip: the other strip triangle holding both.
        std::optional<std::uint32_t> neighbour;
        for (std::uint32_t u = 0; u + 2 < static_cast<std::uint32_t>(m); ++u) {
          if (u == t) continue;
          const bool hasP = P >= u && P <= u + 2, hasQ = Q >= u && Q <= u + 2;
          if (hasP && hasQ) neighbour = u + u + 1 + u + 2 - P - Q;
        }
        if (neighbour) {
          EXPECT_EQ(adj[e], *neighbour) << "m=" << m << " triangle " << t << " edge " << P << "-" << Q;
        } else {
          ASSERT_GE(adj[e], static_cast<std::uint32_t>(m)) << "boundary edge must see an outside vertex";
          // Exactly the mirror of R across this edge, i.e. on the far side of P-Q.
          const glm::dvec2 mirror = pos[P] + pos[Q] - pos[R];
          EXPECT_EQ(pos[adj[e]].x, mirror.x) << "m=" << m << " triangle " << t << " edge " << P << "-" << Q;
          EXPECT_EQ(pos[adj[e]].y, mirror.y);
          EXPECT_LT(area2(pos[P], pos[Q], pos[adj[e]]) * area2(pos[P], pos[Q], pos[R]), 0.0);
        }
      }
    }
  }
}

// GL 4.6 §10.1 (the adjacency topologies): without a geometry shader the adjacent vertices are dropped.
TEST(Assembly, StripAdjacencyDropsAdjacentVertices) {
  Primitive la;
  la.v = {20, 21, 22, 23, 0, 0};
  la.count = 4;
  la.provoking = 2;
  const Primitive l = strip_adjacency(la, Topology::LineStripAdjacency);
  EXPECT_EQ(ids_of({l}), (std::vector<Ids>{{21, 22}}));
  EXPECT_EQ(l.provoking, 1);  // v1 stays the provoking vertex
  EXPECT_EQ(ids_of({strip_adjacency(la, Topology::LinesAdjacency)}), (std::vector<Ids>{{21, 22}}));

  const auto t = run(Topology::TrianglesAdjacency, {0, 3, 1, 4, 2, 5});
  const Primitive s = strip_adjacency(t[0], Topology::TrianglesAdjacency);
  EXPECT_EQ(ids_of({s}), (std::vector<Ids>{{0, 1, 2}}));
  EXPECT_EQ(s.provoking, 2);  // v2 stays the provoking vertex

  // Strip adjacency: triangle i=1 of 8 vertices is 5 3 7 (1-based) -> (4, 2, 6).
  const auto sa = assemble_arrays(Topology::TriangleStripAdjacency, 0, 8);
  EXPECT_EQ(ids_of({strip_adjacency(sa[1], Topology::TriangleStripAdjacency)}), (std::vector<Ids>{{4, 2, 6}}));

  // Non-adjacency primitives pass unchanged.
  const auto tr = run(Topology::Triangles, {6, 7, 8});
  EXPECT_EQ(ids_of({strip_adjacency(tr[0], Topology::Triangles)}), (std::vector<Ids>{{6, 7, 8}}));
}

// glDrawArrays: ids first .. first + count - 1.
TEST(Assembly, ArraysStartAtFirst) {
  EXPECT_EQ(ids_of(assemble_arrays(Topology::TriangleStrip, 3, 4)), (std::vector<Ids>{{3, 4, 5}, {5, 4, 6}}));
  EXPECT_EQ(ids_of(assemble_arrays(Topology::LineLoop, 10, 3)), (std::vector<Ids>{{10, 11}, {11, 12}, {12, 10}}));
  EXPECT_TRUE(assemble_arrays(Topology::Triangles, 0, 0).empty());
}

// GL 4.6 §10.3 (primitive restart): the restart index ends the current strip / fan / loop and starts a new
// one; it is never a vertex, and the new piece restarts the odd/even alternation.
TEST(Assembly, RestartSplitsStripsFansAndLoops) {
  constexpr std::uint32_t R = 99;
  EXPECT_EQ(ids_of(run(Topology::TriangleStrip, {0, 1, 2, R, 3, 4, 5, 6}, R)),
            (std::vector<Ids>{{0, 1, 2}, {3, 4, 5}, {5, 4, 6}}));
  EXPECT_EQ(ids_of(run(Topology::TriangleFan, {0, 1, 2, 3, R, 4, 5, 6, 7}, R)),
            (std::vector<Ids>{{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}}));
  EXPECT_EQ(ids_of(run(Topology::LineStrip, {0, 1, 2, R, 3, 4}, R)), (std::vector<Ids>{{0, 1}, {1, 2}, {3, 4}}));
  EXPECT_EQ(ids_of(run(Topology::LineLoop, {0, 1, 2, R, 3, 4, 5}, R)),
            (std::vector<Ids>{{0, 1}, {1, 2}, {2, 0}, {3, 4}, {4, 5}, {5, 3}}));
  EXPECT_EQ(ids_of(run(Topology::LineStripAdjacency, {0, 1, 2, 3, 4, R, 5, 6, 7, 8}, R)),
            (std::vector<Ids>{{0, 1, 2, 3}, {1, 2, 3, 4}, {5, 6, 7, 8}}));
  // Two 6-vertex strips with adjacency, each the "only" case: 1 3 5 | 2 6 4.
  EXPECT_EQ(ids_of(run(Topology::TriangleStripAdjacency, {0, 1, 2, 3, 4, 5, R, 10, 11, 12, 13, 14, 15}, R)),
            (std::vector<Ids>{{0, 1, 2, 5, 4, 3}, {10, 11, 12, 15, 14, 13}}));
  // The provoking vertex is still vertex i+2 of the restarted strip.
  EXPECT_EQ(provoking_of(run(Topology::TriangleStrip, {0, 1, 2, R, 3, 4, 5, 6}, R)), (std::vector<int>{2, 2, 2}));
}

// Incomplete pieces between restarts are dropped, as at the end of a draw.
TEST(Assembly, RestartDropsIncompletePieces) {
  constexpr std::uint32_t R = 0xFFFFFFFFu;
  EXPECT_EQ(ids_of(run(Topology::TriangleStrip, {0, 1, R, 2, 3, 4, R, 5, R, R}, R)), (std::vector<Ids>{{2, 3, 4}}));
  EXPECT_EQ(ids_of(run(Topology::TriangleFan, {0, 1, R, 2, 3, 4}, R)), (std::vector<Ids>{{2, 3, 4}}));
  EXPECT_EQ(ids_of(run(Topology::LineLoop, {0, R, 1, 2}, R)), (std::vector<Ids>{{1, 2}, {2, 1}}));
  EXPECT_EQ(ids_of(run(Topology::LineStrip, {0, R, 1, R, 2, 3}, R)), (std::vector<Ids>{{2, 3}}));
  EXPECT_EQ(ids_of(run(Topology::TriangleStripAdjacency, {0, 1, 2, 3, 4, R, 5, 6, 7, 8, 9, 10}, R)),
            (std::vector<Ids>{{5, 6, 7, 10, 9, 8}}));
  // Independent primitives restart their count too: the partial triangle (0, 1) is gone.
  EXPECT_EQ(ids_of(run(Topology::Triangles, {0, 1, R, 2, 3, 4}, R)), (std::vector<Ids>{{2, 3, 4}}));
  EXPECT_EQ(ids_of(run(Topology::Lines, {0, R, 1, 2}, R)), (std::vector<Ids>{{1, 2}}));
  // The restart index never appears as a vertex.
  for (Topology t : {Topology::Points, Topology::Lines, Topology::LineStrip, Topology::LineLoop, Topology::Triangles,
                     Topology::TriangleStrip, Topology::TriangleFan, Topology::LinesAdjacency,
                     Topology::LineStripAdjacency, Topology::TrianglesAdjacency, Topology::TriangleStripAdjacency}) {
    const auto p = run(t, {0, 1, 2, 3, R, 4, 5, 6, 7, 8, 9, R, 10, 11, 12, 13, 14, 15, 16}, R);
    for (const auto& q : p)
      for (int k = 0; k < q.count; ++k) EXPECT_NE(q.v[k], R) << to_string(t);
  }
  // Without restart enabled the value is an ordinary index.
  EXPECT_EQ(ids_of(run(Topology::Points, {1, 99})), (std::vector<Ids>{{1}, {99}}));
}

// ---------------------------------------------------------------------------------------
// Draw level: index validation, restart through Pipeline::draw, provoking vertex on screen.

namespace {

struct In { glm::vec4 pos; glm::vec4 color; };
struct V { glm::vec4 position; glm::vec4 color; };
// Every float of the colour flat: the provoking vertex's colour fills the primitive.
struct FlatV {
  glm::vec4 position;
  glm::vec4 color;
  static constexpr std::uint64_t flat_mask = float_mask(4, 4);
};
struct PassVS { V operator()(const In& i) const { return {i.pos, i.color}; } };
struct FlatVS { FlatV operator()(const In& i) const { return {i.pos, i.color}; } };
struct NoColorFS { void operator()(const V&, const FragCoord&) const {} };
struct FlatFS { glm::vec4 operator()(const FlatV& v, const FragCoord&) const { return v.color; } };

constexpr int kW = 16, kH = 16;

// Window coordinates of the 16x16 viewport to NDC (exact for multiples of 1/256).
glm::vec4 at(float wx, float wy) { return {wx / 8.0f - 1.0f, wy / 8.0f - 1.0f, 0.0f, 1.0f}; }

DrawState counting_state() {
  DrawState st;
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::Incr;
  st.stencil.back.dppass = StencilOp::Incr;
  return st;
}

Pipeline make_pipeline(int threads = 2) {
  PipelineOptions o;
  o.threads = threads;
  return Pipeline(o);
}

const glm::vec4 kRed{1, 0, 0, 1}, kGreen{0, 1, 0, 1}, kBlue{0, 0, 1, 1}, kWhite{1, 1, 1, 1};

}  // namespace

// Contract 5: an out-of-range index names the index and its position.
TEST(AssemblyDraw, IndexOutOfRangeNamesIndexAndPosition) {
  Framebuffer fb(kW, kH);
  Pipeline p = make_pipeline();
  const std::vector<In> verts = {{at(1, 1), kRed}, {at(9, 1), kRed}, {at(1, 9), kRed}};
  const Ids idx = {0, 1, 2, 2, 1, 0, 0, 2, 1, 1, 0, 1234};
  MeshView<In> mesh;
  mesh.vertices = verts;
  mesh.indices = idx;
  try {
    p.draw(fb, DrawState{}, mesh, PassVS{}, NoColorFS{});
    FAIL() << "expected PipelineError";
  } catch (const PipelineError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("1234"), std::string::npos) << msg;
    EXPECT_NE(msg.find("11"), std::string::npos) << msg;
  }
  // One past the end is out of range too.
  const Ids edge = {0, 1, 3};
  mesh.indices = edge;
  try {
    p.draw(fb, DrawState{}, mesh, PassVS{}, NoColorFS{});
    FAIL() << "expected PipelineError";
  } catch (const PipelineError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find('3'), std::string::npos) << msg;
    EXPECT_NE(msg.find('2'), std::string::npos) << msg;
  }
  // 0xFFFFFFFF is an ordinary (out-of-range) index when restart is off.
  const Ids big = {0, 1, 2, 0xFFFFFFFFu};
  mesh.indices = big;
  mesh.topology = Topology::TriangleStrip;
  try {
    p.draw(fb, DrawState{}, mesh, PassVS{}, NoColorFS{});
    FAIL() << "expected PipelineError";
  } catch (const PipelineError& e) {
    EXPECT_NE(std::string(e.what()).find("4294967295"), std::string::npos) << e.what();
  }
  // Non-indexed draws beyond the vertex array fail as well.
  MeshView<In> arrays;
  arrays.vertices = verts;
  arrays.first = 1;
  arrays.count = 3;
  EXPECT_THROW(p.draw(fb, DrawState{}, arrays, PassVS{}, NoColorFS{}), PipelineError);
}

// A huge restart index is skipped by validation, and splits the strip on screen: two quads,
// each pixel of each covered exactly once, the gap between them untouched.
TEST(AssemblyDraw, HugeRestartIndexIsNotOutOfRange) {
  Framebuffer fb(kW, kH);
  fb.clear_stencil(0);
  Pipeline p = make_pipeline();
  // Quad A: pixels x 1..5, y 2..9; quad B: x 9..14, y 4..12 (edges on pixel boundaries).
  const std::vector<In> verts = {{at(1, 2), kRed},  {at(1, 10), kRed}, {at(6, 2), kRed},  {at(6, 10), kRed},
                                 {at(9, 4), kRed},  {at(9, 13), kRed}, {at(15, 4), kRed}, {at(15, 13), kRed}};
  constexpr std::uint32_t R = 0xFFFFFFFFu;
  const Ids idx = {0, 1, 2, 3, R, 4, 5, 6, 7};
  MeshView<In> mesh;
  mesh.vertices = verts;
  mesh.indices = idx;
  mesh.topology = Topology::TriangleStrip;
  mesh.restart_index = R;
  DrawStats s;
  ASSERT_NO_THROW(s = p.draw(fb, counting_state(), mesh, PassVS{}, NoColorFS{}));
  EXPECT_EQ(s.primitives_assembled, 4u);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const bool a = x >= 1 && x <= 5 && y >= 2 && y <= 9;
      const bool b = x >= 9 && x <= 14 && y >= 4 && y <= 12;
      EXPECT_EQ(fb.stencil(x, y), (a || b) ? 1 : 0) << x << "," << y;
    }
}

// Flat shading takes the provoking vertex (last-vertex convention, GL 4.6 table 13.2):
// strip triangle i gets vertex i+2, fan triangle i vertex i+2, lines their second vertex,
// the closing segment of a loop its second vertex (the loop's first).
TEST(AssemblyDraw, ProvokingVertexOnScreen) {
  Pipeline p = make_pipeline();
  auto px = [](const Framebuffer& fb, int x, int y) { return fb.color(0).load(x, y); };
  {
    // Zig-zag quad: 0 = BL, 1 = TL, 2 = BR, 3 = TR. Triangle 0 (lower left) gets vertex 2's
    // colour, triangle 1 = (2, 1, 3) (upper right) vertex 3's.
    Framebuffer fb(kW, kH);
    const std::vector<In> verts = {{at(2, 2), kRed}, {at(2, 14), kGreen}, {at(14, 2), kBlue}, {at(14, 14), kWhite}};
    MeshView<In> mesh;
    mesh.vertices = verts;
    mesh.topology = Topology::TriangleStrip;
    p.draw(fb, DrawState{}, mesh, FlatVS{}, FlatFS{});
    EXPECT_EQ(px(fb, 3, 3), kBlue);
    EXPECT_EQ(px(fb, 12, 12), kWhite);
  }
  {
    // Fan around the centre: triangle 0 = (c, 1, 2) right of centre, triangle 1 = (c, 2, 3).
    Framebuffer fb(kW, kH);
    const std::vector<In> verts = {{at(8, 8), kWhite}, {at(15, 1), kRed}, {at(15, 15), kGreen}, {at(1, 15), kBlue}};
    MeshView<In> mesh;
    mesh.vertices = verts;
    mesh.topology = Topology::TriangleFan;
    p.draw(fb, DrawState{}, mesh, FlatVS{}, FlatFS{});
    EXPECT_EQ(px(fb, 13, 8), kGreen);
    EXPECT_EQ(px(fb, 8, 13), kBlue);
  }
  {
    // Line loop around three horizontal/vertical segments: segment 0 (0->1) along y = 2.5
    // gets vertex 1's colour, the closing segment (2->0) along x = 2.5 gets vertex 0's.
    Framebuffer fb(kW, kH);
    const std::vector<In> verts = {{at(2.5f, 2.5f), kRed}, {at(12.5f, 2.5f), kGreen}, {at(2.5f, 12.5f), kBlue}};
    MeshView<In> mesh;
    mesh.vertices = verts;
    mesh.topology = Topology::LineLoop;
    p.draw(fb, DrawState{}, mesh, FlatVS{}, FlatFS{});
    EXPECT_EQ(px(fb, 7, 2), kGreen);   // segment 0 -> 1
    EXPECT_EQ(px(fb, 2, 8), kRed);     // closing segment 2 -> 0: provoked by vertex 0
  }
  {
    // Triangles with adjacency and no geometry shader: (v0, a01, v1, a12, v2, a20), v2 at
    // position 4 provokes; the adjacent vertices are not drawn.
    Framebuffer fb(kW, kH);
    const std::vector<In> verts = {{at(2, 2), kRed},     {at(14, 2), kGreen},   {at(2, 14), kBlue},
                                   {at(8, -6), kWhite},  {at(14, 14), kWhite},  {at(-6, 8), kWhite}};
    const Ids idx = {0, 3, 1, 4, 2, 5};
    MeshView<In> mesh;
    mesh.vertices = verts;
    mesh.indices = idx;
    mesh.topology = Topology::TrianglesAdjacency;
    p.draw(fb, DrawState{}, mesh, FlatVS{}, FlatFS{});
    EXPECT_EQ(px(fb, 4, 4), kBlue);
    EXPECT_EQ(px(fb, 12, 12), glm::vec4(0.0f));  // inside (1, 4, 2)'s would-be area: untouched
  }
}

// Without a geometry shader an adjacency draw rasterizes (v0, v1, v2) only: exactly the
// pixels of the plain triangle, and the recorded post-geometry primitive holds 3 vertices.
TEST(AssemblyDraw, AdjacencyDrawMatchesPlainTriangles) {
  Pipeline p = make_pipeline();
  const std::vector<In> verts = {{at(1, 1), kRed},     {at(13, 3), kRed},    {at(4, 14), kRed},
                                 {at(9, -5), kRed},    {at(15, 15), kRed},   {at(-3, 9), kRed}};
  Framebuffer plain(kW, kH), adj(kW, kH);
  plain.clear_stencil(0);
  adj.clear_stencil(0);
  MeshView<In> m1;
  m1.vertices = verts;
  m1.count = 3;
  p.draw(plain, counting_state(), m1, PassVS{}, NoColorFS{});
  const Ids idx = {0, 3, 1, 4, 2, 5};
  MeshView<In> m2;
  m2.vertices = verts;
  m2.indices = idx;
  m2.topology = Topology::TrianglesAdjacency;
  DrawRecord rec;
  p.set_record(&rec);
  p.draw(adj, counting_state(), m2, PassVS{}, NoColorFS{});
  p.set_record(nullptr);
  EXPECT_EQ(adj.stencil_data(), plain.stencil_data());
  int covered = 0;
  for (auto s : adj.stencil_data()) covered += s;
  EXPECT_GT(covered, 40);
  ASSERT_EQ(rec.post_geometry.size(), 1u);
  ASSERT_EQ(rec.post_geometry[0].vertices.size(), 3u);
  EXPECT_EQ(rec.post_geometry[0].vertices[0].position, verts[0].pos);
  EXPECT_EQ(rec.post_geometry[0].vertices[1].position, verts[1].pos);
  EXPECT_EQ(rec.post_geometry[0].vertices[2].position, verts[2].pos);
}
