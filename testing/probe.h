// Probes for GoogleTest: one pixel or a rectangle of colour, depth or stencil against an
// expected value with a per-channel tolerance. On failure the message names the pixel, the
// channels and, when the frame can replay (testkit::Frame) or a record watched the pixel, that
// pixel's fragment history: which primitives reached it and why each was rejected.
//
//   EXPECT_TRUE(testkit::probe_color(frame, {12, 7}, {1, 0, 0, 1}, glm::vec4(2.0f / 255)));
//   EXPECT_TRUE(testkit::probe_depth_rect(frame, Rect{0, 0, 8, 8}, 0.5f, 1e-6f));
//   EXPECT_TRUE(testkit::probe_stencil(frame, {3, 3}, 1));
//
// Coordinates are GL window coordinates (origin bottom-left, y up), as Framebuffer's. Colour
// tolerances are in the target's units: for RGBA8 the expected value is converted as a store
// converts it (round(clamp(v) * 255)) and the tolerance is tol * 255 levels, so probe_color(..,
// {0.5, 0, 0, 1}) matches 128; R32F compares the red channel only.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <gtest/gtest.h>
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "pipeline/framebuffer.h"
#include "pipeline/record.h"
#include "testing/frame.h"

namespace penumbra::testkit {

// What a probe reads: a framebuffer and, optionally, how to explain one of its pixels.
struct ProbeSource {
  const Framebuffer* fb = nullptr;
  std::function<std::string(glm::ivec2)> history;   // may be empty

  ProbeSource(const Frame& f) : fb(&f.fb()), history([&f](glm::ivec2 p) { return f.history(p); }) {}  // NOLINT
  ProbeSource(const Framebuffer& f) : fb(&f) {}                                                          // NOLINT
  // A framebuffer drawn by the caller's own pipeline with `record` attached (record.pixel set
  // before the draw, pipeline.set_record(&record)); the history covers that last draw.
  ProbeSource(const Framebuffer& f, const DrawRecord& record, const DrawState& state);
};

::testing::AssertionResult probe_color(const ProbeSource& src, glm::ivec2 pixel, glm::vec4 expected,
                                       glm::vec4 tolerance = glm::vec4(0.0f), int target = 0);
::testing::AssertionResult probe_color_rect(const ProbeSource& src, const Rect& rect, glm::vec4 expected,
                                            glm::vec4 tolerance = glm::vec4(0.0f), int target = 0);
::testing::AssertionResult probe_depth(const ProbeSource& src, glm::ivec2 pixel, float expected, float tolerance = 0.0f);
::testing::AssertionResult probe_depth_rect(const ProbeSource& src, const Rect& rect, float expected,
                                            float tolerance = 0.0f);
::testing::AssertionResult probe_stencil(const ProbeSource& src, glm::ivec2 pixel, int expected, int tolerance = 0);
::testing::AssertionResult probe_stencil_rect(const ProbeSource& src, const Rect& rect, int expected, int tolerance = 0);

}  // namespace penumbra::testkit
