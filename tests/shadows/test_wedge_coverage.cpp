// Light coverage by one edge's projected quad (report 3.2.3, 3.2.4): closed forms, an independent
// double-precision polygon-clipping reference, the lookup-table version's measured error, and
// robustness on degenerate input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "shaders/random.h"
#include "shadows/wedge_coverage.h"

using namespace penumbra::shadows;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct P2 {
  double x, y;
};
double cross(P2 a, P2 b) { return a.x * b.y - a.y * b.x; }

// Sutherland-Hodgman against a*x + b*y >= c.
std::vector<P2> clip(const std::vector<P2>& poly, double a, double b, double c) {
  std::vector<P2> out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const P2 p = poly[i], q = poly[(i + 1) % poly.size()];
    const double fp = a * p.x + b * p.y - c, fq = a * q.x + b * q.y - c;
    if (fp >= 0) out.push_back(p);
    if ((fp >= 0) != (fq >= 0)) {
      const double t = fp / (fp - fq);
      out.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
    }
  }
  return out;
}

double area(const std::vector<P2>& poly) {
  double s = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) s += cross(poly[i], poly[(i + 1) % poly.size()]);
  return 0.5 * s;
}

// The light as a polygon: the square exactly; the disk as a regular n-gon scaled to the disk's
// area (the clipped areas of a region bounded by few lines then differ from the disk's by
// O(1/n^2) of the boundary they cut: < 1e-6 at n = 2^12).
std::vector<P2> light_polygon(CoverageShape s) {
  if (s == CoverageShape::Square) return {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  const int n = 1 << 12;
  const double r = std::sqrt(2.0 * kPi / (n * std::sin(2.0 * kPi / n)));
  std::vector<P2> poly(n);
  for (int i = 0; i < n; ++i) poly[i] = {r * std::cos(2.0 * kPi * i / n), r * std::sin(2.0 * kPi * i / n)};
  return poly;
}

// Reference coverage of a region, independently of the chord formula: the light clipped by the
// edge half-plane and by the cone at the origin between the directions of the projected edge's
// two ends (for an end behind the viewer, w < 0, the projected edge leaves through infinity along
// the line, and the cone's second side is that line direction).
double reference(CoverageShape s, const EdgeRegion& r) {
  const P2 n{r.edge.x, r.edge.y};
  std::vector<P2> poly = clip(light_polygon(s), n.x, n.y, std::max<double>(r.offset, 0.0));
  const P2 a{r.end0.x / r.end0.z, r.end0.y / r.end0.z};
  P2 b;
  if (r.end1.z > 0) {
    b = {r.end1.x / r.end1.z, r.end1.y / r.end1.z};
  } else {
    // end1 behind: from end0 the projection runs away from end1's image along the line.
    const P2 img{r.end1.x / r.end1.z, r.end1.y / r.end1.z};
    b = {a.x + (a.x - img.x) * 1e6, a.y + (a.y - img.y) * 1e6};
  }
  P2 p = a, q = b;
  if (cross(p, q) < 0) std::swap(p, q);
  poly = clip(poly, -p.y, p.x, 0.0);   // cross(p, y) >= 0
  poly = clip(poly, q.y, -q.x, 0.0);   // cross(y, q) >= 0
  const double total = s == CoverageShape::Disk ? kPi : 4.0;
  return poly.size() < 3 ? 0.0 : area(poly) / total;
}

EdgeRegion line_region(glm::vec2 normal, float offset, glm::vec2 end0, glm::vec2 end1) {
  EdgeRegion r;
  r.edge = normal;
  r.offset = offset;
  r.end0 = glm::vec3(end0, 1.0f);
  r.end1 = glm::vec3(end1, 1.0f);
  return r;
}

// A line at distance h along the unit normal n with ends far out on both sides.
EdgeRegion far_line(float angle, float h) {
  const glm::vec2 n(std::cos(angle), std::sin(angle)), d(-n.y, n.x);
  return line_region(n, h, h * n - 50.0f * d, h * n + 50.0f * d);
}

}  // namespace

TEST(WedgeCoverage, LineThroughCentreCoversHalf) {
  for (const CoverageShape s : {CoverageShape::Disk, CoverageShape::Square})
    for (int k = 0; k < 16; ++k) {
      const float angle = 0.39f * static_cast<float>(k);
      EXPECT_NEAR(coverage_exact(s, far_line(angle, 0.0f)), 0.5, 2e-6) << k;
    }
}

TEST(WedgeCoverage, DiskCircularSegment) {
  // The part of the unit disk beyond a chord at distance h: (acos h - h sqrt(1 - h^2)) / pi.
  for (int k = 0; k <= 20; ++k) {
    const double h = 0.049 * k;
    const double truth = (std::acos(h) - h * std::sqrt(1.0 - h * h)) / kPi;
    for (const float angle : {0.0f, 1.0f, 2.5f, 4.0f})
      EXPECT_NEAR(coverage_exact(CoverageShape::Disk, far_line(angle, static_cast<float>(h))), truth, 2e-6) << h;
  }
  EXPECT_EQ(coverage_exact(CoverageShape::Disk, far_line(0.3f, 1.0f)), 0.0f);
  EXPECT_EQ(coverage_exact(CoverageShape::Disk, far_line(0.3f, 1.5f)), 0.0f);
}

TEST(WedgeCoverage, SquareHalfPlaneIsLinear) {
  // The square [-1, 1]^2 beyond x = a: (1 - a) / 2; diagonal lines cut corner triangles.
  for (int k = 0; k <= 20; ++k) {
    const float a = 0.05f * static_cast<float>(k);
    EXPECT_NEAR(coverage_exact(CoverageShape::Square, far_line(0.0f, a)), (1.0 - a) / 2.0, 2e-6) << a;
  }
  // The diagonal line x + y = s sqrt 2 (unit normal at 45 degrees, distance s) cuts the corner
  // triangle with legs 2 - s sqrt 2: a fraction (2 - s sqrt 2)^2 / 8 of the area 4.
  for (int k = 0; k <= 14; ++k) {
    const double s = 0.1 * k;
    const double leg = 2.0 - s * std::sqrt(2.0);
    const EdgeRegion r = far_line(0.78539816f, static_cast<float>(s));
    EXPECT_NEAR(reference(CoverageShape::Square, r), leg * leg / 8.0, 1e-7) << "reference, s = " << s;
    EXPECT_NEAR(coverage_exact(CoverageShape::Square, r), leg * leg / 8.0, 3e-6) << s;
  }
}

TEST(WedgeCoverage, EndsInsideTheLightCutTheSector) {
  // Disk, a chord at distance h with both ends inside: the sector between the ends' directions
  // minus the triangle (0, Y, X), checked against the clipping reference.
  const float h = 0.3f;
  const EdgeRegion r = line_region(glm::vec2(0.0f, 1.0f), h, glm::vec2(0.5f, h), glm::vec2(-0.2f, h));
  const double angle = std::atan2(0.5, h) + std::atan2(0.2, h);
  const double truth = (0.5 * angle - 0.5 * h * 0.7) / kPi;
  EXPECT_NEAR(coverage_exact(CoverageShape::Disk, r), truth, 2e-6);
  EXPECT_NEAR(reference(CoverageShape::Disk, r), truth, 1e-6);
}

TEST(WedgeCoverage, RandomRegionsMatchPolygonClipping) {
  for (const CoverageShape s : {CoverageShape::Disk, CoverageShape::Square}) {
    double worst = 0.0;
    int nonzero = 0;
    for (std::uint32_t i = 0; i < 400; ++i) {
      const EdgeRegion r = random_region(s, 77u, i);
      const double ref = reference(s, r);
      const double got = coverage_exact(s, r);
      worst = std::max(worst, std::abs(got - ref));
      nonzero += ref > 1e-3;
      ASSERT_NEAR(got, ref, 1e-5) << (s == CoverageShape::Disk ? "disk " : "square ") << i << " end1.w " << r.end1.z;
    }
    std::printf("%s: max |exact - clipping reference| over 400 regions = %.3g (%d with coverage > 1e-3)\n",
                s == CoverageShape::Disk ? "disk" : "square", worst, nonzero);
    EXPECT_GT(nonzero, 300);
  }
}

TEST(WedgeCoverage, TwoSidesOfALineThroughTheCentreSumToOne) {
  // Next to Q's plane the two sides' regions are a line's two half-lights (continuity of the
  // wedge term, shaders/penumbra_wedge_shaders.h): the ends far out on both sides.
  for (const CoverageShape s : {CoverageShape::Disk, CoverageShape::Square})
    for (int k = 0; k < 12; ++k) {
      const float angle = 0.5f * static_cast<float>(k) + 0.1f;
      EdgeRegion a = far_line(angle, 0.0f), b = a;
      b.edge = -a.edge;
      EXPECT_NEAR(coverage_exact(s, a) + coverage_exact(s, b), 1.0, 4e-6);
    }
}

TEST(WedgeCoverage, LookupTableErrorIsMeasured) {
  // The table replaces the disk's atan by linear interpolation over 32 texels per face: the
  // error of one lookup is at most h^2/8 max|f''| with h = 2/32 and f = (atan s + pi/4)/(pi/2),
  // |f''| <= 0.65 * 2/pi, i.e. 2.1e-4 of a face = 5.3e-5 of the light per end, 1.1e-4 for both.
  // The square's function is linear: the table is exact up to float rounding.
  const CoverageTable disk(CoverageShape::Disk), square(CoverageShape::Square);
  const CoverageError ed = measure_table_error(disk, 200000, 5u);
  const CoverageError es = measure_table_error(square, 200000, 5u);
  std::printf("LUT (32 texels/face) vs exact over %d random regions: disk max %.3g mean %.3g; square max %.3g mean %.3g\n",
              ed.samples, ed.max_abs, ed.mean_abs, es.max_abs, es.mean_abs);
  RecordProperty("disk_lut_max_error", std::to_string(ed.max_abs));
  RecordProperty("disk_lut_mean_error", std::to_string(ed.mean_abs));
  RecordProperty("rect_lut_max_error", std::to_string(es.max_abs));
  RecordProperty("rect_lut_mean_error", std::to_string(es.mean_abs));
  EXPECT_EQ(ed.samples, 200000);
  EXPECT_LT(ed.max_abs, 1.2e-4);
  EXPECT_GT(ed.max_abs, 1e-6);   // it is an approximation: a zero here would mean the table is not used
  EXPECT_LT(es.max_abs, 2e-6);
  // The error falls as 1 / texels^2: four times the texels, about a sixteenth of the error.
  const CoverageError e128 = measure_table_error(CoverageTable(CoverageShape::Disk, 128), 50000, 9u);
  const CoverageError e32 = measure_table_error(CoverageTable(CoverageShape::Disk, 32), 50000, 9u);
  std::printf("disk LUT max error: 32 texels %.3g, 128 texels %.3g\n", e32.max_abs, e128.max_abs);
  EXPECT_LT(e128.max_abs, e32.max_abs / 8.0);
}

TEST(WedgeCoverage, DegenerateInputGivesZeroOrAFraction) {
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  for (const CoverageShape s : {CoverageShape::Disk, CoverageShape::Square}) {
    const CoverageTable table(s);
    std::vector<EdgeRegion> bad;
    bad.push_back(line_region(glm::vec2(0.0f), 0.0f, glm::vec2(1.0f, 0.0f), glm::vec2(-1.0f, 0.0f)));   // no normal
    bad.push_back(line_region(glm::vec2(nan, 1.0f), 0.0f, glm::vec2(1.0f, 0.0f), glm::vec2(-1.0f, 0.0f)));
    bad.push_back(line_region(glm::vec2(0.0f, 1.0f), inf, glm::vec2(1.0f, 0.0f), glm::vec2(-1.0f, 0.0f)));
    bad.push_back(line_region(glm::vec2(0.0f, 1.0f), 0.1f, glm::vec2(inf, 0.1f), glm::vec2(-1.0f, 0.1f)));
    EdgeRegion behind = line_region(glm::vec2(0.0f, 1.0f), 0.1f, glm::vec2(1.0f, 0.1f), glm::vec2(-1.0f, 0.1f));
    behind.end0.z = behind.end1.z = -1.0f;   // the whole edge behind the viewer
    bad.push_back(behind);
    for (const EdgeRegion& r : bad) {
      EXPECT_EQ(coverage_exact(s, r), 0.0f);
      EXPECT_EQ(table.coverage(r), 0.0f);
    }
    // Huge, tiny and coincident values stay fractions.
    for (std::uint32_t i = 0; i < 2000; ++i) {
      auto u = [&](std::uint32_t k) { return penumbra::shaders::random01(3u, i, k); };
      const float scale = std::pow(10.0f, 12.0f * u(0) - 6.0f);
      EdgeRegion r = line_region(glm::vec2(u(1) - 0.5f, u(2) - 0.5f), u(3) < 0.3f ? 0.0f : scale * u(4),
                                 scale * glm::vec2(u(5) - 0.5f, u(6) - 0.5f), scale * glm::vec2(u(7) - 0.5f, u(8) - 0.5f));
      if (u(9) < 0.2f) r.end1 = r.end0;
      if (u(10) < 0.2f) r.end0.z = u(11) - 0.5f;
      const float a = coverage_exact(s, r), b = table.coverage(r);
      ASSERT_TRUE(a >= 0.0f && a <= 1.0f) << i << " " << a;
      ASSERT_TRUE(b >= 0.0f && b <= 1.0f) << i << " " << b;
    }
  }
  EXPECT_THROW(CoverageTable(CoverageShape::Disk, 0), std::invalid_argument);
}
