// Caster culling (shadows/caster_culling.h, issue 8 target 5): a caster whose shadow volume
// cannot reach the view is not drawn, and the image (colour, visibility, stencil) is
// byte-identical with the skip on and off. The scene has one caster off-screen whose shadow
// falls off-screen (culled, the counter shows it) and one off-screen above the camera whose
// shadow falls on-screen (not culled: the image shows its shadow).
#include <gtest/gtest.h>

#include <random>
#include <span>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/procedural.h"
#include "scene/scene.h"
#include "shadows/caster_culling.h"
#include "shadows/shadow_volume.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

constexpr int kW = 160, kH = 120;

// Floor, a visible box, a sphere far to the left (off-screen, shadow thrown further left) and
// a sphere above the camera's view whose shadow lands at the floor's origin (screen centre).
scene::Scene culling_scene(bool with_overhead = true, bool directional = false, bool behind = false) {
  scene::Scene s;
  s.camera.eye = {0.0f, 4.0f, 10.0f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.light.type = directional ? scene::LightType::Directional : scene::LightType::Point;
  s.light.position = {0.0f, 20.0f, 0.0f};
  // Directional: travelling down and to -x, so the far-left sphere's volume leaves the view.
  s.light.direction = {-1.0f, -1.0f, 0.0f};
  s.objects.push_back({scene::make_plane(60.0f, 4), glm::mat4(1.0f), glm::vec3(0.8f), false});
  s.objects.push_back({scene::make_box(glm::vec3(0.5f)), glm::translate(glm::mat4(1.0f), {4.0f, 0.5f, 2.0f}), glm::vec3(0.6f), true});
  s.objects.push_back({scene::make_sphere(1.0f, 24, 12), glm::translate(glm::mat4(1.0f), {-30.0f, 1.5f, 0.0f}), glm::vec3(0.7f), true});
  if (behind)  // behind the camera, its shadow further behind
    s.objects.push_back({scene::make_sphere(1.0f, 24, 12), glm::translate(glm::mat4(1.0f), {0.0f, 1.5f, 25.0f}), glm::vec3(0.7f), true});
  if (with_overhead)
    s.objects.push_back({scene::make_sphere(1.0f, 24, 12), glm::translate(glm::mat4(1.0f), {0.0f, 12.0f, 0.0f}), glm::vec3(0.7f), true});
  return s;
}

struct Frame {
  Framebuffer fb;
  ShadowVolumeStats stats;
};

Frame render(const PreparedScene& ps, const ShadowVolumeSettings& cfg) {
  Pipeline p(PipelineOptions{.threads = 2});
  Frame f{make_frame_buffer(kW, kH), {}};
  FrameOptions fo;
  fo.width = kW;
  fo.height = kH;
  PassTimes t;
  ShadowVolumeTechnique tech;
  const scene::Light lights[1] = {ps.light};
  tech.render(p, f.fb, ps, lights, cfg, fo, t);
  f.stats = tech.stats();
  return f;
}

float visibility_at(const Framebuffer& fb, int x, int y) { return fb.color(1).floats()[static_cast<std::size_t>(y) * fb.width() + x]; }

// The screen position of a world point.
glm::ivec2 screen_of(const scene::Camera& c, const glm::vec3& p) {
  const CameraMatrices m = camera_matrices_infinite(c, kW, kH);
  const glm::vec4 q = m.view_projection * glm::vec4(p, 1.0f);
  return {static_cast<int>((q.x / q.w * 0.5f + 0.5f) * kW), static_cast<int>((q.y / q.w * 0.5f + 0.5f) * kH)};
}

}  // namespace

TEST(CasterCulling, VolumesImageIdenticalAndOffscreenShadowCulled) {
  for (bool directional : {false, true}) {
    const PreparedScene ps = prepare(culling_scene(true, directional));
    for (VolumeCounting counting : {VolumeCounting::ZPass, VolumeCounting::ZFail})
      for (Extrusion ex : {Extrusion::Cpu, Extrusion::Gs})
        for (VolumeFar far : {VolumeFar::Infinite, VolumeFar::DepthClamp}) {
          SCOPED_TRACE(::testing::Message() << "directional " << directional << " counting " << int(counting) << " extrusion "
                                            << int(ex) << " far " << int(far));
          ShadowVolumeSettings cfg;
          cfg.counting = counting;
          cfg.extrusion = ex;
          cfg.far = far;
          cfg.cull_casters = true;
          const Frame on = render(ps, cfg);
          cfg.cull_casters = false;
          const Frame off = render(ps, cfg);
          // Exactly the sphere far to the left is culled; the overhead one and the box are drawn.
          EXPECT_EQ(on.stats.culled_casters, 1u);
          EXPECT_EQ(off.stats.culled_casters, 0u);
          EXPECT_LT(on.stats.volume_triangles, off.stats.volume_triangles);
          EXPECT_EQ(on.stats.stencil_fragments, off.stats.stencil_fragments);
          EXPECT_TRUE(on.fb.color(0).rgba8() == off.fb.color(0).rgba8()) << "colour differs";
          EXPECT_TRUE(on.fb.color(1).floats() == off.fb.color(1).floats()) << "visibility differs";
          EXPECT_TRUE(on.fb.stencil_data() == off.fb.stencil_data()) << "stencil differs";
        }
  }
}

TEST(CasterCulling, OffscreenCasterWithOnscreenShadowIsDrawn) {
  const scene::Scene with = culling_scene(true), without = culling_scene(false);
  const glm::ivec2 c = screen_of(with.camera, {0.0f, 0.0f, 0.0f});
  // The overhead sphere itself is outside the view: above the top of the frame.
  const glm::ivec2 top = screen_of(with.camera, {0.0f, 11.0f, 0.0f});
  EXPECT_GT(top.y, kH);
  ShadowVolumeSettings cfg;
  const Frame a = render(prepare(with), cfg);
  const Frame b = render(prepare(without), cfg);
  EXPECT_EQ(a.stats.culled_casters, 1u);
  EXPECT_EQ(b.stats.culled_casters, 1u);
  EXPECT_EQ(visibility_at(a.fb, c.x, c.y), 0.0f) << "the overhead caster's shadow is missing at the screen centre";
  EXPECT_EQ(visibility_at(b.fb, c.x, c.y), 1.0f);
}

// The test itself against sampled points: whenever it says a volume cannot reach the view,
// no point of the swept sphere (finite or at infinity) is inside the frustum's five planes.
TEST(CasterCulling, SweptSphereOutsideFrustumOnRandomCases) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  scene::Camera cam;
  const CameraMatrices m = camera_matrices_infinite(cam, kW, kH);
  int culled = 0, kept = 0;
  for (int it = 0; it < 400; ++it) {
    BoundingSphere b;
    b.centre = glm::dvec3(20.0f * u(rng), 20.0f * u(rng), 20.0f * u(rng));
    b.radius = 0.2 + 2.0 * (0.5 + 0.5 * u(rng));
    const bool point = it % 3 != 0;
    const glm::vec4 light = point ? glm::vec4(20.0f * u(rng), 20.0f * u(rng), 20.0f * u(rng), 1.0f)
                                  : glm::vec4(glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0.0f, 0.01f, 0.0f)), 0.0f);
    const bool reach = volume_can_reach_view(b, light, m.view_projection, false);
    (reach ? kept : culled)++;
    if (reach) continue;
    for (int k = 0; k < 300; ++k) {
      glm::dvec3 d(u(rng), u(rng), u(rng));
      if (glm::length(d) > 1.0) d = glm::normalize(d);
      const glm::dvec3 q = b.centre + b.radius * d;
      const glm::dvec3 e = q * double(light.w) - glm::dvec3(light);
      for (double s : {0.0, 0.5, 2.0, 10.0, 1e3, -1.0}) {
        const glm::dvec4 h = s >= 0.0 ? glm::dvec4(q + s * e, 1.0) : glm::dvec4(e, 0.0);  // s < 0: the point at infinity
        const glm::dvec4 clip = glm::dmat4(m.view_projection) * h;
        const bool inside = clip.x >= -clip.w && clip.x <= clip.w && clip.y >= -clip.w && clip.y <= clip.w && clip.z >= -clip.w;
        ASSERT_FALSE(inside) << "culled volume reaches the view: centre " << b.centre.x << "," << b.centre.y << "," << b.centre.z
                             << " r " << b.radius << " light w " << light.w;
      }
    }
  }
  // Both outcomes occur, so the check above checks something.
  EXPECT_GT(culled, 20);
  EXPECT_GT(kept, 20);
}

TEST(CasterCulling, LightInsideTheSphereIsNeverCulled) {
  scene::Camera cam;
  const CameraMatrices m = camera_matrices_infinite(cam, kW, kH);
  BoundingSphere b;
  b.centre = glm::dvec3(0.0, 0.0, 40.0);  // behind the camera
  b.radius = 1.0;
  EXPECT_TRUE(volume_can_reach_view(b, glm::vec4(0.0f, 0.0f, 40.0f, 1.0f), m.view_projection, false));
  // Light behind the sphere, away from the view: the volume points into the view.
  EXPECT_TRUE(volume_can_reach_view(b, glm::vec4(0.0f, 0.0f, 60.0f, 1.0f), m.view_projection, false));
  // Light between the sphere and the view: the volume points away, behind the camera.
  EXPECT_FALSE(volume_can_reach_view(b, glm::vec4(0.0f, 0.0f, 30.0f, 1.0f), m.view_projection, false));
}

