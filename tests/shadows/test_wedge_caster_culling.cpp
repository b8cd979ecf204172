// Caster culling for penumbra wedges (shadows/wedge_culling.h, issue 8 target 5): a caster none
// of whose umbra or wedge primitives can produce a fragment in the viewport is skipped, and the
// image (colour target 0, visibility target 1, the raw visibility buffer) is byte-identical with
// the skip on and off, for sphere and rectangle lights, CPU and GS extrusion. Near misses: a
// caster whose hard shadow (the light centre's volume) misses the view but whose wedges reach
// it is kept; the naive test would drop it and change the image.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/procedural.h"
#include "scene/scene.h"
#include "shadows/area_light.h"
#include "shadows/caster_culling.h"
#include "shadows/penumbra_wedge.h"
#include "shadows/wedge_culling.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

constexpr int kW = 160, kH = 120;

scene::Object object(scene::Mesh m, const glm::vec3& at, bool casts = true) {
  return {std::move(m), glm::translate(glm::mat4(1.0f), at), glm::vec3(0.7f), casts};
}

// Floor, a visible box, a sphere far to the left (off-screen, its shadow further left) and one
// above the view whose shadow lands at the screen centre.
scene::Scene culling_scene() {
  scene::Scene s;
  s.light.position = {0.0f, 20.0f, 0.0f};
  s.objects.push_back(object(scene::make_plane(60.0f, 4), {0.0f, 0.0f, 0.0f}, false));
  s.objects.push_back(object(scene::make_box(glm::vec3(0.5f)), {4.0f, 0.5f, 2.0f}));
  s.objects.push_back(object(scene::make_sphere(1.0f, 16, 8), {-30.0f, 1.5f, 0.0f}));
  s.objects.push_back(object(scene::make_sphere(1.0f, 16, 8), {0.0f, 12.0f, 0.0f}));
  return s;
}

// The light aimed at a fixed point, so removing a caster does not turn a rectangle light.
AreaLight light_of(const PreparedScene& ps, LightShape shape, float radius) {
  return area_light_from(ps.light, shape, radius, glm::vec2(2.0f * radius, 1.2f * radius), glm::vec3(0.0f));
}

struct Frame {
  Framebuffer fb;
  std::vector<float> raw;
  PenumbraWedgeStats stats;
};

Frame render(const PreparedScene& ps, const AreaLight& light, const PenumbraWedgeSettings& cfg) {
  Pipeline p(PipelineOptions{.threads = 2});
  Frame f{make_frame_buffer(kW, kH), {}, {}};
  FrameOptions fo;
  fo.width = kW;
  fo.height = kH;
  PassTimes t;
  PenumbraWedgeTechnique tech;
  tech.render(p, f.fb, ps, light, cfg, fo, t);
  f.raw = tech.raw_visibility();
  f.stats = tech.stats();
  return f;
}

bool same_image(const Frame& a, const Frame& b) {
  return a.fb.color(0).rgba8() == b.fb.color(0).rgba8() && a.fb.color(1).floats() == b.fb.color(1).floats() &&
         a.raw == b.raw;
}

Frame expect_identical(const PreparedScene& ps, const AreaLight& light, PenumbraWedgeSettings cfg, const std::string& what) {
  cfg.cull_casters = true;
  Frame on = render(ps, light, cfg);
  cfg.cull_casters = false;
  const Frame off = render(ps, light, cfg);
  EXPECT_EQ(off.stats.culled_casters, 0u) << what;
  EXPECT_TRUE(same_image(on, off)) << what << ": image differs with caster culling on and off";
  EXPECT_EQ(on.stats.umbra_zpass, off.stats.umbra_zpass) << what;
  return on;
}

std::string name_of(LightShape shape, Extrusion ex, float scale) {
  return std::string(shape == LightShape::Sphere ? "sphere" : "rect") + (ex == Extrusion::Cpu ? " cpu" : " gs") +
         " scale " + std::to_string(scale);
}

}  // namespace

TEST(WedgeCasterCulling, OffscreenCasterCulledImageIdentical) {
  const PreparedScene ps = prepare(culling_scene());
  for (const LightShape shape : {LightShape::Sphere, LightShape::Rect})
    for (const Extrusion ex : {Extrusion::Cpu, Extrusion::Gs})
      for (const float scale : {1.0f, 0.5f}) {
        PenumbraWedgeSettings cfg;
        cfg.extrusion = ex;
        cfg.visibility_scale = scale;
        const std::string what = name_of(shape, ex, scale);
        const Frame on = expect_identical(ps, light_of(ps, shape, 0.5f), cfg, what);
        // The far-left sphere only: the overhead one's wedges reach the view, the box is in it.
        EXPECT_EQ(on.stats.culled_casters, 1u) << what;
      }
}

// A sphere slid outward past the left edge of the view under a large light. At every position
// the image is the same with culling on and off; somewhere the naive test (the light centre's
// hard volume cannot reach the view) would skip it although removing it changes the image, and
// further out it is culled.
TEST(WedgeCasterCulling, NearMissKeptWhereTheWedgesReachTheView) {
  for (const LightShape shape : {LightShape::Sphere, LightShape::Rect}) {
    int naive_wrong = 0, culled = 0;
    for (int step = 0; step < 30; ++step) {
      // High above the view, its shadow falling past the left edge: the hard volume's nearest
      // approach to the view is near the floor, far from the caster, where the penumbra is wide.
      const float x = -2.0f - 0.25f * static_cast<float>(step);
      scene::Scene s;
      s.light.position = {0.0f, 30.0f, 0.0f};
      s.objects.push_back(object(scene::make_plane(80.0f, 8), {0.0f, 0.0f, 0.0f}, false));
      s.objects.push_back(object(scene::make_box(glm::vec3(0.5f)), {2.0f, 0.5f, 1.0f}));
      s.objects.push_back(object(scene::make_sphere(1.0f, 16, 8), {x, 15.0f, 0.0f}));
      const PreparedScene ps = prepare(s);
      const AreaLight light = light_of(ps, shape, 2.0f);
      const std::string what = std::string(shape == LightShape::Sphere ? "sphere" : "rect") + " x " + std::to_string(x);
      PenumbraWedgeSettings cfg;
      const Frame on = expect_identical(ps, light, cfg, what);
      s.objects.back().casts_shadow = false;
      cfg.cull_casters = false;
      const Frame without = render(prepare(s), light, cfg);
      const bool changes = !same_image(on, without);
      const CameraMatrices cam = camera_matrices_infinite(ps.camera, kW, kH);
      const bool naive_culls = !volume_can_reach_view(world_bounding_sphere(ps.objects.back()), glm::vec4(light.centre, 1.0f),
                                                      cam.view_projection, true);
      if (on.stats.culled_casters > 0) {
        EXPECT_FALSE(changes) << what << ": culled, yet removing it changes the image";
        ++culled;
      }
      if (naive_culls && changes) ++naive_wrong;
    }
    EXPECT_GT(naive_wrong, 0) << "no position where the wedges reached beyond the hard volume (the test tests nothing)";
    EXPECT_GT(culled, 0) << "the sphere was never culled";
  }
}

// Seeded random scenes: boxes and spheres around the edges of the view, both light shapes and
// both extrusions: on and off give the same bytes, and culling fires somewhere.
TEST(WedgeCasterCulling, RandomScenesIdentical) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uint64_t culled = 0;
  for (int it = 0; it < 6; ++it) {
    scene::Scene s;
    s.light.position = {8.0f * u(rng), 16.0f + 4.0f * u(rng), 8.0f * u(rng)};
    s.objects.push_back(object(scene::make_plane(60.0f, 6), {0.0f, 0.0f, 0.0f}, false));
    for (int k = 0; k < 6; ++k) {
      const float side = k % 2 ? 1.0f : -1.0f;
      const glm::vec3 at(side * (6.0f + 8.0f * (0.5f + 0.5f * u(rng))), 0.5f + 3.0f * (0.5f + 0.5f * u(rng)), 6.0f * u(rng));
      s.objects.push_back(k % 3 ? object(scene::make_sphere(0.4f + 0.4f * (0.5f + 0.5f * u(rng)), 12, 6), at)
                                : object(scene::make_box(glm::vec3(0.5f)), at));
    }
    const PreparedScene ps = prepare(s);
    for (const LightShape shape : {LightShape::Sphere, LightShape::Rect})
      for (const Extrusion ex : {Extrusion::Cpu, Extrusion::Gs}) {
        PenumbraWedgeSettings cfg;
        cfg.extrusion = ex;
        const std::string what = name_of(shape, ex, 1.0f) + " scene " + std::to_string(it);
        culled += expect_identical(ps, light_of(ps, shape, 0.2f + 0.6f * (0.5f + 0.5f * u(rng))), cfg, what).stats.culled_casters;
      }
  }
  EXPECT_GT(culled, 0u);
}

// The primitive test itself: points strictly outside a side plane, by the margin.
TEST(WedgeCasterCulling, OutsideViewSide) {
  const glm::dmat4 m(camera_matrices_infinite(scene::Camera{}, kW, kH).view_projection);
  const glm::vec4 far_left[3] = {{-100.0f, 0.0f, 0.0f, 1.0f}, {-90.0f, 1.0f, 0.0f, 1.0f}, {-1.0f, 0.0f, 0.0f, 0.0f}};
  EXPECT_TRUE(outside_view_side(far_left, m));
  // One vertex in front of the camera: the triangle may cover pixels.
  const glm::vec4 crossing[3] = {{-100.0f, 0.0f, 0.0f, 1.0f}, {0.0f, 0.0f, 0.0f, 1.0f}, {-1.0f, 0.0f, 0.0f, 0.0f}};
  EXPECT_FALSE(outside_view_side(crossing, m));
  // A direction at infinity toward the view centre.
  const glm::vec4 toward[2] = {{-100.0f, 0.0f, 0.0f, 1.0f}, {0.0f, -0.4f, -1.0f, 0.0f}};
  EXPECT_FALSE(outside_view_side(toward, m));
  const glm::vec4 nan_vertex[1] = {{std::nanf(""), 0.0f, 0.0f, 1.0f}};
  EXPECT_FALSE(outside_view_side(nan_vertex, m));
}
