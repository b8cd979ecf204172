// A byte snapshot of a frame buffer (colour targets 0 and 1, depth, stencil) and its bitwise
// comparison: what the determinism and "switch on = switch off" tests compare (design
// contracts 1 and 4). Floats are compared as bytes, so -0 != +0 and every NaN pattern counts.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "pipeline/framebuffer.h"

namespace penumbra::testing_support {

struct FrameBytes {
  std::vector<std::uint8_t> color0, stencil;   // colour 0 as RGBA8 bytes
  std::vector<float> color1, depth;            // colour 1 as floats (empty when not float)

  static FrameBytes of(const Framebuffer& fb) {
    FrameBytes f;
    f.color0 = fb.color(0).rgba8();
    if (fb.has_color(1)) f.color1 = fb.color(1).floats();
    f.depth = fb.depth_data();
    f.stencil = fb.stencil_data();
    return f;
  }
};

// The two-target frame of the rasterizer's determinism tests: colour 0 RGBA8 cleared to
// (0.1, 0.2, 0.3, 1), colour 1 RGBA32F cleared to 0, depth 1, stencil 0.
inline Framebuffer make_mrt_frame(int width, int height) {
  FramebufferDesc d;
  d.width = width;
  d.height = height;
  d.color[0] = ColorFormat::RGBA8;
  d.color[1] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  fb.clear_color(0, glm::vec4(0.1f, 0.2f, 0.3f, 1.0f));
  fb.clear_color(1, glm::vec4(0.0f));
  return fb;
}

inline bool same_floats(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

// Names the first buffer that differs.
inline ::testing::AssertionResult same_bytes(const FrameBytes& a, const FrameBytes& b) {
  if (a.color0 != b.color0) return ::testing::AssertionFailure() << "colour target 0 differs";
  if (!same_floats(a.color1, b.color1)) return ::testing::AssertionFailure() << "colour target 1 differs";
  if (!same_floats(a.depth, b.depth)) return ::testing::AssertionFailure() << "depth differs";
  if (a.stencil != b.stencil) return ::testing::AssertionFailure() << "stencil differs";
  return ::testing::AssertionSuccess();
}

}  // namespace penumbra::testing_support
