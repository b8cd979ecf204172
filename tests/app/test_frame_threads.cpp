// Whole frames for any thread count (design contract 1), including what runs outside the draws
// on the pipeline's threads (clears, the display resolve): for every algorithm, two frames in a
// row (the second one with touched-only clears over the first) give the same colour target 0,
// visibility target 1, depth and stencil bytes at 1, 2, 3 and 8 threads.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "app/render_algo.h"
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

// The lane width of the fragment shaders (PipelineOptions::simd, --simd) is checked the same
// way: every thread count at 4 lanes against the 1-lane (scalar) reference at 1 thread, with
// the linear colour target 2 compared too.
TEST(FrameThreads, EveryAlgorithmIdenticalForAnyThreadCountAndLaneWidthOverTwoFrames) {
  const scene::Scene sc = scene::make_default_scene();
  scene::Scene side = sc;   // frame 1 touches tiles that are sky in frame 2
  side.camera.eye = glm::vec3(-6.0f, 0.8f, 1.0f);
  const shadows::PreparedScene p1 = shadows::prepare(side), p2 = shadows::prepare(sc);
  shadows::FrameOptions fo;
  fo.width = 200;   // partial 64x64 tiles on two sides; 4 x 3 tiles, not square
  fo.height = 150;
  for (const std::string& algo : app::algorithm_names()) {
    app::AlgoArgs a;
    a.algo = algo;
    a.shadow_res = 512;
    a.samples = 4;
    auto render = [&](int threads, Simd simd) {
      Pipeline p(PipelineOptions{.threads = threads, .simd = simd});
      Framebuffer fb = shadows::make_frame_buffer(fo.width, fo.height);
      shadows::PassTimes t;
      app::FrameStats st;
      app::render_algorithm(p, fb, p1, side, a, fo, t, st);
      app::render_algorithm(p, fb, p2, sc, a, fo, t, st);
      return fb;
    };
    const Framebuffer ref = render(1, Simd::Scalar);
    for (int threads : {1, 2, 3, 8}) {
      const Framebuffer f = render(threads, Simd::Sse2);
      const std::string what = algo + " at " + std::to_string(threads) + " threads, 4 lanes";
      expect_same(ref, f, what);
      const auto &l = ref.color(2).floats(), &r = f.color(2).floats();
      EXPECT_TRUE(l.size() == r.size() && std::memcmp(l.data(), r.data(), l.size() * sizeof(float)) == 0) << what << ": colour target 2";
    }
  }
}
