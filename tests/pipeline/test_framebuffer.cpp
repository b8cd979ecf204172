// Tests of pipeline/framebuffer.h: colour formats and their load / store conversions, the
// layout of the storage, clears under the scissor and the write masks, and size limits.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/framebuffer.h"

using namespace penumbra;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

FramebufferDesc desc(int w, int h) {
  FramebufferDesc d;
  d.width = w;
  d.height = h;
  return d;
}

// The byte GL's unorm conversion (GL 4.6 §2.3.5.2, eq. 2.3) produces, computed in double
// from the mathematical definition: round(clamp(f, 0, 1) * 255).
std::uint8_t reference_unorm8(double f) {
  const double c = f < 0.0 ? 0.0 : (f > 1.0 ? 1.0 : f);
  return static_cast<std::uint8_t>(std::lround(c * 255.0));
}

std::uint8_t byte_at(const ColorTarget& t, int x, int y, int channel) {
  return t.rgba8()[(static_cast<std::size_t>(y) * static_cast<std::size_t>(t.width()) + static_cast<std::size_t>(x)) * 4 +
                   static_cast<std::size_t>(channel)];
}

DrawState scissored(int x, int y, int w, int h) {
  DrawState st;
  st.raster.scissor_test = true;
  st.raster.scissor.x = x;
  st.raster.scissor.y = y;
  st.raster.scissor.width = w;
  st.raster.scissor.height = h;
  return st;
}

bool inside(int x, int y, int rx, int ry, int rw, int rh) { return x >= rx && x < rx + rw && y >= ry && y < ry + rh; }

}  // namespace

// ---------------------------------------------------------------------------------------
// Formats and construction.

TEST(Framebuffer, FormatNames) {
  EXPECT_STREQ(to_string(ColorFormat::RGBA8), "RGBA8");
  EXPECT_STREQ(to_string(ColorFormat::RGBA32F), "RGBA32F");
  EXPECT_STREQ(to_string(ColorFormat::R32F), "R32F");
}

TEST(Framebuffer, DefaultDescHasOneRgba8TargetDepthAndStencil) {
  Framebuffer fb(5, 3);
  EXPECT_EQ(fb.width(), 5);
  EXPECT_EQ(fb.height(), 3);
  EXPECT_TRUE(fb.has_color(0));
  EXPECT_FALSE(fb.has_color(1));
  EXPECT_FALSE(fb.has_color(2));
  EXPECT_FALSE(fb.has_color(3));
  EXPECT_FALSE(fb.has_color(-1));
  EXPECT_FALSE(fb.has_color(kMaxColorTargets));
  EXPECT_TRUE(fb.has_depth());
  EXPECT_TRUE(fb.has_stencil());
  EXPECT_EQ(fb.color(0).format(), ColorFormat::RGBA8);
  EXPECT_EQ(fb.color(0).width(), 5);
  EXPECT_EQ(fb.color(0).height(), 3);
  const Rect b = fb.bounds();
  EXPECT_EQ(b.x, 0);
  EXPECT_EQ(b.y, 0);
  EXPECT_EQ(b.width, 5);
  EXPECT_EQ(b.height, 3);
}

TEST(Framebuffer, InitialContentsMatchGlDefaults) {
  // GL's initial clear values: colour (0,0,0,0), depth 1, stencil 0 (GL 4.6 §17.4.3).
  FramebufferDesc d = desc(4, 2);
  d.color[1] = ColorFormat::RGBA32F;
  d.color[2] = ColorFormat::R32F;
  Framebuffer fb(d);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      EXPECT_EQ(fb.depth(x, y), 1.0f);
      EXPECT_EQ(fb.stencil(x, y), 0);
      for (int t = 0; t < 2; ++t) EXPECT_EQ(fb.color(t).load(x, y), glm::vec4(0.0f));
      EXPECT_EQ(fb.color(2).load(x, y), glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
    }
}

TEST(Framebuffer, MixedFormatsAndOptionalDepthStencil) {
  FramebufferDesc d = desc(3, 2);
  d.color[0] = std::nullopt;
  d.color[1] = ColorFormat::RGBA32F;
  d.color[3] = ColorFormat::R32F;
  d.depth = false;
  d.stencil = false;
  Framebuffer fb(d);
  EXPECT_FALSE(fb.has_color(0));
  EXPECT_TRUE(fb.has_color(1));
  EXPECT_FALSE(fb.has_color(2));
  EXPECT_TRUE(fb.has_color(3));
  EXPECT_FALSE(fb.has_depth());
  EXPECT_FALSE(fb.has_stencil());
  EXPECT_TRUE(fb.depth_data().empty());
  EXPECT_TRUE(fb.stencil_data().empty());
  EXPECT_EQ(fb.color(1).format(), ColorFormat::RGBA32F);
  EXPECT_EQ(fb.color(3).format(), ColorFormat::R32F);
  EXPECT_EQ(fb.color(1).channels(), 4);
  EXPECT_EQ(fb.color(3).channels(), 1);
  EXPECT_EQ(fb.color(1).floats().size(), 3u * 2u * 4u);
  EXPECT_EQ(fb.color(3).floats().size(), 3u * 2u);
  EXPECT_TRUE(fb.color(1).rgba8().empty());
  // Clearing absent buffers is a no-op, not a crash.
  fb.clear_depth(0.5f);
  fb.clear_stencil(3);
  EXPECT_TRUE(fb.depth_data().empty());
}

TEST(Framebuffer, StorageSizesPerFormat) {
  ColorTarget a(ColorFormat::RGBA8, 7, 3), b(ColorFormat::RGBA32F, 7, 3), c(ColorFormat::R32F, 7, 3);
  EXPECT_EQ(a.rgba8().size(), 7u * 3u * 4u);
  EXPECT_TRUE(a.floats().empty());
  EXPECT_EQ(a.channels(), 4);
  EXPECT_EQ(b.floats().size(), 7u * 3u * 4u);
  EXPECT_EQ(c.floats().size(), 7u * 3u);
  Framebuffer fb(7, 3);
  EXPECT_EQ(fb.depth_data().size(), 21u);
  EXPECT_EQ(fb.stencil_data().size(), 21u);
}

TEST(Framebuffer, MissingTargetThrowsNamingIt) {
  Framebuffer fb(2, 2);
  try {
    (void)fb.color(2);
    FAIL() << "expected std::out_of_range";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("2"), std::string::npos) << e.what();
  }
  const Framebuffer& cfb = fb;
  EXPECT_THROW((void)cfb.color(1), std::out_of_range);
  EXPECT_THROW((void)cfb.color(-1), std::out_of_range);
  EXPECT_THROW(fb.clear_color(3, glm::vec4(1.0f)), std::out_of_range);
  // Also with a draw state, whose per-target masks must not be read for a target that
  // does not exist.
  const DrawState st;
  EXPECT_THROW(fb.clear_color(3, glm::vec4(1.0f), &st), std::out_of_range);
  EXPECT_THROW(fb.clear_color(kMaxColorTargets, glm::vec4(1.0f), &st), std::out_of_range);
  EXPECT_THROW(fb.clear_color(-1, glm::vec4(1.0f), &st), std::out_of_range);
}

TEST(Framebuffer, DefaultConstructedHasNoStorage) {
  Framebuffer fb;
  EXPECT_EQ(fb.width(), 0);
  EXPECT_EQ(fb.height(), 0);
  EXPECT_FALSE(fb.has_color(0));
  EXPECT_FALSE(fb.has_depth());
  EXPECT_FALSE(fb.has_stencil());
}

// ---------------------------------------------------------------------------------------
// Size limits: 1..16384 on each axis, and the error names the size asked for.

TEST(Framebuffer, SizeLimitsThrowWithTheSize) {
  auto expect_size_error = [](int w, int h) {
    const std::string size = std::to_string(w) + "x" + std::to_string(h);
    try {
      Framebuffer fb(w, h);
      ADD_FAILURE() << "no exception for " << size;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(size), std::string::npos) << e.what();
    }
    try {
      ColorTarget t(ColorFormat::RGBA32F, w, h);
      ADD_FAILURE() << "no exception for target " << size;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(size), std::string::npos) << e.what();
    }
  };
  expect_size_error(0, 4);
  expect_size_error(4, 0);
  expect_size_error(-3, 4);
  expect_size_error(4, -1);
  expect_size_error(16385, 1);
  expect_size_error(1, 16385);
}

TEST(Framebuffer, LargestSizesAreAccepted) {
  FramebufferDesc d = desc(16384, 1);
  d.stencil = false;
  EXPECT_NO_THROW(Framebuffer{d});
  d = desc(1, 16384);
  EXPECT_NO_THROW(Framebuffer{d});
  EXPECT_NO_THROW(Framebuffer(1, 1));
}

// ---------------------------------------------------------------------------------------
// Layout: row-major, row 0 at the bottom (GL window coordinates).

TEST(Framebuffer, RowMajorLayoutBottomRowFirst) {
  Framebuffer fb(4, 3);
  EXPECT_EQ(fb.index(0, 0), 0u);
  EXPECT_EQ(fb.index(3, 0), 3u);
  EXPECT_EQ(fb.index(0, 1), 4u);
  EXPECT_EQ(fb.index(2, 2), 10u);
  fb.depth(2, 1) = 0.25f;
  fb.stencil(1, 2) = 9;
  EXPECT_EQ(fb.depth_data()[6], 0.25f);
  EXPECT_EQ(fb.stencil_data()[9], 9);
  ColorTarget& c = fb.color(0);
  c.store(3, 2, glm::vec4(1.0f, 0.0f, 1.0f, 0.0f));
  EXPECT_EQ(c.rgba8()[11 * 4 + 0], 255);
  EXPECT_EQ(c.rgba8()[11 * 4 + 1], 0);
  EXPECT_EQ(c.rgba8()[11 * 4 + 2], 255);
  EXPECT_EQ(c.rgba8()[11 * 4 + 3], 0);
  ColorTarget f(ColorFormat::RGBA32F, 4, 3);
  f.store(1, 2, glm::vec4(1.0f, 2.0f, 3.0f, 4.0f));
  EXPECT_EQ(f.floats()[9 * 4 + 0], 1.0f);
  EXPECT_EQ(f.floats()[9 * 4 + 3], 4.0f);
  ColorTarget r(ColorFormat::R32F, 4, 3);
  r.store(2, 1, glm::vec4(-7.5f, 1.0f, 1.0f, 1.0f));
  EXPECT_EQ(r.floats()[6], -7.5f);
}

// ---------------------------------------------------------------------------------------
// RGBA8 conversion (GL 4.6 §2.3.5.1 / §2.3.5.2): store is round(clamp(f) * 255), load is c / 255.

TEST(Rgba8, LoadEndpointsAreExact) {
  ColorTarget t(ColorFormat::RGBA8, 1, 1);
  t.store(0, 0, glm::vec4(0.0f, 1.0f, 0.0f, 1.0f));
  const glm::vec4 v = t.load(0, 0);
  EXPECT_EQ(v.r, 0.0f);
  EXPECT_EQ(v.g, 1.0f);  // 255 must read back as exactly 1 (a DstAlpha factor of 1 is exact)
  EXPECT_EQ(v.a, 1.0f);
}

TEST(Rgba8, EveryByteRoundTripsAndLoadsAsByteOver255) {
  ColorTarget t(ColorFormat::RGBA8, 1, 1);
  for (int c = 0; c < 256; ++c) {
    const float f = static_cast<float>(c) / 255.0f;
    t.store(0, 0, glm::vec4(f, f, f, f));
    for (int k = 0; k < 4; ++k) ASSERT_EQ(byte_at(t, 0, 0, k), c) << "channel " << k;
    const glm::vec4 v = t.load(0, 0);
    // Within float rounding of c / 255 (a few ulp).
    EXPECT_NEAR(v.r, static_cast<double>(c) / 255.0, 1e-7) << c;
    // Reloading and storing what was loaded is stable.
    t.store(0, 0, v);
    ASSERT_EQ(byte_at(t, 0, 0, 0), c);
  }
}

TEST(Rgba8, RoundsToNearestAroundHalfStepBoundaries) {
  // Values just below (k + 0.5) / 255 round to k, just above to k + 1.
  ColorTarget t(ColorFormat::RGBA8, 1, 1);
  for (int k = 0; k < 255; ++k) {
    const double b = (k + 0.5) / 255.0;
    const float below = static_cast<float>(b - 1e-5), above = static_cast<float>(b + 1e-5);
    t.store(0, 0, glm::vec4(below, above, below, above));
    ASSERT_EQ(byte_at(t, 0, 0, 0), k) << "below boundary " << k;
    ASSERT_EQ(byte_at(t, 0, 0, 1), k + 1) << "above boundary " << k;
    ASSERT_EQ(byte_at(t, 0, 0, 0), reference_unorm8(below));
    ASSERT_EQ(byte_at(t, 0, 0, 1), reference_unorm8(above));
  }
}

TEST(Rgba8, StoreMatchesReferenceOnAFineSweep) {
  ColorTarget t(ColorFormat::RGBA8, 1, 1);
  for (int i = -200; i <= 10200; ++i) {
    const float f = static_cast<float>(i) * 1.0e-4f + 0.3e-5f;  // never exactly on a tie
    t.store(0, 0, glm::vec4(f));
    ASSERT_EQ(byte_at(t, 0, 0, 0), reference_unorm8(f)) << f;
  }
}

TEST(Rgba8, ClampsOutOfRangeAndNonFinite) {
  ColorTarget t(ColorFormat::RGBA8, 1, 1);
  EXPECT_FALSE(t.store(0, 0, glm::vec4(-0.5f, 1.5f, -1e30f, 7.0f)));
  EXPECT_EQ(byte_at(t, 0, 0, 0), 0);
  EXPECT_EQ(byte_at(t, 0, 0, 1), 255);
  EXPECT_EQ(byte_at(t, 0, 0, 2), 0);
  EXPECT_EQ(byte_at(t, 0, 0, 3), 255);
  // +-Inf clamp like any out-of-range value; NaN stores 0 and is reported (contract 3).
  t.store(0, 0, glm::vec4(kInf, -kInf, 0.5f, 0.5f));
  EXPECT_EQ(byte_at(t, 0, 0, 0), 255);
  EXPECT_EQ(byte_at(t, 0, 0, 1), 0);
  t.store(0, 0, glm::vec4(1.0f));
  EXPECT_TRUE(t.store(0, 0, glm::vec4(kNaN, 1.0f, kNaN, 1.0f)));
  EXPECT_EQ(byte_at(t, 0, 0, 0), 0);
  EXPECT_EQ(byte_at(t, 0, 0, 1), 255);
  EXPECT_EQ(byte_at(t, 0, 0, 2), 0);
}

// The four-channel conversion of the RGBA8 store (SSE2 where available) against the scalar
// reference: the same bytes and the same NaN report for random bit patterns (every class:
// NaN with any payload and sign, +-Inf, denormals, negatives, > 1), the specials, and the
// floats around every rounding boundary (k + 0.5) / 255 and around 0 and 1.
TEST(Rgba8, FourChannelConversionEqualsScalarReference) {
  std::vector<float> v = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, kNaN, -kNaN, kInf, -kInf, FLT_MAX, -FLT_MAX, FLT_MIN,
                          -FLT_MIN, std::numeric_limits<float>::denorm_min(), 1.0f / 255.0f, 254.5f / 255.0f};
  for (int k = 0; k <= 255; ++k) {
    float f = (static_cast<float>(k) + 0.5f) / 255.0f;
    for (int i = 0; i < 16; ++i) f = std::nextafter(f, -1.0f);
    for (int i = 0; i < 33; ++i, f = std::nextafter(f, 2.0f)) v.push_back(f);
  }
  for (const float edge : {0.0f, 1.0f}) {
    float f = edge;
    for (int i = 0; i < 16; ++i) f = std::nextafter(f, -1.0f);
    for (int i = 0; i < 33; ++i, f = std::nextafter(f, 2.0f)) v.push_back(f);
  }
  std::uint64_t state = 0x9E3779B97F4A7C15ull;   // splitmix64: fixed seed, so the test is repeatable
  auto next = [&] {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  for (int i = 0; i < 200000; ++i) {
    const auto bits = static_cast<std::uint32_t>(next());
    float f;
    std::memcpy(&f, &bits, 4);
    v.push_back(f);
    v.push_back(static_cast<float>(next() >> 40) * 0x1.0p-23f - 0.5f);   // dense in [-0.5, 1.5)
  }
  int nan_groups = 0;
  for (std::size_t i = 0; i + 4 <= v.size(); ++i) {   // every window of 4: each value in every lane
    std::uint8_t simd[4], scalar[4];
    const bool a = to_unorm8x4(&v[i], simd), b = to_unorm8x4_scalar(&v[i], scalar);
    ASSERT_EQ(a, b) << "NaN report at " << i;
    for (int k = 0; k < 4; ++k) ASSERT_EQ(simd[k], scalar[k]) << "value " << v[i + k] << " in lane " << k;
    nan_groups += a;
  }
  EXPECT_GT(nan_groups, 4);   // the NaN lanes were exercised
}

TEST(Rgba8, FiniteStoresAreNotReportedAsSanitized) {
  ColorTarget t(ColorFormat::RGBA8, 1, 1);
  EXPECT_FALSE(t.store(0, 0, glm::vec4(0.25f, 0.5f, 0.75f, 1.0f)));
}

// ---------------------------------------------------------------------------------------
// Float formats: values are stored as given; NaN -> 0, +-Inf -> +-FLT_MAX (contract 3).

TEST(Rgba32f, StoresExactValuesIncludingOutOfUnitRange) {
  ColorTarget t(ColorFormat::RGBA32F, 2, 2);
  const glm::vec4 v(-3.25f, 1.0e20f, 0.1f, 12345.678f);
  EXPECT_FALSE(t.store(1, 1, v));
  EXPECT_EQ(t.load(1, 1), v);
  EXPECT_EQ(t.load(0, 0), glm::vec4(0.0f));
  const float denorm = std::numeric_limits<float>::denorm_min();
  t.store(0, 1, glm::vec4(denorm, -0.0f, FLT_MAX, -FLT_MAX));
  EXPECT_EQ(t.load(0, 1).r, denorm);
  EXPECT_EQ(t.load(0, 1).b, FLT_MAX);
  EXPECT_EQ(t.load(0, 1).a, -FLT_MAX);
}

TEST(Rgba32f, NonFiniteValuesAreSanitizedAndReported) {
  ColorTarget t(ColorFormat::RGBA32F, 1, 1);
  EXPECT_TRUE(t.store(0, 0, glm::vec4(kNaN, kInf, -kInf, 0.5f)));
  const glm::vec4 v = t.load(0, 0);
  EXPECT_EQ(v.r, 0.0f);
  EXPECT_EQ(v.g, FLT_MAX);
  EXPECT_EQ(v.b, -FLT_MAX);
  EXPECT_EQ(v.a, 0.5f);
  for (float f : t.floats()) EXPECT_TRUE(std::isfinite(f));
}

TEST(R32f, StoresRedOnlyAndLoadsAsRed001) {
  ColorTarget t(ColorFormat::R32F, 2, 1);
  EXPECT_FALSE(t.store(1, 0, glm::vec4(0.625f, kNaN, kInf, -kInf)));  // only red is stored or checked
  EXPECT_EQ(t.load(1, 0), glm::vec4(0.625f, 0.0f, 0.0f, 1.0f));
  EXPECT_TRUE(t.store(0, 0, glm::vec4(kInf, 0.0f, 0.0f, 0.0f)));
  EXPECT_EQ(t.load(0, 0).r, FLT_MAX);
  EXPECT_TRUE(t.store(0, 0, glm::vec4(kNaN, 0.0f, 0.0f, 0.0f)));
  EXPECT_EQ(t.load(0, 0).r, 0.0f);
}

// ---------------------------------------------------------------------------------------
// Colour write masks (glColorMask: bit 0 = red ... bit 3 = alpha).

TEST(ColorMaskBits, Accessors) {
  ColorMask all;
  EXPECT_EQ(all.bits, 0xF);
  EXPECT_TRUE(all.any());
  for (int c = 0; c < 4; ++c) EXPECT_TRUE(all.channel(c));
  EXPECT_FALSE(ColorMask::none().any());
  ColorMask m{0b1010};
  EXPECT_FALSE(m.channel(0));
  EXPECT_TRUE(m.channel(1));
  EXPECT_FALSE(m.channel(2));
  EXPECT_TRUE(m.channel(3));
}

TEST(ColorMaskBits, StoreWritesOnlyEnabledChannelsInEveryFormat) {
  ColorTarget a(ColorFormat::RGBA8, 1, 1), b(ColorFormat::RGBA32F, 1, 1), c(ColorFormat::R32F, 1, 1);
  const glm::vec4 old(0.2f, 0.4f, 0.6f, 0.8f), neu(1.0f, 1.0f, 1.0f, 1.0f);
  a.store(0, 0, old);
  b.store(0, 0, old);
  c.store(0, 0, old);
  a.store(0, 0, neu, ColorMask{0b0101});
  b.store(0, 0, neu, ColorMask{0b0101});
  EXPECT_EQ(byte_at(a, 0, 0, 0), 255);
  EXPECT_EQ(byte_at(a, 0, 0, 1), reference_unorm8(0.4));
  EXPECT_EQ(byte_at(a, 0, 0, 2), 255);
  EXPECT_EQ(byte_at(a, 0, 0, 3), reference_unorm8(0.8));
  EXPECT_EQ(b.load(0, 0), glm::vec4(1.0f, 0.4f, 1.0f, 0.8f));
  c.store(0, 0, neu, ColorMask{0b1110});  // red masked: R32F unchanged
  EXPECT_EQ(c.load(0, 0).r, 0.2f);
  c.store(0, 0, neu, ColorMask{0b0001});
  EXPECT_EQ(c.load(0, 0).r, 1.0f);
  a.store(0, 0, glm::vec4(0.0f), ColorMask::none());
  EXPECT_EQ(byte_at(a, 0, 0, 0), 255);
}

// ---------------------------------------------------------------------------------------
// Clears (GL 4.6 §17.4.3): the scissor and the write masks apply; nothing else does.

TEST(Clear, ColorWholeBufferWithoutState) {
  FramebufferDesc d = desc(3, 2);
  d.color[1] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  fb.clear_color(0, glm::vec4(1.0f, 0.25f, 0.0f, 1.0f));
  fb.clear_color(1, glm::vec4(-2.0f, 3.5f, 0.125f, 9.0f));
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) {
      EXPECT_EQ(byte_at(fb.color(0), x, y, 0), 255);
      EXPECT_EQ(byte_at(fb.color(0), x, y, 1), 64);  // 63.75 rounds to nearest
      EXPECT_EQ(byte_at(fb.color(0), x, y, 2), 0);
      EXPECT_EQ(fb.color(1).load(x, y), glm::vec4(-2.0f, 3.5f, 0.125f, 9.0f));
    }
}

TEST(Clear, ColorHonoursScissor) {
  Framebuffer fb(6, 5);
  const DrawState st = scissored(1, 2, 3, 2);
  fb.clear_color(0, glm::vec4(1.0f), &st);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 6; ++x)
      EXPECT_EQ(byte_at(fb.color(0), x, y, 0), inside(x, y, 1, 2, 3, 2) ? 255 : 0) << x << "," << y;
}

TEST(Clear, ScissorRectIgnoredWhenScissorTestDisabled) {
  Framebuffer fb(4, 4);
  DrawState st = scissored(0, 0, 1, 1);
  st.raster.scissor_test = false;
  fb.clear_color(0, glm::vec4(1.0f), &st);
  fb.clear_depth(0.25f, &st);
  fb.clear_stencil(7, &st);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      EXPECT_EQ(byte_at(fb.color(0), x, y, 3), 255);
      EXPECT_EQ(fb.depth(x, y), 0.25f);
      EXPECT_EQ(fb.stencil(x, y), 7);
    }
}

TEST(Clear, ScissorPartlyOutsideIsClippedAndFullyOutsideClearsNothing) {
  Framebuffer fb(4, 4);
  DrawState st = scissored(-2, 2, 4, 10);
  fb.clear_color(0, glm::vec4(1.0f), &st);
  fb.clear_depth(0.0f, &st);
  fb.clear_stencil(1, &st);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      const bool in = x < 2 && y >= 2;
      EXPECT_EQ(byte_at(fb.color(0), x, y, 0), in ? 255 : 0);
      EXPECT_EQ(fb.depth(x, y), in ? 0.0f : 1.0f);
      EXPECT_EQ(fb.stencil(x, y), in ? 1 : 0);
    }
  Framebuffer fb2(4, 4);
  const DrawState out = scissored(4, 0, 3, 3);
  fb2.clear_color(0, glm::vec4(1.0f), &out);
  fb2.clear_depth(0.0f, &out);
  fb2.clear_stencil(1, &out);
  for (std::uint8_t b : fb2.color(0).rgba8()) EXPECT_EQ(b, 0);
  for (float z : fb2.depth_data()) EXPECT_EQ(z, 1.0f);
  for (std::uint8_t s : fb2.stencil_data()) EXPECT_EQ(s, 0);
  const DrawState empty = scissored(1, 1, 0, 2);
  fb2.clear_color(0, glm::vec4(1.0f), &empty);
  for (std::uint8_t b : fb2.color(0).rgba8()) EXPECT_EQ(b, 0);
}

TEST(Clear, ColorHonoursPerTargetMasks) {
  FramebufferDesc d = desc(2, 2);
  d.color[1] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  fb.clear_color(0, glm::vec4(0.2f, 0.4f, 0.6f, 0.8f));
  fb.clear_color(1, glm::vec4(0.2f, 0.4f, 0.6f, 0.8f));
  DrawState st;
  st.color_mask[0] = ColorMask{0b1001};
  st.color_mask[1] = ColorMask{0b0110};
  fb.clear_color(0, glm::vec4(1.0f), &st);
  fb.clear_color(1, glm::vec4(1.0f), &st);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) {
      EXPECT_EQ(byte_at(fb.color(0), x, y, 0), 255);
      EXPECT_EQ(byte_at(fb.color(0), x, y, 1), reference_unorm8(0.4));
      EXPECT_EQ(byte_at(fb.color(0), x, y, 2), reference_unorm8(0.6));
      EXPECT_EQ(byte_at(fb.color(0), x, y, 3), 255);
      EXPECT_EQ(fb.color(1).load(x, y), glm::vec4(0.2f, 1.0f, 1.0f, 0.8f));
    }
  st.color_mask[0] = ColorMask::none();
  fb.clear_color(0, glm::vec4(0.0f), &st);
  EXPECT_EQ(byte_at(fb.color(0), 1, 1, 0), 255);
}

TEST(Clear, ColorNonFiniteIntoFloatTargetIsSanitized) {
  FramebufferDesc d = desc(2, 2);
  d.color[0] = ColorFormat::RGBA32F;
  d.color[1] = ColorFormat::R32F;
  Framebuffer fb(d);
  fb.clear_color(0, glm::vec4(kNaN, kInf, -kInf, 1.0f));
  fb.clear_color(1, glm::vec4(kNaN));
  for (float f : fb.color(0).floats()) EXPECT_TRUE(std::isfinite(f));
  for (float f : fb.color(1).floats()) EXPECT_EQ(f, 0.0f);
  EXPECT_EQ(fb.color(0).load(1, 1), glm::vec4(0.0f, FLT_MAX, -FLT_MAX, 1.0f));
}

TEST(Clear, DepthIsClampedToUnitRange) {
  // glClearDepth clamps its value to [0, 1] (GL 4.6 §17.4.3).
  Framebuffer fb(2, 2);
  fb.clear_depth(1.5f);
  for (float z : fb.depth_data()) EXPECT_EQ(z, 1.0f);
  fb.clear_depth(-0.75f);
  for (float z : fb.depth_data()) EXPECT_EQ(z, 0.0f);
  fb.clear_depth(0.375f);
  for (float z : fb.depth_data()) EXPECT_EQ(z, 0.375f);
  fb.clear_depth(kInf);
  for (float z : fb.depth_data()) EXPECT_EQ(z, 1.0f);
  fb.clear_depth(-kInf);
  for (float z : fb.depth_data()) EXPECT_EQ(z, 0.0f);
  fb.clear_depth(kNaN);
  for (float z : fb.depth_data()) EXPECT_TRUE(z >= 0.0f && z <= 1.0f);  // never NaN
}

TEST(Clear, DepthHonoursDepthMaskAndScissor) {
  Framebuffer fb(4, 3);
  DrawState st;
  st.depth.write = false;
  fb.clear_depth(0.0f, &st);
  for (float z : fb.depth_data()) EXPECT_EQ(z, 1.0f);
  // The depth test being disabled does not matter to glClear, only the mask does.
  st.depth.write = true;
  st.depth.test = false;
  st.raster.scissor_test = true;
  st.raster.scissor.x = 2;
  st.raster.scissor.y = 1;
  st.raster.scissor.width = 5;
  st.raster.scissor.height = 1;
  fb.clear_depth(0.5f, &st);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) EXPECT_EQ(fb.depth(x, y), (x >= 2 && y == 1) ? 0.5f : 1.0f) << x << "," << y;
}

TEST(Clear, StencilHonoursFrontWriteMaskBits) {
  // glClear uses the front stencil write mask (GL 4.6 §17.4.3): masked-out bits keep their value.
  Framebuffer fb(3, 2);
  fb.clear_stencil(0xF0);
  DrawState st;
  st.stencil.front.write_mask = 0x3C;
  st.stencil.back.write_mask = 0x00;  // must not matter
  fb.clear_stencil(0x0F, &st);
  for (std::uint8_t s : fb.stencil_data()) EXPECT_EQ(s, 0xCC);  // (0xF0 & ~0x3C) | (0x0F & 0x3C)
  st.stencil.front.write_mask = 0x00;
  fb.clear_stencil(0xFF, &st);
  for (std::uint8_t s : fb.stencil_data()) EXPECT_EQ(s, 0xCC);
  // Stencil test enable has no effect on clears.
  st.stencil.test = true;
  st.stencil.front.write_mask = 0xFF;
  fb.clear_stencil(0x01, &st);
  for (std::uint8_t s : fb.stencil_data()) EXPECT_EQ(s, 0x01);
}

TEST(Clear, StencilHonoursScissor) {
  Framebuffer fb(5, 4);
  const DrawState st = scissored(0, 3, 2, 1);
  fb.clear_stencil(0xAB, &st);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) EXPECT_EQ(fb.stencil(x, y), inside(x, y, 0, 3, 2, 1) ? 0xAB : 0);
}

TEST(Clear, ClearsAreIndependent) {
  // Clearing colour touches neither depth nor stencil, and so on.
  Framebuffer fb(2, 2);
  fb.clear_color(0, glm::vec4(1.0f));
  EXPECT_EQ(fb.depth(0, 0), 1.0f);
  EXPECT_EQ(fb.stencil(0, 0), 0);
  fb.clear_depth(0.25f);
  fb.clear_stencil(5);
  EXPECT_EQ(byte_at(fb.color(0), 1, 1, 2), 255);
  EXPECT_EQ(fb.depth(1, 1), 0.25f);
  EXPECT_EQ(fb.stencil(1, 1), 5);
}

// ---------------------------------------------------------------------------------------
// Rectangles.

TEST(RectOps, IntersectAndEmpty) {
  const Rect a{0, 0, 10, 10}, b{5, 6, 10, 10};
  const Rect i = intersect(a, b);
  EXPECT_EQ(i.x, 5);
  EXPECT_EQ(i.y, 6);
  EXPECT_EQ(i.width, 5);
  EXPECT_EQ(i.height, 4);
  EXPECT_FALSE(i.empty());
  const Rect inner{2, 3, 1, 1};
  const Rect j = intersect(a, inner);
  EXPECT_EQ(j.x, 2);
  EXPECT_EQ(j.y, 3);
  EXPECT_EQ(j.width, 1);
  EXPECT_EQ(j.height, 1);
  EXPECT_TRUE(intersect(a, Rect{10, 0, 5, 5}).empty());   // touching edges share no pixel
  EXPECT_TRUE(intersect(a, Rect{-5, -5, 5, 20}).empty());
  EXPECT_TRUE(intersect(a, Rect{20, 20, 1, 1}).empty());
  EXPECT_TRUE((Rect{0, 0, 0, 5}).empty());
  EXPECT_TRUE((Rect{0, 0, 5, -1}).empty());
  EXPECT_FALSE((Rect{-3, -3, 1, 1}).empty());
}
