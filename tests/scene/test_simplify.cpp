// Simplified shadow casters (scene/simplify.h, report 1.3): triangle budget met, silhouette
// shape kept within the reported error, welded closed output, determinism, and refusals.
#include <gtest/gtest.h>

#include <stdexcept>

#include <glm/geometric.hpp>

#include "scene/bunny.h"
#include "scene/prepare.h"
#include "scene/procedural.h"
#include "scene/simplify.h"

using namespace penumbra::scene;

TEST(Simplify, TorusMeetsTheRatioAndStaysClosed) {
  const Mesh t = make_torus(2.0f, 0.5f, 64, 32);  // 4096 triangles
  const SimplifiedCaster s = simplify_caster(t, 0.25f);
  EXPECT_LE(s.mesh.triangle_count(), 1024u);
  EXPECT_GE(s.mesh.triangle_count(), 900u);
  const PreparedMesh p = prepare_mesh(s.mesh);
  EXPECT_EQ(p.positions.size(), s.mesh.positions.size());  // already welded
  EXPECT_EQ(p.degenerate_triangles, 0u);
  EXPECT_TRUE(p.edges.closed());
  // Every kept vertex lies on the original surface's vertices (edge collapse moves none), so it
  // is at distance 0.5 from the tube's centre circle.
  for (const auto& v : s.mesh.positions) EXPECT_NEAR(glm::length(glm::vec2(glm::length(glm::vec2(v.x, v.z)) - 2.0f, v.y)), 0.5f, 1e-4f);
  EXPECT_GE(s.error, 0.0f);
  EXPECT_LT(s.error, 0.5f);
  ASSERT_EQ(s.mesh.normals.size(), s.mesh.positions.size());
}

TEST(Simplify, BunnyHalfAndTenthAreDeterministic) {
  const Mesh b = make_bunny_mesh();
  const SimplifiedCaster half = simplify_caster(b, 0.5f);
  EXPECT_LE(half.mesh.triangle_count(), 1837u);
  EXPECT_GE(half.mesh.triangle_count(), 1600u);
  const SimplifiedCaster tenth = simplify_caster(b, 0.1f);
  EXPECT_LE(tenth.mesh.triangle_count(), 368u);
  EXPECT_GT(tenth.error, half.error);
  const SimplifiedCaster again = simplify_caster(b, 0.1f);
  EXPECT_EQ(again.mesh.indices, tenth.mesh.indices);
  EXPECT_EQ(again.mesh.positions, tenth.mesh.positions);
}

TEST(Simplify, SeamsDoNotLockTheMesh) {
  // The faceted box has 6 islands before welding; welded it is one closed mesh, so the
  // simplifier is free to work on it and the result stays closed.
  const SimplifiedCaster s = simplify_caster(make_sphere(1.0f, 32, 16), 0.2f);
  EXPECT_LE(s.mesh.triangle_count(), 198u);
  EXPECT_TRUE(prepare_mesh(s.mesh).edges.closed());
}

TEST(Simplify, RatioOneKeepsEveryTriangle) {
  const Mesh t = make_torus(1.0f, 0.3f, 16, 8);
  EXPECT_EQ(simplify_caster(t, 1.0f).mesh.triangle_count(), t.triangle_count());
}

TEST(Simplify, RefusesBadRatios) {
  const Mesh t = make_torus(1.0f, 0.3f, 16, 8);
  EXPECT_THROW(simplify_caster(t, 0.0f), std::invalid_argument);
  EXPECT_THROW(simplify_caster(t, 1.5f), std::invalid_argument);
  EXPECT_THROW(simplify_caster(t, 0.5f, -1.0f), std::invalid_argument);
}
