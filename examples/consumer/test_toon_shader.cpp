// Tests of the example project's toon fragment shader (toon_shader.h): probes on one-line draws
// and a golden image of a lit box.
// [readme:shader-test]
#include <gtest/gtest.h>

#include <memory>

#include <glm/gtc/matrix_transform.hpp>

#include "testing/draws.h"
#include "testing/golden.h"
#include "testing/probe.h"
#include "toon_shader.h"

using namespace penumbra;

TEST(ToonShader, AFaceTowardsTheLightGetsTheTopBand) {
  testkit::Frame frame(64, 64);
  frame.clear_color({0, 0, 0, 1});
  const consumer::ToonFS toon;                               // light along +z, 4 bands
  testkit::draw_fullscreen_quad(frame, DrawState{}, toon);   // normal +z: N.L = 1
  // Every pixel: colour x 3/4 (the top band of 4), exactly.
  EXPECT_TRUE(testkit::probe_color_rect(frame, Rect{0, 0, 64, 64}, {0.75f, 0.375f, 0.15f, 1.0f}));
}

TEST(ToonShader, BoxFacesGetOneBandEach) {
  testkit::Frame frame(96, 96);
  frame.clear_color({0, 0, 0, 1});
  frame.clear_depth();
  DrawState state;
  state.depth.test = true;
  state.raster.cull = CullMode::Back;
  consumer::ToonFS toon;
  toon.light_dir = glm::normalize(glm::vec3(1, 2, 3));       // N.L: +x 0.27, +y 0.53, +z 0.80
  const glm::mat4 mvp = glm::perspective(glm::radians(40.0f), 1.0f, 0.1f, 20.0f) *
                        glm::lookAt(glm::vec3(2.5f, 3.0f, 4.0f), glm::vec3(0.0f), glm::vec3(0, 1, 0));
  testkit::draw_mesh(frame, state, testkit::box_mesh({0, 0, 0}, {0.5f, 0.5f, 0.5f}), mvp, toon);

  // The centre of each visible face, in window coordinates.
  auto pixel_of = [&](glm::vec3 p) {
    const glm::vec4 c = mvp * glm::vec4(p, 1.0f);
    return glm::ivec2((c.x / c.w + 1.0f) * 48.0f, (c.y / c.w + 1.0f) * 48.0f);
  };
  const glm::vec3 color = toon.color;
  EXPECT_TRUE(testkit::probe_color(frame, pixel_of({0.5f, 0, 0}), glm::vec4(color * 0.25f, 1.0f)));
  EXPECT_TRUE(testkit::probe_color(frame, pixel_of({0, 0.5f, 0}), glm::vec4(color * 0.50f, 1.0f)));
  EXPECT_TRUE(testkit::probe_color(frame, pixel_of({0, 0, 0.5f}), glm::vec4(color * 0.75f, 1.0f)));
  // And the whole picture, byte for byte.
  EXPECT_TRUE(testkit::matches_golden("toon/box", frame.color()));
}
// [/readme:shader-test]

// The lane form draws the per-fragment form's bytes, at 4 lanes and at 1.
TEST(ToonShader, TheLaneFormDrawsTheSameBytes) {
  auto draw = [](const auto& fs, Simd simd) {
    PipelineOptions o = testkit::Frame::default_options();
    o.simd = simd;
    auto frame = std::make_unique<testkit::Frame>(96, 96, o);
    frame->clear_color({0, 0, 0, 1});
    frame->clear_depth();
    DrawState state;
    state.depth.test = true;
    state.raster.cull = CullMode::Back;
    const glm::mat4 mvp = glm::perspective(glm::radians(40.0f), 1.0f, 0.1f, 20.0f) *
                          glm::lookAt(glm::vec3(2.5f, 3.0f, 4.0f), glm::vec3(0.0f), glm::vec3(0, 1, 0));
    testkit::draw_mesh(*frame, state, testkit::box_mesh({0, 0, 0}, {0.5f, 0.5f, 0.5f}), mvp, fs);
    return frame;
  };
  consumer::ToonLanesFS lanes;
  lanes.light_dir = glm::normalize(glm::vec3(1, 2, 3));
  consumer::ToonFS scalar = lanes;
  const auto ref = draw(scalar, Simd::Sse2);
  for (Simd simd : {Simd::Sse2, Simd::Scalar}) {
    const auto f = draw(lanes, simd);
    EXPECT_EQ(f->color().rgba8(), ref->color().rgba8());
  }
  EXPECT_TRUE(testkit::matches_golden("toon/box", draw(lanes, Simd::Sse2)->color()));
}
