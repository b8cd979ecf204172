// Clearing only what was touched (Framebuffer::set_clear_touched_only, issue 8). Design
// contract 4: a tracked framebuffer holds the same bytes after every clear as one cleared
// whole, and the switch does skip tiles.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include <glm/vec4.hpp>

#include "pipeline/draw.h"

using namespace penumbra;

namespace {

struct Vtx {
  glm::vec4 clip;
};
struct V {
  glm::vec4 position;
  glm::vec4 color;
};
struct VS {
  V operator()(const Vtx& v) const { return {v.clip, glm::vec4(v.clip.x, v.clip.y, v.clip.z, 0.5f)}; }
};
struct MrtFS {
  FragmentOutput operator()(const V& in, const FragCoord&) const {
    FragmentOutput o;
    o.color[0] = in.color * 0.5f + 0.5f;
    o.color[1] = in.color;
    o.color[2] = glm::vec4(in.color.z, 1.0f, -in.color.x, 2.0f);
    return o;
  }
};

Framebuffer make(int w, int h) {
  FramebufferDesc d;
  d.width = w;
  d.height = h;
  d.color = {ColorFormat::RGBA8, ColorFormat::R32F, ColorFormat::RGBA32F};
  return Framebuffer(d);
}

// Triangles inside the NDC box [x0, x1] x [y0, y1].
std::vector<Vtx> triangles(std::mt19937& rng, int n, float x0, float y0, float x1, float y1) {
  std::uniform_real_distribution<float> ux(x0, x1), uy(y0, y1), z(-0.9f, 0.9f);
  std::vector<Vtx> v;
  for (int i = 0; i < 3 * n; ++i) v.push_back({glm::vec4(ux(rng), uy(rng), z(rng), 1.0f)});
  return v;
}

void expect_same(const Framebuffer& a, const Framebuffer& b, int frame) {
  EXPECT_EQ(a.color(0).rgba8(), b.color(0).rgba8()) << frame;
  EXPECT_EQ(a.color(1).floats(), b.color(1).floats()) << frame;
  EXPECT_EQ(a.color(2).floats(), b.color(2).floats()) << frame;
  EXPECT_EQ(a.depth_data(), b.depth_data()) << frame;
  EXPECT_EQ(a.stencil_data(), b.stencil_data()) << frame;
}

}  // namespace

TEST(ClearTouchedOnly, FramesMatchWholeClearsUnderDrawsScissorsMasksAndPokes) {
  const int w = 211, h = 150;   // partial tiles on the right and top
  Framebuffer tracked = make(w, h), whole = make(w, h);
  tracked.set_clear_touched_only(true);
  ASSERT_TRUE(tracked.clear_touched_only());
  ASSERT_FALSE(whole.clear_touched_only());
  Pipeline p(PipelineOptions{.threads = 2});
  std::mt19937 rng(5);
  DrawState st;
  st.depth.test = true;
  st.stencil.test = true;
  st.stencil.front.dppass = st.stencil.back.dppass = StencilOp::Replace;
  st.stencil.front.ref = st.stencil.back.ref = 7;
  std::uint64_t saved = 0;
  const int ntiles = ((w + 63) / 64) * ((h + 63) / 64);
  for (int frame = 0; frame < 24; ++frame) {
    const glm::vec4 cc = frame % 7 == 6 ? glm::vec4(0.3f, 0.2f, 0.1f, 1.0f) : glm::vec4(0.1f, 0.2f, 0.3f, 1.0f);
    const float cd = frame % 9 == 8 ? 0.5f : 1.0f;
    const std::uint64_t before = tracked.tiles_cleared();
    for (Framebuffer* fb : {&tracked, &whole}) {
      fb->clear_color(0, cc);
      fb->clear_color(1, glm::vec4(1.0f));
      fb->clear_color(2, glm::vec4(0.0f));
      fb->clear_depth(cd);
      fb->clear_stencil(0);
    }
    expect_same(tracked, whole, frame);
    if (frame > 0) saved += 5u * ntiles - (tracked.tiles_cleared() - before);
    // Draws in a corner (few tiles) or anywhere, the same on both.
    const bool corner = frame % 3 != 2;
    const std::vector<Vtx> v = corner ? triangles(rng, 20, -1.0f, -1.0f, -0.5f, -0.3f) : triangles(rng, 30, -1.2f, -1.2f, 1.2f, 1.2f);
    MeshView<Vtx> m;
    m.vertices = v;
    for (Framebuffer* fb : {&tracked, &whole}) p.draw(*fb, st, m, VS{}, MrtFS{});
    if (frame % 4 == 1) {   // a scissored, masked clear marks its rectangle
      DrawState cs;
      cs.raster.scissor_test = true;
      cs.raster.scissor = Rect{150, 90, 50, 40};
      cs.color_mask[0] = ColorMask{0x5};
      cs.stencil.front.write_mask = 0x0F;
      for (Framebuffer* fb : {&tracked, &whole}) {
        fb->clear_color(0, glm::vec4(1.0f, 0.0f, 1.0f, 0.0f), &cs);
        fb->clear_depth(0.25f, &cs);
        fb->clear_stencil(0xAB, &cs);
      }
    }
    if (frame % 5 == 3) {   // direct writes, announced
      for (Framebuffer* fb : {&tracked, &whole}) {
        fb->depth(w - 1, h - 1) = 0.125f;
        fb->stencil(w - 1, h - 1) = 9;
        fb->color(1).store(w - 1, h - 1, glm::vec4(-3.0f));
      }
      tracked.mark_all_touched();
    }
    expect_same(tracked, whole, frame);
  }
  EXPECT_GT(saved, static_cast<std::uint64_t>(ntiles) * 20);   // the corner frames clear a few tiles
}

namespace {

// One depth-only triangle inside tile (0, 0) (pixels 10..40 of a 256 x 128 buffer), colour
// writes masked off, so the draw marks only the depth and stencil of that tile.
void draw_in_tile_00(Pipeline& p, Framebuffer& fb) {
  DrawState st;
  st.depth.test = true;
  st.color_mask = {ColorMask::none(), ColorMask::none(), ColorMask::none(), ColorMask::none()};
  const std::vector<Vtx> v = {{{-0.9f, -0.8f, 0.0f, 1.0f}}, {{-0.7f, -0.8f, 0.0f, 1.0f}}, {{-0.8f, -0.4f, 0.0f, 1.0f}}};
  MeshView<Vtx> m;
  m.vertices = v;
  p.draw(fb, st, m, VS{}, MrtFS{});
}

}  // namespace

TEST(ClearTouchedOnly, ClearsOnlyTheTilesADrawTouched) {
  Framebuffer fb = make(256, 128);   // 4 x 2 tiles
  fb.set_clear_touched_only(true);
  fb.clear_depth(1.0f);
  EXPECT_EQ(fb.tiles_cleared(), 8u);   // first clear: whole
  Pipeline p(PipelineOptions{.threads = 1});
  draw_in_tile_00(p, fb);
  EXPECT_LT(fb.depth(20, 20), 1.0f);
  fb.clear_depth(1.0f);
  EXPECT_EQ(fb.tiles_cleared(), 9u);   // only tile (0, 0)
  for (float d : fb.depth_data()) ASSERT_EQ(d, 1.0f);
  fb.clear_depth(1.0f);
  EXPECT_EQ(fb.tiles_cleared(), 9u);   // nothing touched since
  fb.clear_depth(0.5f);                // another value: whole
  EXPECT_EQ(fb.tiles_cleared(), 17u);
  for (float d : fb.depth_data()) ASSERT_EQ(d, 0.5f);
  // Colour target 0 was masked off: the draw did not mark it.
  fb.clear_color(0, glm::vec4(0.0f));
  const std::uint64_t c = fb.tiles_cleared();
  draw_in_tile_00(p, fb);
  fb.clear_color(0, glm::vec4(0.0f));
  EXPECT_EQ(fb.tiles_cleared(), c);
}

// The tiles are tracked with the switch off too, so a frame buffer switched off and on between
// frames (the bench alternates) still clears only what was touched, and never too little.
TEST(ClearTouchedOnly, SwitchingOffAndOnKeepsWhatIsKnown) {
  Framebuffer fb = make(256, 128);   // 4 x 2 tiles
  Pipeline p(PipelineOptions{.threads = 1});
  fb.clear_depth(1.0f);                // off: a whole clear, not counted
  draw_in_tile_00(p, fb);              // off: tile (0, 0) is still marked
  fb.set_clear_touched_only(true);
  fb.clear_depth(1.0f);
  EXPECT_EQ(fb.tiles_cleared(), 1u);   // only tile (0, 0)
  for (float d : fb.depth_data()) ASSERT_EQ(d, 1.0f);
  fb.set_clear_touched_only(false);
  draw_in_tile_00(p, fb);
  fb.clear_depth(1.0f);                // off: whole, and every tile known clean afterwards
  fb.set_clear_touched_only(true);
  fb.clear_depth(1.0f);
  EXPECT_EQ(fb.tiles_cleared(), 1u);   // nothing touched since the whole clear
  draw_in_tile_00(p, fb);
  fb.clear_depth(1.0f);
  EXPECT_EQ(fb.tiles_cleared(), 2u);
  for (float d : fb.depth_data()) ASSERT_EQ(d, 1.0f);
}
