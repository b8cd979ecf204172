// Stencil shadow volume passes.
#include "shadows/shadow_volume.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>

#include "shaders/camera_depth.h"
#include "shaders/shadow_volume_shaders.h"
#include "shadows/caster_culling.h"
#include "shadows/frame_skeleton.h"

namespace penumbra::shadows {

namespace {
// Linear radiance of the direct term (albedo * light * N.L), added where the stencil is 0;
// output 1 marks the pixel lit in the visibility target.
struct DirectLightFS {
  glm::vec3 light_position{0.0f};
  glm::vec4 light_h{0.0f};
  glm::vec3 light_color{1.0f};
  glm::vec3 albedo{0.8f};
  template <int N>
  std::array<lanes::Vec4<N>, kMaxColorTargets> shade(const FragmentLanes<shaders::LitVaryings, N>& f) const {
    using F = lanes::Float<N>;
    using V = shaders::LitVaryings;
    lanes::Vec3<N> n = f.in(&V::world_normal);
    if (!f.front_facing) n = -n;
    const lanes::Vec3<N> wp = f.in(&V::world_position);
    const lanes::Vec3<N> lp = light_h.w != 0.0f ? lanes::Vec3<N>(light_position) : wp + lanes::Vec3<N>(glm::vec3(light_h)) * F(1e6f);
    // shaders::lambert with a per-lane light position: lambert_cosine's steps, lane by lane.
    const lanes::Vec3<N> to_light = lp - wp;
    const F d2 = lanes::dot(to_light, to_light), nl2 = lanes::dot(n, n);
    const F ndotl = lanes::select((d2 > F(0.0f)) & (nl2 > F(0.0f)), lanes::dot(n, to_light) / lanes::sqrt(d2 * nl2), F(0.0f));
    const lanes::Vec3<N> c = shaders::lambert_from_cosine(ndotl, light_color, albedo, glm::vec3(0.0f), F(1.0f));
    return {lanes::Vec4<N>(glm::vec4(0.0f)), lanes::Vec4<N>(glm::vec4(1.0f)), lanes::Vec4<N>(c, F(0.0f)), lanes::Vec4<N>(glm::vec4(0.0f))};
  }
  FragmentOutput operator()(const shaders::LitVaryings& in, const FragCoord& f) const {
    glm::vec3 n = in.world_normal;
    if (!f.front_facing) n = -n;
    const glm::vec3 lp = light_h.w != 0.0f ? light_position : in.world_position + glm::vec3(light_h) * 1e6f;
    FragmentOutput o;
    const glm::vec3 c = shaders::lambert(in.world_position, n, lp, light_color, albedo, glm::vec3(0.0f), 1.0f);
    o.color[0] = glm::vec4(0.0f);
    o.color[1] = glm::vec4(1.0f);
    o.color[2] = glm::vec4(c, 0.0f);
    return o;
  }
};

}  // namespace

glm::vec4 homogeneous_light(const scene::Light& l) {
  if (l.type == scene::LightType::Directional) {
    const float n = glm::length(l.direction);
    const glm::vec3 d = n > 0.0f ? l.direction / n : glm::vec3(0.0f, -1.0f, 0.0f);
    return glm::vec4(-d, 0.0f);
  }
  return glm::vec4(l.position, 1.0f);
}

CameraMatrices camera_matrices_infinite(const scene::Camera& c, int width, int height) {
  CameraMatrices m;
  m.view = glm::lookAt(c.eye, c.target, c.up);
  // Eq. 2.3's infinite far plane, reversed in GL_ZERO_TO_ONE (shaders/camera_depth.h): clip
  // z = near w_eye, clip w = -z_eye, so window depth is near / distance and a point at infinity
  // (w_eye = 0) has clip z = 0 exactly: on the far plane z >= 0, whatever the rounding of its
  // x, y and w. Everitt & Kilgard's epsilon (z = (1 - eps) w) is not needed: under OpenGL's
  // convention rounding moved such points past the far plane, which cut far caps near the
  // horizon once clipping took a vertex to the guard band (regression test
  // ShadowVolume.InfiniteFarPlaneKeepsFarCapsNearTheHorizon; it needed eps = 2^-8 there).
  const float t = std::tan(0.5f * glm::radians(c.fov_y_degrees));
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  m.projection = glm::mat4(0.0f);
  m.projection[0][0] = 1.0f / (aspect * t);
  m.projection[1][1] = 1.0f / t;
  m.projection[2][3] = -1.0f;
  m.projection[3][2] = c.near;
  m.view_projection = m.projection * m.view;
  m.ndc_near_z = 1.0f;
  m.ndc_far_z = 0.0f;
  return m;
}

namespace {
// Splits the strips of `emit`/`end` calls into triangles as the pipeline does for a geometry
// shader (geometry.h), recording the front-cap flag per triangle.
struct StripSink {
  std::vector<glm::vec4>& out;
  std::vector<std::uint8_t>* front_cap;
  std::array<glm::vec4, 4> strip{};
  int n = 0;
  bool cap = false;
  void emit(const glm::vec4& v, bool is_front_cap) { strip[static_cast<std::size_t>(n++)] = v; cap = is_front_cap; }
  void end() {
    for (int i = 0; i + 2 < n; ++i) {
      const auto at = [&](int k) { return strip[static_cast<std::size_t>(k)]; };
      if (i % 2 == 0) out.insert(out.end(), {at(i), at(i + 1), at(i + 2)});
      else out.insert(out.end(), {at(i + 1), at(i), at(i + 2)});
      if (front_cap) front_cap->push_back(cap ? 1 : 0);
    }
    n = 0;
  }
};
}  // namespace

std::size_t extrude_volume_per_triangle(const DrawableObject& o, const glm::vec4& light, shaders::Caps caps, std::vector<glm::vec4>& out,
                                        std::vector<std::uint8_t>* front_cap) {
  std::size_t edges = 0;
  StripSink sink{out, front_cap};
  auto emit = [&](const glm::vec4& v, bool is_front_cap) { sink.emit(v, is_front_cap); };
  auto end = [&] { sink.end(); };
  std::array<glm::vec3, 6> w;
  for (std::size_t t = 0; t + 5 < o.adjacency.size(); t += 6) {
    for (std::size_t k = 0; k < 6; ++k) w[k] = glm::vec3(o.model * glm::vec4(o.caster_vertices()[o.adjacency[t + k]].position, 1.0f));
    edges += static_cast<std::size_t>(shaders::extrude_triangle(std::span<const glm::vec3, 6>(w), light, caps, emit, end));
  }
  return edges;
}

std::size_t extrude_volume_from_edges(const DrawableObject& o, const glm::vec4& light, shaders::Caps caps, std::vector<glm::vec4>& out,
                                      std::vector<std::uint8_t>* front_cap) {
  // World positions of the vertices the caster's triangles and edges name, once each.
  const std::vector<shaders::MeshVertex>& vertices = o.caster_vertices();
  std::vector<glm::vec3> world(vertices.size());
  std::vector<std::uint8_t> used(vertices.size(), 0);
  const auto place = [&](std::uint32_t v) {
    if (!used[v]) { used[v] = 1; world[v] = glm::vec3(o.model * glm::vec4(vertices[v].position, 1.0f)); }
  };
  for (std::uint32_t v : o.caster_triangles) place(v);
  for (std::uint32_t v : o.edges.ends) place(v);   // the first mesh vertex at an end's position may be another triangle's
  // Each triangle's side: +1 facing the light, -1 facing away on a two-sided caster (its
  // reversed copy faces the light), 0 otherwise (facing away on a closed caster, or edge-on).
  const std::size_t n = o.caster_triangles.size() / 3;
  std::vector<std::int8_t> side(n, 0);
  StripSink sink{out, front_cap};
  const auto inf = [&](std::uint32_t v) { return shaders::extrude_to_infinity(world[v], light); };
  const auto at = [&](std::uint32_t v) { return glm::vec4(world[v], 1.0f); };
  for (std::size_t t = 0; t < n; ++t) {
    const std::uint32_t a = o.caster_triangles[3 * t], b = o.caster_triangles[3 * t + 1], c = o.caster_triangles[3 * t + 2];
    const float f = shaders::light_facing(world[a], world[b], world[c], light);
    side[t] = f > 0.0f ? 1 : (o.two_sided && f < 0.0f ? -1 : 0);
    if (side[t] == 0) continue;
    // The caps: the triangle turned to face the light, and its extrusion reversed.
    const std::uint32_t p = side[t] > 0 ? b : c, q = side[t] > 0 ? c : b;
    if (shaders::has_front_cap(caps)) {
      sink.emit(at(a), true); sink.emit(at(p), true); sink.emit(at(q), true);
      sink.end();
    }
    if (shaders::has_back_cap(caps)) {
      sink.emit(inf(a), false); sink.emit(inf(q), false); sink.emit(inf(p), false);
      sink.end();
    }
  }
  // An edge's side quads: each triangle turned towards the light runs the edge in its own
  // direction; uses in opposite directions cancel, and what is left is the edge's multiplicity
  // as a silhouette, |m| quads in the direction of its sign. On a closed caster that is 1 where
  // a light-facing triangle meets one that faces away and 0 elsewhere; on a two-sided caster an
  // open edge has 1 and a fold 2 (both sheets' silhouettes).
  std::size_t silhouettes = 0;
  for (std::size_t k = 0; k < o.edges.size(); ++k) {
    int m = 0;
    for (std::uint32_t u = o.edges.first_use[k]; u < o.edges.first_use[k + 1]; ++u) {
      const std::uint32_t code = o.edges.uses[u];
      m += side[code >> 1] * ((code & 1u) ? -1 : 1);
    }
    if (m == 0) continue;
    const std::uint32_t e0 = o.edges.ends[2 * k + (m > 0 ? 0 : 1)], e1 = o.edges.ends[2 * k + (m > 0 ? 1 : 0)];
    for (int r = 0; r < std::abs(m); ++r)
      shaders::emit_side_quad(world[e0], world[e1], light, [&](const glm::vec4& v, bool cap) { sink.emit(v, cap); }, [&] { sink.end(); });
    silhouettes += static_cast<std::size_t>(std::abs(m));
  }
  return silhouettes;
}

VolumeCount count_volume(const DrawableObject& o, const glm::vec4& light) {
  VolumeCount c;
  std::array<glm::vec3, 6> w;
  for (std::size_t t = 0; t + 5 < o.adjacency.size(); t += 6) {
    for (std::size_t k = 0; k < 6; ++k) w[k] = glm::vec3(o.model * glm::vec4(o.caster_vertices()[o.adjacency[t + k]].position, 1.0f));
    if (!shaders::faces_light(w[0], w[2], w[4], light)) continue;
    ++c.light_facing;
    for (int e = 0; e < 3; ++e)
      if (!shaders::faces_light(w[static_cast<std::size_t>(2 * e)], w[static_cast<std::size_t>(2 * e + 1)], w[static_cast<std::size_t>((2 * e + 2) % 6)], light))
        ++c.silhouette_edges;
  }
  return c;
}

void ShadowVolumeTechnique::stencil_volumes(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const glm::vec4& light,
                                            const CameraMatrices& cam, const ShadowVolumeSettings& cfg) {
  p.clear_stencil(fb, 0);
  DrawState st = shaders::camera_depth::camera_state();
  st.depth.test = true;
  st.depth.write = false;
  st.depth.func = shaders::camera_depth::kNearer;
  for (auto& m : st.color_mask) m = ColorMask::none();
  st.raster.cull = CullMode::None;
  st.raster.depth_clamp = cfg.far == VolumeFar::DepthClamp;
  st.stencil.test = true;
  if (cfg.counting == VolumeCounting::ZPass) {
    // Report 2.3: increment on front faces, decrement on back faces, where the depth test passes.
    st.stencil.front.dppass = StencilOp::IncrWrap;
    st.stencil.back.dppass = StencilOp::DecrWrap;
  } else {
    // Report 2.3.2 (Carmack's reverse): count where the depth test fails, back faces up.
    st.stencil.back.dpfail = StencilOp::IncrWrap;
    st.stencil.front.dpfail = StencilOp::DecrWrap;
  }
  for (const auto& obj : s.objects) {
    if (!obj.casts_shadow || obj.adjacency.empty()) continue;
    const shaders::Caps caps = cfg.counting == VolumeCounting::ZFail ? shaders::Caps::Both
                               : obj.two_sided                       ? shaders::Caps::Front
                                                                     : shaders::Caps::None;
    if (cfg.cull_casters && !volume_can_reach_view(world_bounding_sphere(obj), light, cam.view_projection, st.raster.depth_clamp)) {
      ++stats_.culled_casters;
      continue;
    }
    const DrawStats ds = draw_extruded(
        p, fb, st, cfg.extrusion, obj, cpu_volume_,
        [&](ExtrudedMesh<glm::vec4>& cpu) {
          std::vector<glm::vec4>& out = cpu.vertices;
          cpu_front_cap_.clear();
          stats_.silhouette_edges += extrude_volume_from_edges(obj, light, caps, out, &cpu_front_cap_);
          // To clip space on the CPU with the geometry shader's arithmetic (shaders::volume_clip,
          // front caps pushed back), drawn with a pass-through vertex stage.
          for (std::size_t i = 0; i < out.size(); ++i) out[i] = shaders::volume_clip(cam.view_projection, out[i], cpu_front_cap_[i / 3] != 0);
          stats_.volume_triangles += out.size() / 3;
        },
        shaders::ClipSpaceVS{}, shaders::VolumeVS{obj.model, cam.view_projection},
        shaders::ShadowVolumeGS{cam.view_projection, light, caps}, shaders::StencilOnlyFS{});
    if (cfg.extrusion == Extrusion::Gs) {
      const VolumeCount c = count_volume(obj, light);
      stats_.silhouette_edges += c.silhouette_edges;
      stats_.volume_triangles += 2 * c.silhouette_edges + (shaders::has_front_cap(caps) ? c.light_facing : 0) +
                                 (shaders::has_back_cap(caps) ? c.light_facing : 0);
    }
    stats_.stencil_fragments += ds.fragments;
  }
}

void ShadowVolumeTechnique::render(Pipeline& p, Framebuffer& fb, const PreparedScene& s, std::span<const scene::Light> lights,
                                   const ShadowVolumeSettings& cfg, const FrameOptions& o, PassTimes& t) {
  FrameSkeleton f(p, fb, o, t, kRadiance | kStencil, "shadow volumes");
  stats_ = {};
  const CameraMatrices cam = f.camera(s.camera, true);
  f.pass("depth_prepass", [&] {
    f.clear(kColor | kVisibility | kRadiance | kDepth);
    depth_prepass(p, fb, s, cam, Prepass::AmbientRadiance);
  });

  double volumes_ms = 0.0, lit_ms = 0.0;
  for (std::size_t li = 0; li < lights.size(); ++li) {
    const glm::vec4 lh = homogeneous_light(lights[li]);
    f.time_into(volumes_ms, "volumes", [&] { stencil_volumes(p, fb, s, lh, cam, cfg); });
    f.time_into(lit_ms, "lit", [&] {
      DrawState st = shaders::camera_depth::camera_state();
      st.depth.test = true;
      st.depth.write = false;
      st.depth.func = shaders::camera_depth::kNearerOrEqual;
      st.raster.cull = CullMode::Back;
      st.stencil.test = true;
      st.stencil.front.func = st.stencil.back.func = CompareFunc::Equal;   // lit where the count is 0
      st.color_mask[0] = ColorMask::none();
      if (li > 0) st.color_mask[1] = ColorMask::none();
      st.blend[2].enable = true;                                            // lights add up
      st.blend[2].src_rgb = st.blend[2].dst_rgb = st.blend[2].src_alpha = st.blend[2].dst_alpha = BlendFactor::One;
      for (const auto& obj : s.objects) {
        shaders::LitVS vs{obj.model, cam.view_projection, obj.normal_matrix};
        p.draw(fb, st, obj.view(), vs, DirectLightFS{lights[li].position, lh, lights[li].color * lights[li].intensity, obj.albedo});
      }
    });
  }
  f.add_pass("volumes", volumes_ms);
  f.time_into(lit_ms, "lit", [&] { f.resolve(); });
  f.add_pass("lit", lit_ms);
}

namespace {

// `--algo sv-zpass|sv-zfail`.
template <VolumeCounting C>
class VolumeTechnique final : public TechniqueWith<ShadowVolumeSettings> {
 public:
  VolumeTechnique() : TechniqueWith(knobs()) {}
  static const KnobList<ShadowVolumeSettings>& knobs() { return shadow_volume_knobs(); }
  void prepare(const PreparedScene&) override {}
  void render(TechniqueFrame& f) override {
    ShadowVolumeSettings s = settings();
    s.counting = C;
    const scene::Light lights[1] = {f.scene.light};
    tech_.render(f.pipeline, f.fb, f.scene, lights, s, f.options, f.times);
    const ShadowVolumeStats& v = tech_.stats();
    f.stats.add("silhouette_edges", static_cast<double>(v.silhouette_edges));
    f.stats.add("volume_triangles", static_cast<double>(v.volume_triangles));
    f.stats.add("stencil_fragments", static_cast<double>(v.stencil_fragments));
    f.stats.add("culled_casters", static_cast<double>(v.culled_casters));
  }
  PixelAccount account(const PixelHistory& h, const PreparedScene& s) const override {
    return stencil_volume_account(h, s, C == VolumeCounting::ZFail);
  }

 private:
  ShadowVolumeTechnique tech_;
};

}  // namespace

TechniqueInfo shadow_volume_technique(VolumeCounting counting) {
  const TechniqueTraits traits{.exact = true, .extrusion = true, .writes = kColor | kVisibility | kRadiance | kDepth | kStencil};
  const bool zfail = counting == VolumeCounting::ZFail;
  const std::vector<PassInfo> passes = {
      {"depth_prepass", "depth and the ambient term", "2.3"},
      {"volumes", "the light's volumes counted in the stencil buffer", zfail ? "2.3.2, eq. 2.3, fig. 2.6; 4.4 (GS)" : "2.3, fig. 2.6; 4.4 (GS)"},
      {"lit", "the direct light where the count is 0, then the display resolve", "2.3"}};
  SweepGrid sweep;
  sweep.quality = {"--extrude"};
  sweep.full = {{{"--extrude", std::string("gs")}}, {{"--extrude", std::string("cpu")}}};
  sweep.quick = sweep.full;
  if (counting == VolumeCounting::ZPass)
    return describe<VolumeTechnique<VolumeCounting::ZPass>>("sv-zpass", "stencil shadow volumes counted z-pass (2.3)", traits, passes,
                                                            sweep);
  return describe<VolumeTechnique<VolumeCounting::ZFail>>("sv-zfail", "stencil shadow volumes counted z-fail, Carmack's reverse (2.3.2)",
                                                          traits, passes, sweep);
}

}  // namespace penumbra::shadows
