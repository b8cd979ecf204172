// Welding by position (scene/weld.h): seam copies merge, distinct positions never do, and the
// welded order is the order of first appearance.
#include <gtest/gtest.h>

#include <cmath>

#include "scene/procedural.h"
#include "scene/weld.h"

using namespace penumbra::scene;

TEST(Weld, SeamSplitCubeWeldsToItsEightCorners) {
  // make_box_faceted splits every corner into 3 copies (one per face normal): 24 vertices.
  const Mesh m = make_box_faceted(glm::vec3(1.0f));
  ASSERT_EQ(m.positions.size(), 24u);
  const Weld w = weld_by_position(m.positions);
  EXPECT_EQ(w.positions.size(), 8u);
  ASSERT_EQ(w.remap.size(), 24u);
  for (std::size_t i = 0; i < 24; ++i) EXPECT_EQ(w.positions[w.remap[i]], m.positions[i]) << i;
  for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(w.remap[w.first[k]], k);
}

TEST(Weld, FirstAppearanceOrder) {
  const std::vector<glm::vec3> p = {{2, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {1, 0, 0}};
  const Weld w = weld_by_position(p);
  ASSERT_EQ(w.positions.size(), 3u);
  EXPECT_EQ(w.positions[0], glm::vec3(2, 0, 0));
  EXPECT_EQ(w.positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(w.positions[2], glm::vec3(3, 0, 0));
  EXPECT_EQ(w.remap, (std::vector<std::uint32_t>{0, 1, 0, 2, 1}));
  EXPECT_EQ(w.first, (std::vector<std::uint32_t>{0, 1, 3}));
}

TEST(Weld, NegativeZeroIsZero) {
  const std::vector<glm::vec3> p = {{0.0f, 1.0f, -0.0f}, {-0.0f, 1.0f, 0.0f}};
  EXPECT_EQ(weld_by_position(p).positions.size(), 1u);
}

TEST(Weld, NearbyButDistinctPositionsStayApart) {
  // One float ulp apart: exact welding keeps them (a tolerance is not the policy).
  const float x = 1.0f, y = std::nextafter(1.0f, 2.0f);
  const std::vector<glm::vec3> p = {{x, 0, 0}, {y, 0, 0}};
  EXPECT_EQ(weld_by_position(p).positions.size(), 2u);
}

TEST(Weld, EmptyInput) {
  const Weld w = weld_by_position({});
  EXPECT_TRUE(w.positions.empty());
  EXPECT_TRUE(w.remap.empty());
}
