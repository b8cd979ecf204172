// Tests of the example project's outline geometry shader (toon_shader.h) on a cube drawn as
// triangles with adjacency (Topology::TrianglesAdjacency, adjacency from penumbra::scene).
#include <gtest/gtest.h>

#include <map>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/adjacency.h"
#include "testing/frame.h"
#include "testing/probe.h"
#include "testing/stages.h"
#include "toon_shader.h"

using namespace penumbra;

namespace {

// A unit cube with shared corners (so edges pair up), counter-clockwise from outside.
struct Cube {
  std::vector<consumer::OutlineVertex> vertices;
  std::vector<std::uint32_t> triangles, adjacency;
};

Cube cube() {
  Cube c;
  for (int i = 0; i < 8; ++i)
    c.vertices.push_back({glm::vec3(i & 1 ? 0.5f : -0.5f, i & 2 ? 0.5f : -0.5f, i & 4 ? 0.5f : -0.5f)});
  // Faces as corner quads (a, b, c, d) counter-clockwise from outside.
  const std::uint32_t q[6][4] = {{1, 3, 7, 5}, {0, 4, 6, 2}, {2, 6, 7, 3}, {0, 1, 5, 4}, {4, 5, 7, 6}, {0, 2, 3, 1}};
  for (const auto& f : q)
    for (std::uint32_t k : {0, 1, 2, 0, 2, 3}) c.triangles.push_back(f[k]);
  const scene::Adjacency a = scene::build_adjacency(c.triangles);
  EXPECT_TRUE(a.edges.closed());
  c.adjacency = a.indices;
  return c;
}

const glm::mat4 kMvp = glm::perspective(glm::radians(40.0f), 1.0f, 0.1f, 20.0f) *
                       glm::lookAt(glm::vec3(2.5f, 3.0f, 4.0f), glm::vec3(0.0f), glm::vec3(0, 1, 0));

}  // namespace

TEST(OutlineGS, ACubeSeenFromACornerHasASixEdgeSilhouette) {
  const Cube c = cube();
  const auto post_vs = testkit::vertex_stage(consumer::OutlineVS{kMvp}, c.vertices);
  const auto gs = testkit::geometry_stage(consumer::OutlineGS{}, Topology::TrianglesAdjacency, c.adjacency, post_vs);
  ASSERT_EQ(gs.invocations.size(), 12u);
  ASSERT_EQ(gs.primitives.size(), 6u);
  EXPECT_EQ(gs.dropped, 0);
  // A closed loop: every silhouette corner ends exactly two edges.
  std::map<std::tuple<float, float, float>, int> ends;
  for (const auto& line : gs.primitives) {
    ASSERT_EQ(line.size(), 2u);
    for (const auto& v : line) ++ends[{v.position.x, v.position.y, v.position.w}];
  }
  EXPECT_EQ(ends.size(), 6u);
  for (const auto& [corner, n] : ends) EXPECT_EQ(n, 2);
}

TEST(OutlineGS, DrawnOutlineLeavesTheInteriorEmpty) {
  const Cube c = cube();
  testkit::Frame frame(64, 64);
  frame.clear_color({0, 0, 0, 1});
  MeshView<consumer::OutlineVertex> mesh;
  mesh.vertices = c.vertices;
  mesh.indices = c.adjacency;
  mesh.topology = Topology::TrianglesAdjacency;
  const DrawStats s = frame.draw("outline", DrawState{}, mesh, consumer::OutlineVS{kMvp}, consumer::OutlineGS{},
                                 consumer::OutlineFS{});
  EXPECT_EQ(s.gs_invocations, 12u);
  EXPECT_EQ(s.primitives_rasterized, 6u);
  EXPECT_GT(s.fragments_passed, 60u);
  // The cube's centre is inside the outline: nothing drawn there.
  const glm::vec4 centre = kMvp * glm::vec4(0, 0, 0, 1);
  const glm::ivec2 p((centre.x / centre.w + 1.0f) * 32.0f, (centre.y / centre.w + 1.0f) * 32.0f);
  EXPECT_TRUE(testkit::probe_color(frame, p, {0, 0, 0, 1}));
}
