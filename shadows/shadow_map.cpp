// The shadow-map technique: pass sequence and the shader bindings for each filter.
#include "shadows/shadow_map.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "shaders/camera_depth.h"
#include "shaders/pcss_shaders.h"
#include "shaders/shadow_cube_shaders.h"
#include "shaders/shadow_map_shaders.h"
#include "shadows/shadow_map_culling.h"
#include "shadows/frame_skeleton.h"

namespace penumbra::shadows {

namespace {
template <class FS>
void draw_receivers(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const CameraMatrices& cam,
                    const LightView& lv, FS fs) {
  DrawState st = shaders::camera_depth::camera_state();
  st.depth.test = true;
  st.raster.cull = CullMode::Back;
  // The receivers' outputs 2 and 3 are zeros that no shadow-map frame reads (the display is
  // output 0, the visibility output 1; only the volume techniques use target 2, and they clear
  // it first): not writing them saves a store per fragment and changes no output of the frame.
  st.color_mask[2] = st.color_mask[3] = ColorMask::none();
  for (const auto& obj : s.objects) {
    shaders::ShadowReceiverVS vs{obj.model, cam.view_projection, obj.normal_matrix, lv.view_projection, lv.view,
                                 lv.perspective};
    fs.albedo = obj.albedo;
    p.draw(fb, st, obj.view(), vs, fs);
  }
}
// The point of triangle abc closest to p (Ericson, Real-Time Collision Detection 5.1.5).
glm::vec3 closest_point_on_triangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  const glm::vec3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0f && d2 <= 0.0f) return a;
  const glm::vec3 bp = p - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0f && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) return a + (d1 / (d1 - d3)) * ab;
  const glm::vec3 cp = p - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0f && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) return a + (d2 / (d2 - d6)) * ac;
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.0f && (d4 - d3) >= 0.0f && (d5 - d6) >= 0.0f) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const float denom = 1.0f / (va + vb + vc);
  if (!std::isfinite(denom)) return a;   // degenerate triangle: a vertex stands for it
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace

void validate(const ShadowMapSettings& s) {
  auto bad = [](const std::string& m) { throw std::invalid_argument(m); };
  if (s.resolution < 16 || s.resolution > 8192) bad("shadow map resolution must be in 16..8192, got " + std::to_string(s.resolution));
  if (s.pcf < 1 || s.pcf > 64) bad("PCF kernel size must be in 1..64, got " + std::to_string(s.pcf));
  if (s.blocker_grid < 1 || s.blocker_grid > 64) bad("blocker grid must be in 1..64, got " + std::to_string(s.blocker_grid));
  if (s.filter_grid < 1 || s.filter_grid > 64) bad("filter grid must be in 1..64, got " + std::to_string(s.filter_grid));
  if (!(s.light_size >= 0.0f) || !std::isfinite(s.light_size)) bad("light size must be finite and >= 0");
  if (!std::isfinite(s.offset_factor) || !std::isfinite(s.offset_units)) bad("polygon offset must be finite");
}

scene::Bounds caster_bounds(const PreparedScene& s) {
  scene::Bounds b;
  b.min = glm::vec3(std::numeric_limits<float>::max());
  b.max = glm::vec3(-std::numeric_limits<float>::max());
  bool any = false;
  for (const auto& o : s.objects) {
    if (!o.casts_shadow) continue;
    for (const auto& v : o.vertices) {
      const glm::vec3 q = glm::vec3(o.model * glm::vec4(v.position, 1.0f));
      b.min = glm::min(b.min, q);
      b.max = glm::max(b.max, q);
      any = true;
    }
  }
  if (!any) b.min = b.max = glm::vec3(0.0f);
  return b;
}

void ShadowMapTechnique::render_shadow_map(Pipeline& p, const PreparedScene& s, const ShadowMapSettings& cfg) {
  render_shadow_map(p, s, s.light, cfg);
}

void ShadowMapTechnique::render_shadow_map(Pipeline& p, const PreparedScene& s, const scene::Light& light,
                                           const ShadowMapSettings& cfg, const CameraMatrices* cull_camera) {
  validate(cfg);
  light_ = fit_light_view(light, caster_bounds(s));   // every caster, culled or not: the same texels
  culled_casters_ = 0;
  const bool cull = cfg.cull_casters && cull_camera != nullptr;
  // Where the lit pass's fragments can lie: the camera frustum within every object's box.
  ReceiverVolume frustum;
  if (cull) {
    glm::dvec3 lo, hi;
    scene_box(s, lo, hi);
    frustum = receiver_volume(cull_camera->view_projection, lo, hi);
  }
  const double reach = cull ? shadow_map_read_reach(cfg, light_, frustum) : 0.0;
  if (depth_fb_.width() != cfg.resolution) {
    FramebufferDesc d;
    d.width = d.height = cfg.resolution;
    d.color = {};
    d.stencil = false;
    depth_fb_ = Framebuffer(d);
    map_holds_depth_ = false;
  }
  // The 16 MiB copy of a 2048^2 map each frame was a serial-then-parallel memcpy of its own
  // (bench/RESULTS.md); swapping storage is O(1) and gives the same texels.
  const bool swap = map_holds_depth_ && map_.width() == depth_fb_.width() && map_.height() == depth_fb_.height();
  // Swapped back however the pass ends (a draw may throw on bad input): map_ then again holds
  // depth_fb_'s contents, whatever the pass managed to draw. Constructed once and never
  // copied: assigning it from a braced temporary made Clang run the temporary's destructor,
  // a second swap at once (GCC 12 skips that destructor), and the pass drew into stale texels.
  struct SwapBack {
    Texture2D* map;
    Framebuffer* fb;
    SwapBack(Texture2D* m, Framebuffer* f) : map(m), fb(f) { if (map) map->swap_depth(*fb); }
    SwapBack(const SwapBack&) = delete;
    SwapBack& operator=(const SwapBack&) = delete;
    ~SwapBack() { if (map) map->swap_depth(*fb); }
  };
  const SwapBack swap_back(swap ? &map_ : nullptr, &depth_fb_);
  depth_fb_.set_clear_touched_only(clear_touched_only_);
  p.clear_depth(depth_fb_, 1.0f);
  DrawState st;
  st.depth.test = true;
  st.raster.cull = CullMode::None;   // open casters and the light inside a mesh stay correct
  st.raster.polygon_offset = true;
  st.raster.offset_factor = cfg.offset_factor;
  st.raster.offset_units = cfg.offset_units;
  for (const auto& obj : s.objects) {
    if (!obj.casts_shadow) continue;
    if (cull && !map_caster_can_matter(world_bounding_sphere(obj), light_.view_projection, cfg.resolution, reach, frustum)) {
      ++culled_casters_;
      continue;
    }
    p.draw(depth_fb_, st, obj.caster_view(), shaders::ShadowCasterVS{light_.view_projection * obj.model}, shaders::DepthOnlyFS{});
  }
  if (!swap) p.copy_depth(map_, depth_fb_);
  map_holds_depth_ = true;
}

void ShadowMapTechnique::take_back_depth() {
  if (!map_holds_depth_) return;
  map_.swap_depth(depth_fb_);   // map_ now holds the stale storage: the next frustum pass copies
  map_holds_depth_ = false;
}

bool ShadowMapTechnique::needs_cube(const scene::Light& l, const scene::Bounds& casters) {
  if (l.type != scene::LightType::Point) return false;
  const float r = 0.5f * glm::length(casters.extent());
  const float d = glm::length(casters.centre() - l.position);
  return d <= r * 1.155f;  // half angle asin(r / d) > 60 degrees
}

void ShadowMapTechnique::render_cube_map(Pipeline& p, const PreparedScene& s, const ShadowMapSettings& cfg) {
  validate(cfg);
  const scene::Bounds b = caster_bounds(s);
  // Near: a small fraction of the scene so close casters still land in front of it; far:
  // the farthest caster corner.
  float far = 0.0f;
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 c((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z);
    far = std::max(far, glm::length(c - s.light.position));
  }
  cube_far_ = std::max(far * 1.01f, 1e-3f);
  cube_near_ = std::max(cube_far_ * 1e-3f, 1e-5f);
  // PCSS's blocker search covers what the light sees from the receiver down to the nearest
  // possible blocker (PcssShadow: the fitted near plane). The cube's near plane is far closer
  // than any caster, so the search starts at the casters' nearest distance along a face's
  // axis instead: at least their nearest Euclidean distance / sqrt(3) (a point's major-axis
  // component is at least |d| / sqrt(3)), lowered by 1% for rounding. Only PCSS reads it.
  cube_search_near_ = cube_near_;
  if (cfg.filter == ShadowFilter::Pcss) {
    float nearest = std::numeric_limits<float>::max();
    for (const auto& obj : s.objects) {
      if (!obj.casts_shadow) continue;
      const auto& v = obj.caster_vertices();
      const auto& idx = obj.caster_indices();
      for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
        const glm::vec3 p0(obj.model * glm::vec4(v[idx[t]].position, 1.0f)), p1(obj.model * glm::vec4(v[idx[t + 1]].position, 1.0f)),
            p2(obj.model * glm::vec4(v[idx[t + 2]].position, 1.0f));
        nearest = std::min(nearest, glm::length(closest_point_on_triangle(s.light.position, p0, p1, p2) - s.light.position));
      }
    }
    if (std::isfinite(nearest)) cube_search_near_ = std::clamp(0.99f * nearest / std::sqrt(3.0f), cube_near_, cube_far_);
  }
  const int n = std::min(cfg.resolution, 4096);
  if (cube_.size() != n) cube_ = TextureCube(TextureFormat::Depth32F, n);
  take_back_depth();
  FramebufferDesc d;
  d.width = d.height = n;
  d.color = {};
  d.stencil = false;
  if (depth_fb_.width() != n) depth_fb_ = Framebuffer(d);
  depth_fb_.set_clear_touched_only(clear_touched_only_);
  // GL cube-map face orientation (table 8.19): the view axis and the "up" that make window x
  // and y follow the face's s and t.
  static const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  static const glm::vec3 ups[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
  const glm::mat4 proj = glm::perspective(glm::radians(90.0f), 1.0f, cube_near_, cube_far_);
  DrawState st;
  st.depth.test = true;
  st.raster.polygon_offset = true;
  st.raster.offset_factor = cfg.offset_factor;
  st.raster.offset_units = cfg.offset_units;
  // Each face is copied into the cube's existing storage on the pipeline's threads: no
  // allocation per frame once the size is set (six 4 MiB faces at 1024^2).
  for (int f = 0; f < 6; ++f) {
    const glm::mat4 view = glm::lookAt(s.light.position, s.light.position + axes[f], ups[f]);
    p.clear_depth(depth_fb_, 1.0f);
    for (const auto& obj : s.objects) {
      if (!obj.casts_shadow) continue;
      p.draw(depth_fb_, st, obj.caster_view(), shaders::ShadowCasterVS{proj * view * obj.model}, shaders::DepthOnlyFS{});
    }
    p.copy_depth(cube_.face(f), depth_fb_);
  }
}

namespace {
// The PCSS knobs both the frustum and the cube lookup take from the settings.
template <class P>
void set_pcss_knobs(P& pc, const ShadowMapSettings& cfg) {
  pc.light_size = cfg.light_size;
  pc.blocker_grid = cfg.blocker_grid;
  pc.filter_grid = cfg.filter_grid;
  pc.poisson = cfg.poisson;
  pc.adaptive = cfg.adaptive;
  pc.seed = cfg.seed;
}
}  // namespace

void ShadowMapTechnique::render(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const ShadowMapSettings& cfg,
                                const FrameOptions& o, PassTimes& t) {
  FrameSkeleton f(p, fb, o, t, 0, "shadow mapping");
  clear_touched_only_ = o.clear_touched_only;
  const CameraMatrices cam = f.camera(s.camera);
  bool pyramid = false;
  f.pass("shadow_map", [&] {
    // Every filter has a cube form (PCSS: shaders::CubePcssShadow), so a point light among the
    // casters gets the cube map whatever the filter: a single frustum would miss casters.
    used_cube_ = cfg.projection == ShadowProjection::Cube ||
                 (cfg.projection == ShadowProjection::Auto && needs_cube(s.light, caster_bounds(s)));
    if (used_cube_ && s.light.type != scene::LightType::Point)
      throw std::invalid_argument("a cube shadow map needs a point light");
    // The cube path draws every caster: its reads cross face edges (seamless taps), and a point
    // light among the casters sees them all around; a per-face reach argument is not made.
    culled_casters_ = 0;
    if (used_cube_) render_cube_map(p, s, cfg);
    else render_shadow_map(p, s, s.light, cfg, &cam);
    // PCSS's early outs answer wide footprints from a min/max pyramid of the map: built once
    // per frame, part of the shadow-map pass's time, only when they are on.
    pyramid = !used_cube_ && cfg.filter == ShadowFilter::Pcss && cfg.early_outs;
    if (pyramid) pyramid_.build(map_);
  });
  if (used_cube_) {
    static const char* const kFaces[6] = {"cube face +x", "cube face -x", "cube face +y", "cube face -y", "cube face +z", "cube face -z"};
    for (int i = 0; i < 6; ++i) f.show_depth("shadow_map", kFaces[i], cube_.face(i));
  } else {
    f.show_depth("shadow_map", "shadow map", map_);
  }

  f.pass("lit", [&] {
    f.clear(kColor | kVisibility | kDepth);
    const glm::vec3 lc = s.light.color * s.light.intensity;
    const bool lfr = cfg.light_facing_rejection;
    if (used_cube_) {
      DrawState st = shaders::camera_depth::camera_state();
      st.depth.test = true;
      st.raster.cull = CullMode::Back;
      if (cfg.filter == ShadowFilter::Pcss) {
        shaders::CubePcssShadow pc;
        pc.map = &cube_;
        pc.light_position = s.light.position;
        pc.near = cube_near_;
        pc.far = cube_far_;
        pc.search_near = cube_search_near_;
        set_pcss_knobs(pc, cfg);
        for (const auto& obj : s.objects) {
          shaders::LitVS vs{obj.model, cam.view_projection, obj.normal_matrix};
          shaders::CubePcssLambertFS fs{pc, s.light.position, lc, obj.albedo, s.ambient, lfr};
          p.draw(fb, st, obj.view(), vs, fs);
        }
        return;
      }
      // Bilinear taps where the frustum path has them: the Bilinear filter (one tap), and PCF
      // with --pcf-bilinear; nearest taps otherwise.
      const bool bilinear = cfg.filter == ShadowFilter::Bilinear || (cfg.filter == ShadowFilter::Pcf && cfg.pcf_bilinear);
      shaders::CubeShadow cs{&cube_, s.light.position, cube_near_, cube_far_, bilinear, cfg.filter == ShadowFilter::Pcf ? cfg.pcf : 1};
      for (const auto& obj : s.objects) {
        shaders::LitVS vs{obj.model, cam.view_projection, obj.normal_matrix};
        shaders::CubeShadowedLambertFS fs{cs, s.light.position, lc, obj.albedo, s.ambient, lfr};
        p.draw(fb, st, obj.view(), vs, fs);
      }
      return;
    }
    with_frustum_shader(s, cfg, pyramid ? &pyramid_ : nullptr, [&](const auto& fs) { draw_receivers(p, fb, s, cam, light_, fs); });
  });
}

template <class F>
void ShadowMapTechnique::with_frustum_shader(const PreparedScene& s, const ShadowMapSettings& cfg, const shaders::DepthRangePyramid* pyramid,
                                             F&& f) const {
  const glm::vec3 lc = s.light.color * s.light.intensity;
  const bool lfr = cfg.light_facing_rejection;
  switch (cfg.filter) {
    case ShadowFilter::Hard:
      f(shaders::ShadowedLambertFS<shaders::HardShadow>{{&map_}, s.light.position, lc, {}, s.ambient, lfr});
      break;
    case ShadowFilter::Bilinear:
      f(shaders::ShadowedLambertFS<shaders::BilinearShadow>{{&map_}, s.light.position, lc, {}, s.ambient, lfr});
      break;
    case ShadowFilter::Pcf:
      f(shaders::ShadowedLambertFS<shaders::PcfShadow>{{&map_, cfg.pcf, cfg.pcf_bilinear}, s.light.position, lc, {}, s.ambient, lfr});
      break;
    case ShadowFilter::Pcss:
      f(shaders::PcssFS{pcss_policy(cfg, pyramid), s.light.position, lc, {}, s.ambient, lfr});
      break;
  }
}

shaders::PcssShadow ShadowMapTechnique::pcss_policy(const ShadowMapSettings& cfg, const shaders::DepthRangePyramid* pyramid) const {
  shaders::PcssShadow pc;
  pc.map = &map_;
  pc.perspective = light_.perspective;
  pc.near = light_.near;
  pc.far = light_.far;
  pc.extent = light_.extent;
  set_pcss_knobs(pc, cfg);
  pc.early_out_lit = pc.early_out_umbra = cfg.early_outs;
  pc.pyramid = pyramid;
  return pc;
}

PixelAccount ShadowMapTechnique::account(const PixelHistory& h, const PreparedScene& s, const ShadowMapSettings& cfg) const {
  using V = shaders::ShadowReceiverVaryings;
  PixelAccount a;
  const PixelDraw* draw = nullptr;
  const RecordedFragment* f = last_written(h, "lit", &draw);
  if (!f) {
    a.lines.push_back("no surface at this pixel: the visibility keeps its clear value");
    a.visibility = h.final_state.color[1] ? h.final_state.color[1]->x : 1.0f;
    return a;
  }
  a.lines.push_back("lit: the visible surface is " + draw->describe_primitive(f->primitive_id, s) + ", depth " + float_text(f->depth));
  if (used_cube_) {
    a.lines.push_back("the cube map's lookup (a point light among the casters) gives visibility " + float_text(f->outputs[1].x));
    a.visibility = f->outputs[1].x;
    return a;
  }
  if (f->inputs.size() != static_cast<std::size_t>(VaryingLayout<V>::floats) ||
      f->quad_inputs.size() != 4 * static_cast<std::size_t>(VaryingLayout<V>::floats))
    throw std::logic_error("shadow map account: the lit fragment's inputs were not recorded");
  auto varyings = [](const float* p) {
    FloatView<V> fv;
    for (int k = 0; k < VaryingLayout<V>::floats; ++k) fv.f[k] = p[k];
    return from_floats<V>(fv);
  };
  const V in = varyings(f->inputs.data());
  Quad<V> q;
  for (int l = 0; l < 4; ++l) q.lane[static_cast<std::size_t>(l)] = varyings(f->quad_inputs.data() + l * VaryingLayout<V>::floats);
  FragCoord fc;
  fc.coord = glm::vec4(static_cast<float>(h.pixel.x) + 0.5f, static_cast<float>(h.pixel.y) + 0.5f, f->depth, 1.0f);
  fc.pixel = h.pixel;
  fc.front_facing = f->front_facing;
  fc.primitive_id = f->primitive_id;

  // The receiver facing the light (light-facing rejection returns 0 without a lookup otherwise).
  glm::vec3 n = in.world_normal;
  if (!f->front_facing) n = -n;
  const float ndotl = shaders::lambert_cosine(in.world_position, n, s.light.position);
  a.lines.push_back("lit: n.l " + float_text(ndotl) + (ndotl > 0.0f ? " (faces the light)" : " (faces away: no light, visibility 0)"));
  a.add("n_dot_l", ndotl);
  const bool looks_up = ndotl > 0.0f || !cfg.light_facing_rejection;
  const int W = map_.width(), H = map_.height();
  float vis = 0.0f;
  const shaders::DepthRangePyramid* pyr = cfg.filter == ShadowFilter::Pcss && cfg.early_outs ? &pyramid_ : nullptr;
  with_frustum_shader(s, cfg, pyr, [&](const auto& fs) {
    const FragmentOutput o = fs(in, fc, q);
    vis = o.color[1].x;
    const auto& policy = [&]() -> const auto& {
      if constexpr (requires { fs.visibility; }) return fs.visibility;
      else return fs.pcss;
    }();
    const shaders::ShadowCoord sc = shaders::shadow_coord(in, shaders::receiver_plane_quad(policy, q));
    a.lines.push_back("shadow map " + std::to_string(W) + "x" + std::to_string(H) + ": uv (" + float_text(sc.uv.x) + ", " +
                      float_text(sc.uv.y) + "), receiver depth " + float_text(sc.ref) + ", receiver-plane gradient (" +
                      float_text(sc.dref_duv.x) + ", " + float_text(sc.dref_duv.y) + ")" +
                      (sc.inside ? "" : ": outside the light's frustum, lit by definition"));
    a.add("u", sc.uv.x);
    a.add("v", sc.uv.y);
    a.add("receiver_depth", sc.ref);
    if (!looks_up) {
      a.lines.push_back("light-facing rejection: the shader does not read the map for a surface facing away");
    } else if (sc.inside) {
      const int tx = std::clamp(static_cast<int>(std::floor(sc.uv.x * static_cast<float>(W))), 0, W - 1);
      const int ty = std::clamp(static_cast<int>(std::floor(sc.uv.y * static_cast<float>(H))), 0, H - 1);
      const float stored = map_.data()[map_.index(tx, ty)];
      a.lines.push_back("texel (" + std::to_string(tx) + ", " + std::to_string(ty) + ") stores depth " + float_text(stored) +
                        " (the caster pass's polygon offset, factor " + float_text(cfg.offset_factor) + " units " +
                        float_text(cfg.offset_units) + ", is in it): the receiver is " +
                        (sc.ref <= std::clamp(stored, 0.0f, 1.0f) ? "not behind it" : "behind it"));
      a.add("stored_depth", stored);
      if constexpr (std::is_same_v<std::decay_t<decltype(policy)>, shaders::PcfShadow>) {
        if (!cfg.pcf_bilinear) {
        const float lit = policy(sc) * static_cast<float>(cfg.pcf * cfg.pcf);
        a.lines.push_back(std::to_string(static_cast<int>(std::lround(lit))) + " of " + std::to_string(cfg.pcf * cfg.pcf) + " taps (" +
                          std::to_string(cfg.pcf) + "x" + std::to_string(cfg.pcf) + " PCF) are lit");
        a.add("taps_lit", std::lround(lit));
        a.add("taps", cfg.pcf * cfg.pcf);
        }
      }
      if constexpr (std::is_same_v<std::decay_t<decltype(policy)>, shaders::PcssShadow>) {
        shaders::PcssTrace t;
        (void)policy(sc, h.pixel, &t);
        a.lines.push_back("PCSS blocker search: " + std::to_string(t.blockers) + " of " + std::to_string(t.search_taps) +
                          " taps are blockers" + (t.blockers ? ", mean depth " + float_text(t.mean_blocker_depth) : std::string()) +
                          ", receiver at " + float_text(t.receiver_depth));
        a.lines.push_back("penumbra width " + float_text(t.penumbra_width) + " (eq. 3.1), filter width " + float_text(t.filter_width) +
                          " in uv, " + std::to_string(t.filter_taps) + " filter taps" +
                          (t.decided_by[0] ? std::string(", decided by the ") + t.decided_by + " early out" : std::string()));
        a.add("blockers", t.blockers);
        a.add("search_taps", t.search_taps);
        a.add("mean_blocker_depth", t.mean_blocker_depth);
        a.add("penumbra_width", t.penumbra_width);
        a.add("filter_width", t.filter_width);
        a.add("filter_taps", t.filter_taps);
      }
    }
  });
  a.visibility = vis;
  a.lines.push_back("visibility " + float_text(vis) + (vis == f->outputs[1].x ? "" : " (but the lit pass wrote " + float_text(f->outputs[1].x) + ")"));
  a.add("visibility", vis);
  return a;
}

namespace {

// `--algo shadowmap|pcf|pcss`: one type per filter.
template <ShadowFilter F>
class MapTechnique final : public TechniqueWith<ShadowMapSettings> {
 public:
  MapTechnique() : TechniqueWith(knobs()) {}
  static const KnobList<ShadowMapSettings>& knobs() { return shadow_map_knobs(); }
  void prepare(const PreparedScene& s) override {
    const scene::Light& l = s.light;
    light_size_ = l.shape == scene::LightShape::Sphere ? 2.0f * l.radius : std::max(l.size.x, l.size.y);
  }
  void render(TechniqueFrame& f) override {
    tech_.render(f.pipeline, f.fb, f.scene, frame_settings(), f.options, f.times);
    f.stats.add("culled_casters", static_cast<double>(tech_.culled_casters()));
  }
  PixelAccount account(const PixelHistory& h, const PreparedScene& s) const override { return tech_.account(h, s, frame_settings()); }
  ShadowMapSettings frame_settings() const {
    ShadowMapSettings s = settings();
    s.light_size = light_size_;
    s.filter = F == ShadowFilter::Pcf && s.pcf_bilinear && s.pcf == 1 ? ShadowFilter::Bilinear : F;
    return s;
  }

 private:
  ShadowMapTechnique tech_;
  float light_size_ = ShadowMapSettings{}.light_size;
};

std::vector<PassInfo> map_passes(const char* lit_section) {
  return {{"shadow_map", "depth from the light into the shadow map (a cube map for a point light among the casters)", "2.2"},
          {"lit", "clear, then the lit pass comparing each fragment with the map", lit_section}};
}

// A sweep point that sets one knob.
KnobSequence one(const char* flag, KnobValue v) { return {{flag, std::move(v)}}; }

SweepGrid map_sweep() {
  SweepGrid g;
  g.quality = {"--shadow-res"};
  for (int r : {512, 1024, 2048, 4096}) g.full.push_back(one("--shadow-res", r));
  for (int r : {1024, 2048}) g.quick.push_back(one("--shadow-res", r));
  return g;
}

// The kernel sizes, then (full sweep only) the map resolution at the default kernel.
SweepGrid pcf_sweep() {
  SweepGrid g;
  g.quality = {"--shadow-res", "--pcf"};
  for (int n : {3, 5, 7, 9}) g.full.push_back(one("--pcf", n));
  for (int r : {1024, 4096}) g.full.push_back(one("--shadow-res", r));
  for (int n : {3, 7}) g.quick.push_back(one("--pcf", n));
  return g;
}

SweepGrid pcss_sweep() {
  SweepGrid g;
  g.quality = {"--shadow-res", "--blocker-grid", "--filter-grid"};
  auto grids = [](std::initializer_list<std::pair<int, int>> bf) {
    std::vector<KnobSequence> out;
    for (const auto& [b, f] : bf) out.push_back({{"--blocker-grid", b}, {"--filter-grid", f}});
    return out;
  };
  g.full = grids({{3, 4}, {3, 8}, {6, 4}, {6, 8}, {6, 16}, {9, 8}, {9, 16}});
  g.quick = grids({{6, 8}, {3, 4}});
  return g;
}

}  // namespace

TechniqueInfo shadow_map_technique() {
  return describe<MapTechnique<ShadowFilter::Hard>>("shadowmap", "depth map from the light, one compare (2.2)", {}, map_passes("2.2"),
                                                    map_sweep());
}
TechniqueInfo pcf_technique() {
  return describe<MapTechnique<ShadowFilter::Pcf>>("pcf", "N x N box of compares with receiver-plane depth bias (2.2.2)", {},
                                                   map_passes("2.2.2"), pcf_sweep());
}
TechniqueInfo pcss_technique() {
  return describe<MapTechnique<ShadowFilter::Pcss>>("pcss", "blocker search, eq. 3.1 penumbra, variable PCF (3.1)", {.soft = true},
                                                    map_passes("3.1, eq. 3.1"), pcss_sweep());
}

}  // namespace penumbra::shadows
