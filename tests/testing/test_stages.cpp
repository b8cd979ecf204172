// testing/stages.h, draws.h and frame.h: stages run alone with captured outputs, one-line draws,
// and a frame's replay giving the same bytes as the frame.
#include <gtest/gtest.h>

#include <array>
#include <span>
#include <string>
#include <vector>

#include "pipeline/error.h"
#include "testing/draws.h"
#include "testing/stages.h"

using namespace penumbra;

namespace {

struct V { glm::vec4 position; float id; };
struct VS {
  float scale = 1.0f;
  V operator()(const glm::vec3& p) const { return {glm::vec4(p * scale, 1.0f), p.x}; }
};

// Emits the edge (v0, v1) of each input triangle with adjacency whose neighbour vertex a01 is
// vertex 0 itself (the boundary marker of scene/adjacency.h), as a line.
struct BoundaryEdgeGS {
  static constexpr Topology input = Topology::TrianglesAdjacency;
  static constexpr GeometryOutput output = GeometryOutput::LineStrip;
  static constexpr int max_vertices = 2;
  void operator()(std::span<const V, 6> in, Emitter<V>& out) const {
    if (in[1].id != in[4].id) return;   // a01 is v2 on the boundary
    out.emit(in[0]);
    out.emit(in[2]);
    out.end_primitive();
  }
};

struct ColorFS {
  glm::vec4 operator()(const testkit::TestVaryings& v, const FragCoord&) const { return glm::vec4(v.uv, 0.0f, 1.0f); }
};

}  // namespace

TEST(TestkitStages, VertexStageAndAssemblyWithAdjacency) {
  const std::vector<glm::vec3> pts = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}, {5, 0, 0}};
  const std::vector<V> post = testkit::vertex_stage(VS{2.0f}, pts);
  ASSERT_EQ(post.size(), 6u);
  EXPECT_EQ(post[3].position, glm::vec4(6, 0, 0, 1));
  EXPECT_EQ(post[3].id, 3.0f);
  // Two triangles with adjacency; the geometry stage sees (v0, a01, v1, a12, v2, a20).
  const std::vector<std::uint32_t> adj = {0, 1, 2, 3, 4, 5, 5, 4, 3, 2, 1, 0};
  const auto prims = testkit::assembled_vertices(Topology::TrianglesAdjacency, adj, post);
  ASSERT_EQ(prims.size(), 2u);
  ASSERT_EQ(prims[1].size(), 6u);
  EXPECT_EQ(prims[1][0].id, 5.0f);
  EXPECT_EQ(prims[1][5].id, 0.0f);
  // Without a geometry shader a triangle keeps v0, v1, v2.
  EXPECT_EQ(strip_adjacency(assemble(Topology::TrianglesAdjacency, adj)[0], Topology::TrianglesAdjacency).v[1], 2u);
  // An index past the vertices is named.
  const std::vector<std::uint32_t> bad = {0, 1, 2, 3, 4, 9};
  try {
    testkit::assembled_vertices(Topology::TrianglesAdjacency, bad, post);
    FAIL() << "no error";
  } catch (const PipelineError& e) {
    EXPECT_NE(std::string(e.what()).find("index 9 is out of range for 6 vertices"), std::string::npos) << e.what();
  }
}

TEST(TestkitStages, GeometryStageCapturesEveryInvocation) {
  const std::vector<glm::vec3> pts = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  const std::vector<V> post = testkit::vertex_stage(VS{}, pts);
  // Triangle 0 (0, 2, 3) has a boundary edge 0-2 (a01 = its own v2 = 3); triangle 1 has none.
  const std::vector<std::uint32_t> adj = {0, 3, 2, 1, 3, 1, 0, 1, 2, 3, 3, 0};
  const auto c = testkit::geometry_stage(BoundaryEdgeGS{}, Topology::TrianglesAdjacency, adj, post);
  ASSERT_EQ(c.invocations.size(), 2u);
  EXPECT_EQ(c.invocations[0].primitives.size(), 1u);
  EXPECT_EQ(c.invocations[1].primitives.size(), 0u);
  ASSERT_EQ(c.primitives.size(), 1u);
  EXPECT_EQ(c.primitives[0][0].id, 0.0f);
  EXPECT_EQ(c.primitives[0][1].id, 2.0f);
  EXPECT_EQ(c.dropped, 0);
  EXPECT_THROW(testkit::geometry_stage(BoundaryEdgeGS{}, Topology::Triangles, adj, post), PipelineError);
}

TEST(TestkitDraws, OneLineDrawsCoverWhatTheySay) {
  testkit::Frame f(16, 8);
  const DrawStats q = testkit::draw_fullscreen_quad(f, DrawState{}, ColorFS{});
  EXPECT_EQ(q.fragments_passed, 16u * 8u);   // every pixel centre once (contract 2)
  // uv (0, 0) at the bottom-left: pixel (0, 0) is near it, (15, 7) near (1, 1).
  EXPECT_LT(f.color().load(0, 0).x, 0.05f);
  EXPECT_GT(f.color().load(15, 7).y, 0.9f);

  testkit::Frame t(16, 16);
  std::array<testkit::TestVertex, 3> tri;
  tri[0].position = {-1, -1, 0};
  tri[1].position = {1, -1, 0};
  tri[2].position = {-1, 1, 0};
  // Centres with x + y + 1 < 16; the hypotenuse is a right edge, so the top-left rule leaves out
  // the 16 centres on it.
  EXPECT_EQ(testkit::draw_triangle(t, DrawState{}, tri, ColorFS{}).fragments_passed, 120u);

  // A closed box seen from outside: with back faces culled every covered pixel centre is
  // shaded exactly once, and without culling twice (front and back).
  const testkit::TestMesh box = testkit::box_mesh({0, 0, 0}, {0.5f, 0.5f, 0.5f});
  ASSERT_EQ(box.indices.size(), 36u);
  const glm::mat4 tilt = glm::mat4(glm::vec4(0.8f, 0.36f, -0.48f, 0), glm::vec4(0, 0.8f, 0.6f, 0),
                                   glm::vec4(0.6f, -0.48f, 0.64f, 0), glm::vec4(0, 0, 0, 1));
  testkit::Frame a(32, 32), b(32, 32);
  DrawState back;
  back.raster.cull = CullMode::Back;
  const DrawStats culled = testkit::draw_mesh(a, back, box, tilt, ColorFS{});
  const DrawStats both = testkit::draw_mesh(b, DrawState{}, box, tilt, ColorFS{});
  EXPECT_GT(culled.fragments_passed, 100u);
  EXPECT_EQ(both.fragments_passed, 2 * culled.fragments_passed);
  EXPECT_EQ(culled.triangles_culled, 6u);
}

TEST(TestkitFrame, ReplayEndsWithTheFramesBytes) {
  testkit::Frame f(24, 24);
  f.clear_color({0.1f, 0.2f, 0.3f, 1.0f});
  f.clear_depth();
  DrawState st;
  st.depth.test = true;
  testkit::draw_mesh(f, st, testkit::box_mesh({0, 0, 0}, {0.6f, 0.6f, 0.6f}), glm::mat4(1.0f), ColorFS{});
  testkit::draw_fullscreen_quad(f, st, ColorFS{}, 0.9f);
  const std::vector<testkit::CommandHistory> h = f.replay({12, 12});
  ASSERT_EQ(h.size(), 4u);
  EXPECT_FALSE(h[0].is_draw);
  EXPECT_TRUE(h[2].is_draw);
  EXPECT_EQ(h[2].label, "draw 0 \"mesh\" (triangles)");
  EXPECT_EQ(h[3].label, "draw 1 \"full-screen quad\" (triangles)");
  // The value after the last command is the frame's own.
  ASSERT_TRUE(h[3].after.color[0]);
  EXPECT_EQ(*h[3].after.color[0], f.color().load(12, 12));
  EXPECT_EQ(*h[3].after.depth, f.fb().depth(12, 12));
  // Both box faces over the centre reached it: the far +z face first, then the near -z one.
  EXPECT_EQ(h[2].record.fragments.size(), 2u);
  EXPECT_NE(f.history({40, 0}).find("outside the 24x24 framebuffer"), std::string::npos);
}
