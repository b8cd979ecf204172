// Procedural meshes (scene/procedural.h): exact triangle counts, closedness, outward winding
// (positive signed volume, close to the analytic volume), unit outward normals, and refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "scene/prepare.h"
#include "scene/procedural.h"

using namespace penumbra::scene;

namespace {

// Divergence theorem: V = 1/6 sum over triangles of a . (b x c), in double.
double signed_volume(const Mesh& m) {
  double v = 0.0;
  for (std::size_t i = 0; i < m.indices.size(); i += 3) {
    const glm::dvec3 a(m.positions[m.indices[i]]), b(m.positions[m.indices[i + 1]]), c(m.positions[m.indices[i + 2]]);
    v += glm::dot(a, glm::cross(b, c));
  }
  return v / 6.0;
}

// Every vertex normal is unit length and agrees with the faces around it.
void expect_outward_unit_normals(const Mesh& m) {
  ASSERT_EQ(m.normals.size(), m.positions.size());
  for (const auto& n : m.normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);
  for (std::size_t i = 0; i < m.indices.size(); i += 3) {
    const glm::vec3 a = m.positions[m.indices[i]], b = m.positions[m.indices[i + 1]], c = m.positions[m.indices[i + 2]];
    const glm::vec3 f = glm::cross(b - a, c - a);
    for (int k = 0; k < 3; ++k) EXPECT_GT(glm::dot(f, m.normals[m.indices[i + static_cast<std::size_t>(k)]]), 0.0f) << "triangle " << i / 3;
  }
}

}  // namespace

TEST(Procedural, TorusTriangleCountAndVolume) {
  const Mesh t = make_torus(2.0f, 0.5f, 64, 32);
  EXPECT_EQ(t.triangle_count(), 2u * 64 * 32);
  EXPECT_EQ(t.positions.size(), 64u * 32);
  const double exact = 2.0 * std::numbers::pi * std::numbers::pi * 2.0 * 0.25;  // 2 pi^2 R r^2
  const double v = signed_volume(t);
  EXPECT_GT(v, 0.97 * exact);
  EXPECT_LT(v, exact);  // inscribed polygons: a little less
  expect_outward_unit_normals(t);
  EXPECT_TRUE(prepare_mesh(t).edges.closed());
}

TEST(Procedural, SphereCountsVolumeAndClosedness) {
  const Mesh s = make_sphere(1.5f, 40, 20);
  EXPECT_EQ(s.triangle_count(), 2u * 40 * 19);  // 2 caps of 40, 18 bands of 80
  EXPECT_EQ(s.positions.size(), 40u * 19 + 2);
  const double exact = 4.0 / 3.0 * std::numbers::pi * 1.5 * 1.5 * 1.5;
  EXPECT_GT(signed_volume(s), 0.97 * exact);
  EXPECT_LT(signed_volume(s), exact);
  expect_outward_unit_normals(s);
  EXPECT_TRUE(prepare_mesh(s).edges.closed());
}

TEST(Procedural, TorusKnotIsClosedOutwardAndGenusOne) {
  const Mesh k = make_torus_knot(1.3f, 0.4f, 2, 3, 128, 16);
  EXPECT_EQ(k.triangle_count(), 2u * 128 * 16);
  // A tube of radius r and centre-line length L has volume pi r^2 L (for a smooth, untangled
  // tube); the knot's centre line is measured here by summing segment lengths.
  double L = 0.0;
  for (int i = 0; i < 4096; ++i) {
    auto c = [](double u) {
      const double cs = std::cos(1.5 * u);
      return glm::dvec3(1.3 * (2 + cs) * 0.5 * std::cos(u), 1.3 * (2 + cs) * 0.5 * std::sin(u), 1.3 * std::sin(1.5 * u) * 0.5);
    };
    const double u0 = 4.0 * std::numbers::pi * i / 4096.0, u1 = 4.0 * std::numbers::pi * (i + 1) / 4096.0;
    L += glm::length(c(u1) - c(u0));
  }
  const double v = signed_volume(k), tube = std::numbers::pi * 0.16 * L;
  EXPECT_GT(v, 0.95 * tube);
  EXPECT_LT(v, 1.05 * tube);
  expect_outward_unit_normals(k);
  const PreparedMesh p = prepare_mesh(k);
  EXPECT_TRUE(p.edges.closed());
  EXPECT_EQ(p.degenerate_triangles, 0u);
  EXPECT_EQ(static_cast<long>(p.positions.size()) - static_cast<long>(p.edges.edges) + static_cast<long>(p.triangle_count()), 0);
}

TEST(Procedural, FenceIsManyClosedBoxes) {
  const Mesh f = make_fence(7, 3, 6.0f, 2.0f, 0.1f);
  EXPECT_EQ(f.triangle_count(), 12u * (7 + 3));
  EXPECT_EQ(f.positions.size(), 8u * (7 + 3));
  const PreparedMesh p = prepare_mesh(f);
  EXPECT_TRUE(p.edges.closed());
  // Ten sphere-like components: Euler characteristic 2 each.
  EXPECT_EQ(static_cast<long>(p.positions.size()) - static_cast<long>(p.edges.edges) + static_cast<long>(p.triangle_count()), 20);
  const Bounds b = bounds_of(f);
  EXPECT_FLOAT_EQ(b.min.y, 0.0f);
  EXPECT_FLOAT_EQ(b.max.y, 2.0f);
  EXPECT_FLOAT_EQ(b.max.x, 3.1f);  // rails overhang the outer pickets by one bar
  EXPECT_FLOAT_EQ(b.max.z, 0.05f);
  // Every box (picket volume 0.1 * 2 * 0.1, rail volume 6.2 * 0.1 * 0.06) is outward.
  EXPECT_NEAR(signed_volume(f), 7 * 0.02 + 3 * 6.2 * 0.1 * 0.06, 1e-5);
}

TEST(Procedural, BoxesAndPlane) {
  const Mesh box = make_box(glm::vec3(1.0f, 2.0f, 3.0f));
  EXPECT_NEAR(signed_volume(box), 48.0, 1e-9);
  EXPECT_NEAR(signed_volume(make_box_faceted(glm::vec3(1.0f, 2.0f, 3.0f))), 48.0, 1e-9);
  expect_outward_unit_normals(make_box_faceted(glm::vec3(0.5f)));
  const Mesh plane = make_plane(4.0f, 3);
  EXPECT_EQ(plane.triangle_count(), 18u);
  const PreparedMesh p = prepare_mesh(plane);
  EXPECT_EQ(p.edges.boundary_edges, 12u);
  EXPECT_EQ(p.edges.nonmanifold_edges, 0u);
  // Counter-clockwise seen from +y: every face normal points up.
  for (std::size_t i = 0; i < plane.indices.size(); i += 3) {
    const glm::vec3 a = plane.positions[plane.indices[i]], b = plane.positions[plane.indices[i + 1]], c = plane.positions[plane.indices[i + 2]];
    EXPECT_GT(glm::cross(b - a, c - a).y, 0.0f);
  }
}

TEST(Procedural, RefusesBadParameters) {
  EXPECT_THROW(make_torus(1.0f, 0.2f, 2, 8), std::invalid_argument);
  EXPECT_THROW(make_sphere(1.0f, 2, 8), std::invalid_argument);
  EXPECT_THROW(make_torus_knot(1.0f, 0.2f, 2, 4, 64, 8), std::invalid_argument);  // not coprime
  EXPECT_THROW(make_torus_knot(1.0f, 0.2f, 2, 3, 2, 8), std::invalid_argument);
  EXPECT_THROW(make_fence(0, 2, 1.0f, 1.0f, 0.1f), std::invalid_argument);
  EXPECT_THROW(make_fence(3, 2, 1.0f, 1.0f, 0.0f), std::invalid_argument);
}
