// Area lights (shadows/area_light.h): emitter maps uniform by area (means, second moments,
// area fractions against the analytic disk and rectangle), stratified sample sets, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <utility>

#include <glm/geometric.hpp>

#include "shadows/area_light.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

constexpr double kPi = 3.14159265358979323846;

AreaLight rect_light(glm::vec3 c, glm::vec2 size) {
  AreaLight a;
  a.shape = LightShape::Rect;
  a.centre = c;
  a.size = size;
  a.normal = glm::vec3(0.0f, -1.0f, 0.0f);
  a.tangent = glm::vec3(1.0f, 0.0f, 0.0f);
  return a;
}

AreaLight sphere_light(glm::vec3 c, float r) {
  AreaLight a;
  a.shape = LightShape::Sphere;
  a.centre = c;
  a.radius = r;
  return a;
}

}  // namespace

// Uniform by area over a w x h rectangle: mean at the centre, E[x^2] = w^2/12, E[y^2] = h^2/12,
// E[xy] = 0 in the (tangent, bitangent) frame, every point in the emitter's plane and inside it.
TEST(AreaLight, RectSamplesUniformByArea) {
  const glm::vec3 c(1.0f, 5.0f, -2.0f);
  const AreaLight L = rect_light(c, glm::vec2(2.0f, 1.0f));
  const glm::vec3 t = L.tangent, b = L.bitangent();
  EXPECT_NEAR(glm::length(b), 1.0f, 1e-6f);
  EXPECT_NEAR(glm::dot(b, L.normal), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::dot(b, t), 0.0f, 1e-6f);
  const auto u = stratified_samples(4096, 3);
  double mx = 0, my = 0, xx = 0, yy = 0, xy = 0;
  int left_quarter = 0;
  for (const glm::vec2& s : u) {
    const glm::vec3 q = sample_point(L, glm::vec3(7.0f, -3.0f, 2.0f), s);
    const double x = glm::dot(q - c, t), y = glm::dot(q - c, b);
    ASSERT_NEAR(glm::dot(q - c, L.normal), 0.0f, 1e-5f);
    ASSERT_LE(std::fabs(x), 1.0 + 1e-6);
    ASSERT_LE(std::fabs(y), 0.5 + 1e-6);
    mx += x; my += y; xx += x * x; yy += y * y; xy += x * y;
    left_quarter += x < -0.5 ? 1 : 0;
  }
  const double n = static_cast<double>(u.size());
  EXPECT_NEAR(mx / n, 0.0, 1e-3);
  EXPECT_NEAR(my / n, 0.0, 1e-3);
  EXPECT_NEAR(xx / n, 4.0 / 12.0, 2e-3);
  EXPECT_NEAR(yy / n, 1.0 / 12.0, 1e-3);
  EXPECT_NEAR(xy / n, 0.0, 1e-3);
  // x < -w/4 is a quarter of the area; on a 64 x 64 jittered grid it is 16 whole columns.
  EXPECT_EQ(left_quarter, 1024);
}

// The sphere's disk: perpendicular to p - centre, radius r, uniform by area: mean at the
// centre, second-moment tensor (r^2/4)(I - w w^T), radial CDF P(|q - c| < s r) = s^2.
TEST(AreaLight, SphereDiskPerpendicularAndUniform) {
  const glm::vec3 c(1.0f, 2.0f, 3.0f);
  const float r = 0.5f;
  const AreaLight L = sphere_light(c, r);
  for (const glm::vec3 p : {glm::vec3(4.0f, -2.0f, 3.5f), glm::vec3(1.0f, 2.0f, -9.0f), glm::vec3(1.0f, -8.0f, 3.0f),
                            glm::vec3(-3.0f, 2.5f, 3.0f)}) {
    const glm::dvec3 w = glm::normalize(glm::dvec3(p - c));
    const auto u = stratified_samples(4096, 11);
    glm::dvec3 mean(0.0);
    double m[3][3] = {};
    int inner = 0, outer = 0;
    for (const glm::vec2& s : u) {
      const glm::dvec3 d = glm::dvec3(sample_point(L, p, s) - c);
      ASSERT_NEAR(glm::dot(d, w), 0.0, 1e-6) << "disk not perpendicular to p - centre";
      ASSERT_LE(glm::length(d), r * (1.0 + 1e-6));
      mean += d;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) m[i][j] += d[i] * d[j];
      inner += glm::length(d) < 0.3 * r ? 1 : 0;
      outer += glm::length(d) < 0.7 * r ? 1 : 0;
    }
    const double n = static_cast<double>(u.size());
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(mean[i] / n, 0.0, 1e-3 * r);
      for (int j = 0; j < 3; ++j) {
        const double expected = r * r / 4.0 * ((i == j ? 1.0 : 0.0) - w[i] * w[j]);
        EXPECT_NEAR(m[i][j] / n, expected, 2e-3 * r * r) << "moment " << i << j;
      }
    }
    EXPECT_NEAR(inner / n, 0.09, 0.005);
    EXPECT_NEAR(outer / n, 0.49, 0.005);
  }
}

// The concentric map sends the centred half-size square [1/4, 3/4)^2 onto the disk of half
// radius, and each of the square's eight triangles about the centre onto one octant.
TEST(AreaLight, ConcentricMapAreaFractions) {
  const auto u = stratified_samples(64 * 64, 5);
  int inside_half = 0;
  int octant[8] = {};
  for (const glm::vec2& s : u) {
    const glm::vec2 d = concentric_disk(s);
    ASSERT_LE(glm::length(d), 1.0f + 1e-6f);
    inside_half += glm::length(d) < 0.5f ? 1 : 0;
    const double a = std::atan2(static_cast<double>(d.y), static_cast<double>(d.x));
    const int k = static_cast<int>(std::floor((a < 0 ? a + 2 * kPi : a) / (kPi / 4.0)));
    ++octant[std::clamp(k, 0, 7)];
  }
  // Strata with index 16..47 in both axes lie inside [1/4, 3/4): exactly a quarter.
  EXPECT_EQ(inside_half, 1024);
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(octant[k], 512, 40) << "octant " << k;
}

// The concentric map against its textbook form with std::cos / std::sin (Shirley & Chiu 1997:
// r = a, phi = pi/4 b/a when |a| > |b|, else r = b, phi = pi/2 - pi/4 a/b, for (a, b) = 2u - 1).
TEST(AreaLight, ConcentricMapMatchesTextbook) {
  for (const glm::vec2& s : stratified_samples(100 * 100, 8)) {
    const double a = 2.0 * s.x - 1.0, b = 2.0 * s.y - 1.0;
    double r, phi;
    if (std::fabs(a) > std::fabs(b)) {
      r = a;
      phi = kPi / 4.0 * (b / a);
    } else {
      r = b;
      phi = kPi / 2.0 - kPi / 4.0 * (a / b);
    }
    const glm::vec2 d = concentric_disk(s);
    ASSERT_NEAR(d.x, r * std::cos(phi), 4e-7) << s.x << "," << s.y;
    ASSERT_NEAR(d.y, r * std::sin(phi), 4e-7) << s.x << "," << s.y;
  }
  EXPECT_EQ(concentric_disk(glm::vec2(0.5f)), glm::vec2(0.0f));
  EXPECT_NEAR(glm::length(concentric_disk(glm::vec2(0.0f, 0.5f))), 1.0f, 1e-7f);
}

// Square n: a jittered grid with exactly one sample per stratum, every sample in [0,1)^2.
TEST(AreaLight, JitteredGridOnePerStratum) {
  for (int m : {1, 2, 4, 7, 32, 64}) {
    const int n = m * m;
    const auto u = stratified_samples(n, 42);
    ASSERT_EQ(static_cast<int>(u.size()), n);
    std::set<std::pair<int, int>> strata;
    for (const glm::vec2& s : u) {
      ASSERT_GE(s.x, 0.0f);
      ASSERT_LT(s.x, 1.0f);
      ASSERT_GE(s.y, 0.0f);
      ASSERT_LT(s.y, 1.0f);
      strata.insert({static_cast<int>(std::floor(static_cast<double>(s.x) * m)),
                     static_cast<int>(std::floor(static_cast<double>(s.y) * m))});
    }
    EXPECT_EQ(static_cast<int>(strata.size()), n) << "m = " << m;
  }
}

// A Cranley-Patterson rotation keeps one sample per stratum, shifted by the offset (toroidal).
TEST(AreaLight, RotatedGridStaysStratified) {
  const int m = 16;
  const auto u = stratified_samples(m * m, 9);
  for (std::uint32_t px = 0; px < 5; ++px) {
    const glm::vec2 o = cranley_patterson_offset(1, px, 3 * px + 1);
    ASSERT_GE(o.x, 0.0f);
    ASSERT_LT(o.x, 1.0f);
    std::set<std::pair<int, int>> strata;
    for (const glm::vec2& s : u) {
      const glm::vec2 r = cranley_patterson(s, o);
      ASSERT_GE(r.x, 0.0f);
      ASSERT_LT(r.x, 1.0f);
      ASSERT_GE(r.y, 0.0f);
      ASSERT_LT(r.y, 1.0f);
      // Undo the shift in double: the stratum of the unshifted point.
      double bx = static_cast<double>(r.x) - o.x, by = static_cast<double>(r.y) - o.y;
      if (bx < 0) bx += 1.0;
      if (by < 0) by += 1.0;
      strata.insert({static_cast<int>(std::floor(bx * m + 1e-9)) % m, static_cast<int>(std::floor(by * m + 1e-9)) % m});
    }
    EXPECT_EQ(static_cast<int>(strata.size()), m * m);
  }
  // Extremes of the wrap: values that add up to just under 2 stay below 1.
  const glm::vec2 r = cranley_patterson(glm::vec2(std::nextafter(1.0f, 0.0f)), glm::vec2(std::nextafter(1.0f, 0.0f)));
  EXPECT_LT(r.x, 1.0f);
  EXPECT_GE(r.x, 0.0f);
}

// Non-square n: scrambled Sobol' points; for n = 2^k a (0,k,2)-net (one point in every dyadic
// box of area 1/n, all shapes); for other n the leading power-of-two block is such a net.
TEST(AreaLight, NonSquareIsANet) {
  for (int k : {1, 3, 5, 7, 9, 11}) {
    const int n = 1 << k;
    const auto u = stratified_samples(n, 77);
    for (int a = 0; a <= k; ++a) {
      const int nx = 1 << a, ny = 1 << (k - a);
      std::set<std::pair<int, int>> boxes;
      for (const glm::vec2& s : u) {
        ASSERT_GE(s.x, 0.0f);
        ASSERT_LT(s.x, 1.0f);
        ASSERT_GE(s.y, 0.0f);
        ASSERT_LT(s.y, 1.0f);
        boxes.insert({static_cast<int>(std::floor(static_cast<double>(s.x) * nx)),
                      static_cast<int>(std::floor(static_cast<double>(s.y) * ny))});
      }
      EXPECT_EQ(static_cast<int>(boxes.size()), n) << "n = " << n << ", boxes " << nx << " x " << ny;
    }
  }
  const auto u = stratified_samples(1000, 5);
  ASSERT_EQ(u.size(), 1000u);
  std::set<std::pair<int, int>> boxes;
  for (int i = 0; i < 512; ++i)
    boxes.insert({static_cast<int>(std::floor(static_cast<double>(u[static_cast<std::size_t>(i)].x) * 16)),
                  static_cast<int>(std::floor(static_cast<double>(u[static_cast<std::size_t>(i)].y) * 32))});
  EXPECT_EQ(boxes.size(), 512u);
}

// Same (n, seed), same points, whatever was computed in between; another seed, other points.
TEST(AreaLight, Deterministic) {
  for (int n : {16, 1000, 1024}) {
    const auto a = stratified_samples(n, 1234);
    (void)stratified_samples(n, 99);
    const auto b = stratified_samples(n, 1234);
    const auto c = stratified_samples(n, 1235);
    ASSERT_EQ(a.size(), b.size());
    int same_as_c = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].x, b[i].x);
      EXPECT_EQ(a[i].y, b[i].y);
      same_as_c += (a[i].x == c[i].x && a[i].y == c[i].y) ? 1 : 0;
    }
    EXPECT_EQ(same_as_c, 0) << "n = " << n;
  }
  EXPECT_TRUE(stratified_samples(0, 1).empty());
  EXPECT_THROW(stratified_samples(-1, 1), std::invalid_argument);
  EXPECT_THROW(stratified_samples(kMaxSamples + 1, 1), std::invalid_argument);
}

// EmitterFrame::point is sample_point, bit for bit.
TEST(AreaLight, EmitterFrameMatchesSamplePoint) {
  const AreaLight lights[] = {sphere_light(glm::vec3(0.3f, 4.0f, 1.0f), 0.7f),
                              rect_light(glm::vec3(0.3f, 4.0f, 1.0f), glm::vec2(0.5f, 1.5f))};
  const glm::vec3 p(2.0f, -1.0f, 0.5f);
  for (const AreaLight& L : lights) {
    const EmitterFrame f = emitter_frame(L, p);
    for (const glm::vec2& s : stratified_samples(64, 2)) {
      const glm::vec3 a = f.point(s), b = sample_point(L, p, s);
      EXPECT_EQ(a.x, b.x);
      EXPECT_EQ(a.y, b.y);
      EXPECT_EQ(a.z, b.z);
    }
  }
}

// Orthonormal bases for normals all over the sphere, including the n.z = -1 pole.
TEST(AreaLight, OrthonormalBasis) {
  for (const glm::vec3 n0 : {glm::vec3(0, 0, 1), glm::vec3(0, 0, -1), glm::vec3(1, 0, 0), glm::vec3(0, -1, 0),
                             glm::vec3(1, 2, -3), glm::vec3(-1e-7f, 0, -1), glm::vec3(0.3f, -0.1f, 1e-9f)}) {
    const glm::vec3 n = glm::normalize(n0);
    glm::vec3 b1, b2;
    orthonormal_basis(n, b1, b2);
    EXPECT_NEAR(glm::length(b1), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::length(b2), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(b1, n), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(b2, n), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(b1, b2), 0.0f, 1e-5f);
  }
}

// area_light_from: centre at the light, rect normal from aim, direction, or -y; tangent from
// `right`, made perpendicular; bad sizes rejected.
TEST(AreaLight, FromSceneLight) {
  scene::Light l;
  l.position = glm::vec3(1.0f, 6.0f, 2.0f);
  l.direction = glm::vec3(0.0f, -2.0f, 0.0f);
  l.right = glm::vec3(1.0f, 0.5f, 0.0f);
  AreaLight a = area_light_from(l, LightShape::Rect, 0.3f, glm::vec2(1.0f, 2.0f));
  EXPECT_EQ(a.shape, LightShape::Rect);
  EXPECT_EQ(a.centre, l.position);
  EXPECT_EQ(a.size, glm::vec2(1.0f, 2.0f));
  EXPECT_FLOAT_EQ(a.radius, 0.3f);
  EXPECT_NEAR(glm::distance(a.normal, glm::vec3(0, -1, 0)), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::distance(a.tangent, glm::vec3(1, 0, 0)), 0.0f, 1e-6f);

  a = area_light_from(l, LightShape::Rect, 0.3f, glm::vec2(1.0f), glm::vec3(4.0f, 2.0f, 2.0f));  // aim
  EXPECT_NEAR(glm::distance(a.normal, glm::normalize(glm::vec3(3.0f, -4.0f, 0.0f))), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::dot(a.tangent, a.normal), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(a.tangent), 1.0f, 1e-6f);

  l.direction = glm::vec3(0.0f);  // no direction: straight down
  a = area_light_from(l, LightShape::Rect, 0.3f, glm::vec2(1.0f));
  EXPECT_EQ(a.normal, glm::vec3(0, -1, 0));

  l.direction = glm::vec3(1.0f, 0.0f, 0.0f);
  l.right = glm::vec3(3.0f, 0.0f, 0.0f);  // parallel to the normal: any perpendicular
  a = area_light_from(l, LightShape::Rect, 0.3f, glm::vec2(1.0f));
  EXPECT_NEAR(glm::dot(a.tangent, a.normal), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(a.tangent), 1.0f, 1e-6f);

  l.shape = LightShape::Sphere;
  l.radius = 0.25f;
  a = area_light_from(l);
  EXPECT_EQ(a.shape, LightShape::Sphere);
  EXPECT_FLOAT_EQ(a.radius, 0.25f);
  EXPECT_NEAR(a.area(), kPi * 0.0625, 1e-6);

  EXPECT_THROW(area_light_from(l, LightShape::Sphere, -1.0f, glm::vec2(1.0f)), std::invalid_argument);
  EXPECT_THROW(area_light_from(l, LightShape::Sphere, std::nanf(""), glm::vec2(1.0f)), std::invalid_argument);
  EXPECT_THROW(area_light_from(l, LightShape::Rect, 1.0f, glm::vec2(1.0f, -2.0f)), std::invalid_argument);
}
