// Ray-traced ground truth (shadows/ground_truth.h) against closed-form visibility: rect and
// disk lights behind a straight occluder edge, exact 0 and 1, noise, determinism, epsilon.
#include <gtest/gtest.h>

#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "shaders/camera_depth.h"
#include "pipeline/image_io.h"
#include "scene/scene.h"
#include "shadows/error_metrics.h"
#include "shadows/frame.h"
#include "shadows/ground_truth.h"
#include "testing/golden.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kOccluderHeight = 1.0f;
constexpr float kLightHeight = 3.0f;

// A quad c, c + e1, c + e1 + e2, c + e2 as two triangles, wound so that it faces `up`.
DrawableObject quad(glm::vec3 c, glm::vec3 e1, glm::vec3 e2, glm::vec3 up, bool casts) {
  if (glm::dot(glm::cross(e1, e2), up) < 0.0f) std::swap(e1, e2);
  const glm::vec3 n = glm::normalize(glm::cross(e1, e2));
  DrawableObject o;
  o.vertices = {{c, n}, {c + e1, n}, {c + e1 + e2, n}, {c + e2, n}};
  o.indices = {0, 1, 2, 0, 2, 3};
  o.casts_shadow = casts;
  return o;
}

// Unit 2D normal of the occluder edge in the xz plane: the occluder is the part of the plane
// y = kOccluderHeight where dot(q.xz, n2) < 0, within 6 units of the origin.
glm::vec2 edge_normal(double theta) { return glm::vec2(static_cast<float>(std::cos(theta)), static_cast<float>(std::sin(theta))); }

// Floor (y = 0, a receiver that does not cast) and the half-plane occluder.
PreparedScene edge_scene(glm::vec2 n2, bool occluder_casts = true) {
  PreparedScene s;
  s.objects.push_back(quad(glm::vec3(-6, 0, -6), glm::vec3(12, 0, 0), glm::vec3(0, 0, 12), glm::vec3(0, 1, 0), false));
  const glm::vec3 e(-n2.y, 0.0f, n2.x), inward(-n2.x, 0.0f, -n2.y);
  s.objects.push_back(quad(glm::vec3(0, kOccluderHeight, 0) - 6.0f * e, 12.0f * e, 6.0f * inward, glm::vec3(0, 1, 0),
                           occluder_casts));
  s.camera.eye = glm::vec3(0.0f, 7.0f, 5.0f);
  s.camera.target = glm::vec3(0.0f);
  return s;
}

AreaLight rect_light() {
  AreaLight a;
  a.shape = LightShape::Rect;
  a.centre = glm::vec3(0.0f, kLightHeight, 0.0f);
  a.size = glm::vec2(1.0f, 0.6f);
  a.normal = glm::vec3(0.0f, -1.0f, 0.0f);
  a.tangent = glm::normalize(glm::vec3(1.0f, 0.0f, 0.2f));
  a.tangent = glm::normalize(a.tangent - glm::dot(a.tangent, a.normal) * a.normal);
  return a;
}

AreaLight disk_light() {
  AreaLight a;
  a.shape = LightShape::Sphere;
  a.centre = glm::vec3(0.0f, kLightHeight, 0.0f);
  a.radius = 0.4f;
  return a;
}

// Area of a convex polygon (shoelace).
double polygon_area(const std::vector<glm::dvec2>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::dvec2& u = p[i];
    const glm::dvec2& v = p[(i + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return 0.5 * std::fabs(a);
}

// The closed-form reference. A point p below the occluder plane sees an emitter point s above
// it iff s lies on the lit side of the plane P through p and the occluder's edge line (the
// segment p-s meets the occluder plane on the same side of the edge as s is of P). On the
// emitter, P's trace is a straight line: the visible part is the rectangle clipped by a
// half-plane (Sutherland-Hodgman, shoelace area) or a circular segment of the disk
// perpendicular to p - centre, (acos(-a) + a sqrt(1 - a^2)) / pi with a = signed distance
// of the centre from the line over the radius.
double analytic_visibility(const AreaLight& L, glm::dvec3 p, glm::vec2 n2f) {
  const glm::dvec2 n2(n2f);
  const glm::dvec3 l0(0.0, kOccluderHeight, 0.0), e(-n2.y, 0.0, n2.x);
  glm::dvec3 nP = glm::normalize(glm::cross(e, p - l0));
  const glm::dvec3 lit_side_point = l0 + glm::dvec3(n2.x, 0.0, n2.y);
  if (glm::dot(nP, lit_side_point - p) < 0.0) nP = -nP;
  const glm::dvec3 c(L.centre);
  const double gc = glm::dot(nP, c - p);
  if (L.shape == LightShape::Rect) {
    const glm::dvec3 t(L.tangent), b(L.bitangent());
    const double al = glm::dot(nP, t), be = glm::dot(nP, b);
    const double hw = 0.5 * L.size.x, hh = 0.5 * L.size.y;
    const std::vector<glm::dvec2> rect = {{-hw, -hh}, {hw, -hh}, {hw, hh}, {-hw, hh}};
    auto f = [&](glm::dvec2 q) { return al * q.x + be * q.y + gc; };
    std::vector<glm::dvec2> clipped;
    for (std::size_t i = 0; i < rect.size(); ++i) {
      const glm::dvec2 u = rect[i], v = rect[(i + 1) % rect.size()];
      const double fu = f(u), fv = f(v);
      if (fu >= 0.0) clipped.push_back(u);
      if ((fu >= 0.0) != (fv >= 0.0)) clipped.push_back(u + (v - u) * (fu / (fu - fv)));
    }
    return clipped.size() < 3 ? 0.0 : polygon_area(clipped) / (4.0 * hw * hh);
  }
  const glm::dvec3 w = glm::normalize(p - c);
  const glm::dvec3 nperp = nP - glm::dot(nP, w) * w;
  const double len = glm::length(nperp);
  if (len < 1e-12) return gc > 0.0 ? 1.0 : 0.0;
  const double a = std::clamp(gc / (len * L.radius), -1.0, 1.0);
  return (std::acos(-a) + a * std::sqrt(1.0 - a * a)) / kPi;
}

// The straight-edge bound of ground_truth.h for a rotated jittered grid of N = m^2 points: the
// edge meets at most 2m + 3 (shifted) strata, each a Bernoulli of variance <= 1/4.
double edge_sigma(int n) {
  const double m = std::sqrt(static_cast<double>(n));
  return std::sqrt(2.0 * m + 3.0) / (2.0 * n);
}

}  // namespace

// The reference itself, against the textbook case: a rect light of width w at height H over
// an edge along z at height h gives clamp((w/2 + x (H - h)/h) / w, 0, 1) at (x, 0, z).
TEST(GroundTruthReference, AxisAlignedEdgeClosedForm) {
  AreaLight L = rect_light();
  L.tangent = glm::vec3(1, 0, 0);
  for (double x = -0.4; x <= 0.4; x += 0.05) {
    const double expected = std::clamp((0.5 + x * 2.0) / 1.0, 0.0, 1.0);
    EXPECT_NEAR(analytic_visibility(L, glm::dvec3(x, 0.0, 0.7), edge_normal(0.0)), expected, 1e-12) << x;
  }
  // Disk: for p straight under the edge the disk is cut through its centre.
  EXPECT_NEAR(analytic_visibility(disk_light(), glm::dvec3(0.0, 0.0, 0.3), edge_normal(0.0)), 0.5, 1e-12);
}

TEST(GroundTruth, NoiseFigure) {
  EXPECT_DOUBLE_EQ(noise_sigma(1024), 0.015625);
  EXPECT_DOUBLE_EQ(noise_sigma(kDefaultGroundTruthSamples), 0.5 / 32.0);
  EXPECT_LT(edge_sigma(1024), 0.0041);
}

// Points across the penumbra of a rect light behind an edge at 0 and 35 degrees: within 4
// sigma of the closed form (the straight-edge sigma), with and without per-pixel rotation;
// exactly 1 and 0 outside the penumbra.
TEST(GroundTruth, RectLightBehindStraightEdge) {
  const int n = 1024;
  for (double theta : {0.0, 35.0 * kPi / 180.0}) {
    const glm::vec2 n2 = edge_normal(theta);
    const GroundTruth gt(edge_scene(n2));
    const AreaLight L = rect_light();
    const glm::vec3 along(-n2.y, 0.0f, n2.x), across(n2.x, 0.0f, n2.y);
    int penumbra = 0;
    for (int i = -12; i <= 12; ++i) {
      const glm::vec3 p = (0.03f * static_cast<float>(i)) * across + 0.8f * along;
      const double expected = analytic_visibility(L, glm::dvec3(p), n2);
      for (bool rotate : {false, true}) {
        const glm::vec2 rot = rotate ? cranley_patterson_offset(7, static_cast<std::uint32_t>(i + 20), 3) : glm::vec2(0.0f);
        const float v = gt.visibility_at(p, glm::vec3(0, 1, 0), L, n, 7, rot);
        EXPECT_NEAR(v, expected, 4.0 * edge_sigma(n)) << "theta " << theta << " i " << i << " rotate " << rotate;
      }
      penumbra += expected > 0.0 && expected < 1.0 ? 1 : 0;
    }
    EXPECT_GE(penumbra, 10);
    for (float s : {0.6f, 2.0f, 4.5f}) {
      EXPECT_EQ(gt.visibility_at(s * across, glm::vec3(0, 1, 0), L, n, 7), 1.0f) << s;
      EXPECT_EQ(gt.visibility_at(-s * across, glm::vec3(0, 1, 0), L, n, 7), 0.0f) << s;
    }
  }
}

// A spherical light (the disk perpendicular to p - centre) behind the same edges: the
// circular-segment formula within 4 noise_sigma at every point, mean error under one sigma.
// The second light sits 2 units to the side, so the disk is tilted by up to 45 degrees about
// the edge's direction and a disk of the wrong orientation would be caught.
TEST(GroundTruth, DiskLightBehindStraightEdge) {
  const int n = 1024;
  for (double theta : {0.0, 120.0 * kPi / 180.0})
    for (const glm::vec3 centre : {glm::vec3(0.0f, kLightHeight, 0.0f), glm::vec3(2.0f, kLightHeight, 0.5f)}) {
      const glm::vec2 n2 = edge_normal(theta);
      const GroundTruth gt(edge_scene(n2));
      AreaLight L = disk_light();
      L.centre = centre;
      const glm::vec3 along(-n2.y, 0.0f, n2.x), across(n2.x, 0.0f, n2.y);
      // The umbra boundary of the light's centre on the floor: across = -(c . across) / 2.
      const float boundary = -0.5f * glm::dot(centre, across);
      double sum_err = 0.0;
      int count = 0, penumbra = 0;
      for (int i = -14; i <= 14; ++i)
        for (float a : {-2.0f, 0.0f, 1.5f}) {
          const glm::vec3 p = (boundary + 0.03f * static_cast<float>(i)) * across + a * along;
          const double expected = analytic_visibility(L, glm::dvec3(p), n2);
          const glm::vec2 rot =
              cranley_patterson_offset(3, static_cast<std::uint32_t>(i + 20), static_cast<std::uint32_t>(a + 5));
          const float v = gt.visibility_at(p, glm::vec3(0, 1, 0), L, n, 3, rot);
          EXPECT_NEAR(v, expected, 4.0 * noise_sigma(n)) << "theta " << theta << " i " << i << " a " << a;
          sum_err += std::fabs(v - expected);
          ++count;
          penumbra += expected > 0.05 && expected < 0.95 ? 1 : 0;
        }
      EXPECT_GE(penumbra, 20);
      EXPECT_LT(sum_err / count, noise_sigma(n) / 2.0);
      EXPECT_EQ(gt.visibility_at((boundary + 1.0f) * across, glm::vec3(0, 1, 0), L, n, 3), 1.0f);
      EXPECT_EQ(gt.visibility_at((boundary - 1.0f) * across, glm::vec3(0, 1, 0), L, n, 3), 0.0f);
    }
}

// The estimate is unbiased and its spread over Cranley-Patterson rotations stays under the
// stated bounds (the stratified sigma is far below the independent-sample 0.5/sqrt(N)).
TEST(GroundTruth, NoiseWithinStatedSigma) {
  const int n = 1024, trials = 200;
  const glm::vec2 n2 = edge_normal(0.3);
  const GroundTruth gt(edge_scene(n2));
  for (const AreaLight& L : {rect_light(), disk_light()}) {
    const glm::vec3 p = 0.05f * glm::vec3(n2.x, 0.0f, n2.y);
    const double expected = analytic_visibility(L, glm::dvec3(p), n2);
    ASSERT_GT(expected, 0.2);
    ASSERT_LT(expected, 0.8);
    double sum = 0.0, sum_sq = 0.0;
    for (int t = 0; t < trials; ++t) {
      const double v = gt.visibility_at(p, glm::vec3(0, 1, 0), L, n, 1, cranley_patterson_offset(11, static_cast<std::uint32_t>(t), 0));
      sum += v - expected;
      sum_sq += (v - expected) * (v - expected);
    }
    const double bias = sum / trials, rms = std::sqrt(sum_sq / trials);
    EXPECT_LT(std::fabs(bias), 4.0 * noise_sigma(n) / std::sqrt(static_cast<double>(trials)));
    EXPECT_LT(rms, noise_sigma(n) / 2.0) << (L.shape == LightShape::Rect ? "rect" : "disk");
    if (L.shape == LightShape::Rect) {
      EXPECT_LT(rms, edge_sigma(n));
    }
  }
}

// A point on the occluder's own top face (and on a tilted face) sees the whole light: the
// offset along the normal keeps its rays from hitting the face they start on.
TEST(GroundTruth, NoSelfShadowing) {
  PreparedScene s = edge_scene(edge_normal(0.0));
  // A face tilted 40 degrees about z, through (3, 0.5, 0), facing up and towards the light.
  const float c = std::cos(0.698f), sn = std::sin(0.698f);
  s.objects.push_back(quad(glm::vec3(3, 0.5f, -1) - 0.5f * glm::vec3(c, sn, 0), glm::vec3(c, sn, 0), glm::vec3(0, 0, 2),
                           glm::vec3(-sn, c, 0), true));
  const GroundTruth gt(s);
  for (const AreaLight& L : {rect_light(), disk_light()}) {
    for (float x : {-0.5f, -1.7f, -3.33f})
      EXPECT_EQ(gt.visibility_at(glm::vec3(x, kOccluderHeight, 0.37f * x), glm::vec3(0, 1, 0), L), 1.0f) << x;
    EXPECT_EQ(gt.visibility_at(glm::vec3(3, 0.5f, 0.1f), glm::vec3(-sn, c, 0), L), 1.0f);
  }
}

// Every object occludes unless told otherwise; then only casts_shadow objects do.
TEST(GroundTruth, NonCastersOccludeByDefault) {
  const GroundTruth gt(edge_scene(edge_normal(0.0), /*occluder_casts=*/false));
  const glm::vec3 p(-2.0f, 0.0f, 0.0f);
  EXPECT_EQ(gt.visibility_at(p, glm::vec3(0, 1, 0), rect_light(), 64, 1), 0.0f);
  EXPECT_EQ(gt.visibility_at(p, glm::vec3(0, 1, 0), rect_light(), 64, 1, glm::vec2(0.0f), false), 1.0f);
  EXPECT_EQ(gt.triangle_count(), 4u);
}

namespace {

struct Rendered {
  PreparedScene scene;
  Framebuffer fb;
  CameraMatrices cam;
};

Rendered render_depth(const PreparedScene& s, int w, int h) {
  Rendered r{s, make_frame_buffer(w, h), camera_matrices(s.camera, w, h)};
  Pipeline p(PipelineOptions{.threads = 2});
  FrameOptions fo;
  fo.width = w;
  fo.height = h;
  PassTimes t;
  render_unshadowed(p, r.fb, s, fo, t);
  return r;
}

// The world point of pixel (x, y) by glm::unProject (float, independent of the ground truth's
// double-precision reconstruction).
glm::vec3 pixel_point(const Rendered& r, int x, int y) {
  const glm::vec3 win(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f, r.fb.depth(x, y));
  const glm::vec4 viewport(0.0f, 0.0f, static_cast<float>(r.fb.width()), static_cast<float>(r.fb.height()));
  return glm::unProjectZO(win, r.cam.view, r.cam.projection, viewport);   // reversed Z, GL_ZERO_TO_ONE
}

}  // namespace

// The image path: each pixel's own camera ray. Background pixels are 1 and not surface, and
// the rasterizer saw background there too (but for a few silhouette pixels); the occluder's
// top is exactly 1; floor pixels match the closed form at the rasterized depth's point
// (glm::unProject) within 4 sigma, exactly where the whole neighbourhood is fully lit or
// shadowed.
TEST(GroundTruth, ImageFromCameraRays) {
  const glm::vec2 n2 = edge_normal(0.4);
  const int w = 96, h = 72, n = 256;
  const Rendered r = render_depth(edge_scene(n2), w, h);
  const GroundTruth gt(r.scene);
  for (const AreaLight& L : {rect_light(), disk_light()}) {
    const VisibilityImage img = gt.visibility(r.fb, r.cam, L, n, 5);
    ASSERT_EQ(img.width, w);
    ASSERT_EQ(img.height, h);
    ASSERT_EQ(img.visibility.size(), static_cast<std::size_t>(w * h));
    int background = 0, top = 0, floor = 0, exact = 0, penumbra = 0, disagree = 0;
    double penumbra_err = 0.0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        const float d = r.fb.depth(x, y);
        const float v = img.visibility[i];
        if (!img.surface[i]) {
          EXPECT_EQ(v, 1.0f);
          EXPECT_EQ(img.receives_light[i], 0);
          ++background;
          disagree += shaders::camera_depth::is_surface(d) ? 1 : 0;
          continue;
        }
        if (!shaders::camera_depth::is_surface(d)) {
          ++disagree;
          continue;
        }
        EXPECT_EQ(img.receives_light[i], 1);  // everything is under a downward-facing emitter
        const glm::vec3 p = pixel_point(r, x, y);
        if (std::fabs(p.y - kOccluderHeight) < 0.01f) {
          EXPECT_EQ(v, 1.0f) << "occluder top " << x << "," << y;
          ++top;
        } else if (std::fabs(p.y) < 0.01f && std::fabs(p.x) < 5.0f && std::fabs(p.z) < 5.0f) {
          const double expected = analytic_visibility(L, glm::dvec3(p), n2);
          EXPECT_NEAR(v, expected, 4.0 * noise_sigma(n)) << x << "," << y;
          if (expected > 0.0 && expected < 1.0) {
            penumbra_err += std::fabs(v - expected);
            ++penumbra;
          }
          const glm::vec3 across(n2.x, 0.0f, n2.y);
          const double e0 = analytic_visibility(L, glm::dvec3(p - 0.02f * across), n2);
          const double e1 = analytic_visibility(L, glm::dvec3(p + 0.02f * across), n2);
          if ((expected == 0.0 || expected == 1.0) && e0 == expected && e1 == expected) {
            EXPECT_EQ(v, static_cast<float>(expected)) << x << "," << y;
            ++exact;
          }
          ++floor;
        }
      }
    EXPECT_GT(background, 0);
    EXPECT_LE(disagree, w * h / 200) << "pixels where the rasterizer and the camera ray disagree on background";
    EXPECT_GT(top, 200);
    EXPECT_GT(floor, 2000);
    EXPECT_GT(exact, 1500);
    // Averaged over the penumbra the error is far under one sigma: the points are the right
    // points (half a pixel off would show as ~0.05 here).
    EXPECT_GT(penumbra, 100);
    EXPECT_LT(penumbra_err / penumbra, noise_sigma(n) / 3.0) << penumbra_err / penumbra;
  }
}

// Bit-identical images for 1, 2 and 3 threads and for repeated runs.
TEST(GroundTruth, DeterministicAcrossThreadCounts) {
  const Rendered r = render_depth(edge_scene(edge_normal(1.1)), 64, 48);
  const GroundTruth gt(r.scene);
  for (const AreaLight& L : {rect_light(), disk_light()}) {
    TraceOptions o;
    o.threads = 1;
    const VisibilityImage a = gt.visibility(r.fb, r.cam, L, 100, 9, o);
    for (int threads : {2, 3, 2}) {
      o.threads = threads;
      const VisibilityImage b = gt.visibility(r.fb, r.cam, L, 100, 9, o);
      EXPECT_EQ(a.visibility, b.visibility) << threads;
      EXPECT_EQ(a.surface, b.surface);
      EXPECT_EQ(a.receives_light, b.receives_light);
    }
    // Another seed gives another estimate (the noise is a function of the seed).
    const VisibilityImage c = gt.visibility(r.fb, r.cam, L, 100, 10, o);
    EXPECT_NE(a.visibility, c.visibility);
  }
}

// receives_light: an emitter facing away from every surface lights none of them; the mask
// built with exclude_unlit then counts nothing, without it every surface pixel.
TEST(GroundTruth, ReceivesLightFlagAndMask) {
  const Rendered r = render_depth(edge_scene(edge_normal(0.0)), 48, 36);
  const GroundTruth gt(r.scene);
  AreaLight up = rect_light();
  up.normal = glm::vec3(0, 1, 0);
  const VisibilityImage img = gt.visibility(r.fb, r.cam, up, 16, 1);
  const auto all = receiver_mask(img), lit = receiver_mask(img, true);
  std::size_t surfaces = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(img.receives_light[i], 0);
    EXPECT_EQ(all[i], img.surface[i]);
    EXPECT_EQ(lit[i], 0);
    surfaces += img.surface[i];
  }
  EXPECT_GT(surfaces, 0u);
  // A small sphere light between the floor and the occluder's plane: every floor point
  // receives light; the occluder's top sees only the disk's far side below its tangent plane
  // (n . (c - p) = -0.5 and r sqrt(1 - (n . w)^2) < 0.1), so none of it does.
  AreaLight low = disk_light();
  low.centre = glm::vec3(0.0f, 0.5f, 0.0f);
  low.radius = 0.1f;
  const VisibilityImage img2 = gt.visibility(r.fb, r.cam, low, 16, 1);
  int floor = 0, top = 0;
  for (int y = 0; y < r.fb.height(); ++y)
    for (int x = 0; x < r.fb.width(); ++x) {
      const std::size_t i = r.fb.index(x, y);
      if (!img2.surface[i]) continue;
      const glm::vec3 p = pixel_point(r, x, y);
      if (std::fabs(p.y) < 0.01f) {
        EXPECT_EQ(img2.receives_light[i], 1) << x << "," << y;
        ++floor;
      } else if (std::fabs(p.y - kOccluderHeight) < 0.01f) {
        EXPECT_EQ(img2.receives_light[i], 0) << x << "," << y;
        EXPECT_EQ(img2.visibility[i], 0.0f) << "a surface facing away from the whole light is in shadow " << x << "," << y;
        ++top;
      }
    }
  EXPECT_GT(floor, 100);
  EXPECT_GT(top, 100);
}

// Issue 22: the truth's shadow-ray offset comes from the hit, not from the depth buffer. A plate
// 0.05 above a floor 1500 units from the origin, a near plane of 0.05 and a light at a grazing
// slope of 0.01, so the plate's edge casts a 5-unit shadow on the floor beside it. The old
// offset (1e-4 max|p| + 4 depth steps, over 0.15 here) lifted the rays' origin above the
// plate and lit the whole strip. The oracle is the test's own: each pixel's floor point by a
// ray-plane intersection in double, shadowed where the segment to the light crosses the plate's
// rectangle both from the floor point and from the point 2e-3 above it (the largest offset the
// test allows: at a slope of 0.01 it moves the shadow's edge by 0.2), lit where neither does.
TEST(GroundTruth, ThinOccluderFarFromTheOriginCastsItsShadow) {
  PreparedScene s;
  s.objects.push_back(quad({1000, 0, -500}, {1000, 0, 0}, {0, 0, 1000}, {0, 1, 0}, false));
  const float plate_y = 0.05f;
  s.objects.push_back(quad({1490, plate_y, -10}, {10, 0, 0}, {0, 0, 20}, {0, 1, 0}, true));
  const GroundTruth gt(s);
  AreaLight L;
  L.shape = LightShape::Sphere;
  L.radius = 0.0f;
  L.centre = glm::vec3(1500.0f - 5000.0f, plate_y + 50.0f, 0.0f);
  scene::Camera c;
  c.eye = glm::vec3(1503.0f, 8.0f, 12.0f);
  c.target = glm::vec3(1503.0f, 0.0f, 0.0f);
  c.near = 0.05f;
  c.far = 100.0f;
  const int w = 96, h = 72;
  const CameraMatrices cam = camera_matrices(c, w, h);
  const VisibilityImage img = gt.visibility(w, h, cam, L, 1);
  const glm::dmat4 inv = glm::inverse(glm::dmat4(cam.view_projection));
  const glm::dvec3 lc(L.centre);
  int shadowed = 0, lit = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double nx = 2.0 * (x + 0.5) / w - 1.0, ny = 2.0 * (y + 0.5) / h - 1.0;
      const glm::dvec4 a = inv * glm::dvec4(nx, ny, -1.0, 1.0), b = inv * glm::dvec4(nx, ny, 1.0, 1.0);
      const glm::dvec3 pa = glm::dvec3(a) / a.w, pb = glm::dvec3(b) / b.w;
      const auto at_height = [&](double yy) { return pa + (pa.y - yy) / (pa.y - pb.y) * (pb - pa); };
      const glm::dvec3 top = at_height(plate_y);
      if (top.x >= 1490.0 && top.x <= 1500.0 && std::abs(top.z) <= 10.0) continue;   // the ray meets the plate
      const glm::dvec3 q = at_height(0.0);
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      ASSERT_EQ(img.surface[i], 1) << x << "," << y;
      // Whether the segment from q lifted by `lift` to the light crosses the plate.
      const auto blocked = [&](double lift) {
        const glm::dvec3 o = q + glm::dvec3(0.0, lift, 0.0);
        const glm::dvec3 cross = o + ((plate_y - lift) / (lc.y - lift)) * (lc - o);
        return cross.x > 1490.0 && cross.x < 1500.0 && std::abs(cross.z) < 10.0;
      };
      const bool low = blocked(0.0), high = blocked(2e-3);
      if (low && high) {
        EXPECT_EQ(img.visibility[i], 0.0f) << "floor point " << q.x << "," << q.z << " under the plate's shadow";
        ++shadowed;
      } else if (!low && !high) {
        EXPECT_EQ(img.visibility[i], 1.0f) << "floor point " << q.x << "," << q.z;
        ++lit;
      }
    }
  EXPECT_GT(shadowed, 200);
  EXPECT_GT(lit, 1000);
  // The offset at a floor pixel: tiny against the plate's height, and the truth's own account.
  const PixelTruth t = gt.trace_pixel(w, h, w / 2, h / 2, cam, L, 1);
  ASSERT_TRUE(t.surface);
  EXPECT_EQ(t.object, 0);
  EXPECT_TRUE(t.have_normal);
  EXPECT_GT(t.offset, 0.0);
  EXPECT_LT(t.offset, 2e-3);
  EXPECT_NEAR(t.point.y, 0.0, 1e-9);
  EXPECT_GT(static_cast<double>(t.origin.y), 0.0);
}

// Clear errors (contract 5).
TEST(GroundTruth, RejectsBadInput) {
  PreparedScene s = edge_scene(edge_normal(0.0));
  const GroundTruth gt(s);
  EXPECT_THROW(gt.visibility_at(glm::vec3(0), glm::vec3(0, 1, 0), rect_light(), 0), std::invalid_argument);
  EXPECT_THROW(gt.visibility(-1, 4, CameraMatrices{}, rect_light()), std::invalid_argument);
  EXPECT_THROW(gt.trace_pixel(4, 4, 4, 0, CameraMatrices{}, rect_light()), std::invalid_argument);
  EXPECT_THROW(gt.trace_pixel(4, 4, 0, 0, CameraMatrices{}, rect_light(), 0), std::invalid_argument);
  s.objects[1].indices.push_back(17);
  s.objects[1].indices.push_back(0);
  s.objects[1].indices.push_back(1);
  try {
    const GroundTruth bad(s);
    FAIL() << "an out-of-range index must be rejected";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("object 1"), std::string::npos) << e.what();
  }
}

// Not run by default (--gtest_also_run_disabled_tests): the default scene at 640x480 with the
// default 1024 samples, timed; writes the visibility image to the test output folder.
TEST(GroundTruth, DISABLED_FullFrameTiming) {
  const PreparedScene s = prepare(scene::make_default_scene());
  const int w = 640, h = 480;
  const Rendered r = render_depth(s, w, h);
  const auto t0 = std::chrono::steady_clock::now();
  const GroundTruth gt(s);
  const auto t1 = std::chrono::steady_clock::now();
  const AreaLight L = area_light_from(s.light);
  const std::clock_t c0 = std::clock();
  const VisibilityImage img = gt.visibility(r.fb, r.cam, L);
  const std::clock_t c1 = std::clock();
  const auto t2 = std::chrono::steady_clock::now();
  std::size_t surfaces = 0;
  for (auto m : img.surface) surfaces += m;
  std::printf("triangles %zu, surface pixels %zu, build %.1f ms, trace %.1f ms wall, %.1f ms CPU (%.1f Mrays/s)\n",
              gt.triangle_count(), surfaces, std::chrono::duration<double, std::milli>(t1 - t0).count(),
              std::chrono::duration<double, std::milli>(t2 - t1).count(),
              1000.0 * static_cast<double>(c1 - c0) / CLOCKS_PER_SEC,
              static_cast<double>(surfaces) * kDefaultGroundTruthSamples /
                  std::chrono::duration<double>(t2 - t1).count() * 1e-6);
  write_exr(testkit::output_path("ground_truth/default_1024.vis.exr"), img.visibility.data(), w, h, 1);
}
