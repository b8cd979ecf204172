// Shadow mapping (report 2.2), PCF (2.2.2) and PCSS (3.1) as passes: a depth-only pass from
// the light into a shadow map, then the lit pass comparing each fragment against it.
#pragma once

#include <cstdint>

#include "pipeline/draw.h"
#include "pipeline/texture.h"
#include "shaders/depth_range_pyramid.h"
#include "shadows/frame.h"
#include "shadows/light_space.h"
#include "shadows/settings.h"
#include "shadows/technique.h"

namespace penumbra::shaders {
struct PcssShadow;   // shaders/pcss_shaders.h
}  // namespace penumbra::shaders

namespace penumbra::shadows {

enum class ShadowFilter : std::uint8_t {
  Hard,      // one nearest compare
  Bilinear,  // one bilinear-weighted compare (sampler2DShadow, GL_LINEAR)
  Pcf,       // N x N box of compares
  Pcss,      // percentage-closer soft shadows
};

// How the light's view is parameterized. Auto: a cube map for a point light that a single
// frustum cannot cover (inside or close to the casters' bounds), a fitted frustum otherwise.
enum class ShadowProjection : std::uint8_t { Auto, Frustum, Cube };

struct ShadowMapSettings {
  ShadowFilter filter = ShadowFilter::Pcf;
  ShadowProjection projection = ShadowProjection::Auto;
  int resolution = 2048;          // 256 .. 8192
  int pcf = 3;                    // N of the N x N PCF kernel
  bool pcf_bilinear = false;      // each PCF tap a bilinear compare
  // Bias by polygon offset in the shadow-map pass (glPolygonOffset(factor, units)).
  float offset_factor = 1.5f;
  float offset_units = 64.0f;
  // PCSS.
  float light_size = 0.4f;        // emitter width (world units) = 2 x light radius
  int blocker_grid = 6;
  int filter_grid = 8;
  bool poisson = false;
  bool adaptive = false;
  bool early_outs = true;         // PCSS's exact early outs (lit / umbra footprints), a skip
  // Light-facing rejection: no shadow lookup for fragments facing away from the light (their
  // colour is the ambient term whatever the lookup says, their visibility 0: shaders::shadowed_lambert).
  bool light_facing_rejection = true;
  std::uint32_t seed = 1;
  // Leave out of the map pass the casters none of whose texels a fragment in the viewport
  // can read (shadows/shadow_map_culling.h; design contract 4: the image is identical).
  bool cull_casters = true;
};

// The knobs of ShadowMapSettings, each declared once (the defaults are the initializers above);
// `filter` is the technique's (shadowmap, pcf, pcss) and `light_size` the scene light's.
inline const KnobList<ShadowMapSettings>& shadow_map_knobs() {
  using S = ShadowMapSettings;
  static const KnobList<S> k = {
      int_knob<S>("--shadow-res", &S::resolution, 256, 8192, "Shadow map resolution (256..8192)"),
      int_knob<S>("--pcf", &S::pcf, 1, 64, "PCF kernel size N (N x N compares)"),
      switch_knob<S>("--pcf-bilinear", &S::pcf_bilinear, true, "Each PCF tap is a bilinear compare"),
      int_knob<S>("--blocker-grid", &S::blocker_grid, 1, 64, "PCSS blocker search grid N (N x N)"),
      int_knob<S>("--filter-grid", &S::filter_grid, 1, 64, "PCSS filter grid N (N x N)"),
      switch_knob<S>("--poisson", &S::poisson, true, "PCSS: Poisson-disk taps rotated per pixel"),
      switch_knob<S>("--adaptive", &S::adaptive, true, "PCSS: adaptive filter size"),
      switch_knob<S>("--no-early-out", &S::early_outs, false, "PCSS: disable the (exact) lit / umbra early outs"),
      float_knob<S>("--offset-factor", &S::offset_factor, "Shadow map polygon offset factor"),
      float_knob<S>("--offset-units", &S::offset_units, "Shadow map polygon offset units"),
      choice_knob<S, ShadowProjection>("--shadow-projection", &S::projection,
                                       {{"auto", ShadowProjection::Auto}, {"frustum", ShadowProjection::Frustum}, {"cube", ShadowProjection::Cube}},
                                       "Shadow map projection: auto, frustum, or cube (omni)"),
      switch_knob<S>("--no-light-facing-rejection", &S::light_facing_rejection, false,
                     "Shadow maps: look up the map also for fragments facing away from the light (the skip's image is identical)"),
      cull_casters_knob<S>(&S::cull_casters),
      seed_knob<S>(&S::seed),
  };
  return k;
}

// Throws std::invalid_argument naming the bad setting.
void validate(const ShadowMapSettings& s);

class ShadowMapTechnique {
 public:
  // Renders one frame into fb (see make_frame_buffer): target 0 the lit image, target 1 the
  // visibility term. Passes: "shadow_map", "lit".
  void render(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const ShadowMapSettings& cfg,
              const FrameOptions& o, PassTimes& t);

  // Only the shadow-map pass (for tests and the bench).
  void render_shadow_map(Pipeline& p, const PreparedScene& s, const ShadowMapSettings& cfg);
  // The same from another light (accumulated shadows place point lights on an area light).
  // With `cull_camera` (and cfg.cull_casters) the casters that cannot matter to a receiver in
  // that camera's view are left out (culled_casters counts them); the light's view is still
  // fitted around every caster.
  void render_shadow_map(Pipeline& p, const PreparedScene& s, const scene::Light& light, const ShadowMapSettings& cfg,
                         const CameraMatrices* cull_camera = nullptr);

  // Touched-only clears of the map's depth target (render() takes it from FrameOptions).
  void set_clear_touched_only(bool on) { clear_touched_only_ = on; }

  const Texture2D& shadow_map() const { return map_; }
  // The min/max pyramid of the last PCSS frame's map with early outs on (else stale or empty).
  const shaders::DepthRangePyramid& depth_range_pyramid() const { return pyramid_; }
  const LightView& light_view() const { return light_; }
  // Whether the last frame used the cube map, and the cube map itself.
  bool used_cube() const { return used_cube_; }
  const TextureCube& cube_map() const { return cube_; }
  // Casters left out of the last map pass (ShadowMapSettings::cull_casters).
  std::uint64_t culled_casters() const { return culled_casters_; }
  float cube_near() const { return cube_near_; }
  float cube_far() const { return cube_far_; }
  // PCSS on the cube map: a lower bound of every caster's depth along a face's axis.
  float cube_search_near() const { return cube_search_near_; }

  // Decides Auto: true when the light's frustum would need more than ~120° of view.
  static bool needs_cube(const scene::Light& l, const scene::Bounds& casters);

  // After a frame with `cfg` watched by a PixelWatch: the lit fragment's light-space coordinate,
  // the texel it reads, taps lit (PCF), the blocker search and filter (PCSS), and the visibility
  // its shader computes from the recorded inputs (shadows/explain.h).
  PixelAccount account(const PixelHistory& h, const PreparedScene& s, const ShadowMapSettings& cfg) const;

 private:
  // f(fs) with the lit pass's fragment shader of the frustum map for cfg.filter.
  template <class F>
  void with_frustum_shader(const PreparedScene& s, const ShadowMapSettings& cfg, const shaders::DepthRangePyramid* pyramid, F&& f) const;
  shaders::PcssShadow pcss_policy(const ShadowMapSettings& cfg, const shaders::DepthRangePyramid* pyramid) const;
  void render_cube_map(Pipeline& p, const PreparedScene& s, const ShadowMapSettings& cfg);
  // Gives depth_fb_ back its own contents before anything but the frustum pass uses it.
  void take_back_depth();

  Framebuffer depth_fb_;
  bool clear_touched_only_ = true;   // for depth_fb_ (FrameOptions::clear_touched_only)
  Texture2D map_{TextureFormat::Depth32F, 1, 1};
  // Render to texture without a copy: once map_ holds what depth_fb_ last rendered, the next
  // frustum pass swaps map_'s storage into depth_fb_ (which then holds exactly its own last
  // contents, so its touched-tile clear stays right), draws, and swaps back. True while map_
  // holds depth_fb_'s contents; depth_fb_'s own storage is then stale and unused.
  bool map_holds_depth_ = false;
  shaders::DepthRangePyramid pyramid_;
  LightView light_;
  TextureCube cube_{TextureFormat::Depth32F, 1};
  bool used_cube_ = false;
  std::uint64_t culled_casters_ = 0;
  float cube_near_ = 0.05f, cube_far_ = 100.0f;
  float cube_search_near_ = 0.05f;   // PCSS on the cube: the nearest blocker depth (render_cube_map)
};

// The registry's `--algo shadowmap`, `pcf` and `pcss`: ShadowMapTechnique with the filter fixed
// (pcf: a bilinear compare for a 1-tap kernel with --pcf-bilinear) and PCSS's light size from
// the scene light (the sphere's diameter or the rectangle's larger side).
TechniqueInfo shadow_map_technique();
TechniqueInfo pcf_technique();
TechniqueInfo pcss_technique();

// World bounds of the objects that cast shadows.
scene::Bounds caster_bounds(const PreparedScene& s);

}  // namespace penumbra::shadows
