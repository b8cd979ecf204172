// Penumbra wedge passes: depth pre-pass, umbra estimate, the two wedge passes, and the final
// clamp with lighting; and the CPU extrusion of umbra volumes and wedges.
#include "shadows/penumbra_wedge.h"

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/trigonometric.hpp>

#include "pipeline/draw_profile.h"
#include "shaders/camera_depth.h"
#include "shadows/frame_skeleton.h"
#include "shadows/shadow_map.h"
#include "shadows/wedge_culling.h"

namespace penumbra::shadows {

namespace {
// Final resolve (report 3.2.3, last step): the visibility is clamped to [0, 1] here and only
// here. Wedge terms are signed and their sum is the covered fraction only once every wedge is
// in; clamping earlier would make the result depend on the order of the wedges. Outside [0, 1]
// the sum shows the method's own approximation (overlapping silhouettes counted twice, report
// 3.2.5), which the clamp bounds. Then ambient + visibility * direct light from the centre.
struct WedgeLitFS {
  const float* visibility = nullptr;   // the visibility buffer, vis_w x vis_h floats
  int vis_w = 0, vis_h = 0;
  bool filtered = false;        // a reduced buffer: bilinear (clamp to edge) at the pixel centre
  glm::vec2 scale{1.0f};        // visibility texels per frame pixel
  glm::vec3 light_position{0.0f};
  glm::vec3 light_color{1.0f};
  glm::vec3 albedo{0.8f};
  glm::vec3 ambient{0.1f};
  float fetch(int x, int y) const {
    x = std::clamp(x, 0, vis_w - 1);
    y = std::clamp(y, 0, vis_h - 1);
    return visibility[static_cast<std::size_t>(y) * static_cast<std::size_t>(vis_w) + static_cast<std::size_t>(x)];
  }
  FragmentOutput operator()(const shaders::LitVaryings& in, const FragCoord& f) const {
    float raw;
    if (filtered) {
      // GL's linear texel selection (GL 4.6 §8.14.2): u' = u - 1/2, i0 = floor(u'), weight u' - i0.
      const float u = f.coord.x * scale.x - 0.5f, v = f.coord.y * scale.y - 0.5f;
      const float fu = std::floor(u), fv = std::floor(v);
      const int i0 = static_cast<int>(fu), j0 = static_cast<int>(fv);
      const float a = u - fu, b = v - fv;
      raw = (1.0f - a) * (1.0f - b) * fetch(i0, j0) + a * (1.0f - b) * fetch(i0 + 1, j0) + (1.0f - a) * b * fetch(i0, j0 + 1) +
            a * b * fetch(i0 + 1, j0 + 1);
    } else {
      raw = fetch(f.pixel.x, f.pixel.y);
    }
    const float vis = std::clamp(raw, 0.0f, 1.0f);
    glm::vec3 n = in.world_normal;
    if (!f.front_facing) n = -n;
    FragmentOutput o;
    o.color[1] = glm::vec4(vis, 0.0f, 0.0f, 1.0f);
    o.color[2] = glm::vec4(shaders::lambert(in.world_position, n, light_position, light_color, albedo, ambient, vis), 1.0f);
    return o;
  }
};

bool finite_vec(glm::vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

// Collects strips as the pipeline decomposes a geometry shader's (geometry.h) into a triangle list.
template <class V>
struct StripCollector {
  std::vector<V>& out;
  std::array<V, 6> strip{};
  int n = 0;
  void emit(const V& v) { strip[static_cast<std::size_t>(n++)] = v; }
  void end() {
    for (int k = 0; k + 2 < n; ++k) {
      const std::size_t i = static_cast<std::size_t>(k);
      if (k % 2 == 0) out.insert(out.end(), {strip[i], strip[i + 1], strip[i + 2]});
      else out.insert(out.end(), {strip[i + 1], strip[i], strip[i + 2]});
    }
    n = 0;
  }
};

// World bounds of one object: its box and bounding sphere.
struct ObjectExtent {
  glm::vec3 lo{0.0f}, hi{0.0f};   // world AABB
  glm::vec3 centre{0.0f};         // bounding sphere
  float radius = 0.0f;
};

ObjectExtent object_extent(const DrawableObject& o) {
  ObjectExtent e;
  if (o.vertices.empty()) return e;
  glm::vec3 lo(3.0e38f), hi(-3.0e38f);
  for (const auto& v : o.vertices) {
    const glm::vec3 w(o.model * glm::vec4(v.position, 1.0f));
    lo = glm::min(lo, w);
    hi = glm::max(hi, w);
  }
  e.lo = lo;
  e.hi = hi;
  e.centre = 0.5f * (lo + hi);
  e.radius = 0.5f * glm::length(hi - lo);
  return e;
}

// Where an object's umbra volumes end (shaders::UmbraSetup): where each vertex's light ray leaves
// the box [lo, hi] (every receiver and the eye), plus margins. Neighbouring far vertices are at
// most chord = reach * L / nearest apart (L the object's longest edge, nearest its nearest
// distance from c, reach the box's farthest distance from c). The fixed margin, 1/1000 of the
// reach, keeps every receiver clear of the far edges by far more than rasterization and depth
// rounding. Infinite extrusion when the light is inside or at the object's bounds, or the chord
// is not small against the reach.
shaders::UmbraSetup umbra_setup(const DrawableObject& o, const ObjectExtent& e, const glm::vec3& c, const glm::vec3& lo,
                                const glm::vec3& hi) {
  shaders::UmbraSetup u;
  u.centre = c;
  const float nearest = glm::length(e.centre - c) - e.radius;
  if (!(nearest > 0.0f)) return u;
  float reach = 0.0f;
  for (int k = 0; k < 8; ++k)
    reach = std::max(reach, glm::length(glm::vec3(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z) - c));
  const glm::mat3 m(o.model);
  float longest = 0.0f;
  for (std::size_t t = 0; t + 5 < o.adjacency.size(); t += 6)
    for (std::size_t k = 0; k < 3; ++k) {
      const glm::vec3 a = o.caster_vertices()[o.adjacency[t + 2 * k]].position, b = o.caster_vertices()[o.adjacency[t + (2 * k + 2) % 6]].position;
      longest = std::max(longest, glm::length(m * (b - a)));
    }
  const float chord = 1.01f * longest * reach / nearest;
  if (!(chord < 0.1f * reach)) return u;
  u.finite = true;
  u.lo = lo;
  u.hi = hi;
  u.margin = 1e-3f * reach;
  u.chord = chord;
  return u;
}

// True when the ball of radius `margin` around the eye is provably outside the object's shadow
// volumes: they lie inside the cone from c through the object's bounding sphere, beyond the
// sphere's nearest distance from c.
bool eye_outside_volumes(const ObjectExtent& e, const glm::vec3& c, const glm::vec3& eye, float margin) {
  const glm::vec3 b = e.centre - c, v = eye - c;
  const float db = glm::length(b), dv = glm::length(v);
  if (!(db > 1.001f * e.radius) || !(dv > margin)) return false;
  if (dv < db - e.radius - margin) return true;   // nearer to the light than any volume point
  const float cone = std::asin(std::min(1.0f, e.radius / db));
  const float grow = std::asin(std::min(1.0f, margin / dv));
  const float angle = std::acos(std::clamp(glm::dot(b, v) / (db * dv), -1.0f, 1.0f));
  return angle > cone + grow + 1e-3f;
}

// The state of every umbra and wedge draw: blended ONE + ONE into the visibility target only,
// and GL_DEPTH_CLAMP. Depth clamp turns off near- and far-plane clipping (GL 4.6 §13.7) and
// clamps fragment depth to [0, 1], which changes nothing for depths inside (every finite point
// of the scene), keeps points at infinity at depth 0 (the far end of the camera's reversed Z),
// and keeps entry faces between the eye and the near plane. It was needed for infinite volumes
// and wedges under OpenGL's depth convention, where a point at infinity was only ~4 ulps inside
// the far plane (Everitt & Kilgard's epsilon) and a vertex that clipping (at w ~ 0, near the
// horizon) left in float could fall outside it and cut a far cap or wedge off; under reversed
// Z such points have clip z = 0 exactly, and the clamp stays for the entry faces.
DrawState additive_visibility_state() {
  DrawState st = shaders::camera_depth::camera_state();
  st.raster.depth_clamp = true;
  st.color_mask[0] = st.color_mask[2] = st.color_mask[3] = ColorMask::none();
  st.blend[1].enable = true;
  st.blend[1].src_rgb = st.blend[1].dst_rgb = st.blend[1].src_alpha = st.blend[1].dst_alpha = BlendFactor::One;
  return st;
}
}  // namespace

void validate(const PenumbraWedgeSettings& s) {
  if (s.light_shape != LightShape::Sphere && s.light_shape != LightShape::Rect)
    throw std::invalid_argument("penumbra wedges: unknown light shape");
  if (!(s.light_radius >= 0.0f) || !std::isfinite(s.light_radius))
    throw std::invalid_argument("penumbra wedges: light radius must be finite and >= 0, got " + std::to_string(s.light_radius));
  if (!finite_vec(s.light_size) || !(s.light_size.x >= 0.0f) || !(s.light_size.y >= 0.0f))
    throw std::invalid_argument("penumbra wedges: light size must be finite and >= 0, got " + std::to_string(s.light_size.x) +
                                " x " + std::to_string(s.light_size.y));
  if (s.extrusion != Extrusion::Cpu && s.extrusion != Extrusion::Gs)
    throw std::invalid_argument("penumbra wedges: extrusion must be cpu or gs");
  if (s.coverage != WedgeCoverage::Exact && s.coverage != WedgeCoverage::Lut)
    throw std::invalid_argument("penumbra wedges: coverage must be exact or lut");
  if (!(s.visibility_scale > 0.0f && s.visibility_scale <= 1.0f))
    throw std::invalid_argument("penumbra wedges: visibility scale must be in (0, 1], got " + std::to_string(s.visibility_scale));
}

AreaLight wedge_area_light(const PreparedScene& s, const PenumbraWedgeSettings& cfg) {
  return area_light_from(s.light, cfg.light_shape, cfg.light_radius, cfg.light_size, caster_bounds(s).centre());
}

shaders::WedgeLight wedge_light(const AreaLight& light) {
  shaders::WedgeLight w;
  w.centre = light.centre;
  if (light.shape == LightShape::Sphere) {
    w.shape = CoverageShape::Disk;
    w.radius = light.radius;
  } else {
    w.shape = CoverageShape::Square;
    w.normal = light.normal;
    w.half_u = 0.5f * light.size.x * light.tangent;
    w.half_v = 0.5f * light.size.y * light.bitangent();
    const float uu = glm::dot(w.half_u, w.half_u), vv = glm::dot(w.half_v, w.half_v);
    w.dual_u = uu > 0.0f ? w.half_u / uu : glm::vec3(0.0f);
    w.dual_v = vv > 0.0f ? w.half_v / vv : glm::vec3(0.0f);
  }
  return w;
}

float light_bound(const AreaLight& light) {
  if (light.shape == LightShape::Sphere) return light.radius;
  return 0.5f * std::sqrt(light.size.x * light.size.x + light.size.y * light.size.y);
}

std::size_t extrude_wedges_cpu(const DrawableObject& o, const shaders::WedgeSetup& setup, shaders::WedgePass pass,
                               std::vector<shaders::WedgeMeshVertex>& vertices, std::vector<std::uint32_t>& indices,
                               std::uint64_t* wedges, std::uint64_t* clamped) {
  std::size_t edges = 0;
  std::uint64_t count = 0;
  int nclamped = 0;
  std::array<glm::vec3, 6> w;
  for (std::size_t t = 0; t + 5 < o.adjacency.size(); t += 6) {
    for (std::size_t k = 0; k < 6; ++k) w[k] = glm::vec3(o.model * glm::vec4(o.caster_vertices()[o.adjacency[t + k]].position, 1.0f));
    edges += static_cast<std::size_t>(shaders::wedges_of_triangle(
        std::span<const glm::vec3, 6>(w), setup, pass,
        [&](const shaders::WedgeGeometry& g, const shaders::WedgeData& d) {
          ++count;
          const auto base = static_cast<std::uint32_t>(vertices.size());
          for (const glm::vec4& v : g.v) vertices.push_back({v, d});
          // The strips decomposed as the pipeline decomposes a geometry shader's (geometry.h).
          for (const auto& strip : shaders::kWedgeStrips) {
            int n = 0;
            while (n < 6 && strip[static_cast<std::size_t>(n)] >= 0) ++n;
            for (int k = 0; k + 2 < n; ++k) {
              const std::uint32_t a = base + static_cast<std::uint32_t>(strip[static_cast<std::size_t>(k)]);
              const std::uint32_t b = base + static_cast<std::uint32_t>(strip[static_cast<std::size_t>(k + 1)]);
              const std::uint32_t c = base + static_cast<std::uint32_t>(strip[static_cast<std::size_t>(k + 2)]);
              if (k % 2 == 0) indices.insert(indices.end(), {a, b, c});
              else indices.insert(indices.end(), {b, a, c});
            }
          }
        },
        &nclamped));
  }
  if (wedges) *wedges += count;
  if (clamped) *clamped += static_cast<std::uint64_t>(nclamped);
  return edges;
}

PenumbraWedgeTechnique::PenumbraWedgeTechnique() = default;
PenumbraWedgeTechnique::~PenumbraWedgeTechnique() = default;

void PenumbraWedgeTechnique::render(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const PenumbraWedgeSettings& cfg,
                                    const FrameOptions& o, PassTimes& t) {
  validate(cfg);
  render(p, fb, s, wedge_area_light(s, cfg), cfg, o, t);
}

std::size_t extrude_umbra_cpu(const DrawableObject& o, const shaders::UmbraSetup& setup,
                              std::vector<shaders::UmbraMeshVertex>& out) {
  std::size_t edges = 0;
  StripCollector<shaders::UmbraMeshVertex> strips{out};
  std::array<glm::vec3, 6> w;
  for (std::size_t t = 0; t + 5 < o.adjacency.size(); t += 6) {
    for (std::size_t k = 0; k < 6; ++k) w[k] = glm::vec3(o.model * glm::vec4(o.caster_vertices()[o.adjacency[t + k]].position, 1.0f));
    edges += static_cast<std::size_t>(shaders::umbra_volume_of_triangle(
        std::span<const glm::vec3, 6>(w), setup,
        [&](const glm::vec4& p, const glm::vec3& n) { strips.emit({p, n}); }, [&] { strips.end(); }));
  }
  return edges;
}

void PenumbraWedgeTechnique::umbra_pass(Pipeline& p, Framebuffer& f, const PreparedScene& s, const AreaLight& light,
                                        const CameraMatrices& cam, const PenumbraWedgeSettings& cfg) {
  scene_ = shaders::ScenePoints{};
  scene_.depth = f.depth_data().data();
  scene_.width = f.width();
  scene_.inverse_view_projection = glm::mat4(glm::inverse(glm::dmat4(cam.view_projection)));
  scene_.sx = 2.0f / static_cast<float>(f.width());
  scene_.sy = 2.0f / static_cast<float>(f.height());

  // Report 3.2.1: the z-fail volumes of the light centre, V = 1 - count (shaders/penumbra_wedge_shaders.h),
  // extruded only to where they leave the scene's box (umbra_setup). When the eye (with its near
  // plane) is provably outside every volume the same count is taken z-pass, which needs no caps
  // and whose quad fragments behind the scene fail the early depth test.
  p.clear_color(f, 1, glm::vec4(1.0f));
  std::vector<ObjectExtent> extents;
  bool zpass = !force_zfail_;
  box_lo_ = glm::vec3(3.0e38f);
  box_hi_ = glm::vec3(-3.0e38f);
  for (const auto& obj : s.objects) {
    extents.push_back(object_extent(obj));
    if (!obj.vertices.empty()) {
      box_lo_ = glm::min(box_lo_, extents.back().lo);
      box_hi_ = glm::max(box_hi_, extents.back().hi);
    }
    // Z-pass draws no caps, which a two-sided caster needs (shaders::Caps): count those z-fail.
    if (obj.casts_shadow && !obj.adjacency.empty())
      zpass = zpass && !obj.two_sided && eye_outside_volumes(extents.back(), light.centre, s.camera.eye, eye_margin_);
  }
  stats_.umbra_zpass = zpass;
  // The box of every receiver, grown to hold the eye and its near plane (z-pass crossings lie
  // between the eye and a receiver).
  const glm::vec3 lo = glm::min(box_lo_, s.camera.eye - glm::vec3(eye_margin_));
  const glm::vec3 hi = glm::max(box_hi_, s.camera.eye + glm::vec3(eye_margin_));
  // Caster culling (shadows/wedge_culling.h): decided here, before any of a caster's geometry is
  // drawn, from exactly the setups its umbra and wedge draws use. The receivers' box, the z-pass
  // choice and the light are those of every caster, culled or not.
  culled_.assign(s.objects.size(), 0);
  if (cfg.cull_casters) {
    const shaders::WedgeSetup ws = wedge_setup(s, light);
    for (std::size_t oi = 0; oi < s.objects.size(); ++oi) {
      const auto& obj = s.objects[oi];
      if (!obj.casts_shadow || obj.adjacency.empty()) continue;
      const WedgeCasterDraws draws{umbra_setup(obj, extents[oi], light.centre, lo, hi), !zpass, ws};
      if (!wedge_caster_can_reach_view(obj, draws, cam.view_projection)) {
        culled_[oi] = 1;
        ++stats_.culled_casters;
      }
    }
  }
  DrawState caps = additive_visibility_state();
  caps.depth.test = true;
  caps.depth.write = false;
  caps.depth.func = shaders::camera_depth::kFartherOrEqual;   // z-fail counts where kNearer fails
  // Quads: the float side test decides (UmbraQuadFS); the depth test, pushed a pixel's slope
  // and 64 ulps past the quad, only drops fragments that test could not count.
  DrawState quads = additive_visibility_state();
  quads.depth.test = true;
  quads.depth.write = false;
  quads.depth.func = zpass ? shaders::camera_depth::kNearerOrEqual : shaders::camera_depth::kFartherOrEqual;
  quads.raster.polygon_offset = true;
  // The offset's sign: z-pass pushes the quads towards the camera, z-fail away from it.
  const float push = zpass ? -shaders::camera_depth::kAway : shaders::camera_depth::kAway;
  quads.raster.offset_factor = push;
  quads.raster.offset_units = 64.0f * push;
  const shaders::UmbraCapFS cfs{f.depth_data().data(), f.width()};
  shaders::UmbraQuadFS qfs;
  qfs.scene = scene_;
  qfs.centre = light.centre;
  qfs.zpass = zpass;
  for (std::size_t oi = 0; oi < s.objects.size(); ++oi) {
    const auto& obj = s.objects[oi];
    if (!obj.casts_shadow || obj.adjacency.empty() || culled_[oi]) continue;
    shaders::UmbraSetup setup = umbra_setup(obj, extents[oi], light.centre, lo, hi);
    for (const shaders::UmbraPart part : {shaders::UmbraPart::Caps, shaders::UmbraPart::Quads}) {
      if (zpass && part == shaders::UmbraPart::Caps) continue;
      setup.part = part;
      const DrawState& st = part == shaders::UmbraPart::Caps ? caps : quads;
      const auto build = [&](ExtrudedMesh<shaders::UmbraMeshVertex>& out) {
        const std::size_t edges = extrude_umbra_cpu(obj, setup, out.vertices);
        if (part == shaders::UmbraPart::Quads) stats_.silhouette_edges += edges;
      };
      const shaders::UmbraVS cpu_vs{cam.view_projection};
      const shaders::VolumeVS vs{obj.model, cam.view_projection};
      const shaders::UmbraVolumeGS gs{cam.view_projection, setup};
      if (part == shaders::UmbraPart::Caps) {
        draw_extruded(p, f, st, cfg.extrusion, obj, cpu_umbra_, build, cpu_vs, vs, gs, cfs);
      } else {
        const DrawStats ds = draw_extruded(p, f, st, cfg.extrusion, obj, cpu_umbra_, build, cpu_vs, vs, gs, qfs);
        if (cfg.extrusion == Extrusion::Gs) stats_.silhouette_edges += ds.gs_vertices_emitted / 4;
      }
    }
  }
  umbra_ = f.color(1).floats();
}

shaders::WedgeSetup PenumbraWedgeTechnique::wedge_setup(const PreparedScene& s, const AreaLight& light) const {
  shaders::WedgeSetup setup;
  setup.light_centre = light.centre;
  setup.plane_radius = light_bound(light) * (1.0f + shaders::kWedgeMargin);
  setup.eye = s.camera.eye;
  setup.eye_margin = eye_margin_;
  setup.bounded = !unbounded_wedges_;   // every receiver lies in the scene box (umbra_pass)
  setup.box_lo = box_lo_;
  setup.box_hi = box_hi_;
  // Receivers stay this far inside the cut (well over rasterization and depth rounding).
  setup.box_margin = 1e-3f * (glm::length(box_hi_ - box_lo_) + glm::length(box_lo_ - light.centre));
  return setup;
}

void PenumbraWedgeTechnique::wedge_passes(Pipeline& p, Framebuffer& f, const PreparedScene& s, const AreaLight& light,
                                          const CameraMatrices& cam, const PenumbraWedgeSettings& cfg) {
  const shaders::WedgeSetup setup = wedge_setup(s, light);

  if (cfg.coverage == WedgeCoverage::Lut) {
    const CoverageShape shape = light.shape == LightShape::Sphere ? CoverageShape::Disk : CoverageShape::Square;
    if (!table_ || table_->shape() != shape) table_ = std::make_unique<CoverageTable>(shape);
  }
  shaders::WedgeFS fs;
  fs.scene = scene_;
  fs.light = wedge_light(light);
  fs.table = cfg.coverage == WedgeCoverage::Lut ? table_.get() : nullptr;
  fs.plane_rejection = cfg.wedge_plane_rejection;

  for (const shaders::WedgePass pass : {shaders::WedgePass::Outside, shaders::WedgePass::NearEye}) {
    const bool outside = pass == shaders::WedgePass::Outside;
    DrawState st = additive_visibility_state();
    st.depth.test = true;
    st.depth.write = false;
    // Outside: entries in front of the scene point. Near the eye: exits behind it.
    st.depth.func = outside ? shaders::camera_depth::kNearerOrEqual : shaders::camera_depth::kFartherOrEqual;
    st.raster.cull = outside ? CullMode::Back : CullMode::Front;
    std::uint64_t drawn = 0;
    for (std::size_t oi = 0; oi < s.objects.size(); ++oi) {
      const auto& obj = s.objects[oi];
      if (!obj.casts_shadow || obj.adjacency.empty() || culled_[oi]) continue;
      std::atomic<std::uint64_t> clamped{0};
      const DrawStats ds = draw_extruded(
          p, f, st, cfg.extrusion, obj, cpu_wedges_,
          [&](ExtrudedMesh<shaders::WedgeMeshVertex>& cpu) {
            extrude_wedges_cpu(obj, setup, pass, cpu.vertices, cpu.indices, &drawn, &stats_.wedges_clamped);
          },
          shaders::WedgeVS{cam.view_projection}, shaders::VolumeVS{obj.model, cam.view_projection},
          shaders::PenumbraWedgeGS{cam.view_projection, setup, pass, &clamped}, fs);
      if (cfg.extrusion == Extrusion::Gs) {
        stats_.wedges_clamped += clamped.load();
        drawn += ds.gs_vertices_emitted / static_cast<std::uint64_t>(shaders::kWedgeStripVertices);
      }
      stats_.wedge_fragments += ds.fragments;
      stats_.wedge_fragments_shaded += ds.fragments_shaded;
    }
    stats_.wedges += drawn;
    if (!outside) stats_.wedges_near_eye += drawn;
  }
  stats_.wedge_triangles = stats_.wedges * static_cast<std::uint64_t>(shaders::kWedgeTriangles);
}

void PenumbraWedgeTechnique::render(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const AreaLight& light,
                                    const PenumbraWedgeSettings& cfg, const FrameOptions& o, PassTimes& t) {
  const WedgeLightPart whole{light, 1.0f};
  render_impl(p, fb, s, light, std::span<const WedgeLightPart>(&whole, 1), false, cfg, o, t);
}

void PenumbraWedgeTechnique::render_parts(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const AreaLight& light,
                                          std::span<const WedgeLightPart> parts, const PenumbraWedgeSettings& cfg,
                                          const FrameOptions& o, PassTimes& t) {
  if (parts.empty()) throw std::invalid_argument("penumbra wedges: a split light needs at least one part");
  for (const WedgeLightPart& part : parts)
    if (!(part.weight >= 0.0f && part.weight <= 1.0f))
      throw std::invalid_argument("penumbra wedges: a part's weight must be in [0, 1], got " + std::to_string(part.weight));
  render_impl(p, fb, s, light, parts, true, cfg, o, t);
}

void PenumbraWedgeTechnique::render_impl(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const AreaLight& light,
                                         std::span<const WedgeLightPart> parts, bool split, const PenumbraWedgeSettings& cfg,
                                         const FrameOptions& o, PassTimes& t) {
  validate(cfg);
  FrameSkeleton f(p, fb, o, t, kVisibility | kRadiance | kDepth, "penumbra wedges", true);
  stats_ = {};
  split_ = split;
  const CameraMatrices cam = f.camera(s.camera, true);

  const bool scaled = cfg.visibility_scale < 1.0f;
  Framebuffer* vf = &fb;
  f.pass("depth_prepass", [&] {
    f.clear(kColor | (scaled ? unsigned{kVisibility} : 0u) | kRadiance | kDepth);   // unscaled, umbra_pass clears the visibility
    depth_prepass(p, fb, s, cam, Prepass::DepthOnly);
    if (scaled) {
      const int vw = std::max(1, static_cast<int>(std::lround(static_cast<double>(o.width) * cfg.visibility_scale)));
      const int vh = std::max(1, static_cast<int>(std::lround(static_cast<double>(o.height) * cfg.visibility_scale)));
      if (vis_fb_.width() != vw || vis_fb_.height() != vh) vis_fb_ = make_frame_buffer(vw, vh);
      vis_fb_.set_clear_touched_only(o.clear_touched_only);
      p.clear_depth(vis_fb_, shaders::camera_depth::kClear);
      depth_prepass(p, vis_fb_, s, cam, Prepass::DepthOnly);
      vf = &vis_fb_;
    }
    vis_w_ = vf->width();
    vis_h_ = vf->height();
  });

  // The near-plane rectangle lies within eye_margin_ of the eye (1 % to spare).
  const float tan_half = std::tan(0.5f * glm::radians(s.camera.fov_y_degrees));
  const float aspect = static_cast<float>(o.width) / static_cast<float>(o.height);
  eye_margin_ = 1.01f * s.camera.near * std::sqrt(1.0f + tan_half * tan_half * (1.0f + aspect * aspect));

  // Per part its umbra and its wedges, with the part as the light (one part, the whole light,
  // unless split); a split frame adds each part's clamped, weighted visibility to the sum
  // after its wedges. A multiply by the weight and an add per pixel, each pixel on its own: the
  // fixed-function equivalent is a full-screen ONE + ONE blend of the part's buffer.
  double umbra_ms = 0.0, wedges_ms = 0.0;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const AreaLight& part = parts[k].light;
    f.time_into(umbra_ms, "umbra", [&] { umbra_pass(p, *vf, s, part, cam, cfg); });
    if (scaled) f.show_buffer("umbra", "reduced visibility buffer", *vf);
    f.time_into(wedges_ms, "wedges", [&] {
      wedge_passes(p, *vf, s, part, cam, cfg);
      raw_ = vf->color(1).floats();
      if (split) {
        const float w = parts[k].weight;
        if (k == 0) accumulated_.assign(raw_.size(), 0.0f);
        const std::size_t row = static_cast<std::size_t>(vis_w_);
        p.parallel_for(
            static_cast<std::size_t>(vis_h_),
            [&](std::size_t y) {
              for (std::size_t i = y * row; i < (y + 1) * row; ++i) {
                const float term = w * std::clamp(raw_[i], 0.0f, 1.0f);
                accumulated_[i] = k == 0 ? term : accumulated_[i] + term;
              }
            },
            draw_profile::kCopy);
      }
    });
    if (scaled) f.show_buffer("wedges", "reduced visibility buffer", *vf);
  }
  f.add_pass("umbra", umbra_ms);
  f.add_pass("wedges", wedges_ms);
  const std::vector<float>& lit_input = lit_visibility();

  f.pass("lit", [&] {
    WedgeLitFS fs;
    fs.visibility = lit_input.data();
    fs.vis_w = vf->width();
    fs.vis_h = vf->height();
    fs.filtered = scaled;
    fs.scale = glm::vec2(static_cast<float>(vf->width()) / static_cast<float>(o.width),
                         static_cast<float>(vf->height()) / static_cast<float>(o.height));
    fs.light_position = light.centre;
    fs.light_color = s.light.color * s.light.intensity;
    fs.ambient = s.ambient;
    DrawState lit = shaders::camera_depth::camera_state();
    lit.depth.test = true;
    lit.depth.write = false;
    lit.depth.func = shaders::camera_depth::kNearerOrEqual;
    lit.raster.cull = CullMode::Back;
    lit.color_mask[0] = lit.color_mask[3] = ColorMask::none();
    for (const auto& obj : s.objects) {
      fs.albedo = obj.albedo;
      p.draw(fb, lit, obj.view(), shaders::LitVS{obj.model, cam.view_projection, obj.normal_matrix}, fs);
    }
    f.resolve();
  });
}

void add_wedge_stats(FrameStats& out, const PenumbraWedgeStats& w) {
  out.add("silhouette_edges", static_cast<double>(w.silhouette_edges));
  out.add("wedges", static_cast<double>(w.wedges));
  out.add("wedges_near_eye", static_cast<double>(w.wedges_near_eye));
  out.add("wedges_clamped", static_cast<double>(w.wedges_clamped));
  out.add("wedge_triangles", static_cast<double>(w.wedge_triangles));
  out.add("wedge_fragments", static_cast<double>(w.wedge_fragments));
  out.add("wedge_fragments_shaded", static_cast<double>(w.wedge_fragments_shaded));
  out.add("culled_casters", static_cast<double>(w.culled_casters));
}

// The umbra's count (1 minus the volume faces the part centre's ray crossed), then each wedge's
// signed coverage added in the order the blend added it, then the clamp; split, the weighted sum.
PixelAccount wedge_account(const PixelHistory& h, const PreparedScene& s, float visibility_scale,
                           std::span<const WedgeLightPart> parts) {
  PixelAccount a;
  const bool split = !parts.empty();
  struct Part {
    float umbra = 1.0f, raw = 1.0f;
    int faces = 0, wedges = 0;
  };
  std::vector<Part> seen;
  auto prefix = [&] { return split ? "part " + std::to_string(seen.size()) + ": " : std::string(); };
  for (const auto& st : h.target_steps(1, s)) {
    if (st.pass == "umbra") {
      if (!st.fragment || seen.empty()) seen.emplace_back();   // each umbra pass begins with its clear
      Part& part = seen.back();
      part.umbra = part.raw = st.value;
      if (st.fragment) {
        ++part.faces;
        a.lines.push_back(prefix() + "umbra: volume face of " + st.what);
      } else {
        a.lines.push_back(prefix() + "umbra: " + st.what);
      }
    } else if (st.pass == "wedges" && st.fragment && !seen.empty()) {
      Part& part = seen.back();
      ++part.wedges;
      part.raw = st.value;
      a.lines.push_back(prefix() + "wedges: the wedge of " + st.what.substr(0, st.what.find(',')) +
                        (st.draw->info.geometry_shader ? " (geometry shader)" : st.draw->source == DrawSource::Own ? " (CPU)" : "") +
                        ", coverage " + float_text(st.fragment->outputs[1].x) + ": " + float_text(st.fragment->target_before[1].x) +
                        " + " + float_text(st.fragment->outputs[1].x) + " = " + float_text(st.value));
    }
  }
  if (seen.empty() && visibility_scale < 1.0f) {
    a.lines.push_back("the umbra and wedge passes ran in the reduced visibility buffer (--visibility-scale " +
                      float_text(visibility_scale) + "), which this account does not follow");
    a.visibility = h.final_state.color[1] ? h.final_state.color[1]->x : 1.0f;
    return a;
  }
  if (seen.empty()) seen.emplace_back();   // no umbra pass reached the pixel: the visibility as cleared
  if (!split) {
    const Part& part = seen.front();
    a.lines.push_back("umbra value " + float_text(part.umbra) + " after " + std::to_string(part.faces) + " volume faces; " +
                      std::to_string(part.wedges) + " wedge fragments bring it to " + float_text(part.raw));
    a.visibility = std::clamp(part.raw, 0.0f, 1.0f);
    a.lines.push_back("lit: visibility clamp(" + float_text(part.raw) + ", 0, 1) = " + float_text(a.visibility));
    a.add("umbra", part.umbra);
    a.add("umbra_faces", part.faces);
    a.add("wedges", part.wedges);
    a.add("raw", part.raw);
    a.add("visibility", a.visibility);
    return a;
  }
  if (seen.size() != parts.size()) {
    a.lines.push_back("the pixel saw " + std::to_string(seen.size()) + " umbra passes for " + std::to_string(parts.size()) +
                      " parts of the light, which this account cannot pair; the visibility buffer holds it");
    a.visibility = h.final_state.color[1] ? h.final_state.color[1]->x : 1.0f;
    return a;
  }
  // The sum as render_parts forms it: the first part's term, then + each next one's.
  float sum = 0.0f;
  int faces = 0, wedges = 0;
  for (std::size_t k = 0; k < seen.size(); ++k) {
    const Part& part = seen[k];
    const float w = parts[k].weight, clamped = std::clamp(part.raw, 0.0f, 1.0f), term = w * clamped;
    const float before = sum;
    sum = k == 0 ? term : sum + term;
    faces += part.faces;
    wedges += part.wedges;
    a.lines.push_back("part " + std::to_string(k + 1) + " of " + std::to_string(parts.size()) + ": umbra value " +
                      float_text(part.umbra) + " after " + std::to_string(part.faces) + " volume faces, " +
                      std::to_string(part.wedges) + " wedge fragments bring it to " + float_text(part.raw) + "; clamp " +
                      float_text(clamped) + " x weight " + float_text(w) + " = " + float_text(term) + (k == 0 ? "" : ": " + float_text(before) + " + " + float_text(term)) +
                      ", sum " + float_text(sum));
  }
  a.visibility = std::clamp(sum, 0.0f, 1.0f);
  a.lines.push_back("lit: visibility clamp(" + float_text(sum) + ", 0, 1) = " + float_text(a.visibility));
  a.add("parts", static_cast<double>(parts.size()));
  a.add("umbra_faces", faces);
  a.add("wedges", wedges);
  a.add("sum", sum);
  a.add("visibility", a.visibility);
  return a;
}

namespace {

// `--algo wedges`.
class WedgeTechnique final : public TechniqueWith<PenumbraWedgeSettings> {
 public:
  WedgeTechnique() : TechniqueWith(knobs()) {}
  static const KnobList<PenumbraWedgeSettings>& knobs() { return penumbra_wedge_knobs(); }
  void prepare(const PreparedScene& s) override { light_ = area_light_from(s.light, caster_bounds(s).centre()); }
  void render(TechniqueFrame& f) override {
    tech_.render(f.pipeline, f.fb, f.scene, light_, settings(), f.options, f.times);
    add_wedge_stats(f.stats, tech_.stats());
  }
  PixelAccount account(const PixelHistory& h, const PreparedScene& s) const override {
    return wedge_account(h, s, settings().visibility_scale);
  }

 private:
  PenumbraWedgeTechnique tech_;
  AreaLight light_;
};

}  // namespace

TechniqueInfo penumbra_wedge_technique() {
  // Each coverage at each visibility-buffer scale (the quick sweep: the full-resolution buffer).
  SweepGrid sweep;
  sweep.quality = {"--coverage", "--extrude", "--visibility-scale"};
  for (const char* cov : {"exact", "lut"}) {
    for (float vs : {1.0f, 0.5f, 0.25f}) sweep.full.push_back({{"--coverage", std::string(cov)}, {"--visibility-scale", vs}});
    sweep.quick.push_back({{"--coverage", std::string(cov)}, {"--visibility-scale", 1.0f}});
  }
  return describe<WedgeTechnique>(
      "wedges", "penumbra wedges, soft shadow volumes for spherical and rectangular lights (3.2, 4.5)",
      {.soft = true, .extrusion = true, .writes = kColor | kVisibility | kRadiance | kDepth},
      {{"depth_prepass", "depth only (also into the reduced visibility buffer)", "3.2.4"},
       {"umbra", "the light centre's z-fail volumes counted into the visibility, V = 1 - count", "3.2, 2.3.2"},
       {"wedges", "per silhouette edge a wedge adding the signed light coverage", "3.2.2 to 3.2.4; 4.5 (GS)"},
       {"lit", "visibility clamped to [0, 1], lighting, display resolve", "3.2"}},
      sweep);
}

}  // namespace penumbra::shadows
