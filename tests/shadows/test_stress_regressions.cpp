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
// d = 1e5, near = 1e-4). The truth now casts its own camera rays from the near plane (issue
// 22): at that camera they stay finite, and the pixel whose ray goes through the target sees
// the box.
TEST(StressRegression, GroundTruthSurvivesDepthsAtInfinityOfTheInfiniteProjection) {
  const PreparedScene ps = floor_and_box();
  const GroundTruth gt(ps);
  scene::Camera c;
  c.eye = glm::vec3(0.0f, 5e4f, 8e4f);
  c.target = glm::vec3(0.0f);
  c.near = 1e-4f;
  AreaLight light;
  light.centre = glm::vec3(0.0f, 8.0f, 0.0f);
  light.radius = 0.0f;
  const VisibilityImage img = gt.visibility(4, 1, camera_matrices_infinite(c, 4, 1), light, 1);
  ASSERT_EQ(img.visibility.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(std::isfinite(img.visibility[static_cast<std::size_t>(i)])) << i;
    EXPECT_GE(img.visibility[static_cast<std::size_t>(i)], 0.0f) << i;
    EXPECT_LE(img.visibility[static_cast<std::size_t>(i)], 1.0f) << i;
  }
  // One pixel: its centre's ray goes through the target, the floor's centre (it passes beside
  // the box, which stands 0.5 above the floor), straight under the box and the light: shadow.
  const VisibilityImage one = gt.visibility(1, 1, camera_matrices_infinite(c, 1, 1), light, 1);
  EXPECT_EQ(one.surface[0], 1);
  EXPECT_EQ(one.visibility[0], 0.0f);
}

// A floor seen at a grazing angle whose depth came 64 ulps behind the true surface (the
// rasterizer's depth is the plane of its snapped vertices; at 17x13 and near = 10 the stress
// matrix saw 40): the point reconstructed from it lay under the floor, and the truth used to
// shadow it by the floor itself. The truth now casts its own camera rays (issue 22), so the
// depth buffer cannot put its point anywhere; the grazing floor must still be lit: nothing is
// between it and the light.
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
  AreaLight light;
  light.centre = s.light.position;
  light.radius = 0.0f;
  const VisibilityImage img = gt.visibility(w, h, cam, light, 1);
  int surfaces = 0;
  for (std::size_t i = 0; i < img.surface.size(); ++i)
    if (img.surface[i]) {
      EXPECT_EQ(img.visibility[i], 1.0f) << "pixel " << i;
      ++surfaces;
    }
  EXPECT_GT(surfaces, 10);
}

