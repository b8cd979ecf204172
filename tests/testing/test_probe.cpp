// testing/probe.h and history.h: colour, depth and stencil probes, and the fragment history a
// failing probe prints (fragments with their outcomes; clipped, culled, uncovered primitives).
#include <gtest/gtest.h>
#include <gtest/gtest-spi.h>

#include <cmath>
#include <optional>
#include <string>

#include "testing/draws.h"
#include "testing/probe.h"

using namespace penumbra;

namespace {

bool contains(const std::string& haystack, const std::string& needle) { return haystack.find(needle) != std::string::npos; }

struct ColorFS {
  glm::vec4 c;
  glm::vec4 operator()(const testkit::TestVaryings&, const FragCoord&) const { return c; }
};

// Discards the left half of the screen (x < 8 of 16).
struct HalfDiscardFS {
  std::optional<glm::vec4> operator()(const testkit::TestVaryings&, const FragCoord& f) const {
    if (f.pixel.x < 8) return std::nullopt;
    return glm::vec4(0, 0, 1, 1);
  }
};

testkit::TestVertex at(float x, float y, float z = 0.0f) {
  testkit::TestVertex v;
  v.position = {x, y, z};
  return v;
}

constexpr glm::vec4 kRed{1, 0, 0, 1}, kGreen{0, 1, 0, 1}, kBlack{0, 0, 0, 1};

}  // namespace

TEST(TestkitProbe, PassesOnTheDrawnColourAndQuantizesRgba8) {
  testkit::Frame f(16, 16);
  f.clear_color(kBlack);
  testkit::draw_fullscreen_quad(f, DrawState{}, ColorFS{{0.5f, 0.25f, 1.0f, 1.0f}});
  EXPECT_TRUE(testkit::probe_color(f, {3, 4}, {0.5f, 0.25f, 1.0f, 1.0f}));   // 128, 64, 255
  EXPECT_TRUE(testkit::probe_color_rect(f, Rect{0, 0, 16, 16}, {0.5f, 0.25f, 1.0f, 1.0f}));
  EXPECT_FALSE(testkit::probe_color(f, {3, 4}, {0.5f + 1.0f / 255.0f, 0.25f, 1.0f, 1.0f}));
  EXPECT_TRUE(testkit::probe_color(f, {3, 4}, {0.5f + 1.0f / 255.0f, 0.25f, 1.0f, 1.0f}, glm::vec4(1.0f / 255.0f)));
}

TEST(TestkitProbe, FailureNamesThePixelChannelAndUncoveringPrimitives) {
  testkit::Frame f(16, 16);
  f.clear_color(kBlack);
  // Covers the lower-left half-triangle of the screen only.
  testkit::draw_triangle(f, DrawState{}, {at(-1, -1), at(1, -1), at(-1, 1)}, ColorFS{kRed});
  EXPECT_TRUE(testkit::probe_color(f, {2, 2}, kRed));
  const ::testing::AssertionResult r = testkit::probe_color(f, {14, 14}, kRed);
  ASSERT_FALSE(r);
  const std::string m = r.message();
  EXPECT_TRUE(contains(m, "colour target 0 (RGBA8) at pixel (14, 14): expected (1, 0, 0, 1)")) << m;
  EXPECT_TRUE(contains(m, "actual (0, 0, 0, 1): r off by 1 (255 levels)")) << m;
  EXPECT_TRUE(contains(m, "history of pixel (14, 14)")) << m;
  EXPECT_TRUE(contains(m, "clear colour 0 to (0, 0, 0, 1)")) << m;
  EXPECT_TRUE(contains(m, "draw 0 \"triangle\" (triangles)")) << m;
  EXPECT_TRUE(contains(m, "1 other primitive(s) do not cover the pixel centre")) << m;
  EXPECT_NONFATAL_FAILURE(EXPECT_TRUE(testkit::probe_color(f, {14, 14}, kRed)), "history of pixel (14, 14)");
}

TEST(TestkitProbe, HistoryExplainsDepthStencilDiscardAndWrites) {
  testkit::Frame f(16, 16);
  f.clear_color(kBlack);
  f.clear_depth(1.0f);
  f.clear_stencil(0);
  DrawState depth;
  depth.depth.test = true;
  testkit::draw_fullscreen_quad(f, depth, ColorFS{kGreen}, -0.5f);   // near: window depth 0.25
  testkit::draw_fullscreen_quad(f, depth, ColorFS{kRed}, 0.5f);      // far: fails Less
  DrawState stencil;
  stencil.stencil.test = true;
  stencil.stencil.front.func = CompareFunc::Equal;
  stencil.stencil.front.ref = 1;
  testkit::draw_fullscreen_quad(f, stencil, ColorFS{kRed});          // fails: the buffer holds 0
  testkit::draw_fullscreen_quad(f, DrawState{}, HalfDiscardFS{});    // discards x < 8

  EXPECT_TRUE(testkit::probe_depth(f, {2, 2}, 0.25f));
  EXPECT_TRUE(testkit::probe_stencil(f, {2, 2}, 0));
  const ::testing::AssertionResult r = testkit::probe_color(f, {2, 2}, kRed);
  ASSERT_FALSE(r);
  const std::string m = r.message();
  EXPECT_TRUE(contains(m, "passed, shaded (0, 1, 0, 1), written")) << m;
  EXPECT_TRUE(contains(m, "failed the depth test (Less against the buffer, which held 0.25 before this draw)")) << m;
  EXPECT_TRUE(contains(m, "failed the stencil test (Equal ref 1 mask 255; the buffer held 0 before this draw)")) << m;
  EXPECT_TRUE(contains(m, "discarded by the fragment shader")) << m;
  EXPECT_TRUE(contains(m, "after: colour 0 (0, 1, 0, 1), depth 0.25, stencil 0")) << m;
  // To the right of the discard the last draw wins.
  EXPECT_TRUE(testkit::probe_color(f, {12, 2}, {0, 0, 1, 1}));
}

TEST(TestkitProbe, HistoryExplainsCulledClippedAndScissoredPrimitives) {
  testkit::Frame f(16, 16);
  f.clear_color(kBlack);
  DrawState cull;
  cull.raster.cull = CullMode::Back;
  // Clockwise: back-facing, culled; it covers the whole lower-left half.
  testkit::draw_triangle(f, cull, {at(-1, -1), at(-1, 1), at(1, -1)}, ColorFS{kRed});
  // Beyond the far plane (z > w): clipped away before rasterization, though it would cover the
  // pixel. (Beside the viewport it would not be: the guard band keeps it for the rasterizer.)
  testkit::draw_triangle(f, DrawState{}, {at(-1, -1, 2), at(1, -1, 2), at(-1, 1, 2)}, ColorFS{kRed});
  DrawState scissor;
  scissor.raster.scissor_test = true;
  scissor.raster.scissor = Rect{8, 8, 8, 8};
  testkit::draw_fullscreen_quad(f, scissor, ColorFS{kRed});
  const ::testing::AssertionResult r = testkit::probe_color(f, {2, 2}, kRed);
  ASSERT_FALSE(r);
  const std::string m = r.message();
  EXPECT_TRUE(contains(m, "covers the pixel centre but was culled (back-facing, cull mode Back)")) << m;
  EXPECT_TRUE(contains(m, "clipped away: entirely outside the clip volume")) << m;
  EXPECT_TRUE(contains(m, "the pixel is outside the draw's viewport / scissor")) << m;
}

TEST(TestkitProbe, RectangleReportsCountFirstAndWorst) {
  testkit::Frame f(16, 16);
  f.clear_color(kBlack);
  testkit::draw_triangle(f, DrawState{}, {at(-1, -1), at(1, -1), at(-1, 1)}, ColorFS{{0.9f, 0, 0, 1}});
  const ::testing::AssertionResult r = testkit::probe_color_rect(f, Rect{0, 0, 4, 16}, {0.9f, 0, 0, 1});
  ASSERT_FALSE(r);
  const std::string m = r.message();
  // Column x = 0..3 is covered up to the diagonal: rows y > 15 - x - ... miss. Pixels (x, y) with
  // centre x + y + 1 > 16 are outside: for x = 0..3 that is y >= 15 - x, 1 + 2 + 3 + 4 = 10 pixels.
  EXPECT_TRUE(contains(m, "10 of 64 pixels of the rectangle (0, 0) + 4x16 fail")) << m;
  EXPECT_TRUE(contains(m, "first: colour target 0 (RGBA8) at pixel (3, 12)")) << m;
  EXPECT_TRUE(contains(m, "worst: colour target 0 (RGBA8) at pixel")) << m;
  EXPECT_TRUE(contains(m, "history of pixel (3, 12)")) << m;
  EXPECT_TRUE(testkit::probe_stencil_rect(f, Rect{0, 0, 16, 16}, 0));
  EXPECT_TRUE(testkit::probe_depth_rect(f, Rect{0, 0, 16, 16}, 1.0f));   // no depth test: untouched
}

TEST(TestkitProbe, BadInputIsAClearFailureNotACrash) {
  testkit::Frame f(8, 8);
  const ::testing::AssertionResult outside = testkit::probe_color(f, {8, 0}, kRed);
  EXPECT_FALSE(outside);
  EXPECT_TRUE(contains(outside.message(), "pixel (8, 0) is not inside the 8x8 framebuffer")) << outside.message();
  EXPECT_TRUE(contains(testkit::probe_depth_rect(f, Rect{-1, 0, 2, 2}, 1.0f).message(), "is not inside"));
  EXPECT_TRUE(contains(testkit::probe_color(f, {1, 1}, kRed, glm::vec4(0), 2).message(), "no colour target 2"));
  EXPECT_TRUE(contains(testkit::probe_color(f, {1, 1}, glm::vec4(std::nanf("")), glm::vec4(0)).message(), "must be finite"));
  EXPECT_TRUE(contains(testkit::probe_color(f, {1, 1}, kRed, glm::vec4(-1)).message(), "non-negative"));
  FramebufferDesc d{4, 4};
  d.depth = false;
  d.stencil = false;
  const Framebuffer bare(d);
  EXPECT_TRUE(contains(testkit::probe_depth(bare, {0, 0}, 1.0f).message(), "no depth buffer"));
  EXPECT_TRUE(contains(testkit::probe_stencil(bare, {0, 0}, 0).message(), "no stencil buffer"));
  // A bare framebuffer has no history to give, and says so.
  EXPECT_TRUE(contains(testkit::probe_color(bare, {0, 0}, kRed).message(), "no fragment history"));
}

TEST(TestkitProbe, ARecordFromTheCallersOwnPipelineGivesTheHistory) {
  struct In { glm::vec4 pos; };
  struct V { glm::vec4 position; };
  struct VS { V operator()(const In& i) const { return {i.pos}; } };
  struct FS { glm::vec4 operator()(const V&, const FragCoord&) const { return {1, 1, 0, 1}; } };
  const std::vector<In> verts = {{{-1, -1, 0, 1}}, {{1, -1, 0, 1}}, {{-1, 1, 0, 1}}};
  const std::vector<std::uint32_t> idx = {0, 1, 2};
  MeshView<In> mesh;
  mesh.vertices = verts;
  mesh.indices = idx;
  Framebuffer fb(8, 8);
  Pipeline p(PipelineOptions{.threads = 1});
  DrawRecord rec;
  rec.pixel = glm::ivec2(1, 1);
  p.set_record(&rec);
  const DrawState st;
  p.draw(fb, st, mesh, VS{}, FS{});
  const ::testing::AssertionResult r = testkit::probe_color(testkit::ProbeSource(fb, rec, st), {1, 1}, kRed);
  ASSERT_FALSE(r);
  EXPECT_TRUE(contains(r.message(), "primitive 0: fragment depth 0.5, front-facing: passed, shaded (1, 1, 0, 1), written"))
      << r.message();
  const ::testing::AssertionResult other = testkit::probe_color(testkit::ProbeSource(fb, rec, st), {6, 6}, kRed);
  EXPECT_TRUE(contains(other.message(), "the record watched pixel (1, 1), not this one")) << other.message();
}
