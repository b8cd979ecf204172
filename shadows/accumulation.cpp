// Accumulated hard shadows: the sample loop and the final lit pass.
#include "shadows/accumulation.h"

#include <chrono>
#include <stdexcept>
#include <string>

#include "pipeline/sampler.h"
#include "pipeline/texture.h"
#include "shaders/shadow_map.h"

namespace penumbra::shadows {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// Adds `weight` to the visibility target (target 1, blended ONE + ONE) where the pass's tests pass.
struct AddVisibilityFS {
  float weight = 1.0f;
  FragmentOutput operator()(const shaders::LitVaryings&, const FragCoord&) const {
    FragmentOutput o;
    o.color[1] = glm::vec4(weight, 0.0f, 0.0f, 0.0f);
    return o;
  }
};

// The same from one shadow map's hard compare.
struct AddShadowMapVisibilityFS {
  shaders::HardShadow shadow;
  float weight = 1.0f;
  FragmentOutput operator()(const shaders::ShadowReceiverVaryings& in, const FragCoord&) const {
    FragmentOutput o;
    o.color[1] = glm::vec4(weight * shadow(shaders::shadow_coord(in, static_cast<const Quad<shaders::ShadowReceiverVaryings>*>(nullptr))), 0.0f, 0.0f, 0.0f);
    return o;
  }
};

// Final colour from the accumulated visibility: ambient + visibility * direct light from the
// light's centre, into the linear target 2 (resolved to target 0 afterwards).
struct AccumulatedLitFS {
  const Texture2D* visibility = nullptr;
  glm::vec3 light_position{0.0f};
  glm::vec3 light_color{1.0f};
  glm::vec3 albedo{0.8f};
  glm::vec3 ambient{0.1f};
  FragmentOutput operator()(const shaders::LitVaryings& in, const FragCoord& f) const {
    const float vis = std::clamp(texel_fetch(*visibility, f.pixel).r, 0.0f, 1.0f);
    glm::vec3 n = in.world_normal;
    if (!f.front_facing) n = -n;
    FragmentOutput o;
    o.color[1] = glm::vec4(vis, 0.0f, 0.0f, 1.0f);
    o.color[2] = glm::vec4(shaders::lambert(in.world_position, n, light_position, light_color, albedo, ambient, vis), 1.0f);
    return o;
  }
};
}  // namespace

std::vector<glm::vec3> accumulation_lights(const AreaLight& light, const glm::vec3& reference, int samples,
                                           std::uint32_t seed) {
  if (samples < 1 || samples > 4096) throw std::invalid_argument("accumulation samples must be in 1..4096, got " + std::to_string(samples));
  std::vector<glm::vec3> out;
  for (const glm::vec2& u : stratified_samples(samples, seed)) out.push_back(sample_point(light, reference, u));
  return out;
}

void AccumulationTechnique::render(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const AreaLight& light,
                                   const AccumSettings& cfg, const FrameOptions& o, PassTimes& t) {
  if (!fb.has_color(1) || !fb.has_color(2) || !fb.has_stencil())
    throw std::invalid_argument("accumulation needs the frame buffer of make_frame_buffer");
  const scene::Bounds b = caster_bounds(s);
  const std::vector<glm::vec3> lights = accumulation_lights(light, b.centre(), cfg.samples, cfg.seed);
  const float weight = 1.0f / static_cast<float>(lights.size());
  const bool volumes = cfg.source == AccumSource::ShadowVolumes;
  const CameraMatrices cam = volumes ? camera_matrices_infinite(s.camera, o.width, o.height)
                                     : camera_matrices(s.camera, o.width, o.height);

  auto t0 = Clock::now();
  begin_frame(fb, o);
  maps_.set_clear_touched_only(o.clear_touched_only);
  p.clear_color(fb, 0, o.clear_color);
  p.clear_color(fb, 1, glm::vec4(1.0f));
  p.clear_color(fb, 2, glm::vec4(0.0f));
  p.clear_depth(fb, 1.0f);
  volumes_.depth_prepass(p, fb, s, cam);   // also sets visibility to 0 on every surface
  t.ms.emplace_back("depth_prepass", ms_since(t0));

  t0 = Clock::now();
  DrawState add;
  add.depth.test = true;
  add.depth.write = false;
  add.depth.func = CompareFunc::LEqual;
  add.raster.cull = CullMode::Back;
  add.color_mask[0] = add.color_mask[2] = ColorMask::none();
  add.blend[1].enable = true;
  add.blend[1].src_rgb = add.blend[1].dst_rgb = add.blend[1].src_alpha = add.blend[1].dst_alpha = BlendFactor::One;
  if (volumes) {
    add.stencil.test = true;
    add.stencil.front.func = add.stencil.back.func = CompareFunc::Equal;
  }
  for (const glm::vec3& lp : lights) {
    scene::Light pl = s.light;
    pl.type = scene::LightType::Point;
    pl.position = lp;
    if (volumes) {
      volumes_.stencil_volumes(p, fb, s, homogeneous_light(pl), cam, cfg.volumes);
      for (const auto& obj : s.objects)
        p.draw(fb, add, obj.view(), shaders::LitVS{obj.model, cam.view_projection, obj.normal_matrix}, AddVisibilityFS{weight});
    } else {
      ShadowMapSettings ms = cfg.maps;
      ms.filter = ShadowFilter::Hard;
      maps_.render_shadow_map(p, s, pl, ms);
      const LightView& lv = maps_.light_view();
      for (const auto& obj : s.objects) {
        shaders::ShadowReceiverVS vs{obj.model, cam.view_projection, obj.normal_matrix, lv.view_projection, lv.view, lv.perspective};
        p.draw(fb, add, obj.view(), vs, AddShadowMapVisibilityFS{{&maps_.shadow_map()}, weight});
      }
    }
  }
  t.ms.emplace_back("samples", ms_since(t0));

  t0 = Clock::now();
  p.copy_color(vis_, fb.color(1));
  DrawState lit;
  lit.depth.test = true;
  lit.depth.write = false;
  lit.depth.func = CompareFunc::LEqual;
  lit.raster.cull = CullMode::Back;
  lit.color_mask[0] = ColorMask::none();
  const glm::vec3 lc = s.light.color * s.light.intensity;
  for (const auto& obj : s.objects)
    p.draw(fb, lit, obj.view(), shaders::LitVS{obj.model, cam.view_projection, obj.normal_matrix},
           AccumulatedLitFS{&vis_, light.centre, lc, obj.albedo, s.ambient});
  resolve_display(p, fb, o);
  t.ms.emplace_back("lit", ms_since(t0));
}

}  // namespace penumbra::shadows
