// Caster culling in the shadow-map pass (shadows/shadow_map_culling.h, issue 8 target 5): a
// caster none of whose texels a fragment in the viewport reads is left out of the map, and the
// image (colour target 0 and visibility target 1) is byte-identical with the skip on and off,
// for every filter (hard, bilinear, PCF 3 and 5, PCF with bilinear taps, PCSS). Near misses: a
// caster just outside the view whose hard shadow misses the view but whose filter footprint
// reaches it must be kept; a naive test (the footprint without the filter's reach) would drop it
// and change the image.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/procedural.h"
#include "scene/scene.h"
#include "shadows/shadow_map.h"
#include "shadows/shadow_map_culling.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

constexpr int kW = 160, kH = 120;

struct Filter {
  std::string name;
  ShadowFilter filter;
  int pcf = 1;
  bool bilinear = false;
};

const std::vector<Filter>& filters() {
  static const std::vector<Filter> f = {{"hard", ShadowFilter::Hard},       {"bilinear", ShadowFilter::Bilinear, 1, true},
                                        {"pcf3", ShadowFilter::Pcf, 3},      {"pcf5", ShadowFilter::Pcf, 5},
                                        {"pcf3-bilinear", ShadowFilter::Pcf, 3, true}, {"pcss", ShadowFilter::Pcss}};
  return f;
}

ShadowMapSettings settings(const Filter& f, int resolution) {
  ShadowMapSettings s;
  s.filter = f.filter;
  s.pcf = f.pcf;
  s.pcf_bilinear = f.bilinear;
  s.projection = ShadowProjection::Frustum;
  s.resolution = resolution;
  s.light_size = 0.6f;
  return s;
}

scene::Object object(scene::Mesh m, const glm::vec3& at, bool casts = true) {
  return {std::move(m), glm::translate(glm::mat4(1.0f), at), glm::vec3(0.7f), casts};
}

// Floor, a visible box, a sphere far to the left (off-screen, its shadow further left) and one
// above the view whose shadow lands at the screen centre (as in test_caster_culling.cpp).
scene::Scene culling_scene(bool directional) {
  scene::Scene s;
  s.light.type = directional ? scene::LightType::Directional : scene::LightType::Point;
  // High enough that the light is outside the casters' bounds (a narrow fitted frustum: PCSS's
  // search and filter widths are bounded by size / (2 extent near)).
  s.light.position = {0.0f, 60.0f, 0.0f};
  s.light.direction = {-1.0f, -1.0f, 0.0f};
  s.objects.push_back(object(scene::make_plane(60.0f, 4), {0.0f, 0.0f, 0.0f}, false));
  s.objects.push_back(object(scene::make_box(glm::vec3(0.5f)), {4.0f, 0.5f, 2.0f}));
  s.objects.push_back(object(scene::make_sphere(1.0f, 24, 12), {-30.0f, 1.5f, 0.0f}));
  s.objects.push_back(object(scene::make_sphere(1.0f, 24, 12), {0.0f, 12.0f, 0.0f}));
  return s;
}

struct Frame {
  Framebuffer fb;
  std::uint64_t culled = 0;
  LightView light;
};

Frame render(const PreparedScene& ps, const ShadowMapSettings& cfg) {
  Pipeline p(PipelineOptions{.threads = 2});
  Frame f{make_frame_buffer(kW, kH), 0, {}};
  FrameOptions fo;
  fo.width = kW;
  fo.height = kH;
  PassTimes t;
  ShadowMapTechnique tech;
  tech.render(p, f.fb, ps, cfg, fo, t);
  f.culled = tech.culled_casters();
  f.light = tech.light_view();
  return f;
}

bool same_image(const Frame& a, const Frame& b) {
  return a.fb.color(0).rgba8() == b.fb.color(0).rgba8() && a.fb.color(1).floats() == b.fb.color(1).floats();
}

// On and off: the same bytes; returns the "on" frame.
Frame expect_identical(const PreparedScene& ps, ShadowMapSettings cfg, const std::string& what) {
  cfg.cull_casters = true;
  Frame on = render(ps, cfg);
  cfg.cull_casters = false;
  const Frame off = render(ps, cfg);
  EXPECT_EQ(off.culled, 0u) << what;
  EXPECT_TRUE(same_image(on, off)) << what << ": image differs with caster culling on and off";
  return on;
}

}  // namespace

TEST(MapCasterCulling, OffscreenCasterCulledImageIdentical) {
  for (bool directional : {false, true}) {
    const PreparedScene ps = prepare(culling_scene(directional));
    for (const Filter& f : filters()) {
      if (directional && f.filter == ShadowFilter::Pcss) continue;   // checked below with a smaller light
      const std::string what = f.name + (directional ? " directional" : " point");
      const Frame on = expect_identical(ps, settings(f, 512), what);
      // Point light: the far-left sphere is culled; the overhead sphere (its shadow is at the
      // screen centre) and the visible box are not. Directional (travelling to -x): the
      // overhead sphere's shadow falls 12 units left, off screen, and it is culled too.
      EXPECT_EQ(on.culled, directional ? 2u : 1u) << what;
    }
  }
  // Directional PCSS: the search width grows with the receiver's light depth (light_size is
  // the tangent of the angular size there); with a small one the far sphere is still culled.
  const PreparedScene ps = prepare(culling_scene(true));
  ShadowMapSettings cfg = settings(filters().back(), 512);
  cfg.light_size = 0.02f;
  EXPECT_GE(expect_identical(ps, cfg, "pcss directional").culled, 1u);
}

// A sphere slid outward past the left edge of the view. At every position the image is the
// same with culling on and off; somewhere the naive test (the footprint without the filter's
// reach) would cull it although removing it changes the image (its filtered shadow reaches
// into the view), and further out it is culled.
TEST(MapCasterCulling, NearMissKeptWhereTheFilterReachesTheView) {
  for (const Filter& f : filters()) {
    if (f.filter == ShadowFilter::Hard) continue;   // no reach beyond the nearest texel
    int naive_wrong = 0, culled = 0;
    const bool pcss = f.filter == ShadowFilter::Pcss;
    for (int step = 0; step < (pcss ? 72 : 40); ++step) {
      const float x = -6.0f - 0.15f * static_cast<float>(step);
      scene::Scene s;
      s.light.position = {0.0f, 40.0f, 0.0f};
      s.objects.push_back(object(scene::make_plane(80.0f, 8), {0.0f, 0.0f, 0.0f}, false));
      s.objects.push_back(object(scene::make_box(glm::vec3(0.5f)), {2.0f, 0.5f, 1.0f}));
      // Anchors fix the casters' bounds, so the fitted light view is the same without the sphere.
      s.objects.push_back(object(scene::make_box(glm::vec3(0.1f)), {-18.0f, 0.1f, -18.0f}));
      s.objects.push_back(object(scene::make_box(glm::vec3(0.1f)), {18.0f, 9.5f, 18.0f}));
      // PCSS: higher and under a larger light, for a penumbra (and so a filter) a few texels wide.
      s.objects.push_back(object(scene::make_sphere(1.0f, 16, 8), {x, pcss ? 8.0f : 1.5f, 0.0f}));
      const PreparedScene ps = prepare(s);
      const std::string what = f.name + " x " + std::to_string(x);
      ShadowMapSettings cfg = settings(f, 256);
      if (pcss) cfg.light_size = 5.0f;
      const Frame on = expect_identical(ps, cfg, what);
      s.objects.back().casts_shadow = false;
      const Frame without = render(prepare(s), cfg);
      ASSERT_TRUE(without.light.view_projection == on.light.view_projection) << what;
      const bool changes = !same_image(on, without);
      glm::dvec3 lo, hi;
      scene_box(ps, lo, hi);
      const ReceiverVolume cam = receiver_volume(camera_matrices(ps.camera, kW, kH).view_projection, lo, hi);
      const BoundingSphere b = world_bounding_sphere(ps.objects.back());
      const bool naive_culls = !map_caster_can_matter(b, on.light.view_projection, cfg.resolution, 0.0, cam);
      const bool culls = !map_caster_can_matter(b, on.light.view_projection, cfg.resolution,
                                                shadow_map_read_reach(cfg, on.light, cam), cam);
      if (culls) {
        EXPECT_FALSE(changes) << what << ": culled, yet removing it changes the image";
        ++culled;
      }
      if (naive_culls && changes) ++naive_wrong;
    }
    // The naive test errs where the reach exceeds the slack of the footprint's bound (a texel
    // or so): the wide filters.
    if (f.filter == ShadowFilter::Pcss || (f.filter == ShadowFilter::Pcf && (f.pcf >= 5 || f.bilinear))) {
      EXPECT_GT(naive_wrong, 0) << f.name << ": no position where the filter's reach mattered (the test tests nothing)";
    }
    // PCSS's filter here may reach ~30 texels (size / (2 extent near) of uv): beyond the sweep.
    if (!pcss) {
      EXPECT_GT(culled, 0) << f.name << ": the sphere was never culled";
    }
  }
}

// Seeded random scenes: boxes and spheres around the edges of the view, every filter, point
// and directional lights: on and off give the same bytes, and culling fires somewhere.
TEST(MapCasterCulling, RandomScenesIdentical) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uint64_t culled = 0;
  for (int it = 0; it < 8; ++it) {
    scene::Scene s;
    const bool directional = it % 3 == 2;
    s.light.type = directional ? scene::LightType::Directional : scene::LightType::Point;
    s.light.position = {8.0f * u(rng), 18.0f + 4.0f * u(rng), 8.0f * u(rng)};
    s.light.direction = glm::vec3(0.5f * u(rng), -1.0f, 0.5f * u(rng));
    s.objects.push_back(object(scene::make_plane(60.0f, 6), {0.0f, 0.0f, 0.0f}, false));
    for (int k = 0; k < 6; ++k) {
      // Around the frustum's left and right edges at the floor (x about +-6 near z = 0).
      const float side = k % 2 ? 1.0f : -1.0f;
      const glm::vec3 at(side * (7.0f + 6.0f * (0.5f + 0.5f * u(rng))), 0.5f + 2.0f * (0.5f + 0.5f * u(rng)), 6.0f * u(rng));
      s.objects.push_back(k % 3 ? object(scene::make_sphere(0.4f + 0.4f * (0.5f + 0.5f * u(rng)), 12, 6), at)
                                : object(scene::make_box(glm::vec3(0.5f)), at));
    }
    const PreparedScene ps = prepare(s);
    for (const Filter& f : filters()) {
      ShadowMapSettings cfg = settings(f, 128);
      if (directional) cfg.light_size = 0.02f;
      culled += expect_identical(ps, cfg, f.name + " scene " + std::to_string(it)).culled;
    }
  }
  EXPECT_GT(culled, 0u);
}

// The reach of each filter, in texels: the pinned rules of shaders/shadow_map_shaders.h and pcss.h.
TEST(MapCasterCulling, ReachGrowsWithTheFilter) {
  LightView lv;
  lv.near = 5.0f;
  lv.extent = 0.5f;
  const ReceiverVolume cam = receiver_volume(camera_matrices(scene::Camera{}, kW, kH).view_projection, glm::dvec3(-10.0),
                                            glm::dvec3(10.0));
  const auto& f = filters();
  auto reach = [&](const Filter& x) { return shadow_map_read_reach(settings(x, 1024), lv, cam); };
  EXPECT_GE(reach(f[0]), 0.5);          // hard: the nearest texel
  EXPECT_GE(reach(f[1]), 1.0);          // bilinear: the four around
  EXPECT_GE(reach(f[2]), 2.0);          // PCF 3: one texel out, bilinear-wide
  EXPECT_GE(reach(f[3]), 3.0);          // PCF 5
  EXPECT_GE(reach(f[4]), 2.0);          // PCF 3, bilinear taps
  EXPECT_LT(reach(f[0]), reach(f[3]));
  // PCSS: half the blocker search and half the widest filter, both size / (2 extent near) of
  // uv (the filter at most 1/4 of the map).
  EXPECT_GE(reach(f[5]), 0.5 * 0.6 / (2.0 * 0.5 * 5.0) * 1024.0 + 1.0);
  ShadowMapSettings wide = settings(f[5], 1024);
  wide.light_size = 100.0f;
  EXPECT_GE(shadow_map_read_reach(wide, lv, cam), 0.5 * 100.0 / (2.0 * 0.5 * 5.0) * 1024.0);
}
