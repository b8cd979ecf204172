// The unshadowed frame of the built-in scene: golden image, thread-count determinism, and
// the skips of PipelineOptions leaving the image unchanged (design contracts 1 and 4).
#include <gtest/gtest.h>

#include "pipeline/draw.h"
#include "scene/scene.h"
#include "shadows/frame.h"
#include "tests/support/golden.h"

using namespace penumbra;

namespace {

Framebuffer render_default(int w, int h, PipelineOptions opt) {
  const shadows::PreparedScene ps = shadows::prepare(scene::make_default_scene());
  Pipeline p(opt);
  Framebuffer fb(w, h);
  shadows::FrameOptions fo;
  fo.width = w;
  fo.height = h;
  shadows::PassTimes t;
  shadows::render_unshadowed(p, fb, ps, fo, t);
  return fb;
}

void expect_same_buffers(const Framebuffer& a, const Framebuffer& b) {
  EXPECT_EQ(a.color(0).rgba8(), b.color(0).rgba8());
  EXPECT_EQ(a.depth_data(), b.depth_data());
  EXPECT_EQ(a.stencil_data(), b.stencil_data());
}

}  // namespace

TEST(Frame, DefaultSceneMatchesGolden) {
  const Framebuffer fb = render_default(320, 240, PipelineOptions{.threads = 2});
  EXPECT_TRUE(matches_golden("frame/default_320x240", fb.color(0)));
}

TEST(Frame, IdenticalForAnyThreadCount) {
  const Framebuffer ref = render_default(200, 150, PipelineOptions{.threads = 1});
  for (int t : {2, 3, 8}) {
    SCOPED_TRACE(t);
    expect_same_buffers(ref, render_default(200, 150, PipelineOptions{.threads = t}));
  }
}

TEST(Frame, SkipsDoNotChangeTheImage) {
  PipelineOptions on{.threads = 2};
  PipelineOptions off = on;
  off.early_tests = false;
  off.skip_empty_tiles = false;
  off.skip_null_draws = false;
  off.hierarchical_reject = false;
  expect_same_buffers(render_default(200, 150, on), render_default(200, 150, off));
}

TEST(Frame, OddResolutionRenders) {
  const Framebuffer fb = render_default(67, 33, PipelineOptions{.threads = 2});
  // The sky (clear colour) fills the top row, the floor the bottom row.
  const glm::vec4 top = fb.color(0).load(33, 32), bottom = fb.color(0).load(33, 0);
  EXPECT_NE(top, bottom);
}
