// PCSS over the cube shadow map (report 3.1 with chapter 6's omnidirectional map,
// shaders::CubePcssShadow): the blocker search on a known cube map against an oracle written
// from the documented tap placement, and a point light inside a ring of casters, where every
// caster casts (a single frustum would miss some) with the hard cube map's umbra and a soft
// penumbra.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "pipeline/image_io.h"
#include "scene/procedural.h"
#include "scene/scene.h"
#include "shaders/shadow_cube_shaders.h"
#include "shadows/shadow_map.h"
#include "testing/golden.h"
#include "tests/support/cube_face_oracle.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

using testing_support::FaceST;
using testing_support::face_of;

double persp_depth(double z, double n, double f) { return std::clamp(((f + n) / (f - n) - 2 * f * n / ((f - n) * z)) * 0.5 + 0.5, 0.0, 1.0); }
double persp_linear(double d, double n, double f) { return 2 * f * n / (f + n - (2 * d - 1) * (f - n)); }

}  // namespace

// A 32^2 cube map at depth 1 (nothing) but for an occluder patch on +X near its seam with +Z
// and another on +Z across that seam, at different distances. A receiver on +X beside the
// seam: the blocker search's taps (a G x G grid over the light's footprint at the near plane,
// PcssShadow's placement in face units, 2 ma of the tangent plane per unit) that cross the seam
// read +Z, and the count and mean blocker depth equal the oracle's, which enumerates the taps
// from the texel values.
TEST(CubePcss, BlockerSearchMatchesTheTexelValuesAcrossASeam) {
  constexpr int N = 32;
  const double near = 0.2, far = 12.0, search_near = 1.0;   // no blocker nearer than 1
  TextureCube cube(TextureFormat::Depth32F, N);
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < N; ++y)
      for (int x = 0; x < N; ++x) cube.face(f).set(x, y, glm::vec4(1.0f, 0, 0, 1));
  const double zx = 1.5, zz = 2.5;   // occluder distances along +X and +Z
  // +X: s = (-z/x + 1)/2, so small s is toward +Z. Patch s in [0, 6/32), t in [12, 20).
  for (int y = 12; y < 20; ++y)
    for (int x = 0; x < 6; ++x) cube.face(0).set(x, y, glm::vec4(static_cast<float>(persp_depth(zx, near, far)), 0, 0, 1));
  // +Z: s = (x/z + 1)/2, so large s is toward +X. Patch s in [28/32, 1), t in [10, 22).
  for (int y = 10; y < 22; ++y)
    for (int x = 28; x < N; ++x) cube.face(4).set(x, y, glm::vec4(static_cast<float>(persp_depth(zz, near, far)), 0, 0, 1));

  shaders::CubePcssShadow pc;
  pc.map = &cube;
  pc.near = static_cast<float>(near);
  pc.far = static_cast<float>(far);
  pc.search_near = static_cast<float>(search_near);
  pc.light_size = 1.2f;
  pc.blocker_grid = 7;
  // Receiver at distance 4 along +X, just beside the seam (z slightly below x), normal along -X
  // (the plane perpendicular to the face's axis: every tap's receiver point is at depth ma in
  // the face it selects).
  const glm::dvec3 d(4.0, 0.13, 3.71);
  const glm::dvec3 nrm(-1.0, 0.0, 0.0);
  const shaders::CubePcssShadow::Blockers b = pc.blocker_search(glm::vec3(d), glm::vec3(nrm));

  // Oracle.
  const double ma = 4.0;
  const double search_w = 1.2 * (ma - search_near) / ma / (2.0 * search_near);
  const int G = pc.blocker_grid;
  int count = 0, on_x = 0, on_z = 0;
  double sum = 0.0, margin = 1e9;
  for (int j = 0; j < G; ++j)
    for (int i = 0; i < G; ++i) {
      const double ox = ((i + 0.5) / G - 0.5) * search_w, oy = ((j + 0.5) / G - 0.5) * search_w;
      // Tangents of the X faces: u = Y, v = Z.
      const glm::dvec3 t = d + glm::dvec3(0.0, ox * 2.0 * ma, oy * 2.0 * ma);
      // On the plane x = 4 every tap's point is t itself; its depth in the face it selects.
      const double tma = std::max({std::abs(t.x), std::abs(t.y), std::abs(t.z)});
      const double ref = persp_depth(tma, near, far);
      const FaceST c = face_of(t);
      margin = std::min({margin, std::abs(c.s * N - std::round(c.s * N)), std::abs(c.t * N - std::round(c.t * N))});
      const int x = std::clamp(static_cast<int>(std::floor(c.s * N)), 0, N - 1), y = std::clamp(static_cast<int>(std::floor(c.t * N)), 0, N - 1);
      double z = 1.0;
      if (c.face == 0 && x < 6 && y >= 12 && y < 20) z = persp_depth(zx, near, far);
      if (c.face == 4 && x >= 28 && y >= 10 && y < 22) z = persp_depth(zz, near, far);
      if (z < ref) {
        ++count;
        sum += persp_linear(z, near, far);
        on_x += c.face == 0;
        on_z += c.face == 4;
      }
    }
  ASSERT_GT(margin, 1e-3) << "a tap too close to a texel edge to call";
  EXPECT_EQ(b.taps, G * G);
  EXPECT_NEAR(b.search_w, search_w, 1e-6);
  EXPECT_EQ(b.count, count);
  EXPECT_NEAR(b.depth_sum, sum, 1e-4);
  // The case decides what it claims: blockers on both faces, and not every tap a blocker.
  EXPECT_GT(on_x, 3);
  EXPECT_GT(on_z, 3);
  EXPECT_LT(count, G * G);
  EXPECT_NEAR(b.depth_sum / static_cast<float>(b.count), (on_x * zx + on_z * zz) / count, 1e-3);
}

namespace {

// A point light at the centre of a ring of eight boxes taller than it, over a floor: each box
// casts a shadow wedge radially outward, to infinity. The camera looks down on the ring.
constexpr int kCasters = 8;
constexpr float kRing = 3.0f, kLightY = 1.0f;

scene::Scene ring_scene(float light_radius) {
  scene::Scene s;
  s.objects.push_back({scene::make_plane(30.0f, 8), glm::mat4(1.0f), glm::vec3(0.8f), false});
  for (int k = 0; k < kCasters; ++k) {
    const float a = 6.2831853f * static_cast<float>(k) / static_cast<float>(kCasters);
    const glm::mat4 m = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(kRing * std::cos(a), 1.25f, kRing * std::sin(a))), -a, glm::vec3(0, 1, 0));
    s.objects.push_back({scene::make_box_faceted(glm::vec3(0.2f, 1.25f, 0.5f)), m, glm::vec3(0.6f, 0.4f, 0.3f), true});
  }
  s.light.type = scene::LightType::Point;
  s.light.position = glm::vec3(0.0f, kLightY, 0.0f);
  s.light.radius = light_radius;
  s.light.size = glm::vec2(2.0f * light_radius);
  s.camera.eye = glm::vec3(0.0f, 15.0f, 0.01f);
  s.camera.target = glm::vec3(0.0f);
  s.camera.up = glm::vec3(0.0f, 0.0f, -1.0f);
  s.camera.fov_y_degrees = 60.0f;
  s.camera.near = 1.0f;
  s.camera.far = 40.0f;
  return s;
}

constexpr int kW = 320, kH = 320;

struct Frame {
  std::vector<float> vis;
  Framebuffer fb;
  bool cube = false;
  float search_near = 0.0f;
};

Frame render(const PreparedScene& ps, ShadowFilter filter, ShadowProjection proj, int threads = 2, bool poisson = false,
             bool adaptive = false) {
  ShadowMapSettings cfg;
  cfg.filter = filter;
  cfg.projection = proj;
  cfg.resolution = 512;
  cfg.light_size = 2.0f * ps.light.radius;
  cfg.poisson = poisson;
  cfg.adaptive = adaptive;
  Pipeline p(PipelineOptions{.threads = threads});
  Framebuffer fb = make_frame_buffer(kW, kH);
  FrameOptions fo;
  fo.width = kW;
  fo.height = kH;
  PassTimes t;
  ShadowMapTechnique tech;
  tech.render(p, fb, ps, cfg, fo, t);
  Frame f{fb.color(1).floats(), std::move(fb), tech.used_cube(), tech.cube_search_near()};
  return f;
}

// The pixel a floor point shows in.
glm::ivec2 pixel_of(const PreparedScene& ps, glm::vec3 w) {
  const CameraMatrices cam = camera_matrices(ps.camera, kW, kH);
  const glm::vec4 c = cam.view_projection * glm::vec4(w, 1.0f);
  const glm::vec2 ndc = glm::vec2(c) / c.w;
  return glm::ivec2(static_cast<int>((ndc.x * 0.5f + 0.5f) * kW), static_cast<int>((ndc.y * 0.5f + 0.5f) * kH));
}

float vis_at(const Frame& f, glm::ivec2 px) { return f.vis[static_cast<std::size_t>(px.y * kW + px.x)]; }

}  // namespace

TEST(CubePcss, PointLightInsideARingOfCastersShadowsEveryCaster) {
  const PreparedScene ps = prepare(ring_scene(0.15f));
  ASSERT_TRUE(ShadowMapTechnique::needs_cube(ps.light, caster_bounds(ps)));
  const Frame hard = render(ps, ShadowFilter::Hard, ShadowProjection::Auto);
  const Frame pcss = render(ps, ShadowFilter::Pcss, ShadowProjection::Auto);
  ASSERT_TRUE(hard.cube);
  ASSERT_TRUE(pcss.cube);   // Auto picks the cube map for PCSS too
  // The blocker search starts at the casters' nearest distance (2.8, the boxes' inner faces at
  // the light's height) over sqrt(3), less 1%: no caster point is nearer along a face's axis.
  EXPECT_NEAR(pcss.search_near, 0.99f * 2.8f / std::sqrt(3.0f), 1e-4f);
  write_png(testkit::output_path("cube_pcss/ring_pcss.png"), pcss.fb.color(0));
  write_png(testkit::output_path("cube_pcss/ring_hard.png"), hard.fb.color(0));

  // Behind every caster (radially out, on the floor) the umbra; between casters lit. Both
  // filters, every caster.
  for (int k = 0; k < kCasters; ++k) {
    const float a = 6.2831853f * static_cast<float>(k) / static_cast<float>(kCasters);
    const glm::vec2 dir(std::cos(a), std::sin(a)), side(std::cos(a + 0.3927f), std::sin(a + 0.3927f));
    for (float r : {4.5f, 6.0f, 7.5f}) {
      SCOPED_TRACE(testing::Message() << "caster " << k << " r " << r);
      const glm::ivec2 behind = pixel_of(ps, glm::vec3(r * dir.x, 0.0f, r * dir.y));
      const glm::ivec2 between = pixel_of(ps, glm::vec3(r * side.x, 0.0f, r * side.y));
      EXPECT_EQ(vis_at(hard, behind), 0.0f);
      EXPECT_EQ(vis_at(pcss, behind), 0.0f);
      EXPECT_EQ(vis_at(hard, between), 1.0f);
      EXPECT_EQ(vis_at(pcss, between), 1.0f);
    }
  }

  // Over the frame: PCSS's umbra (0) lies in the hard map's shadow and its fully lit pixels in
  // the hard map's light; where the hard map is in shadow (lit) with its whole 19 x 19
  // neighbourhood (wider than the penumbra's half width in this view, about 9 pixels at the
  // frame's corners), PCSS agrees; the penumbra is soft: many pixels strictly between 0 and 1,
  // where the hard map has none.
  constexpr int R = 9;
  int deep = 0, deep_agree = 0, soft_pcss = 0, soft_hard = 0, umbra = 0, umbra_lit = 0, lit = 0, lit_dark = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const float h = hard.vis[static_cast<std::size_t>(y * kW + x)], q = pcss.vis[static_cast<std::size_t>(y * kW + x)];
      soft_pcss += q > 0.02f && q < 0.98f;
      soft_hard += h > 0.0f && h < 1.0f;
      umbra += q == 0.0f;
      umbra_lit += q == 0.0f && h == 1.0f;
      lit += q == 1.0f;
      lit_dark += q == 1.0f && h == 0.0f;
      if (y < R || x < R || y >= kH - R || x >= kW - R) continue;
      bool uniform = true;
      for (int dy = -R; dy <= R && uniform; ++dy)
        for (int dx = -R; dx <= R && uniform; ++dx) uniform = hard.vis[static_cast<std::size_t>((y + dy) * kW + x + dx)] == h;
      if (!uniform) continue;
      ++deep;
      deep_agree += std::abs(q - h) < 0.05f;
    }
  std::printf("umbra %d (%d hard-lit), lit %d (%d hard-dark), deep %d (%d agree), soft %d (hard %d)\n", umbra, umbra_lit, lit, lit_dark,
              deep, deep_agree, soft_pcss, soft_hard);
  EXPECT_EQ(soft_hard, 0);
  EXPECT_GT(soft_pcss, 2000);
  EXPECT_GT(umbra, kW * kH / 10);
  EXPECT_LE(umbra_lit, umbra / 1000);
  EXPECT_GT(lit, kW * kH / 10);
  EXPECT_LE(lit_dark, lit / 1000);
  EXPECT_GT(deep, kW * kH / 3);
  EXPECT_GE(static_cast<double>(deep_agree), 0.995 * deep);

  // A larger light widens the penumbra (eq. 3.1).
  const Frame wide = render(prepare(ring_scene(0.45f)), ShadowFilter::Pcss, ShadowProjection::Auto);
  int soft_wide = 0;
  for (float q : wide.vis) soft_wide += q > 0.02f && q < 0.98f;
  EXPECT_GT(soft_wide, soft_pcss * 3 / 2);
}

// What the cube map fixes: the frustum projection fitted around a ring that surrounds the
// light misses casters (their umbra samples come out lit).
TEST(CubePcss, TheFrustumProjectionMissesCastersOfTheRing) {
  const PreparedScene ps = prepare(ring_scene(0.15f));
  const Frame f = render(ps, ShadowFilter::Pcss, ShadowProjection::Frustum);
  ASSERT_FALSE(f.cube);
  int missed = 0;
  for (int k = 0; k < kCasters; ++k) {
    const float a = 6.2831853f * static_cast<float>(k) / static_cast<float>(kCasters);
    missed += vis_at(f, pixel_of(ps, glm::vec3(7.5f * std::cos(a), 0.0f, 7.5f * std::sin(a)))) > 0.5f;
  }
  EXPECT_GT(missed, 0);
}

// Design contract 1 for the cube PCSS, with the per-pixel rotated Poisson taps and the adaptive
// kernel: the same bytes at 1 and 3 threads; and those variants keep every caster's umbra and
// the light between casters.
TEST(CubePcss, PoissonAndAdaptiveSameBytesForAnyThreadCount) {
  const PreparedScene ps = prepare(ring_scene(0.15f));
  for (const bool adaptive : {false, true}) {
    SCOPED_TRACE(adaptive ? "poisson + adaptive" : "poisson");
    const Frame a = render(ps, ShadowFilter::Pcss, ShadowProjection::Auto, 1, true, adaptive);
    const Frame b = render(ps, ShadowFilter::Pcss, ShadowProjection::Auto, 3, true, adaptive);
    ASSERT_TRUE(a.cube);
    EXPECT_EQ(a.fb.color(0).rgba8(), b.fb.color(0).rgba8());
    ASSERT_EQ(a.vis.size(), b.vis.size());
    EXPECT_EQ(std::memcmp(a.vis.data(), b.vis.data(), a.vis.size() * sizeof(float)), 0);
    for (int k = 0; k < kCasters; ++k) {
      const float t = 6.2831853f * static_cast<float>(k) / static_cast<float>(kCasters);
      EXPECT_EQ(vis_at(a, pixel_of(ps, glm::vec3(6.0f * std::cos(t), 0.0f, 6.0f * std::sin(t)))), 0.0f) << k;
      EXPECT_EQ(vis_at(a, pixel_of(ps, glm::vec3(6.0f * std::cos(t + 0.3927f), 0.0f, 6.0f * std::sin(t + 0.3927f)))), 1.0f) << k;
    }
  }
}
