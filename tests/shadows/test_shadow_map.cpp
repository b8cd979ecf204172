// Shadow maps, PCF and PCSS (report 2.2, 3.1): analytic edges and penumbrae, acne, numerics,
// golden images, and the PCSS early outs as exact skips.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>

#include "pipeline/image_io.h"
#include "scene/procedural.h"
#include "scene/scene.h"
#include "shaders/pcss_shaders.h"
#include "shaders/shadow_cube_shaders.h"
#include "shaders/shadow_map_shaders.h"
#include "shadows/shadow_map.h"
#include "tests/support/frame_bytes.h"
#include "testing/golden.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

Framebuffer render(const PreparedScene& ps, const ShadowMapSettings& cfg, int w, int h, int threads = 2) {
  Pipeline p(PipelineOptions{.threads = threads});
  Framebuffer fb = make_frame_buffer(w, h);
  FrameOptions fo;
  fo.width = w;
  fo.height = h;
  PassTimes t;
  ShadowMapTechnique tech;
  tech.render(p, fb, ps, cfg, fo, t);
  return fb;
}

}  // namespace

TEST(ShadowMap, DefaultSceneAllFilters) {
  const PreparedScene ps = prepare(scene::make_default_scene());
  for (ShadowFilter f : {ShadowFilter::Hard, ShadowFilter::Bilinear, ShadowFilter::Pcf, ShadowFilter::Pcss}) {
    ShadowMapSettings cfg;
    cfg.filter = f;
    cfg.resolution = 1024;
    const Framebuffer fb = render(ps, cfg, 320, 240);
    write_png(testkit::output_path("shadow_map/default_" + std::to_string(static_cast<int>(f)) + ".png"), fb.color(0));
    write_exr(testkit::output_path("shadow_map/default_" + std::to_string(static_cast<int>(f)) + ".vis.exr"), fb.color(1));
    // Visibility in [0, 1], no NaN (contract 3).
    for (float v : fb.color(1).floats()) {
      ASSERT_GE(v, 0.0f);
      ASSERT_LE(v, 1.0f);
    }
  }
}

namespace {

// A square occluder of half width `half` at height `h` over a floor at y = 0, light straight
// above the occluder's centre at height `light_h`.
PreparedScene occluder_scene(float half, float h, float light_h, bool floor_casts = false) {
  scene::Scene s;
  s.objects.push_back({scene::make_plane(40.0f, 4), glm::mat4(1.0f), glm::vec3(0.8f), floor_casts});
  s.objects.push_back({scene::make_box_faceted(glm::vec3(half, 0.01f, half)),
                       glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, h, 0.0f)), glm::vec3(0.5f), true});
  s.light.type = scene::LightType::Point;
  s.light.position = glm::vec3(0.0f, light_h, 0.0f);
  s.camera.eye = glm::vec3(0.0f, 10.0f, 10.0f);
  return prepare(s);
}

shaders::ShadowReceiverVaryings receiver_at(const LightView& lv, glm::vec3 p) {
  shaders::ShadowReceiverVaryings v{};
  v.world_position = p;
  v.light_clip = lv.view_projection * glm::vec4(p, 1.0f);
  v.light_depth = -(lv.view * glm::vec4(p, 1.0f)).z;
  return v;
}

template <class Policy>
float visibility_at(const ShadowMapTechnique& t, const Policy& policy, glm::vec3 p) {
  const auto v = receiver_at(t.light_view(), p);
  return policy(shaders::shadow_coord(v, static_cast<const Quad<shaders::ShadowReceiverVaryings>*>(nullptr)));
}

shaders::PcssShadow pcss_for(const ShadowMapTechnique& t, float light_size) {
  shaders::PcssShadow pc;
  pc.map = &t.shadow_map();
  pc.perspective = t.light_view().perspective;
  pc.near = t.light_view().near;
  pc.far = t.light_view().far;
  pc.extent = t.light_view().extent;
  pc.light_size = light_size;
  pc.filter_grid = 16;
  pc.blocker_grid = 8;
  return pc;
}

// Width of the visibility ramp from 0.05 to 0.95 along +x on the floor, from the centre out.
template <class F>
float ramp_width(F vis, float x0, float x1, int steps) {
  float lo = x1, hi = x0;
  for (int i = 0; i <= steps; ++i) {
    const float x = x0 + (x1 - x0) * static_cast<float>(i) / static_cast<float>(steps);
    const float v = vis(x);
    if (v > 0.05f && x < lo) lo = x;
    if (v < 0.95f && x > hi) hi = x;
  }
  return hi - lo;
}

}  // namespace

TEST(ShadowMap, HardEdgeWithinOneTexelOfTrueEdge) {
  const float half = 1.0f, h = 2.0f, light_h = 8.0f;
  const PreparedScene ps = occluder_scene(half, h, light_h);
  Pipeline p(PipelineOptions{.threads = 2});
  ShadowMapTechnique t;
  ShadowMapSettings cfg;
  cfg.resolution = 512;
  t.render_shadow_map(p, ps, cfg);
  // True edge on the floor: the occluder edge x = half at height h projected from the light.
  const float edge = half * light_h / (light_h - h);
  // One shadow-map texel on the floor (light looks straight down; floor depth = light_h).
  const float texel = t.light_view().uv_world_size(light_h) / static_cast<float>(cfg.resolution);
  const shaders::HardShadow hard{&t.shadow_map()};
  float transition = -1.0f;
  for (int i = 0; i <= 4000; ++i) {
    const float x = 0.5f + 2.0f * static_cast<float>(i) / 4000.0f;
    if (visibility_at(t, hard, {x, 0.0f, 0.0f}) > 0.5f) { transition = x; break; }
  }
  ASSERT_GT(transition, 0.0f);
  EXPECT_NEAR(transition, edge, texel) << "texel on the floor " << texel;
  // Points well inside are shadowed, well outside lit.
  EXPECT_EQ(visibility_at(t, hard, {0.0f, 0.0f, 0.0f}), 0.0f);
  EXPECT_EQ(visibility_at(t, hard, {edge + 5 * texel, 0.0f, 0.0f}), 1.0f);
}

TEST(ShadowMap, PcssPenumbraFollowsEquation31) {
  // w_penumbra = (d_receiver - d_blocker) * w_light / d_blocker (report eq. 3.1).
  Pipeline p(PipelineOptions{.threads = 2});
  for (float light_size : {0.4f, 0.8f}) {
    for (float h : {1.0f, 2.0f}) {
      const float half = 1.0f, light_h = 8.0f;
      const PreparedScene ps = occluder_scene(half, h, light_h);
      ShadowMapTechnique t;
      ShadowMapSettings cfg;
      cfg.resolution = 2048;
      t.render_shadow_map(p, ps, cfg);
      const auto pc = pcss_for(t, light_size);
      const float d_b = light_h - h, d_r = light_h;
      const float expected = (d_r - d_b) * light_size / d_b;
      const float edge = half * light_h / (light_h - h);
      const float measured = ramp_width([&](float x) { return visibility_at(t, [&](const shaders::ShadowCoord& sc) { return pc(sc, {0, 0}); }, {x, 0.0f, 0.0f}); },
                                        edge - 2.0f * expected - 0.1f, edge + 2.0f * expected + 0.1f, 800);
      SCOPED_TRACE(testing::Message() << "light " << light_size << " h " << h);
      // A box filter of width w turns the step into a linear ramp of width w; 5%..95% is 0.9 w.
      EXPECT_NEAR(measured, 0.9f * expected, 0.3f * expected + 0.01f);
    }
  }
}

TEST(ShadowMap, NoAcneOnLitPlaneFrom5To85Degrees) {
  Pipeline p(PipelineOptions{.threads = 2});
  for (float elev : {5.0f, 15.0f, 30.0f, 45.0f, 60.0f, 75.0f, 85.0f}) {
    scene::Scene s;
    s.objects.push_back({scene::make_plane(20.0f, 4), glm::mat4(1.0f), glm::vec3(0.8f), true});  // the plane casts onto itself
    const float e = glm::radians(elev);
    s.light.type = scene::LightType::Point;
    s.light.position = glm::vec3(30.0f * std::cos(e), 30.0f * std::sin(e), 0.0f);
    const PreparedScene ps = prepare(s);
    ShadowMapTechnique t;
    ShadowMapSettings cfg;
    cfg.resolution = 1024;
    t.render_shadow_map(p, ps, cfg);
    const shaders::HardShadow hard{&t.shadow_map()};
    const shaders::PcfShadow pcf{&t.shadow_map(), 3, false};
    int shadowed = 0, total = 0;
    for (int j = -20; j <= 20; ++j)
      for (int i = -20; i <= 20; ++i) {
        const glm::vec3 q(0.4f * static_cast<float>(i) + 0.013f, 0.0f, 0.4f * static_cast<float>(j) + 0.007f);
        ++total;
        if (visibility_at(t, hard, q) < 1.0f) ++shadowed;
      }
    EXPECT_EQ(shadowed, 0) << "acne at elevation " << elev << ": " << shadowed << " of " << total;
    (void)pcf;
  }
}

TEST(ShadowMap, NumericsStayInRange) {
  Pipeline p(PipelineOptions{.threads = 2});
  // Light almost touching the blocker (d_blocker -> 0), receiver = blocker, outside frustum.
  for (float light_h : {2.0001f, 2.01f, 3.0f}) {
    const PreparedScene ps = occluder_scene(1.0f, 2.0f, light_h, true);
    ShadowMapTechnique t;
    ShadowMapSettings cfg;
    cfg.resolution = 256;
    t.render_shadow_map(p, ps, cfg);
    const auto pc = pcss_for(t, 1.0f);
    for (glm::vec3 q : {glm::vec3(0, 0, 0), glm::vec3(0, 2.01f, 0), glm::vec3(0.5f, 2.0f, 0.5f), glm::vec3(100, 0, 0),
                        glm::vec3(0, light_h + 1.0f, 0), glm::vec3(0, light_h, 0)}) {
      const float v = visibility_at(t, [&](const shaders::ShadowCoord& sc) { return pc(sc, {3, 4}); }, q);
      EXPECT_TRUE(v >= 0.0f && v <= 1.0f) << v;
    }
  }
}

TEST(ShadowMap, PcssEarlyOutsAreExact) {
  // Across the occluder's shadow (umbra, penumbra, lit floor), the early outs return exactly
  // what the filter returns (pcss.h): the same float with them on and off.
  const PreparedScene ps = occluder_scene(1.0f, 2.0f, 8.0f);
  Pipeline p(PipelineOptions{.threads = 2});
  ShadowMapTechnique t;
  ShadowMapSettings cfg;
  cfg.resolution = 1024;
  t.render_shadow_map(p, ps, cfg);
  shaders::DepthRangePyramid pyramid;
  pyramid.build(t.shadow_map());
  auto on = pcss_for(t, 0.5f), off = on;
  on.pyramid = &pyramid;
  off.early_out_lit = off.early_out_umbra = false;
  int lit = 0, umbra = 0;
  for (int i = 0; i <= 400; ++i) {
    const float x = 4.0f * static_cast<float>(i) / 400.0f;
    auto vis = [&](const shaders::PcssShadow& s) {
      return visibility_at(t, [&](const shaders::ShadowCoord& sc) { return s(sc, {0, 0}); }, {x, 0.0f, 0.1f});
    };
    const float a = vis(on), b = vis(off);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a), std::bit_cast<std::uint32_t>(b)) << x << ": " << a << " vs " << b;
    lit += a == 1.0f;
    umbra += a == 0.0f;
  }
  // The line crosses both regions where the early outs apply.
  EXPECT_GT(lit, 50);
  EXPECT_GT(umbra, 50);
}

TEST(ShadowMap, CubeMapShadowsEveryDirection) {
  // A point light at the origin with a small sphere 2 units away along each of the six axes:
  // the point 4 units out behind each sphere is shadowed, points off to the side are lit.
  scene::Scene s;
  const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const auto& a : axes)
    s.objects.push_back({scene::make_sphere(0.5f, 24, 12), glm::translate(glm::mat4(1.0f), 2.0f * a), glm::vec3(0.5f), true});
  s.light.type = scene::LightType::Point;
  s.light.position = glm::vec3(0.0f);
  const PreparedScene ps = prepare(s);
  ASSERT_TRUE(ShadowMapTechnique::needs_cube(s.light, caster_bounds(ps)));
  Pipeline p(PipelineOptions{.threads = 2});
  ShadowMapTechnique t;
  ShadowMapSettings cfg;
  cfg.filter = ShadowFilter::Hard;
  cfg.resolution = 256;
  Framebuffer fb = make_frame_buffer(64, 48);
  FrameOptions fo;
  fo.width = 64;
  fo.height = 48;
  PassTimes times;
  t.render(p, fb, ps, cfg, fo, times);
  ASSERT_TRUE(t.used_cube());
  shaders::CubeShadow cs{&t.cube_map(), glm::vec3(0.0f), t.cube_near(), t.cube_far(), false, 1};
  for (const auto& a : axes) {
    SCOPED_TRACE(testing::Message() << a.x << "," << a.y << "," << a.z);
    EXPECT_EQ(cs(4.0f * a), 0.0f);
    EXPECT_EQ(cs(4.0f * a + 1.5f * glm::vec3(a.y + a.z, a.z + a.x, a.x + a.y)), 1.0f);
  }
}

TEST(ShadowMap, CubeFacesReuseTheirStorageAndHoldTheCurrentFrame) {
  // The cube's faces are copied into their existing storage every frame (Pipeline::copy_depth):
  // the second frame allocates nothing, and what it holds is that frame's map, byte for byte
  // what a fresh one-thread technique renders (no stale face from the first frame).
  auto scene_at = [](float shift) {
    scene::Scene s;
    const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (const auto& a : axes)
      s.objects.push_back({scene::make_sphere(0.5f, 24, 12), glm::translate(glm::mat4(1.0f), (2.0f + shift) * a), glm::vec3(0.5f), true});
    s.light.type = scene::LightType::Point;
    s.light.position = glm::vec3(0.1f * shift);
    return prepare(s);
  };
  const PreparedScene first = scene_at(0.0f), second = scene_at(0.5f);
  ShadowMapSettings cfg;
  cfg.filter = ShadowFilter::Hard;
  cfg.projection = ShadowProjection::Cube;
  cfg.resolution = 128;
  FrameOptions fo;
  fo.width = 32;
  fo.height = 24;
  PassTimes times;
  Framebuffer fb = make_frame_buffer(32, 24);
  Pipeline p2(PipelineOptions{.threads = 2});
  ShadowMapTechnique t;
  t.render(p2, fb, first, cfg, fo, times);
  ASSERT_TRUE(t.used_cube());
  const float* storage[6];
  for (int f = 0; f < 6; ++f) storage[f] = t.cube_map().face(f).data();
  t.render(p2, fb, second, cfg, fo, times);
  Pipeline p1(PipelineOptions{.threads = 1});
  ShadowMapTechnique fresh;
  Framebuffer fb1 = make_frame_buffer(32, 24);
  fresh.render(p1, fb1, second, cfg, fo, times);
  int differs_from_first = 0;
  ShadowMapTechnique old;
  old.render(p1, fb1, first, cfg, fo, times);
  for (int f = 0; f < 6; ++f) {
    SCOPED_TRACE(f);
    const Texture2D& a = t.cube_map().face(f);
    const Texture2D& b = fresh.cube_map().face(f);
    EXPECT_EQ(a.data(), storage[f]) << "face reallocated";
    ASSERT_EQ(a.width(), b.width());
    const std::size_t n = static_cast<std::size_t>(a.width()) * a.height();
    EXPECT_EQ(std::memcmp(a.data(), b.data(), n * sizeof(float)), 0) << "face differs from a fresh render";
    differs_from_first += std::memcmp(a.data(), old.cube_map().face(f).data(), n * sizeof(float)) != 0;
  }
  EXPECT_EQ(differs_from_first, 6) << "the second scene must change every face, or the test cannot see a stale one";
}

TEST(ShadowMap, SwappedMapEqualsACopiedOneOverAnyFrameSequence) {
  // The frustum pass renders straight into the map's storage (Texture2D::swap_depth in and
  // out of the depth framebuffer) instead of copying it. Over a sequence of frames that moves
  // the caster (so each frame touches other tiles and the touched-tile clear must see the
  // framebuffer's own last contents), switches filters, goes through the cube path (which uses
  // the same depth framebuffer) and changes the map size, every frame's map and image equal a
  // fresh technique's, whose only map pass is the copying one.
  auto scene_at = [](glm::vec3 caster) {
    scene::Scene s;
    // The floor receives but does not cast, so the map holds only the two spheres and the
    // tiles a frame touches change from frame to frame (a stale buffer would show).
    s.objects.push_back({scene::make_plane(8.0f, 4), glm::mat4(1.0f), glm::vec3(0.8f), false});
    s.objects.push_back({scene::make_sphere(0.3f, 24, 12), glm::translate(glm::mat4(1.0f), glm::vec3(-2.0f, 0.5f, -2.0f)), glm::vec3(0.5f), true});
    s.objects.push_back({scene::make_sphere(0.6f, 24, 12), glm::translate(glm::mat4(1.0f), caster), glm::vec3(0.5f), true});
    s.light.type = scene::LightType::Point;
    s.light.position = glm::vec3(0.5f, 6.0f, 1.0f);
    return prepare(s);
  };
  struct Step {
    glm::vec3 caster;
    ShadowFilter filter;
    ShadowProjection projection;
    int resolution;
  };
  const Step steps[] = {
      {{0.0f, 1.0f, 0.0f}, ShadowFilter::Hard, ShadowProjection::Frustum, 256},
      {{2.5f, 1.5f, -2.0f}, ShadowFilter::Pcf, ShadowProjection::Frustum, 256},
      {{-2.0f, 0.8f, 2.0f}, ShadowFilter::Hard, ShadowProjection::Frustum, 256},
      {{1.0f, 1.0f, 1.0f}, ShadowFilter::Hard, ShadowProjection::Cube, 256},
      {{-1.0f, 2.0f, -1.0f}, ShadowFilter::Pcf, ShadowProjection::Frustum, 256},
      {{0.5f, 1.0f, 0.5f}, ShadowFilter::Hard, ShadowProjection::Frustum, 128},
      {{-2.5f, 1.0f, -2.5f}, ShadowFilter::Pcss, ShadowProjection::Frustum, 256},
      {{2.0f, 1.0f, 2.0f}, ShadowFilter::Hard, ShadowProjection::Frustum, 256},
  };
  FrameOptions fo;
  fo.width = 48;
  fo.height = 32;
  PassTimes times;
  Pipeline p(PipelineOptions{.threads = 2});
  ShadowMapTechnique kept;
  Framebuffer fb = make_frame_buffer(48, 32);
  int i = 0;
  for (const Step& step : steps) {
    SCOPED_TRACE(testing::Message() << "frame " << i++);
    const PreparedScene ps = scene_at(step.caster);
    ShadowMapSettings cfg;
    cfg.filter = step.filter;
    cfg.projection = step.projection;
    cfg.resolution = step.resolution;
    kept.render(p, fb, ps, cfg, fo, times);
    ShadowMapTechnique fresh;
    Framebuffer fb_fresh = make_frame_buffer(48, 32);
    fresh.render(p, fb_fresh, ps, cfg, fo, times);
    ASSERT_EQ(kept.used_cube(), step.projection == ShadowProjection::Cube);
    EXPECT_TRUE(testing_support::same_bytes(testing_support::FrameBytes::of(fb), testing_support::FrameBytes::of(fb_fresh)));
    if (kept.used_cube()) continue;
    const Texture2D& a = kept.shadow_map();
    const Texture2D& b = fresh.shadow_map();
    ASSERT_EQ(a.width(), step.resolution);
    ASSERT_EQ(b.width(), step.resolution);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.width()) * a.height() * sizeof(float)), 0)
        << "map differs from a copied one";
  }
}

TEST(ShadowMap, SwapDepthNeedsTheSameSizeAndADepthBuffer) {
  Texture2D t(TextureFormat::Depth32F, 8, 4);
  Framebuffer fb(8, 4);
  fb.depth(3, 2) = 0.25f;
  t.swap_depth(fb);
  EXPECT_EQ(t.fetch(3, 2).x, 0.25f);
  EXPECT_EQ(fb.depth(3, 2), 0.0f);   // the texture's zeroed texels
  Framebuffer wrong(8, 5);
  EXPECT_THROW(t.swap_depth(wrong), std::invalid_argument);
  FramebufferDesc d;
  d.width = 8;
  d.height = 4;
  d.depth = false;
  Framebuffer none(d);
  EXPECT_THROW(t.swap_depth(none), std::invalid_argument);
  Texture2D colour(TextureFormat::R32F, 8, 4);
  EXPECT_THROW(colour.swap_depth(fb), std::invalid_argument);
}

TEST(ShadowMap, FastComparesEqualTheSampler) {
  // compare_nearest / compare_linear are inline copies of the sampler's rule for shadow maps.
  Texture2D m(TextureFormat::Depth32F, 37, 23);
  for (int y = 0; y < 23; ++y)
    for (int x = 0; x < 37; ++x) m.set(x, y, glm::vec4(shaders::random01(7, static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y)), 0, 0, 0));
  int n = 0;
  for (std::uint32_t i = 0; i < 20000; ++i) {
    const glm::vec2 uv(shaders::random01(1, i) * 1.4f - 0.2f, shaders::random01(2, i) * 1.4f - 0.2f);
    const float ref = shaders::random01(3, i) * 1.2f - 0.1f;
    ASSERT_EQ(shaders::compare_nearest(m, uv, ref), texture_compare(m, shaders::shadow_sampler(Filter::Nearest), glm::vec3(uv, ref))) << i;
    ASSERT_EQ(shaders::compare_linear(m, uv, ref), texture_compare(m, shaders::shadow_sampler(Filter::Linear), glm::vec3(uv, ref))) << i;
    ++n;
  }
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (glm::vec3 q : {glm::vec3(nan, 0.5f, 0.5f), glm::vec3(inf, -inf, 0.5f), glm::vec3(0.5f, 0.5f, nan)}) {
    EXPECT_EQ(shaders::compare_linear(m, glm::vec2(q), q.z), texture_compare(m, shaders::shadow_sampler(Filter::Linear), q));
    EXPECT_EQ(shaders::compare_nearest(m, glm::vec2(q), q.z), texture_compare(m, shaders::shadow_sampler(Filter::Nearest), q));
  }
  EXPECT_EQ(n, 20000);
}
