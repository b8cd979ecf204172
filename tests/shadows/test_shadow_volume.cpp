// Stencil shadow volumes (report 2.3, 2.3.2, 4.4): CPU and geometry-shader extrusion agree bit
// for bit, z-pass equals z-fail with the camera outside every volume, z-fail stays right with
// the camera inside one while z-pass inverts, and the mask matches a point-in-volume oracle.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <array>
#include <span>

#include <glm/gtc/matrix_transform.hpp>

#include "shaders/camera_depth.h"
#include "pipeline/image_io.h"
#include "scene/procedural.h"
#include "scene/scene.h"
#include "shaders/shadow_volume_shaders.h"
#include "shadows/shadow_volume.h"
#include "testing/golden.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

struct SvFrame {
  Framebuffer fb;
  ShadowVolumeStats stats;
};

// Renders with the given lights (default: the scene's one light).
SvFrame render_sv_lights(const PreparedScene& ps, std::span<const scene::Light> lights, const ShadowVolumeSettings& cfg,
                         int w, int h, int threads = 2) {
  Pipeline p(PipelineOptions{.threads = threads});
  SvFrame f{make_frame_buffer(w, h), {}};
  FrameOptions fo;
  fo.width = w;
  fo.height = h;
  PassTimes t;
  ShadowVolumeTechnique tech;
  tech.render(p, f.fb, ps, lights, cfg, fo, t);
  f.stats = tech.stats();
  return f;
}

SvFrame render_sv(const PreparedScene& ps, const ShadowVolumeSettings& cfg, int w, int h, int threads = 2) {
  const scene::Light lights[1] = {ps.light};
  return render_sv_lights(ps, lights, cfg, w, h, threads);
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
        write_png(testkit::output_path("shadow_volume/default.png"), f.fb.color(0));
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
  const glm::vec4 ndc((fx + 0.5f) / fw * 2.0f - 1.0f, (fy + 0.5f) / fh * 2.0f - 1.0f, shaders::camera_depth::ndc_z(d), 1.0f);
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
  write_stencil_png(testkit::output_path("shadow_volume/inside_zfail_stencil.png"), a.fb);
  write_stencil_png(testkit::output_path("shadow_volume/inside_zpass_stencil.png"), b.fb);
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
  write_stencil_png(testkit::output_path("shadow_volume/torus_stencil.png"), f.fb);
  const CameraMatrices cam = camera_matrices_infinite(ps.camera, 160, 120);
  const glm::vec4 L = homogeneous_light(ps.light);
  int checked = 0, nonzero = 0;
  for (int y = 0; y < 120; y += 3)
    for (int x = 0; x < 160; x += 3) {
      if (!shaders::camera_depth::is_surface(f.fb.depth(x, y))) continue;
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
#include "shaders/shadow_map_shaders.h"
#include "shadows/shadow_map.h"

TEST(ShadowVolume, CpuEqualsGsOnBunnyFenceTorus) {
  // Report 4.4: the geometry shader (per triangle, from adjacency) and the CPU (from the edge
  // list) find the same silhouettes and extrude the same quads, so the stencil masks agree bit
  // for bit, for both counting methods; also with a shadow-only LOD caster (resolution 1000).
  for (const char* name : {"bunny", "fence", "torus", "bunny-lod"}) {
    SCOPED_TRACE(name);
    const bool lod = std::string(name) == "bunny-lod";
    const PreparedScene ps = prepare(lod ? scene::make_builtin_scene("bunny", 1000) : scene::make_builtin_scene(name));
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
    // With the camera outside every volume (the built-in views are), z-pass equals z-fail. Not
    // with a shadow-only LOD: its volume's front caps are not the surface the camera sees, so
    // z-fail shadows the parts of the full bunny inside the simplified one (LOD self-shadowing,
    // 396 px here) where z-pass, without caps, does not.
    if (lod) continue;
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
      if (!shaders::camera_depth::is_surface(sv.fb.depth(x, y))) continue;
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

namespace {

// Segment p -> l against the axis-aligned box [lo, hi] (slab test): does it pass through, and how
// far inside (the smallest slab margin, to skip points whose answer sits on a shadow edge)?
bool segment_hits_box(glm::vec3 p, glm::vec3 l, glm::vec3 lo, glm::vec3 hi, float& margin) {
  float t0 = 0.0f, t1 = 1.0f;
  const glm::vec3 d = l - p;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12f) {
      if (p[i] < lo[i] || p[i] > hi[i]) { margin = 0.0f; return false; }
      continue;
    }
    float a = (lo[i] - p[i]) / d[i], b = (hi[i] - p[i]) / d[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  margin = std::abs(t1 - t0) * glm::length(d);   // length of the chord (or of the miss)
  return t0 <= t1;
}

}  // namespace


namespace {

// Floor + one caster, camera looking down at the floor from the side, a light given.
struct BoxScene {
  scene::Scene s;
  glm::vec3 half{1.0f, 0.5f, 1.0f}, centre{0.0f, 2.0f, 0.0f};
};

BoxScene box_scene(scene::Mesh caster) {
  BoxScene b;
  b.s.objects.push_back({scene::make_plane(40.0f, 4), glm::mat4(1.0f), glm::vec3(0.8f), false});
  b.s.objects.push_back({std::move(caster), glm::translate(glm::mat4(1.0f), b.centre), glm::vec3(0.5f), true});
  b.s.camera.eye = glm::vec3(0.5f, 9.0f, 9.0f);
  b.s.camera.target = glm::vec3(0.0f, 0.0f, 0.0f);
  return b;
}

// Compares the stencil mask of every far/extrusion/counting variant with a CPU oracle
// `shadowed(p)` on floor pixels whose answer is at least `margin` away from changing.
std::vector<ShadowVolumeSettings> counting_and_extrusion_variants() {
  std::vector<ShadowVolumeSettings> v;
  for (auto counting : {VolumeCounting::ZFail, VolumeCounting::ZPass})
    for (auto ex : {Extrusion::Cpu, Extrusion::Gs}) {
      ShadowVolumeSettings cfg;
      cfg.counting = counting;
      cfg.extrusion = ex;
      v.push_back(cfg);
    }
  return v;
}

template <class Oracle>
void expect_mask(const PreparedScene& ps, int w, int h, Oracle shadowed, int min_checked, int* shadowed_count = nullptr,
                 const std::vector<ShadowVolumeSettings>& variants = counting_and_extrusion_variants()) {
  for (const ShadowVolumeSettings& cfg : variants) {
      SCOPED_TRACE(testing::Message() << "zfail " << (cfg.counting == VolumeCounting::ZFail) << " gs "
                                      << (cfg.extrusion == Extrusion::Gs) << " infinite " << (cfg.far == VolumeFar::Infinite));
      const SvFrame f = render_sv(ps, cfg, w, h);
      const CameraMatrices cam = camera_matrices_infinite(ps.camera, w, h);
      int checked = 0, wrong = 0, dark = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          if (!shaders::camera_depth::is_surface(f.fb.depth(x, y))) continue;
          const glm::vec3 p = unproject(f.fb, cam, x, y);
          if (std::abs(p.y) > 1e-3f) continue;   // floor points only
          float margin = 0.0f;
          const bool in = shadowed(p, margin);
          if (margin < 0.05f) continue;
          ++checked;
          dark += in;
          if ((f.fb.stencil(x, y) != 0) != in) ++wrong;
        }
      EXPECT_GT(checked, min_checked);
      EXPECT_EQ(wrong, 0);
      if (shadowed_count) *shadowed_count = dark;
    }
}

// The mesh's triangles whose normal is (keep = true) or is not (keep = false) within ~25
// degrees of `normal`.
scene::Mesh faces_by_normal(const scene::Mesh& m, glm::vec3 normal, bool keep) {
  scene::Mesh out = m;
  out.indices.clear();
  for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    const glm::vec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]], c = m.positions[m.indices[t + 2]];
    if ((glm::dot(glm::normalize(glm::cross(b - a, c - a)), normal) > 0.9f) != keep) continue;
    out.indices.insert(out.indices.end(), {m.indices[t], m.indices[t + 1], m.indices[t + 2]});
  }
  return out;
}

}  // namespace

// Directional light (report 2.3: the light at infinity, w = 0): the volume is the box swept
// along the light's direction, every point whose ray against the direction meets the box.
TEST(ShadowVolume, DirectionalLightShadowIsTheBoxSweptAlongTheDirection) {
  BoxScene b = box_scene(scene::make_box_faceted(glm::vec3(1.0f, 0.5f, 1.0f)));
  b.s.light.type = scene::LightType::Directional;
  b.s.light.direction = glm::normalize(glm::vec3(0.6f, -1.0f, 0.3f));
  const PreparedScene ps = prepare(b.s);
  const glm::vec3 to_light = -b.s.light.direction;
  int dark = 0;
  expect_mask(ps, 160, 120, [&](glm::vec3 p, float& margin) {
    return segment_hits_box(p, p + 1000.0f * to_light, b.centre - b.half, b.centre + b.half, margin);
  }, 5000, &dark);
  EXPECT_GT(dark, 300);   // the shadow is in view
}

// Open casters (boundary policy, scene/adjacency.h): every unpaired edge of a light-facing
// triangle is a silhouette, so the light-facing part's volume is closed. A box without its
// bottom (unseen from a light above) shadows exactly like the closed box; a single card facing
// the light casts its exact shadow.
TEST(ShadowVolume, OpenCastersGiveClosedVolumes) {
  const glm::vec3 light(-1.5f, 8.0f, 1.0f);
  {
    BoxScene b = box_scene(faces_by_normal(scene::make_box_faceted(glm::vec3(1.0f, 0.5f, 1.0f)), glm::vec3(0, -1, 0), false));
    b.s.light.position = light;
    const PreparedScene ps = prepare(b.s);
    ASSERT_FALSE(ps.objects.back().closed);
    int dark = 0;
    expect_mask(ps, 160, 120, [&](glm::vec3 p, float& margin) {
      return segment_hits_box(p, light, b.centre - b.half, b.centre + b.half, margin);
    }, 5000, &dark);
    EXPECT_GT(dark, 300);
  }
  {
    // The top face alone: a card at y = 2.5 facing up, toward the light.
    const scene::Mesh card = faces_by_normal(scene::make_box_faceted(glm::vec3(1.0f, 0.5f, 1.0f)), glm::vec3(0, 1, 0), true);
    ASSERT_EQ(card.triangle_count(), 2u);
    BoxScene b = box_scene(card);
    b.s.light.position = light;
    const PreparedScene ps = prepare(b.s);
    // The segment from a floor point to the light crosses the card's plane y = 2.5 at q; the
    // margin is q's distance to the card's border.
    int dark = 0;
    expect_mask(ps, 160, 120, [&](glm::vec3 p, float& margin) {
      const float t = (2.5f - p.y) / (light.y - p.y);
      const glm::vec3 q = p + t * (light - p);
      margin = std::abs(std::min(1.0f - std::abs(q.x), 1.0f - std::abs(q.z)));
      return std::abs(q.x) < 1.0f && std::abs(q.z) < 1.0f;
    }, 5000, &dark);
    EXPECT_GT(dark, 300);
  }
}

// Open casters bound their shadow with both sides (DrawableObject::two_sided): a card whose back
// faces the light casts the same shadow as one facing it (this was a documented limit: nothing
// extruded). The oracle is the segment from the floor point to the light against the card.
TEST(ShadowVolume, OpenCasterFacingAwayCastsItsShadow) {
  const glm::vec3 light(-1.5f, 8.0f, 1.0f);
  const scene::Mesh card = faces_by_normal(scene::make_box_faceted(glm::vec3(1.0f, 0.5f, 1.0f)), glm::vec3(0, -1, 0), true);
  ASSERT_EQ(card.triangle_count(), 2u);
  BoxScene b = box_scene(card);   // the bottom face: a card at y = 1.5 facing down, away from the light
  b.s.light.position = light;
  const PreparedScene ps = prepare(b.s);
  ASSERT_TRUE(ps.objects.back().two_sided);
  ASSERT_EQ(ps.objects.back().silhouette_candidates, 4u);   // both triangles, twice
  int dark = 0;
  expect_mask(ps, 160, 120, [&](glm::vec3 p, float& margin) {
    const float t = (1.5f - p.y) / (light.y - p.y);
    const glm::vec3 q = p + t * (light - p);
    margin = std::abs(std::min(1.0f - std::abs(q.x), 1.0f - std::abs(q.z)));
    return std::abs(q.x) < 1.0f && std::abs(q.z) < 1.0f;
  }, 5000, &dark);
  EXPECT_GT(dark, 300);
  ShadowVolumeSettings cfg;
  EXPECT_EQ(render_sv(ps, cfg, 96, 72).stats.silhouette_edges, 4u);   // the card's border, from the reversed sheet
}

// An open box seen into from the light (its top face missing, the light above and to the side):
// the segment from a floor point to the light meets the box's remaining faces exactly when it
// meets the solid box (it comes from below, through the bottom or a side). With one-sided
// extrusion only the outer faces turned to the light extruded, and the floor under the far
// inner walls stayed lit.
TEST(ShadowVolume, OpenBoxSeenIntoFromTheLightShadowsLikeTheSolidBox) {
  const glm::vec3 light(-3.0f, 8.0f, 2.0f);
  BoxScene b = box_scene(faces_by_normal(scene::make_box_faceted(glm::vec3(1.0f, 0.5f, 1.0f)), glm::vec3(0, 1, 0), false));
  b.s.light.position = light;
  const PreparedScene ps = prepare(b.s);
  ASSERT_TRUE(ps.objects.back().two_sided);
  int dark = 0;
  expect_mask(ps, 160, 120, [&](glm::vec3 p, float& margin) {
    return segment_hits_box(p, light, b.centre - b.half, b.centre + b.half, margin);
  }, 5000, &dark);
  EXPECT_GT(dark, 300);
}

// Three cards sharing one edge (a non-manifold "book", open at every other edge) and a card
// crossing another: the mask is the segment against any card, from both extrusion paths.
TEST(ShadowVolume, NonManifoldBookOfCardsShadowsWhereAnyCardIs) {
  scene::Mesh m;
  m.name = "book";
  // The spine runs along z at (0, 2.5); pages go out to (+-1.2, 2.0) and straight down to 1.6.
  const glm::vec3 s0(0.0f, 2.5f, -1.0f), s1(0.0f, 2.5f, 1.0f);
  const glm::vec3 ends[3] = {{1.2f, 2.0f, 0.0f}, {-1.2f, 2.0f, 0.0f}, {0.0f, 1.6f, 0.0f}};
  std::vector<std::array<glm::vec3, 3>> tris;
  for (int k = 0; k < 3; ++k) {
    const glm::vec3 a(ends[k].x, ends[k].y, -1.0f), c(ends[k].x, ends[k].y, 1.0f);
    // Alternate windings so that some pages face the light and some face away.
    if (k % 2 == 0) { tris.push_back({s0, s1, c}); tris.push_back({s0, c, a}); }
    else { tris.push_back({s0, c, s1}); tris.push_back({s0, a, c}); }
  }
  for (const auto& t : tris)
    for (const glm::vec3& v : t) {
      m.indices.push_back(static_cast<std::uint32_t>(m.positions.size()));
      m.positions.push_back(v);
      m.normals.push_back(glm::vec3(0, 1, 0));
    }
  scene::Scene sc;
  sc.objects.push_back({scene::make_plane(40.0f, 4), glm::mat4(1.0f), glm::vec3(0.8f), false});
  sc.objects.push_back({m, glm::mat4(1.0f), glm::vec3(0.5f), true});
  const glm::vec3 light(-1.0f, 8.0f, 0.5f);
  sc.light.position = light;
  sc.camera.eye = glm::vec3(0.5f, 9.0f, 9.0f);
  sc.camera.target = glm::vec3(0.0f);
  const PreparedScene ps = prepare(sc);
  ASSERT_TRUE(ps.objects.back().two_sided);
  int dark = 0;
  expect_mask(ps, 160, 120, [&](glm::vec3 p, float& margin) {
    bool hit = false;
    margin = 1e9f;
    for (const auto& t : tris) {
      float mg = 0.0f;
      const bool h = segment_hit(p, light - p, t[0], t[1], t[2], mg) >= 0.0f;
      hit = hit || h;
      // Distance (in barycentric units) from the answer changing, for hits and near misses.
      if (h || mg > -0.05f) margin = std::min(margin, std::abs(mg));
    }
    return hit;
  }, 3000, &dark);
  EXPECT_GT(dark, 300);
}

// The CPU path builds its volume from the edge list (extrude_volume_from_edges), the geometry
// shader per triangle from adjacency (extrude_triangle, run here on the CPU as
// extrude_volume_per_triangle): two constructions that must give the same triangles, up to
// order, on closed and two-sided casters, for point and directional lights, caps or not.
TEST(ShadowVolume, EdgeListVolumeHasTheGeometryShadersTriangles) {
  using Tri = std::array<float, 12>;
  const auto sorted = [](const std::vector<glm::vec4>& v, const std::vector<std::uint8_t>& cap) {
    std::vector<std::pair<Tri, std::uint8_t>> out;
    for (std::size_t i = 0; i + 2 < v.size(); i += 3) {
      // The same triangle may start at any corner: rotate to the smallest first.
      std::array<glm::vec4, 3> t = {v[i], v[i + 1], v[i + 2]};
      const auto key = [](const glm::vec4& q) { return std::array<float, 4>{q.x, q.y, q.z, q.w}; };
      std::size_t k = 0;
      for (std::size_t j = 1; j < 3; ++j) if (key(t[j]) < key(t[k])) k = j;
      Tri r;
      for (std::size_t j = 0; j < 3; ++j)
        for (std::size_t c = 0; c < 4; ++c) r[4 * j + c] = t[(k + j) % 3][static_cast<glm::length_t>(c)];
      out.push_back({r, cap[i / 3]});
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  std::vector<PreparedScene> scenes;
  for (const char* name : {"bunny", "fence", "torus"}) scenes.push_back(prepare(scene::make_builtin_scene(name)));
  scenes.push_back(prepare(scene::make_builtin_scene("bunny", 1000)));   // a shadow-only LOD caster (own vertices)
  scenes.push_back(prepare(box_scene(faces_by_normal(scene::make_box_faceted(glm::vec3(1.0f, 0.5f, 1.0f)), glm::vec3(0, 1, 0), false)).s));
  scenes.push_back(prepare(box_scene(faces_by_normal(scene::make_box_faceted(glm::vec3(1.0f, 0.5f, 1.0f)), glm::vec3(0, -1, 0), true)).s));
  int casters = 0, two_sided = 0;
  for (const PreparedScene& ps : scenes)
    for (const DrawableObject& o : ps.objects) {
      if (!o.casts_shadow) continue;
      ++casters;
      two_sided += o.two_sided;
      for (const glm::vec4 light : {homogeneous_light(ps.light), glm::vec4(glm::normalize(glm::vec3(0.3f, 1.0f, -0.2f)), 0.0f),
                                    glm::vec4(0.7f, 0.9f, 0.4f, 1.0f)})
        for (shaders::Caps caps : {shaders::Caps::Both, shaders::Caps::Front, shaders::Caps::None}) {
          SCOPED_TRACE(testing::Message() << "caster of " << o.silhouette_candidates << " triangles, light w " << light.w << " caps "
                                          << static_cast<int>(caps));
          std::vector<glm::vec4> a, b;
          std::vector<std::uint8_t> ca, cb;
          const std::size_t ea = extrude_volume_from_edges(o, light, caps, a, &ca);
          const std::size_t eb = extrude_volume_per_triangle(o, light, caps, b, &cb);
          EXPECT_EQ(ea, eb);
          EXPECT_GT(ea, 0u);
          ASSERT_EQ(a.size(), b.size());
          EXPECT_TRUE(sorted(a, ca) == sorted(b, cb));
        }
    }
  EXPECT_EQ(casters, 6);   // bunny, fence, torus, the LOD bunny and the two open ones
  EXPECT_EQ(two_sided, 2);
}

// Several lights add up (report 2.3: one volume and lit pass per light): the radiance target
// of two lights is ambient + light A's term + light B's term, each shadowed by its own volumes.
TEST(ShadowVolume, SeveralLightsAddUp) {
  BoxScene b = box_scene(scene::make_box_faceted(glm::vec3(1.0f, 0.5f, 1.0f)));
  const PreparedScene ps = prepare(b.s);
  scene::Light la = ps.light, lb = ps.light;
  la.position = glm::vec3(-3.0f, 8.0f, 1.0f);
  lb.position = glm::vec3(3.0f, 7.0f, -1.0f);
  lb.color = glm::vec3(0.3f, 0.6f, 1.0f);
  auto render_lights = [&](std::vector<scene::Light> ls) {
    return render_sv_lights(ps, ls, ShadowVolumeSettings{}, 96, 72).fb.color(2).floats();
  };
  const auto none = render_lights({}), a = render_lights({la}), bb = render_lights({lb}), ab = render_lights({la, lb});
  ASSERT_EQ(ab.size(), a.size());
  int only_a = 0, only_b = 0;
  for (std::size_t i = 0; i < ab.size(); ++i) {
    EXPECT_NEAR(ab[i], a[i] + bb[i] - none[i], 1e-5f) << i;
    if (i % 4 == 0 && a[i] > none[i] + 1e-3f && bb[i] <= none[i]) ++only_a;   // lit by A, shadowed from B
    if (i % 4 == 0 && bb[i] > none[i] + 1e-3f && a[i] <= none[i]) ++only_b;
  }
  EXPECT_GT(only_a, 20);   // each light's shadow shows where the other still lights
  EXPECT_GT(only_b, 20);
}

// Regression (found in session 1): with the infinite far plane, points at infinity sit a few
// float ulps inside the far plane. Clipping rounded each new vertex to float, so a vertex of a
// far cap clipped near the horizon could land outside the far plane and the cap was cut: the
// lit area grew from 5808 to 13348 pixels in this very view. Both far-plane variants must give
// the shadow that a CPU segment-against-box test gives.
TEST(ShadowVolume, InfiniteFarPlaneKeepsFarCapsNearTheHorizon) {
  BoxScene b = box_scene(scene::make_box_faceted(glm::vec3(1.0f, 0.5f, 1.0f)));
  b.s.light.position = glm::vec3(0.95f, 2.56f, 0.1f);   // 0.06 above the box: volumes reach the horizon
  b.s.camera.eye = glm::vec3(0.0f, 6.0f, 8.0f);
  b.s.camera.target = glm::vec3(0.0f, 0.5f, 0.0f);
  b.s.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
  const PreparedScene ps = prepare(b.s);
  std::vector<ShadowVolumeSettings> variants(2);
  variants[1].far = VolumeFar::DepthClamp;
  expect_mask(ps, 160, 120, [&](glm::vec3 p, float& margin) {
    return segment_hits_box(p, b.s.light.position, b.centre - b.half, b.centre + b.half, margin);
  }, 5000, nullptr, variants);
}

// A triangle's facing is one value whichever corner it is read from (a silhouette test reads
// each triangle once for itself and once as a neighbour, from another corner), and reversing it
// negates the value exactly; random triangles include nearly edge-on ones, where a corner-
// dependent rounding would split the two readings.
TEST(ShadowVolume, FacingIsTheSameFromEveryCornerAndNegatesWhenReversed) {
  std::uint32_t state = 12345u;
  const auto rnd = [&] {
    state = state * 1664525u + 1013904223u;
    return static_cast<float>(state >> 8) / 16777216.0f * 2.0f - 1.0f;
  };
  int near_zero = 0;
  for (int i = 0; i < 20000; ++i) {
    const glm::vec4 light(rnd() * 5.0f, 6.0f + rnd(), rnd() * 5.0f, i % 3 == 0 ? 0.0f : 1.0f);
    const glm::vec3 a(rnd() * 3.0f, rnd(), rnd() * 3.0f), b = a + glm::vec3(rnd(), rnd(), rnd());
    // c close to the plane through a, b and the light: the facing value is tiny.
    const glm::vec3 to_light = glm::vec3(light) - a * light.w;
    const glm::vec3 c = b + (rnd() * 1e-6f) * glm::cross(b - a, to_light) + rnd() * (b - a) + rnd() * to_light * 0.01f;
    const float f = shaders::light_facing(a, b, c, light);
    if (std::abs(f) < 1e-4f) ++near_zero;
    ASSERT_EQ(std::bit_cast<std::uint32_t>(f), std::bit_cast<std::uint32_t>(shaders::light_facing(b, c, a, light))) << i;
    ASSERT_EQ(std::bit_cast<std::uint32_t>(f), std::bit_cast<std::uint32_t>(shaders::light_facing(c, a, b, light))) << i;
    // Exactly the negation (as values: an exact zero may come back with either sign).
    ASSERT_EQ(-f, shaders::light_facing(a, c, b, light)) << i;
  }
  EXPECT_GT(near_zero, 1000);
}
