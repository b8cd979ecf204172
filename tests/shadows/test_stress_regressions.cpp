// Regressions found by `penumbra stress` (issue 9), each failing before its fix.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/procedural.h"
#include "scene/scene.h"
#include "shadows/area_light.h"
#include "shadows/frame.h"
#include "shadows/ground_truth.h"
#include "shadows/shadow_volume.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

PreparedScene floor_and_box() {
  scene::Scene s;
  scene::Object fl;
  fl.mesh = scene::make_plane(20.0f, 1);
  fl.casts_shadow = false;
  s.objects.push_back(fl);
  scene::Object b;
  b.mesh = scene::make_box(glm::vec3(0.5f));
  b.transform = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 1.0f, 0.0f));
  s.objects.push_back(b);
  s.light.position = glm::vec3(0.0f, 8.0f, 0.0f);
  return prepare(s);
}

}  // namespace

// With the infinite far-plane projection (eps = 2.4e-7) window depth 1 - eps/2 ~ 1 - 2^-23 is
// infinity; a camera far from the scene with a small near plane rounds the scene's depths to the
// last floats below 1, at or beyond it. Unprojecting them gave w <= 0: a non-finite camera ray
// that Embree's debug assertion `ray.valid()` aborted on (stress: depth-precision study,
// d = 1e5, near = 1e-4). Such pixels now count as background (no surface point exists there).
TEST(StressRegression, GroundTruthSurvivesDepthsAtInfinityOfTheInfiniteProjection) {
  const PreparedScene ps = floor_and_box();
  const GroundTruth gt(ps);
  scene::Camera c;
  c.eye = glm::vec3(0.0f, 5e4f, 8e4f);
  c.target = glm::vec3(0.0f);
  c.near = 1e-4f;
  const CameraMatrices cam = camera_matrices_infinite(c, 4, 1);
  const float d1 = std::nextafter(1.0f, 0.0f), d2 = std::nextafter(d1, 0.0f), d3 = std::nextafter(d2, 0.0f);
  const std::vector<float> depth = {d1, d2, d3, 0.5f};
  AreaLight light;
  light.centre = glm::vec3(0.0f, 8.0f, 0.0f);
  light.radius = 0.0f;
  const VisibilityImage img = gt.visibility(depth.data(), 4, 1, cam, light, 1);
  ASSERT_EQ(img.visibility.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(std::isfinite(img.visibility[static_cast<std::size_t>(i)])) << i;
    EXPECT_GE(img.visibility[static_cast<std::size_t>(i)], 0.0f) << i;
    EXPECT_LE(img.visibility[static_cast<std::size_t>(i)], 1.0f) << i;
  }
  // The depth 0.5 is an ordinary point in front of the camera: a surface.
  EXPECT_EQ(img.surface[3], 1);
  // 1 - 2^-24 lies beyond 1 - eps/2 (w < 0): no surface.
  EXPECT_EQ(img.surface[0], 0);
}

// A floor seen at a grazing angle whose depth comes 64 ulps behind the true surface (the
// rasterizer's depth is the plane of its snapped vertices; at 17x13 and near = 10 the stress
// matrix saw 40): the reconstructed point lies under the floor, and the truth used to shadow
// it by the floor itself. Nothing is between the floor and the light: visibility 1.
TEST(StressRegression, GroundTruthClimbsOutOfASurfaceTheDepthPutsItBehind) {
  scene::Scene s;
  scene::Object fl;
  fl.mesh = scene::make_plane(40.0f, 1);
  fl.casts_shadow = false;
  s.objects.push_back(fl);
  s.light.position = glm::vec3(2.0f, 8.0f, 1.0f);
  const PreparedScene ps = prepare(s);
  const GroundTruth gt(ps);
  scene::Camera c;
  c.eye = glm::vec3(0.0f, 3.0f, 11.0f);
  c.target = glm::vec3(0.0f, 0.0f, 0.0f);
  c.near = 0.1f;
  const int w = 9, h = 9;
  const CameraMatrices cam = camera_matrices_infinite(c, w, h);
  const glm::dmat4 inv = glm::inverse(glm::dmat4(cam.view_projection));
  const glm::dmat4 vp = glm::dmat4(cam.view_projection);
  std::vector<float> depth(static_cast<std::size_t>(w * h), 1.0f);
  int surfaces = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // The floor point of the pixel centre's ray, in double, then its window depth + 64 ulps.
      const double nx = 2.0 * (x + 0.5) / w - 1.0, ny = 2.0 * (y + 0.5) / h - 1.0;
      glm::dvec4 a = inv * glm::dvec4(nx, ny, -1.0, 1.0), b = inv * glm::dvec4(nx, ny, 0.0, 1.0);
      const glm::dvec3 pa = glm::dvec3(a) / a.w, pb = glm::dvec3(b) / b.w;
      if (!(pb.y < pa.y)) continue;
      const double t = pa.y / (pa.y - pb.y);
      const glm::dvec3 q = pa + t * (pb - pa);
      if (std::abs(q.x) > 15.0 || std::abs(q.z) > 15.0) continue;
      const glm::dvec4 clip = vp * glm::dvec4(q, 1.0);
      float d = static_cast<float>(0.5 * clip.z / clip.w + 0.5);
      for (int k = 0; k < 64; ++k) d = std::nextafter(d, 1.0f);
      depth[static_cast<std::size_t>(y * w + x)] = d;
      ++surfaces;
    }
  ASSERT_GT(surfaces, 10);
  AreaLight light;
  light.centre = s.light.position;
  light.radius = 0.0f;
  const VisibilityImage img = gt.visibility(depth.data(), w, h, cam, light, 1);
  for (std::size_t i = 0; i < depth.size(); ++i)
    if (img.surface[i]) {
      EXPECT_EQ(img.visibility[i], 1.0f) << "pixel " << i;
    }
}

