// Stencil shadow volumes (report 2.3, 2.3.2, 4.4): CPU and geometry-shader extrusion agree bit
// for bit, z-pass equals z-fail with the camera outside every volume, z-fail stays right with
// the camera inside one while z-pass inverts, and the mask matches a point-in-volume oracle.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "pipeline/image_io.h"
#include "scene/procedural.h"
#include "scene/scene.h"
#include "shaders/shadow_volume.h"
#include "shadows/shadow_volume.h"
#include "tests/support/golden.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

struct SvFrame {
  Framebuffer fb;
  ShadowVolumeStats stats;
};

SvFrame render_sv(const PreparedScene& ps, const ShadowVolumeSettings& cfg, int w, int h, int threads = 2) {
  Pipeline p(PipelineOptions{.threads = threads});
  SvFrame f{make_frame_buffer(w, h), {}};
  FrameOptions fo;
  fo.width = w;
  fo.height = h;
  PassTimes t;
  ShadowVolumeTechnique tech;
  const scene::Light lights[1] = {ps.light};
  tech.render(p, f.fb, ps, lights, cfg, fo, t);
  f.stats = tech.stats();
  return f;
}

// The stencil of light 0 is the last one counted: the whole buffer.
const std::vector<std::uint8_t>& stencil(const SvFrame& f) { return f.fb.stencil_data(); }

}  // namespace

TEST(ShadowVolume, DefaultSceneCpuEqualsGsAndZPassEqualsZFail) {
  const PreparedScene ps = prepare(scene::make_default_scene());
  ShadowVolumeSettings cfg;
  std::vector<std::uint8_t> ref;
  for (auto counting : {VolumeCounting::ZFail, VolumeCounting::ZPass})
    for (auto ex : {Extrusion::Cpu, Extrusion::Gs}) {
      cfg.counting = counting;
      cfg.extrusion = ex;
      const SvFrame f = render_sv(ps, cfg, 320, 240);
      SCOPED_TRACE(testing::Message() << "counting " << static_cast<int>(counting) << " extrusion " << static_cast<int>(ex));
      if (ref.empty()) {
        ref = stencil(f);
        write_png(test_output_path("shadow_volume/default.png"), f.fb.color(0));
        EXPECT_GT(f.stats.silhouette_edges, 0u);
      } else {
        EXPECT_EQ(stencil(f), ref);
      }
    }
}

namespace {

// Square occluder (a thin closed box) at height h over a floor, light above.
PreparedScene occluder_scene(float half, float h, glm::vec3 light, glm::vec3 eye, glm::vec3 target) {
  scene::Scene s;
  s.objects.push_back({scene::make_plane(40.0f, 4), glm::mat4(1.0f), glm::vec3(0.8f), false});
  s.objects.push_back({scene::make_box_faceted(glm::vec3(half, 0.05f, half)),
                       glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, h, 0.0f)), glm::vec3(0.5f), true});
  s.light.position = light;
  s.camera.eye = eye;
  s.camera.target = target;
  s.camera.up = glm::vec3(0.0f, 0.0f, -1.0f);
  s.camera.near = 0.05f;
  return prepare(s);
}

// World point of a pixel from the depth buffer.
glm::vec3 unproject(const Framebuffer& fb, const CameraMatrices& cam, int x, int y) {
  const float d = fb.depth(x, y);
  const float fx = static_cast<float>(x), fy = static_cast<float>(y);
  const float fw = static_cast<float>(fb.width()), fh = static_cast<float>(fb.height());
  const glm::vec4 ndc((fx + 0.5f) / fw * 2.0f - 1.0f, (fy + 0.5f) / fh * 2.0f - 1.0f, 2.0f * d - 1.0f, 1.0f);
  const glm::vec4 w = glm::inverse(cam.view_projection) * ndc;
  return glm::vec3(w) / w.w;
}

// Moller-Trumbore: t of the hit of segment o + t d, t in [0,1], or -1; `margin` reports how
// close the hit is to the triangle's border (min barycentric).
float segment_hit(glm::vec3 o, glm::vec3 d, glm::vec3 a, glm::vec3 b, glm::vec3 c, float& margin) {
  const glm::vec3 e1 = b - a, e2 = c - a, pv = glm::cross(d, e2);
  const float det = glm::dot(e1, pv);
  if (std::abs(det) < 1e-12f) return -1.0f;
  const float inv = 1.0f / det;
  const glm::vec3 tv = o - a;
  const float u = glm::dot(tv, pv) * inv;
  const glm::vec3 qv = glm::cross(tv, e1);
  const float v = glm::dot(d, qv) * inv;
  const float t = glm::dot(e2, qv) * inv;
  margin = std::min({u, v, 1.0f - u - v});
  if (margin < 0.0f || t < 0.0f || t > 1.0f) return -1.0f;
  return t;
}

}  // namespace

TEST(ShadowVolume, CameraInsideVolumeZFailRightZPassInverted) {
  // The camera sits under the occluder, inside its shadow volume, looking down at the floor.
  const PreparedScene ps = occluder_scene(2.0f, 3.0f, {0.0f, 10.0f, 0.0f}, {0.2f, 1.5f, 0.1f}, {0.2f, 0.0f, 0.1f});
  ShadowVolumeSettings zf, zp;
  zp.counting = VolumeCounting::ZPass;
  const SvFrame a = render_sv(ps, zf, 96, 72), b = render_sv(ps, zp, 96, 72);
  write_stencil_png(test_output_path("shadow_volume/inside_zfail_stencil.png"), a.fb);
  write_stencil_png(test_output_path("shadow_volume/inside_zpass_stencil.png"), b.fb);
  const CameraMatrices cam = camera_matrices_infinite(ps.camera, 96, 72);
  int checked = 0, zpass_inverted = 0;
  for (int y = 0; y < 72; ++y)
    for (int x = 0; x < 96; ++x) {
      const glm::vec3 p = unproject(a.fb, cam, x, y);
      // Floor points under the occluder's shadow: |x|,|z| < half * 10 / (10 - 3).
      const float edge = 2.0f * 10.0f / 7.0f;
      if (std::abs(std::abs(p.x) - edge) < 0.1f || std::abs(std::abs(p.z) - edge) < 0.1f) continue;
      const bool shadowed = std::abs(p.x) < edge && std::abs(p.z) < edge;
      ++checked;
      EXPECT_EQ(a.fb.stencil(x, y) != 0, shadowed) << x << "," << y;
      if ((b.fb.stencil(x, y) != 0) != shadowed) ++zpass_inverted;
    }
  EXPECT_GT(checked, 1000);
  // The known z-pass failure (report 2.3): the count is off by one volume everywhere.
  EXPECT_EQ(zpass_inverted, checked);
}

TEST(ShadowVolume, StencilCountEqualsCrossingsOnRandomRays) {
  // Closed casters: the stencil at a pixel equals the number of light-facing caster triangles
  // the segment from its surface point to the light crosses (the volumes containing it).
  scene::Scene s;
  s.objects.push_back({scene::make_plane(30.0f, 4), glm::mat4(1.0f), glm::vec3(0.8f), false});
  s.objects.push_back({scene::make_torus(1.2f, 0.4f, 32, 16),
                       glm::rotate(glm::translate(glm::mat4(1.0f), {0.0f, 2.0f, 0.0f}), glm::radians(60.0f), {1, 0, 0}),
                       glm::vec3(0.7f), true});
  s.objects.push_back({scene::make_sphere(0.7f, 24, 12), glm::translate(glm::mat4(1.0f), {1.5f, 4.0f, 0.5f}), glm::vec3(0.7f), true});
  s.light.position = {1.0f, 9.0f, 1.5f};
  s.camera.eye = {0.0f, 7.0f, 9.0f};
  s.camera.target = {0.0f, 1.0f, 0.0f};
  const PreparedScene ps = prepare(s);
  for (const auto& o : ps.objects) {
    if (o.casts_shadow) { ASSERT_TRUE(o.closed); }
  }
  const SvFrame f = render_sv(ps, ShadowVolumeSettings{}, 160, 120);
  write_stencil_png(test_output_path("shadow_volume/torus_stencil.png"), f.fb);
  const CameraMatrices cam = camera_matrices_infinite(ps.camera, 160, 120);
  const glm::vec4 L = homogeneous_light(ps.light);
  int checked = 0, nonzero = 0;
  for (int y = 0; y < 120; y += 3)
    for (int x = 0; x < 160; x += 3) {
      if (f.fb.depth(x, y) >= 1.0f) continue;
      const glm::vec3 p = unproject(f.fb, cam, x, y);
      const glm::vec3 d = glm::vec3(L) - p;
      int count = 0;
      bool ambiguous = false;
      for (const auto& o : ps.objects) {
        if (!o.casts_shadow) continue;
        for (std::size_t t = 0; t + 2 < o.indices.size(); t += 3) {
          const glm::vec3 a = glm::vec3(o.model * glm::vec4(o.vertices[o.indices[t]].position, 1.0f));
          const glm::vec3 b = glm::vec3(o.model * glm::vec4(o.vertices[o.indices[t + 1]].position, 1.0f));
          const glm::vec3 c = glm::vec3(o.model * glm::vec4(o.vertices[o.indices[t + 2]].position, 1.0f));
          if (!shaders::faces_light(a, b, c, L)) continue;
          float margin = 0.0f;
          const float th = segment_hit(p, d, a, b, c, margin);
          if (th < 0.0f) { if (margin > -1e-3f && margin < 0.0f) ambiguous = true; continue; }
          if (th < 2e-3f || margin < 1e-3f) ambiguous = true;
          ++count;
        }
      }
      if (ambiguous) continue;
      ++checked;
      if (count) ++nonzero;
      EXPECT_EQ(static_cast<int>(f.fb.stencil(x, y)), count % 256) << x << "," << y;
    }
  EXPECT_GT(checked, 500);
  EXPECT_GT(nonzero, 50);
}

TEST(ShadowVolume, HierarchicalRejectionLeavesStencilUnchanged) {
  // Volume quads reaching infinity are long slivers: the case block and tile rejection is for.
  const PreparedScene ps = prepare(scene::make_default_scene());
  std::vector<std::uint8_t> ref;
  for (bool on : {true, false}) {
    Pipeline p(PipelineOptions{.threads = 2});
    PipelineOptions o = p.options();
    o.hierarchical_reject = on;
    p.set_options(o);
    Framebuffer fb = make_frame_buffer(200, 150);
    FrameOptions fo;
    fo.width = 200;
    fo.height = 150;
    PassTimes t;
    ShadowVolumeTechnique tech;
    const scene::Light lights[1] = {ps.light};
    tech.render(p, fb, ps, lights, ShadowVolumeSettings{}, fo, t);
    if (on) ref = fb.stencil_data();
    else EXPECT_EQ(fb.stencil_data(), ref);
  }
}

#include "scene/builtin.h"
#include "shaders/shadow_map.h"
#include "shadows/shadow_map.h"

TEST(ShadowVolume, CpuEqualsGsOnBunnyFenceTorus) {
  // Report 4.4: the geometry shader and the CPU find the same silhouettes and extrude the same
  // quads, so the stencil masks agree bit for bit, for both counting methods.
  for (const char* name : {"bunny", "fence", "torus"}) {
    SCOPED_TRACE(name);
    const PreparedScene ps = prepare(scene::make_builtin_scene(name));
    for (auto counting : {VolumeCounting::ZFail, VolumeCounting::ZPass}) {
      ShadowVolumeSettings cpu, gs;
      cpu.counting = gs.counting = counting;
      cpu.extrusion = Extrusion::Cpu;
      gs.extrusion = Extrusion::Gs;
      const SvFrame a = render_sv(ps, cpu, 160, 120), b = render_sv(ps, gs, 160, 120);
      EXPECT_EQ(a.fb.stencil_data(), b.fb.stencil_data());
      EXPECT_EQ(a.stats.silhouette_edges, b.stats.silhouette_edges);
      EXPECT_GT(a.stats.silhouette_edges, 0u);
    }
    // With the camera outside every volume (the built-in views are), z-pass equals z-fail.
    ShadowVolumeSettings zp, zf;
    zp.counting = VolumeCounting::ZPass;
    const SvFrame a = render_sv(ps, zp, 160, 120), b = render_sv(ps, zf, 160, 120);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < a.fb.stencil_data().size(); ++i)
      differ += (a.fb.stencil_data()[i] == 0) != (b.fb.stencil_data()[i] == 0);
    EXPECT_EQ(differ, 0u);
  }
}

TEST(ShadowVolume, MaskAgreesWithHighResolutionShadowMap) {
  // The hard-volume mask and an 8192² shadow map see the same shadow except within a pixel of
  // shadow edges (where the map's texels and the bias decide differently).
  const PreparedScene ps = prepare(scene::make_builtin_scene("bunny"));
  const SvFrame sv = render_sv(ps, ShadowVolumeSettings{}, 160, 120);
  Pipeline p(PipelineOptions{.threads = 2});
  Framebuffer sm = make_frame_buffer(160, 120);
  FrameOptions fo;
  fo.width = 160;
  fo.height = 120;
  PassTimes t;
  ShadowMapTechnique tech;
  ShadowMapSettings cfg;
  cfg.filter = ShadowFilter::Hard;
  cfg.resolution = 8192;
  cfg.projection = ShadowProjection::Frustum;
  tech.render(p, sm, ps, cfg, fo, t);
  const auto& a = sv.fb.color(1).floats();
  const auto& b = sm.color(1).floats();
  auto at = [&](const std::vector<float>& v, int x, int y) { return v[static_cast<std::size_t>(y) * 160 + x]; };
  int checked = 0, disagree = 0, shadowed = 0;
  for (int y = 1; y < 119; ++y)
    for (int x = 1; x < 159; ++x) {
      if (sv.fb.depth(x, y) >= 1.0f) continue;
      // Near an edge of either mask: skip.
      bool edge = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          edge = edge || at(a, x + dx, y + dy) != at(a, x, y) || at(b, x + dx, y + dy) != at(b, x, y);
      if (edge) continue;
      ++checked;
      if (at(a, x, y) == 0.0f) ++shadowed;
      if (at(a, x, y) != at(b, x, y)) ++disagree;
    }
  EXPECT_GT(checked, 10000);
  EXPECT_GT(shadowed, 200);   // the comparison covers real shadow (459 px at 160x120), not only lit floor
  EXPECT_EQ(disagree, 0);
}
