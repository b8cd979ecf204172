// Clearing only what was touched (design contract 4, FrameOptions::clear_touched_only): for
// every algorithm, a frame rendered into a buffer that held another frame, with touched-only
// clears, has the bytes of the same frame rendered with full clears; and the clears did skip tiles.
#include <gtest/gtest.h>

#include <string>

#include "app/render_algo.h"
#include "scene/load.h"
#include "scene/scene.h"
#include "shadows/frame.h"
#include "tests/support/frame_bytes.h"

using namespace penumbra;

namespace {

// Colour 0, visibility (colour 1), depth and stencil, byte for byte.
void expect_same(const Framebuffer& a, const Framebuffer& b, const std::string& what) {
  EXPECT_TRUE(testing_support::same_bytes(testing_support::FrameBytes::of(a), testing_support::FrameBytes::of(b))) << what;
}

}  // namespace

TEST(TouchedClears, EveryAlgorithmRendersTheSameBytesAfterAnotherFrame) {
  const scene::Scene sc = scene::make_default_scene();
  // Frame 1 looks at the scene from the side and low, so it touches tiles that are sky in frame 2
  // (stale bytes there would show); frame 2 is the default view.
  scene::Scene side = sc;
  side.camera.eye = glm::vec3(-6.0f, 0.8f, 1.0f);
  const shadows::PreparedScene p1 = shadows::prepare(side), p2 = shadows::prepare(sc);
  shadows::FrameOptions fo;
  fo.width = 192;
  fo.height = 144;
  for (const std::string& algo : app::algorithm_names()) {
    app::AlgoArgs a;
    a.algo = algo;
    a.shadow_res = 512;
    a.samples = 4;
    Pipeline p(PipelineOptions{.threads = 2});
    Framebuffer tracked = shadows::make_frame_buffer(fo.width, fo.height);
    shadows::PassTimes t;
    app::FrameStats st;
    app::render_algorithm(p, tracked, p1, side, a, fo, t, st);
    const std::uint64_t before = tracked.tiles_cleared();
    app::render_algorithm(p, tracked, p2, sc, a, fo, t, st);
    const std::uint64_t cleared = tracked.tiles_cleared() - before;

    app::AlgoArgs full = a;
    full.no_touched_clears = true;
    Framebuffer plain = shadows::make_frame_buffer(fo.width, fo.height);
    app::render_algorithm(p, plain, p1, side, full, fo, t, st);
    app::render_algorithm(p, plain, p2, sc, full, fo, t, st);
    EXPECT_EQ(plain.tiles_cleared(), 0u) << algo << ": the switch is off, nothing is tracked";
    expect_same(tracked, plain, algo);
    // The skip fired: frame 1's first clears rewrote every tile of their attachments, frame 2's
    // only those frame 1 touched, and frame 1 left sky tiles untouched.
    EXPECT_GT(cleared, 0u) << algo;
    EXPECT_LT(cleared, before) << algo << ": no tile was skipped";
  }
}
