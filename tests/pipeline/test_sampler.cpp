// Tests for pipeline/sampler.h: the pinned texel-selection rule (8-bit weights), wrap modes,
// nearest and linear filtering, depth comparison and PCF, cube lookups, texelFetch and
// robustness against NaN and Inf coordinates.
#include "pipeline/sampler.h"

#include <cfloat>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace penumbra {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// R32F texture whose texel (x, y) holds x + 10 y: a filtered value names its footprint.
Texture2D ramp(int w, int h) {
  Texture2D t(TextureFormat::R32F, w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) t.set(x, y, glm::vec4(static_cast<float>(x + 10 * y)));
  return t;
}

Sampler make_sampler(Filter f, Wrap ws, Wrap wt = Wrap::ClampToEdge) {
  Sampler s;
  s.mag_filter = s.min_filter = f;
  s.wrap_s = ws;
  s.wrap_t = wt;
  return s;
}

// Texture coordinate whose linear footprint starts at texel i0 with weight frac along an
// axis of `size` texels: u' = s * size - 0.5 = i0 + frac.
float coord_for(float i0_plus_frac, int size) { return (i0_plus_frac + 0.5f) / static_cast<float>(size); }

TEST(Sampler, DefaultsAreGls) {
  const Sampler s;
  EXPECT_EQ(s.wrap_s, Wrap::Repeat);
  EXPECT_EQ(s.wrap_t, Wrap::Repeat);
  EXPECT_EQ(s.mag_filter, Filter::Linear);
  EXPECT_EQ(s.border_color, glm::vec4(0.0f));
  EXPECT_FALSE(s.compare);
  EXPECT_EQ(s.compare_func, CompareFunc::LEqual);
}

// ---- The pinned rule ---------------------------------------------------------------------

TEST(LinearFootprint, FollowsTheRule) {
  // u = 0.375 * 4 = 1.5, u' = 1.0: texel 1 with weight 0.
  LinearFootprint f = linear_footprint(0.375f, 4);
  EXPECT_EQ(f.i0, 1);
  EXPECT_EQ(f.frac, 0.0f);
  // u = 2, u' = 1.5.
  f = linear_footprint(0.5f, 4);
  EXPECT_EQ(f.i0, 1);
  EXPECT_EQ(f.frac, 0.5f);
  // Negative: s = 0 -> u' = -0.5 -> i0 = -1, frac = 0.5.
  f = linear_footprint(0.0f, 4);
  EXPECT_EQ(f.i0, -1);
  EXPECT_EQ(f.frac, 0.5f);
  // s = -0.25 on 4 texels: u = -1, u' = -1.5.
  f = linear_footprint(-0.25f, 4);
  EXPECT_EQ(f.i0, -2);
  EXPECT_EQ(f.frac, 0.5f);
}

TEST(LinearFootprint, WeightsAreQuantizedTo8BitsByTruncation) {
  // Exactly on step 129: kept.
  EXPECT_EQ(linear_footprint(coord_for(1.0f + 129.0f / 256.0f, 4), 4).frac, 129.0f / 256.0f);
  // Three quarters of the way from step 128 to 129: the lower step.
  const float between = coord_for(1.0f + 128.75f / 256.0f, 4);
  ASSERT_EQ(between * 4.0f - 0.5f, 1.0f + 128.75f / 256.0f);  // the coordinate is exact
  EXPECT_EQ(linear_footprint(between, 4).frac, 128.0f / 256.0f);
  EXPECT_EQ(linear_footprint(between, 4).i0, 1);
  // Just below a step (one float ulp of the coordinate): still the lower step.
  const float just_below = std::nextafter(coord_for(1.0f + 129.0f / 256.0f, 4), 0.0f);
  EXPECT_EQ(linear_footprint(just_below, 4).frac, 128.0f / 256.0f);
  // The top: 255.9/256 -> 255/256, never 1.
  EXPECT_EQ(linear_footprint(coord_for(2.0f + 255.9f / 256.0f, 4), 4).frac, 255.0f / 256.0f);
  // A tiny negative u' rounds u' - floor(u') up to 1 in float; frac is still 255/256.
  const LinearFootprint edge = linear_footprint(std::nextafter(0.5f, 0.0f), 1);
  EXPECT_EQ(edge.i0, -1);
  EXPECT_EQ(edge.frac, 255.0f / 256.0f);
  EXPECT_EQ(kSubTexelBits, 8);
}

TEST(LinearFootprint, QuantizationShowsInFilteredValues) {
  // Two texels 0 and 1, clamped: the filtered value is exactly the quantized weight.
  const Texture2D t = ramp(2, 1);
  const Sampler s = make_sampler(Filter::Linear, Wrap::ClampToEdge);
  const float between = coord_for(0.0f + 100.6f / 256.0f, 2);
  EXPECT_EQ(texture(t, s, {between, 0.5f}).x, 100.0f / 256.0f);
  EXPECT_EQ(texture(t, s, {coord_for(100.0f / 256.0f, 2), 0.5f}).x, 100.0f / 256.0f);
  EXPECT_EQ(texture(t, s, {coord_for(101.0f / 256.0f, 2), 0.5f}).x, 101.0f / 256.0f);
}

TEST(NearestTexel, FloorOfScaledCoordinate) {
  EXPECT_EQ(nearest_texel(0.3f, 4), 1);    // u = 1.2
  EXPECT_EQ(nearest_texel(0.25f, 4), 1);   // u = 1, exactly on the edge: the right texel
  EXPECT_EQ(nearest_texel(0.2499f, 4), 0);
  EXPECT_EQ(nearest_texel(-0.1f, 4), -1);  // u = -0.4
  EXPECT_EQ(nearest_texel(1.0f, 4), 4);    // wrapping decides what 4 means
}

// ---- Wrap modes (GL 4.6 table 8.20) -------------------------------------------------------

TEST(WrapTexel, Repeat) {
  EXPECT_EQ(wrap_texel(0, 4, Wrap::Repeat), 0);
  EXPECT_EQ(wrap_texel(3, 4, Wrap::Repeat), 3);
  EXPECT_EQ(wrap_texel(4, 4, Wrap::Repeat), 0);
  EXPECT_EQ(wrap_texel(9, 4, Wrap::Repeat), 1);
  EXPECT_EQ(wrap_texel(-1, 4, Wrap::Repeat), 3);
  EXPECT_EQ(wrap_texel(-4, 4, Wrap::Repeat), 0);
  EXPECT_EQ(wrap_texel(-5, 4, Wrap::Repeat), 3);
  EXPECT_EQ(wrap_texel(-13, 5, Wrap::Repeat), 2);
}

TEST(WrapTexel, MirroredRepeat) {
  // Period 2·size: 0 1 2 3 | 3 2 1 0 | 0 1 2 3 ..., mirrored about -0.5 as well.
  const int expected[] = {0, 1, 2, 3, 3, 2, 1, 0};  // for i mod 8
  for (int i = -16; i < 16; ++i)
    EXPECT_EQ(wrap_texel(i, 4, Wrap::MirroredRepeat), expected[((i % 8) + 8) % 8]) << i;
  EXPECT_EQ(wrap_texel(-1, 4, Wrap::MirroredRepeat), 0);
  EXPECT_EQ(wrap_texel(-4, 4, Wrap::MirroredRepeat), 3);
  EXPECT_EQ(wrap_texel(-5, 4, Wrap::MirroredRepeat), 3);
  EXPECT_EQ(wrap_texel(4, 4, Wrap::MirroredRepeat), 3);
  EXPECT_EQ(wrap_texel(0, 1, Wrap::MirroredRepeat), 0);
  EXPECT_EQ(wrap_texel(-1, 1, Wrap::MirroredRepeat), 0);
}

TEST(WrapTexel, ClampToEdgeAndBorder) {
  EXPECT_EQ(wrap_texel(-5, 4, Wrap::ClampToEdge), 0);
  EXPECT_EQ(wrap_texel(2, 4, Wrap::ClampToEdge), 2);
  EXPECT_EQ(wrap_texel(10, 4, Wrap::ClampToEdge), 3);
  EXPECT_EQ(wrap_texel(-5, 4, Wrap::ClampToBorder), -1);
  EXPECT_EQ(wrap_texel(2, 4, Wrap::ClampToBorder), 2);
  EXPECT_EQ(wrap_texel(10, 4, Wrap::ClampToBorder), 4);
}

TEST(Texture, NearestWithEachWrapMode) {
  const Texture2D t = ramp(4, 1);
  auto at = [&](Wrap w, float s) { return texture(t, make_sampler(Filter::Nearest, w), {s, 0.5f}).x; };
  EXPECT_EQ(at(Wrap::Repeat, 0.3f), 1.0f);
  EXPECT_EQ(at(Wrap::Repeat, -0.1f), 3.0f);   // u = -0.4 -> -1 -> 3
  EXPECT_EQ(at(Wrap::Repeat, -1.1f), 3.0f);   // u = -4.4 -> -5 -> 3
  EXPECT_EQ(at(Wrap::Repeat, 1.3f), 1.0f);    // u = 5.2 -> 5 -> 1
  EXPECT_EQ(at(Wrap::Repeat, 1.0f), 0.0f);
  EXPECT_EQ(at(Wrap::MirroredRepeat, 1.1f), 3.0f);   // u = 4.4 -> 4 -> 3
  EXPECT_EQ(at(Wrap::MirroredRepeat, 1.9f), 0.0f);   // u = 7.6 -> 7 -> 0
  EXPECT_EQ(at(Wrap::MirroredRepeat, -0.1f), 0.0f);  // -1 -> 0
  EXPECT_EQ(at(Wrap::MirroredRepeat, -0.6f), 2.0f);  // u = -2.4 -> -3 -> 2
  EXPECT_EQ(at(Wrap::ClampToEdge, -3.0f), 0.0f);
  EXPECT_EQ(at(Wrap::ClampToEdge, 1.0f), 3.0f);
  EXPECT_EQ(at(Wrap::ClampToEdge, 7.0f), 3.0f);
}

TEST(Texture, ClampToBorderReadsTheBorderInTheTexturesFormat) {
  Sampler s = make_sampler(Filter::Nearest, Wrap::ClampToBorder, Wrap::ClampToBorder);
  s.border_color = glm::vec4(0.25f, 1.5f, -0.5f, 0.75f);

  Texture2D rgba(TextureFormat::RGBA32F, 2, 2);
  rgba.set(0, 0, glm::vec4(9.0f));
  EXPECT_EQ(texture(rgba, s, {0.25f, 0.25f}), glm::vec4(9.0f));
  EXPECT_EQ(texture(rgba, s, {-0.01f, 0.25f}), s.border_color);
  EXPECT_EQ(texture(rgba, s, {0.25f, 1.0f}), s.border_color);
  // RGBA8: clamped to [0, 1] (GL 4.6 §8.14.2).
  const Texture2D u(TextureFormat::RGBA8, 2, 2);
  EXPECT_EQ(texture(u, s, {1.5f, 0.5f}), glm::vec4(0.25f, 1.0f, 0.0f, 0.75f));
  // Single channel: (r, 0, 0, 1).
  const Texture2D r = ramp(2, 2);
  EXPECT_EQ(texture(r, s, {-2.0f, 0.5f}), glm::vec4(0.25f, 0.0f, 0.0f, 1.0f));
  // A NaN border reads as 0.
  s.border_color = glm::vec4(kNaN);
  EXPECT_EQ(texture(rgba, s, {-1.0f, -1.0f}), glm::vec4(0.0f));
}

TEST(Texture, LinearAtTheEdgeForEachWrapMode) {
  // 4 texels 0..3; s = 0 puts u' at -0.5: texels -1 and 0 with weight 1/2 each.
  const Texture2D t = ramp(4, 1);
  auto at = [&](Wrap w) {
    Sampler s = make_sampler(Filter::Linear, w);
    s.border_color = glm::vec4(10.0f);
    return texture(t, s, {0.0f, 0.5f}).x;
  };
  EXPECT_EQ(at(Wrap::Repeat), 1.5f);          // (3 + 0) / 2
  EXPECT_EQ(at(Wrap::MirroredRepeat), 0.0f);  // (0 + 0) / 2
  EXPECT_EQ(at(Wrap::ClampToEdge), 0.0f);
  EXPECT_EQ(at(Wrap::ClampToBorder), 5.0f);   // (10 + 0) / 2
}

TEST(Texture, WrapSAndWrapTAreIndependent) {
  const Texture2D t = ramp(4, 4);
  const Sampler s = make_sampler(Filter::Nearest, Wrap::Repeat, Wrap::ClampToEdge);
  // s = -0.1 repeats to x = 3; t = -0.1 clamps to y = 0.
  EXPECT_EQ(texture(t, s, {-0.1f, -0.1f}).x, 3.0f);
  // t = 1.1 clamps to y = 3, s = 1.1 repeats to x = 0.
  EXPECT_EQ(texture(t, s, {1.1f, 1.1f}).x, 30.0f);
}

TEST(Texture, NearestVersusLinearHandComputed) {
  // Texels (x, y): (0,0)=0, (1,0)=1, (0,1)=2, (1,1)=4. Row 0 is t near 0.
  Texture2D t(TextureFormat::R32F, 2, 2);
  t.set(0, 0, glm::vec4(0.0f));
  t.set(1, 0, glm::vec4(1.0f));
  t.set(0, 1, glm::vec4(2.0f));
  t.set(1, 1, glm::vec4(4.0f));
  // a = 0.25 (u' = 0.25 -> s = 0.375), b = 0.5 (v' = 0.5 -> t = 0.5).
  const glm::vec2 uv(0.375f, 0.5f);
  EXPECT_EQ(texture(t, make_sampler(Filter::Nearest, Wrap::ClampToEdge), uv).x, 2.0f);  // (0, 1)
  // 0.75·0.5·0 + 0.25·0.5·1 + 0.75·0.5·2 + 0.25·0.5·4 = 1.375
  EXPECT_EQ(texture(t, make_sampler(Filter::Linear, Wrap::ClampToEdge), uv).x, 1.375f);
  // Bottom row only, a = 0.75: 0.25·0 + 0.75·1.
  EXPECT_EQ(texture(t, make_sampler(Filter::Linear, Wrap::ClampToEdge), {coord_for(0.75f, 2), 0.0f}).x, 0.75f);
  // The filter is mag_filter (λ = 0, see sampler.h), whatever min_filter says.
  Sampler mixed = make_sampler(Filter::Linear, Wrap::ClampToEdge);
  mixed.min_filter = Filter::Nearest;
  EXPECT_EQ(texture(t, mixed, uv).x, 1.375f);
}

TEST(Texture, LinearOfAPlaneIsThePlane) {
  const Texture2D t = ramp(8, 8);
  const Sampler s = make_sampler(Filter::Linear, Wrap::ClampToEdge);
  const float fx = 37.0f / 256.0f, fy = 200.0f / 256.0f;
  const glm::vec4 v = texture(t, s, {coord_for(3.0f + fx, 8), coord_for(5.0f + fy, 8)});
  EXPECT_EQ(v.x, (3.0f + fx) + 10.0f * (5.0f + fy));
  EXPECT_EQ(v.y, 0.0f);
  EXPECT_EQ(v.w, 1.0f);
}

TEST(Texture, RgbaChannelsFilterIndependently) {
  Texture2D t(TextureFormat::RGBA32F, 2, 1);
  t.set(0, 0, glm::vec4(0.0f, 1.0f, 2.0f, 4.0f));
  t.set(1, 0, glm::vec4(4.0f, 3.0f, 2.0f, 0.0f));
  const glm::vec4 v = texture(t, make_sampler(Filter::Linear, Wrap::ClampToEdge), {coord_for(0.25f, 2), 0.5f});
  EXPECT_EQ(v, glm::vec4(1.0f, 1.5f, 2.0f, 3.0f));
}

// ---- Depth comparison (GL 4.6 §8.23.1) -----------------------------------------------------

TEST(TextureCompare, AllEightFunctionsNearest) {
  Texture2D d(TextureFormat::Depth32F, 1, 1);
  d.set(0, 0, glm::vec4(0.5f));
  struct Row { CompareFunc func; float below, equal, above; };  // ref = 0.25, 0.5, 0.75
  const Row rows[] = {
      {CompareFunc::Never, 0, 0, 0},   {CompareFunc::Less, 1, 0, 0},     {CompareFunc::Equal, 0, 1, 0},
      {CompareFunc::LEqual, 1, 1, 0},  {CompareFunc::Greater, 0, 0, 1},  {CompareFunc::NotEqual, 1, 0, 1},
      {CompareFunc::GEqual, 0, 1, 1},  {CompareFunc::Always, 1, 1, 1},
  };
  for (const Row& r : rows) {
    Sampler s = make_sampler(Filter::Nearest, Wrap::ClampToEdge);
    s.compare = true;
    s.compare_func = r.func;
    const int f = static_cast<int>(r.func);
    EXPECT_EQ(texture_compare(d, s, {0.5f, 0.5f, 0.25f}), r.below) << f;
    EXPECT_EQ(texture_compare(d, s, {0.5f, 0.5f, 0.5f}), r.equal) << f;
    EXPECT_EQ(texture_compare(d, s, {0.5f, 0.5f, 0.75f}), r.above) << f;
  }
}

// Depths (x, y): (0,0)=d00, (1,0)=d10, (0,1)=d01, (1,1)=d11.
Texture2D depth2x2(float d00, float d10, float d01, float d11) {
  Texture2D t(TextureFormat::Depth32F, 2, 2);
  t.set(0, 0, glm::vec4(d00));
  t.set(1, 0, glm::vec4(d10));
  t.set(0, 1, glm::vec4(d01));
  t.set(1, 1, glm::vec4(d11));
  return t;
}

TEST(TextureCompare, BilinearPcfIsTheExactWeightedFraction) {
  Sampler s = make_sampler(Filter::Linear, Wrap::ClampToEdge, Wrap::ClampToEdge);
  s.compare = true;
  s.compare_func = CompareFunc::LEqual;
  // ref 0.5 <= texel is lit for every texel but (0, 0): 1 - (1-a)(1-b).
  const Texture2D one_dark = depth2x2(0.2f, 0.6f, 0.6f, 0.8f);
  EXPECT_EQ(texture_compare(one_dark, s, {coord_for(0.25f, 2), coord_for(0.75f, 2), 0.5f}), 1.0f - 0.75f * 0.25f);
  // Checkerboard: lit (0,0) and (1,1): (1-a)(1-b) + ab.
  const Texture2D checker = depth2x2(0.9f, 0.1f, 0.1f, 0.9f);
  EXPECT_EQ(texture_compare(checker, s, {coord_for(0.25f, 2), coord_for(0.75f, 2), 0.5f}), 0.375f);
  // Fractions that are not "nice": a = 37/256, b = 201/256, exact in float.
  const float a = 37.0f / 256.0f, b = 201.0f / 256.0f;
  const double expected = (1.0 - a) * (1.0 - b) + double(a) * double(b);
  EXPECT_EQ(static_cast<double>(texture_compare(checker, s, {coord_for(a, 2), coord_for(b, 2), 0.5f})), expected);
  // A coordinate between quantization steps uses the lower step, in PCF too.
  const float a_between = 37.6f / 256.0f;
  EXPECT_EQ(static_cast<double>(texture_compare(checker, s, {coord_for(a_between, 2), coord_for(b, 2), 0.5f})),
            expected);
  // Nearest at the same spot: the single texel (0, 1), which is dark.
  Sampler n = s;
  n.mag_filter = n.min_filter = Filter::Nearest;
  EXPECT_EQ(texture_compare(checker, n, {coord_for(a, 2), coord_for(b, 2), 0.5f}), 0.0f);
}

TEST(TextureCompare, DepthReferenceAndTexelsAreClampedToUnitRange) {
  Sampler s = make_sampler(Filter::Nearest, Wrap::ClampToEdge);
  s.compare = true;
  Texture2D d(TextureFormat::Depth32F, 1, 1);
  d.set(0, 0, glm::vec4(1.0f));  // a cleared depth buffer
  s.compare_func = CompareFunc::LEqual;
  EXPECT_EQ(texture_compare(d, s, {0.5f, 0.5f, 1.5f}), 1.0f);  // 1.5 -> 1 <= 1
  EXPECT_EQ(texture_compare(d, s, {0.5f, 0.5f, kInf}), 1.0f);
  d.set(0, 0, glm::vec4(0.0f));
  s.compare_func = CompareFunc::Greater;
  EXPECT_EQ(texture_compare(d, s, {0.5f, 0.5f, -0.5f}), 0.0f);  // -0.5 -> 0 > 0 is false
  s.compare_func = CompareFunc::GEqual;
  EXPECT_EQ(texture_compare(d, s, {0.5f, 0.5f, -0.5f}), 1.0f);
  // Texel values outside [0, 1] are clamped too.
  d.set(0, 0, glm::vec4(1.5f));
  s.compare_func = CompareFunc::Less;
  EXPECT_EQ(texture_compare(d, s, {0.5f, 0.5f, 1.0f}), 0.0f);  // 1 < clamp(1.5) = 1 is false
  // A non-depth format compares unclamped.
  Texture2D r(TextureFormat::R32F, 1, 1);
  r.set(0, 0, glm::vec4(1.0f));
  s.compare_func = CompareFunc::LEqual;
  EXPECT_EQ(texture_compare(r, s, {0.5f, 0.5f, 1.5f}), 0.0f);
  // NaN reference counts as 0.
  d.set(0, 0, glm::vec4(0.0f));
  s.compare_func = CompareFunc::Equal;
  EXPECT_EQ(texture_compare(d, s, {0.5f, 0.5f, kNaN}), 1.0f);
}

TEST(TextureCompare, BorderDepthTakesPartInTheComparison) {
  Sampler s = make_sampler(Filter::Linear, Wrap::ClampToBorder, Wrap::ClampToBorder);
  s.compare = true;
  s.compare_func = CompareFunc::LEqual;
  const Texture2D d = depth2x2(0.0f, 0.0f, 0.0f, 0.0f);  // everything in the map is dark at ref 0.5
  s.border_color = glm::vec4(1.0f);                      // outside the map is lit
  // At (0, 0): the footprint is texels -1 and 0 on both axes; 3 of the 4 are border.
  EXPECT_EQ(texture_compare(d, s, {0.0f, 0.0f, 0.5f}), 0.75f);
  s.border_color = glm::vec4(0.0f);
  EXPECT_EQ(texture_compare(d, s, {0.0f, 0.0f, 0.5f}), 0.0f);
}

// ---- Cube maps ----------------------------------------------------------------------------

TEST(TextureCube, LooksUpTheSelectedFace) {
  TextureCube cube(TextureFormat::RGBA32F, 2);
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) cube.face(f).set(x, y, glm::vec4(static_cast<float>(f)));
  const Sampler s;
  EXPECT_EQ(texture(cube, s, {1, 0, 0}).x, 0.0f);
  EXPECT_EQ(texture(cube, s, {-1, 0, 0}).x, 1.0f);
  EXPECT_EQ(texture(cube, s, {0, 3, 0}).x, 2.0f);
  EXPECT_EQ(texture(cube, s, {0, -1, 0}).x, 3.0f);
  EXPECT_EQ(texture(cube, s, {0, 0, 1}).x, 4.0f);
  EXPECT_EQ(texture(cube, s, {0.2f, -0.3f, -1}).x, 5.0f);
  EXPECT_EQ(texture(cube, s, {0, 0, 0}).x, 0.0f);  // degenerate: +X
}

TEST(TextureCube, ClampsToEdgeWithinAFaceWhateverTheWrapMode) {
  TextureCube cube(TextureFormat::R32F, 4);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 4; ++y) cube.face(0).set(x, y, glm::vec4(static_cast<float>(x)));
  const Sampler repeat = make_sampler(Filter::Linear, Wrap::Repeat, Wrap::Repeat);
  // (1, 0, 1): +X by the tie rule, s = 0. Repeat would blend texels 3 and 0 (1.5).
  EXPECT_EQ(texture(cube, repeat, {1, 0, 1}).x, 0.0f);
  // (1, 0, -1): s = 1; clamped to texel 3.
  EXPECT_EQ(texture(cube, repeat, {1, 0, -1}).x, 3.0f);
  // The centre is the plain 2D lookup at (0.5, 0.5): texels 1 and 2 blended.
  EXPECT_EQ(texture(cube, repeat, {1, 0, 0}).x, 1.5f);
}

TEST(TextureCube, CompareUsesTheFourthComponentAsReference) {
  TextureCube cube(TextureFormat::Depth32F, 2);
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) cube.face(f).set(x, y, glm::vec4(0.1f * static_cast<float>(f + 1)));
  Sampler s;
  s.compare = true;
  s.compare_func = CompareFunc::LEqual;
  EXPECT_EQ(texture_compare(cube, s, {1, 0, 0, 0.05f}), 1.0f);    // 0.05 <= 0.1
  EXPECT_EQ(texture_compare(cube, s, {1, 0, 0, 0.15f}), 0.0f);    // 0.15 > 0.1
  EXPECT_EQ(texture_compare(cube, s, {0, 0, -1, 0.55f}), 1.0f);   // -Z holds 0.6
  EXPECT_EQ(texture_compare(cube, s, {0, 0, -1, 0.65f}), 0.0f);
  EXPECT_EQ(texture_compare(cube, s, {0, 0, -1, 2.0f}), 0.0f);    // clamped to 1, still > 0.6
}

// ---- texelFetch / textureSize -------------------------------------------------------------

TEST(TexelFetch, InRangeIsTheRawTexelOutOfRangeIsZero) {
  const Texture2D t = ramp(3, 2);
  EXPECT_EQ(texel_fetch(t, {2, 1}), glm::vec4(12.0f, 0.0f, 0.0f, 1.0f));
  EXPECT_EQ(texel_fetch(t, {0, 0}), t.fetch(0, 0));
  EXPECT_EQ(texel_fetch(t, {-1, 0}), glm::vec4(0.0f));
  EXPECT_EQ(texel_fetch(t, {3, 0}), glm::vec4(0.0f));
  EXPECT_EQ(texel_fetch(t, {0, 2}), glm::vec4(0.0f));
  EXPECT_EQ(texel_fetch(t, {0, -100000}), glm::vec4(0.0f));
  EXPECT_EQ(texture_size(t), glm::ivec2(3, 2));
  EXPECT_EQ(texture_size(Texture2D(TextureFormat::RGBA8, 16384, 1)), glm::ivec2(16384, 1));
}

// ---- NaN and Inf coordinates --------------------------------------------------------------

bool finite(glm::vec4 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::isfinite(v.w);
}

TEST(Robustness, NaNCoordinatesActLikeZero) {
  EXPECT_EQ(linear_footprint(kNaN, 4).i0, linear_footprint(0.0f, 4).i0);
  EXPECT_EQ(linear_footprint(kNaN, 4).frac, linear_footprint(0.0f, 4).frac);
  EXPECT_EQ(nearest_texel(kNaN, 4), 0);
  const Texture2D t = ramp(4, 4);
  for (Filter f : {Filter::Nearest, Filter::Linear})
    for (Wrap w : {Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToEdge, Wrap::ClampToBorder}) {
      const Sampler s = make_sampler(f, w, w);
      EXPECT_EQ(texture(t, s, {kNaN, kNaN}), texture(t, s, {0.0f, 0.0f}));
      EXPECT_EQ(texture(t, s, {kNaN, 0.6f}), texture(t, s, {0.0f, 0.6f}));
    }
}

TEST(Robustness, InfAndHugeCoordinatesAreClampedNotUndefined) {
  EXPECT_EQ(nearest_texel(kInf, 4), 16777216);
  EXPECT_EQ(nearest_texel(-kInf, 4), -16777216);
  EXPECT_EQ(nearest_texel(FLT_MAX, 16384), 16777216);
  EXPECT_EQ(linear_footprint(kInf, 4).i0, 16777216);
  EXPECT_EQ(linear_footprint(-kInf, 4).i0, -16777216);
  const Texture2D t = ramp(4, 4);
  const float bad[] = {kInf, -kInf, FLT_MAX, -FLT_MAX, 1e30f, -1e30f, 3e9f, kNaN};
  for (Filter f : {Filter::Nearest, Filter::Linear})
    for (Wrap w : {Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToEdge, Wrap::ClampToBorder})
      for (float u : bad)
        for (float v : bad) {
          const Sampler s = make_sampler(f, w, w);
          const glm::vec4 r = texture(t, s, {u, v});
          EXPECT_TRUE(finite(r)) << u << "," << v;
          EXPECT_GE(r.x, 0.0f);
          EXPECT_LE(r.x, 33.0f);
        }
  // Clamp-to-edge at +-Inf is the edge texel.
  EXPECT_EQ(texture(t, make_sampler(Filter::Linear, Wrap::ClampToEdge, Wrap::ClampToEdge), {kInf, -kInf}).x, 3.0f);
}

TEST(Robustness, CompareAndCubeNeverReturnNaN) {
  Texture2D d(TextureFormat::Depth32F, 4, 4);
  Sampler s;
  s.compare = true;
  for (float u : {kNaN, kInf, -kInf, 1e30f})
    for (float ref : {kNaN, kInf, -kInf, 0.5f}) {
      const float r = texture_compare(d, s, {u, u, ref});
      EXPECT_TRUE(r >= 0.0f && r <= 1.0f) << u << " " << ref;
    }
  TextureCube cube(TextureFormat::Depth32F, 2);
  for (glm::vec4 p : {glm::vec4(kNaN), glm::vec4(kInf, kInf, kInf, kInf), glm::vec4(0.0f),
                      glm::vec4(-kInf, 1.0f, kNaN, 0.5f)}) {
    const float r = texture_compare(cube, s, p);
    EXPECT_TRUE(r >= 0.0f && r <= 1.0f);
    EXPECT_TRUE(finite(texture(cube, Sampler{}, glm::vec3(p))));
  }
}

}  // namespace
}  // namespace penumbra
