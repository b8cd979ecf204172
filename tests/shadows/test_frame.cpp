// The unshadowed frame of the built-in scene: golden image, thread-count determinism, and
// the skips of PipelineOptions leaving the image unchanged (design contracts 1 and 4).
#include <gtest/gtest.h>

#include "pipeline/draw.h"
#include "scene/scene.h"
#include "shadows/frame.h"

#include <algorithm>

#include <glm/gtc/matrix_transform.hpp>
#include "testing/golden.h"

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
  EXPECT_TRUE(testkit::matches_golden("frame/default_320x240", fb.color(0)));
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

// Issue 9, coordinates near 1e6 (float spacing 1/16 there): prepare() moves the origin to the
// scene, so the frame of a scene translated by (1e6, 0, 1e6) is the frame of the scene at the
// origin up to the rounding of a small shift. Without the floating origin the view transform
// cancels 1e6 against 1e6 in float and edges move by pixels (5% of this frame's pixels differed).
TEST(Frame, FarFromTheOriginRendersLikeAtTheOrigin) {
  scene::Scene far = scene::make_default_scene();
  const glm::vec3 offset(1e6f, 0.0f, 1e6f);
  for (auto& o : far.objects) o.transform = glm::translate(glm::mat4(1.0f), offset) * o.transform;
  far.camera.eye += offset;
  far.camera.target += offset;
  far.light.position += offset;
  // The same (1/16-quantized) scene moved back exactly: x - 1e6 is exact for floats near 1e6.
  scene::Scene near = far;
  for (auto& o : near.objects) o.transform[3] -= glm::vec4(offset, 0.0f);
  near.camera.eye -= offset;
  near.camera.target -= offset;
  near.light.position -= offset;
  const shadows::PreparedScene pn = shadows::prepare(near), pf = shadows::prepare(far);
  EXPECT_EQ(pn.origin, glm::dvec3(0.0));   // scenes near the origin are left alone
  EXPECT_EQ(pn.objects[0].model, near.objects[0].transform);
  EXPECT_GT(pf.origin.x, 9.9e5);
  EXPECT_LT(glm::length(pf.camera.eye), 1e3f);
  auto render = [](const shadows::PreparedScene& ps) {
    Pipeline p(PipelineOptions{.threads = 2});
    Framebuffer fb(200, 150);
    shadows::FrameOptions fo;
    fo.width = 200;
    fo.height = 150;
    shadows::PassTimes t;
    shadows::render_unshadowed(p, fb, ps, fo, t);
    return fb;
  };
  const Framebuffer a = render(pn), b = render(pf);
  int differ = 0;
  for (int y = 0; y < 150; ++y)
    for (int x = 0; x < 200; ++x) {
      const glm::vec4 d = glm::abs(a.color(0).load(x, y) - b.color(0).load(x, y));
      if (std::max({d.x, d.y, d.z}) > 2.0f / 255.0f) ++differ;
    }
  EXPECT_LT(differ, 200 * 150 / 200) << differ << " pixels differ by more than 2/255";
}
