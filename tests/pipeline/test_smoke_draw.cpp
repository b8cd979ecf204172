// Smoke test of a full draw: one triangle into an RGBA8 target.
#include <gtest/gtest.h>

#include "pipeline/draw.h"

using namespace penumbra;

namespace {
struct V { glm::vec4 position; glm::vec3 color; };
struct In { glm::vec4 pos; glm::vec3 color; };
struct PassVS { V operator()(const In& i) const { return {i.pos, i.color}; } };
struct ColorFS { glm::vec4 operator()(const V& v, const FragCoord&) const { return glm::vec4(v.color, 1.0f); } };
}  // namespace

TEST(SmokeDraw, TriangleCoversCentre) {
  Framebuffer fb(16, 16);
  Pipeline p({.threads = 2});
  std::vector<In> verts = {{{-1, -1, 0, 1}, {1, 0, 0}}, {{1, -1, 0, 1}, {1, 0, 0}}, {{-1, 1, 0, 1}, {1, 0, 0}}};
  MeshView<In> mesh;
  mesh.vertices = verts;
  DrawState st;
  const DrawStats s = p.draw(fb, st, mesh, PassVS{}, ColorFS{});
  EXPECT_EQ(s.vertices_shaded, 3u);
  EXPECT_GT(s.fragments, 100u);
  EXPECT_FLOAT_EQ(fb.color(0).load(2, 2).r, 1.0f);
  EXPECT_FLOAT_EQ(fb.color(0).load(14, 14).r, 0.0f);
}
