// Accumulated hard shadows: the sample loop and the final lit pass.
#include "shadows/accumulation.h"

#include <stdexcept>
#include <string>

#include "pipeline/sampler.h"
#include "pipeline/texture.h"
#include "shaders/camera_depth.h"
#include "shaders/shadow_map_shaders.h"
#include "shadows/frame_skeleton.h"

namespace penumbra::shadows {

namespace {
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
  FrameSkeleton f(p, fb, o, t, kVisibility | kRadiance | kStencil, "accumulation");
  const scene::Bounds b = caster_bounds(s);
  const std::vector<glm::vec3> lights = accumulation_lights(light, b.centre(), cfg.samples, cfg.seed);
  const float weight = 1.0f / static_cast<float>(lights.size());
  const bool volumes = cfg.source == AccumSource::ShadowVolumes;
  const CameraMatrices cam = f.camera(s.camera, volumes);

  maps_.set_clear_touched_only(o.clear_touched_only);
  f.pass("depth_prepass", [&] {
    f.clear(kColor | kVisibility | kRadiance | kDepth);
    depth_prepass(p, fb, s, cam, Prepass::AmbientRadiance);   // also sets visibility to 0 on every surface
  });

  f.pass("samples", [&] {
    DrawState add = shaders::camera_depth::camera_state();
    add.depth.test = true;
    add.depth.write = false;
    add.depth.func = shaders::camera_depth::kNearerOrEqual;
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
  });

  f.pass("lit", [&] {
    p.copy_color(vis_, fb.color(1));
    DrawState lit = shaders::camera_depth::camera_state();
    lit.depth.test = true;
    lit.depth.write = false;
    lit.depth.func = shaders::camera_depth::kNearerOrEqual;
    lit.raster.cull = CullMode::Back;
    lit.color_mask[0] = ColorMask::none();
    const glm::vec3 lc = s.light.color * s.light.intensity;
    for (const auto& obj : s.objects)
      p.draw(fb, lit, obj.view(), shaders::LitVS{obj.model, cam.view_projection, obj.normal_matrix},
             AccumulatedLitFS{&vis_, light.centre, lc, obj.albedo, s.ambient});
    f.resolve();
  });
}

namespace {

// `--algo accum`.
class AccumTechnique final : public TechniqueWith<AccumSettings> {
 public:
  AccumTechnique() : TechniqueWith(knobs()) {}
  static const KnobList<AccumSettings>& knobs() { return accumulation_knobs(); }
  void prepare(const PreparedScene& s) override { light_ = area_light_from(s.light, caster_bounds(s).centre()); }
  void render(TechniqueFrame& f) override {
    tech_.render(f.pipeline, f.fb, f.scene, light_, settings(), f.options, f.times);
    f.stats.add("samples", static_cast<double>(settings().samples));
  }

  // Per sample point of the light: the stencil count of its volumes at the pixel (or its shadow
  // map's answer, as the fragment's output), and whether its 1/N was added; the sum in the order
  // the blend added it; the lit pass's clamp.
  PixelAccount account(const PixelHistory& h, const PreparedScene& s) const override {
    PixelAccount a;
    const AccumSettings& cfg = settings();
    const bool volumes = cfg.source == AccumSource::ShadowVolumes;
    const std::vector<glm::vec3> points = accumulation_lights(light_, caster_bounds(s).centre(), cfg.samples, cfg.seed);
    float v = 1.0f;
    for (const auto& st : h.target_steps(1, s))
      if (st.pass == "depth_prepass") v = st.value;
    a.lines.push_back("depth_prepass: visibility " + float_text(v) + " on the surface");
    // The add draws (visibility blended in) of the samples pass, in order: one per object per
    // sample; the volume draws before each sample's adds count its stencil.
    std::vector<const PixelDraw*> volume_draws;
    int sample = 0, lit = 0;
    const std::size_t per_sample = s.objects.size();
    std::size_t adds = 0;
    for (const PixelDraw* d : draws_of(h, "samples")) {
      if (!d->state.blend[1].enable) {
        volume_draws.push_back(d);
        continue;
      }
      for (const RecordedFragment& f : d->fragments) {
        if (f.outcome == TestOutcome::DepthFail) continue;   // not the visible surface
        int count = 0;
        for (const StencilStep& st : stencil_steps(volume_draws)) count += st.delta;
        std::string line = "sample " + std::to_string(sample + 1) + " of " + std::to_string(points.size());
        if (static_cast<std::size_t>(sample) < points.size()) {
          const glm::vec3 p = points[static_cast<std::size_t>(sample)];
          line += " at (" + float_text(p.x) + ", " + float_text(p.y) + ", " + float_text(p.z) + ")";
        }
        if (volumes) line += ": stencil count " + std::to_string(count);
        if (f.written && f.outputs[1].x > 0.0f) {
          const float before = v;
          v = v + f.outputs[1].x;   // the blend's s + d, in float
          ++lit;
          line += ", lit: " + float_text(before) + " + " + float_text(f.outputs[1].x) + " = " + float_text(v);
        } else {
          line += ", shadowed: nothing added";
        }
        a.lines.push_back(line);
      }
      if (++adds % per_sample == 0) {
        ++sample;
        volume_draws.clear();
      }
    }
    const float clamped = std::clamp(v, 0.0f, 1.0f);
    a.lines.push_back(std::to_string(lit) + " of " + std::to_string(points.size()) + " samples lit: visibility " + float_text(v) +
                      (clamped != v ? ", clamped by the lit pass to " + float_text(clamped) : std::string(" (the lit pass keeps it)")));
    a.visibility = clamped;
    a.add("samples", static_cast<double>(points.size()));
    a.add("samples_lit", lit);
    a.add("visibility", a.visibility);
    return a;
  }

 private:
  AccumulationTechnique tech_;
  AreaLight light_;
};

}  // namespace

TechniqueInfo accumulation_technique() {
  SweepGrid sweep;
  sweep.quality = {"--samples"};
  for (int n : {4, 16, 64, 256, 1024}) sweep.full.push_back({{"--samples", n}});
  for (int n : {4, 16}) sweep.quick.push_back({{"--samples", n}});
  return describe<AccumTechnique>(
      "accum", "N hard shadows from stratified points of the area light (2.3.3)",
      {.soft = true, .extrusion = true, .writes = kColor | kVisibility | kRadiance | kDepth | kStencil},
      {{"depth_prepass", "depth and the ambient term", "2.3.3"},
       {"samples", "per point light: its volumes (or shadow map) and 1/N added to the visibility where lit", "2.3.3"},
       {"lit", "the light's centre times the accumulated visibility, then the display resolve", "2.3.3"}},
      sweep);
}

}  // namespace penumbra::shadows
