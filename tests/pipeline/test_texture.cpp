// Tests for pipeline/texture.h: storage, format conversion, copies from render targets, cube
// maps and the GL cube-map face rule.
#include "pipeline/texture.h"

#include <cfloat>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace penumbra {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

std::string invalid_argument_message(TextureFormat f, int w, int h) {
  try {
    Texture2D t(f, w, h);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Texture2D, SizeChecksNameTheSize) {
  EXPECT_NE(invalid_argument_message(TextureFormat::RGBA8, 0, 4).find("0x4"), std::string::npos);
  EXPECT_NE(invalid_argument_message(TextureFormat::R32F, 4, -1).find("4x-1"), std::string::npos);
  EXPECT_NE(invalid_argument_message(TextureFormat::Depth32F, 16385, 1).find("16385x1"), std::string::npos);
  EXPECT_NE(invalid_argument_message(TextureFormat::RGBA32F, 1, 16385).find("1x16385"), std::string::npos);
  EXPECT_NO_THROW(Texture2D(TextureFormat::R32F, 16384, 1));
  EXPECT_NO_THROW(Texture2D(TextureFormat::R32F, 1, 1));
}

TEST(Texture2D, ShapeAndChannels) {
  const Texture2D t(TextureFormat::RGBA32F, 3, 5);
  EXPECT_EQ(t.width(), 3);
  EXPECT_EQ(t.height(), 5);
  EXPECT_EQ(t.format(), TextureFormat::RGBA32F);
  EXPECT_EQ(t.channels(), 4);
  EXPECT_EQ(channel_count(TextureFormat::R32F), 1);
  EXPECT_EQ(channel_count(TextureFormat::Depth32F), 1);
  EXPECT_EQ(channel_count(TextureFormat::RGBA8), 4);
  EXPECT_TRUE(is_depth(TextureFormat::Depth32F));
  EXPECT_FALSE(is_depth(TextureFormat::R32F));
  EXPECT_STREQ(to_string(TextureFormat::Depth32F), "Depth32F");
  // Starts zeroed.
  EXPECT_EQ(t.fetch(2, 4), glm::vec4(0.0f));
}

TEST(Texture2D, SetAndFetchPerFormat) {
  Texture2D f(TextureFormat::RGBA32F, 2, 2);
  f.set(1, 0, glm::vec4(-2.5f, 0.125f, 3.0f, 1e6f));
  EXPECT_EQ(f.fetch(1, 0), glm::vec4(-2.5f, 0.125f, 3.0f, 1e6f));
  EXPECT_EQ(f.fetch(0, 0), glm::vec4(0.0f));
  // Contiguous storage, row-major, 4 floats per texel.
  EXPECT_EQ(f.data()[f.index(1, 0) * 4 + 1], 0.125f);

  Texture2D r(TextureFormat::R32F, 2, 2);
  r.set(0, 1, glm::vec4(7.0f, 8.0f, 9.0f, 10.0f));
  EXPECT_EQ(r.fetch(0, 1), glm::vec4(7.0f, 0.0f, 0.0f, 1.0f));  // (v, 0, 0, 1)
  EXPECT_EQ(r.data()[r.index(0, 1)], 7.0f);

  Texture2D d(TextureFormat::Depth32F, 2, 2);
  d.set(1, 1, glm::vec4(0.75f));
  EXPECT_EQ(d.fetch(1, 1), glm::vec4(0.75f, 0.0f, 0.0f, 1.0f));
  d.set(0, 0, glm::vec4(1.5f));  // stored unclamped, like the depth buffer
  EXPECT_EQ(d.fetch(0, 0).x, 1.5f);

  Texture2D u(TextureFormat::RGBA8, 2, 2);
  u.set(0, 0, glm::vec4(0.5f, 1.7f, -0.2f, 0.2f));
  // round(clamp(v) * 255) / 255: 0.5 -> 128, 1.7 -> 255, -0.2 -> 0, 0.2 -> 51.
  const glm::vec4 q = u.fetch(0, 0);
  EXPECT_EQ(q.x, 128.0f * (1.0f / 255.0f));
  EXPECT_EQ(q.y, 255.0f * (1.0f / 255.0f));
  EXPECT_EQ(q.z, 0.0f);
  EXPECT_EQ(q.w, 51.0f * (1.0f / 255.0f));
}

TEST(Texture2D, SetNeverStoresNaNOrInf) {
  Texture2D f(TextureFormat::RGBA32F, 1, 1);
  f.set(0, 0, glm::vec4(kNaN, kInf, -kInf, 1.0f));
  EXPECT_EQ(f.fetch(0, 0), glm::vec4(0.0f, FLT_MAX, -FLT_MAX, 1.0f));
  Texture2D d(TextureFormat::Depth32F, 1, 1);
  d.set(0, 0, glm::vec4(kNaN));
  EXPECT_EQ(d.fetch(0, 0).x, 0.0f);
  Texture2D u(TextureFormat::RGBA8, 1, 1);
  u.set(0, 0, glm::vec4(kNaN, kInf, -kInf, 0.0f));
  EXPECT_EQ(u.fetch(0, 0), glm::vec4(0.0f, 1.0f, 0.0f, 0.0f));
}

TEST(Texture2D, FromDepthCopiesTheDepthBufferRowForRow) {
  Framebuffer fb(3, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) fb.depth(x, y) = 0.1f * static_cast<float>(x + 3 * y);
  const Texture2D t = Texture2D::from_depth(fb);
  EXPECT_EQ(t.format(), TextureFormat::Depth32F);
  EXPECT_EQ(t.width(), 3);
  EXPECT_EQ(t.height(), 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) EXPECT_EQ(t.fetch(x, y), glm::vec4(fb.depth(x, y), 0.0f, 0.0f, 1.0f)) << x << "," << y;
}

TEST(Texture2D, FromDepthThrowsWithoutADepthBuffer) {
  FramebufferDesc desc;
  desc.width = 4;
  desc.height = 4;
  desc.depth = false;
  const Framebuffer fb(desc);
  try {
    (void)Texture2D::from_depth(fb);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no depth buffer"), std::string::npos) << e.what();
  }
}

TEST(Texture2D, FromColorMatchesTheTargetsLoads) {
  for (ColorFormat cf : {ColorFormat::RGBA8, ColorFormat::RGBA32F, ColorFormat::R32F}) {
    ColorTarget target(cf, 3, 2);
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 3; ++x)
        target.store(x, y, glm::vec4(0.1f * static_cast<float>(x), 0.3f * static_cast<float>(y), 0.77f, 0.5f));
    const Texture2D t = Texture2D::from_color(target);
    const TextureFormat expected = cf == ColorFormat::RGBA8     ? TextureFormat::RGBA8
                                   : cf == ColorFormat::RGBA32F ? TextureFormat::RGBA32F
                                                                : TextureFormat::R32F;
    EXPECT_EQ(t.format(), expected) << to_string(cf);
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 3; ++x) EXPECT_EQ(t.fetch(x, y), target.load(x, y)) << to_string(cf) << " " << x << "," << y;
  }
}

TEST(TextureCube, FacesInGlOrder) {
  TextureCube cube(TextureFormat::R32F, 4);
  EXPECT_EQ(cube.size(), 4);
  EXPECT_EQ(cube.format(), TextureFormat::R32F);
  for (int i = 0; i < 6; ++i) cube.face(i).set(0, 0, glm::vec4(static_cast<float>(i)));
  EXPECT_EQ(cube.face(CubeFace::PositiveX).fetch(0, 0).x, 0.0f);
  EXPECT_EQ(cube.face(CubeFace::NegativeY).fetch(0, 0).x, 3.0f);
  EXPECT_EQ(cube.face(CubeFace::NegativeZ).fetch(0, 0).x, 5.0f);
  EXPECT_THROW((void)cube.face(6), std::out_of_range);
  EXPECT_THROW((void)cube.face(-1), std::out_of_range);
  EXPECT_THROW(TextureCube(TextureFormat::R32F, 0), std::invalid_argument);
}

TEST(TextureCube, FromFacesChecksCompleteness) {
  std::vector<Texture2D> faces(6, Texture2D(TextureFormat::RGBA8, 2, 2));
  EXPECT_NO_THROW(TextureCube{faces});
  std::vector<Texture2D> five(5, Texture2D(TextureFormat::RGBA8, 2, 2));
  EXPECT_THROW(TextureCube{five}, std::invalid_argument);
  std::vector<Texture2D> not_square(6, Texture2D(TextureFormat::RGBA8, 2, 3));
  EXPECT_THROW(TextureCube{not_square}, std::invalid_argument);
  std::vector<Texture2D> mixed = faces;
  mixed[4] = Texture2D(TextureFormat::RGBA32F, 2, 2);
  EXPECT_THROW(TextureCube{mixed}, std::invalid_argument);
  std::vector<Texture2D> sizes = faces;
  sizes[5] = Texture2D(TextureFormat::RGBA8, 4, 4);
  EXPECT_THROW(TextureCube{sizes}, std::invalid_argument);
}

void expect_cube(glm::vec3 dir, int face, float s, float t) {
  const CubeCoord c = cube_face_coord(dir);
  EXPECT_EQ(c.face, face) << dir.x << "," << dir.y << "," << dir.z;
  EXPECT_EQ(c.st.x, s) << dir.x << "," << dir.y << "," << dir.z;
  EXPECT_EQ(c.st.y, t) << dir.x << "," << dir.y << "," << dir.z;
}

TEST(CubeFaceCoord, MajorAxesHitFaceCentres) {
  expect_cube({1, 0, 0}, 0, 0.5f, 0.5f);
  expect_cube({-1, 0, 0}, 1, 0.5f, 0.5f);
  expect_cube({0, 1, 0}, 2, 0.5f, 0.5f);
  expect_cube({0, -1, 0}, 3, 0.5f, 0.5f);
  expect_cube({0, 0, 1}, 4, 0.5f, 0.5f);
  expect_cube({0, 0, -1}, 5, 0.5f, 0.5f);
  expect_cube({0, 0, -7.5f}, 5, 0.5f, 0.5f);
}

// Off-centre directions pin the signs of GL 4.6 table 8.19. Major axis 2, minor components
// 1 and 0.5, so sc/|ma| and tc/|ma| are +-0.5 and +-0.25.
TEST(CubeFaceCoord, Table819Signs) {
  const float a = 1.0f, b = 0.5f;  // the two minor components
  auto st = [](float sc, float tc) { return glm::vec2(0.5f * (sc / 2.0f + 1.0f), 0.5f * (tc / 2.0f + 1.0f)); };
  struct Case { glm::vec3 dir; int face; glm::vec2 st; };
  const Case cases[] = {
      {{2, a, b}, 0, st(-b, -a)},   // +X: sc = -rz, tc = -ry
      {{-2, a, b}, 1, st(b, -a)},   // -X: sc = +rz, tc = -ry
      {{a, 2, b}, 2, st(a, b)},     // +Y: sc = +rx, tc = +rz
      {{a, -2, b}, 3, st(a, -b)},   // -Y: sc = +rx, tc = -rz
      {{a, b, 2}, 4, st(a, -b)},    // +Z: sc = +rx, tc = -ry
      {{a, b, -2}, 5, st(-a, -b)},  // -Z: sc = -rx, tc = -ry
  };
  for (const Case& c : cases) expect_cube(c.dir, c.face, c.st.x, c.st.y);
  // Spelled out once: +X at (2, 1, 0.5) -> s = (-0.25 + 1)/2, t = (-0.5 + 1)/2.
  expect_cube({2, 1, 0.5f}, 0, 0.375f, 0.25f);
}

TEST(CubeFaceCoord, DiagonalsAndTies) {
  // Ties go to X, then Y, then Z.
  expect_cube({1, 1, 0}, 0, 0.5f, 0.0f);
  expect_cube({1, 1, 1}, 0, 0.0f, 0.0f);
  expect_cube({-1, -1, -1}, 1, 0.0f, 1.0f);
  expect_cube({0, -1, -1}, 3, 0.5f, 1.0f);
  expect_cube({0, 1, 1}, 2, 0.5f, 1.0f);
  // Clear winners.
  expect_cube({2, -3, 1}, 3, 0.5f * (2.0f / 3.0f + 1.0f), 0.5f * (-1.0f / 3.0f + 1.0f));
  expect_cube({0.25f, 0.5f, -4}, 5, 0.5f * (-0.0625f + 1.0f), 0.5f * (-0.125f + 1.0f));
  expect_cube({-0.5f, 3, -0.75f}, 2, 0.5f * (-0.5f / 3.0f + 1.0f), 0.5f * (-0.25f + 1.0f));
}

TEST(CubeFaceCoord, DegenerateDirectionsNeverGiveNaN) {
  expect_cube({0, 0, 0}, 0, 0.5f, 0.5f);
  expect_cube({-0.0f, -0.0f, -0.0f}, 0, 0.5f, 0.5f);
  expect_cube({kNaN, kNaN, kNaN}, 0, 0.5f, 0.5f);
  expect_cube({kNaN, 0, -2}, 5, 0.5f, 0.5f);
  expect_cube({kInf, 1, 0}, 0, 0.5f, 0.5f);
  expect_cube({kInf, kInf, 0}, 0, 0.5f, 0.0f);
  expect_cube({0, -kInf, kInf}, 3, 0.5f, 0.0f);
  const CubeCoord tiny = cube_face_coord({1e-38f, -1e-45f, 0.0f});
  EXPECT_EQ(tiny.face, 0);
  EXPECT_FALSE(std::isnan(tiny.st.x) || std::isnan(tiny.st.y));
  const CubeCoord huge = cube_face_coord({FLT_MAX, -FLT_MAX, FLT_MAX});
  EXPECT_EQ(huge.face, 0);
  EXPECT_EQ(huge.st, glm::vec2(0.0f, 1.0f));
}

}  // namespace
}  // namespace penumbra
