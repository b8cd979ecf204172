// Scene preparation, camera matrices, and the unshadowed forward pass.
#include "shadows/frame.h"
#include "shadows/frame_skeleton.h"
#include "shadows/technique.h"

#include "scene/prepare.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "pipeline/draw_profile.h"
#include "shaders/camera_depth.h"
#include "pipeline/image_io.h"

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace penumbra::shadows {

namespace {

// A floating origin (issue 9): far from the world origin, float coordinates are coarse (spacing
// 1/16 at 1e6) and every float transform cancels a large translation against a large position
// (the view matrix's translation against the world position), so a scene near 1e6 lost ~4% of
// its shadow pixels. When the casters' and receivers' bounding box lies farther from the origin
// than kRebaseRadii of its own radii, the prepared scene is moved (in double) so that its origin
// is the box centre rounded to a power-of-two grid near the radius; rendering is translation
// invariant, and the model translations, the camera and the light then hold small, exact
// differences. Scenes near the origin are left alone bit for bit.
constexpr double kRebaseRadii = 64.0;

void rebase_origin(PreparedScene& p, const scene::Scene& s) {
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const auto& o : s.objects) {
    const glm::dmat4 m(o.transform);
    for (const auto& v : o.mesh.positions) {
      const glm::dvec3 w(m * glm::dvec4(glm::dvec3(v), 1.0));
      lo = glm::min(lo, w);
      hi = glm::max(hi, w);
    }
  }
  if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) return;   // no vertices, or not finite
  const glm::dvec3 c = 0.5 * (lo + hi);
  const double r = 0.5 * glm::length(hi - lo);
  const double far = std::max({std::abs(c.x), std::abs(c.y), std::abs(c.z)});
  if (!std::isfinite(far) || far <= kRebaseRadii * std::max(r, 1e-30)) return;
  const double grid = std::ldexp(1.0, std::ilogb(std::max(r, 1e-30)));
  const glm::dvec3 origin = glm::round(c / grid) * grid;
  const glm::dmat4 to_local = glm::translate(glm::dmat4(1.0), -origin);
  for (auto& d : p.objects) d.model = glm::mat4(to_local * glm::dmat4(d.model));
  auto move = [&](glm::vec3& v) { v = glm::vec3(glm::dvec3(v) - origin); };
  move(p.camera.eye);
  move(p.camera.target);
  move(p.light.position);
  p.origin = origin;
}

}  // namespace

PreparedScene prepare(const scene::Scene& s) {
  PreparedScene p;
  for (const auto& o : s.objects) {
    DrawableObject d;
    d.vertices.reserve(o.mesh.positions.size());
    for (std::size_t i = 0; i < o.mesh.positions.size(); ++i)
      d.vertices.push_back({o.mesh.positions[i], i < o.mesh.normals.size() ? o.mesh.normals[i] : glm::vec3(0, 1, 0)});
    d.indices = o.mesh.indices;
    d.model = o.transform;
    d.normal_matrix = glm::inverseTranspose(glm::mat3(o.transform));
    d.albedo = o.albedo;
    d.casts_shadow = o.casts_shadow;
    if (o.casts_shadow && o.shadow_mesh && !o.shadow_mesh->indices.empty()) {
      const scene::Mesh& lod = *o.shadow_mesh;
      for (std::size_t i = 0; i < lod.positions.size(); ++i)
        d.lod_vertices.push_back({lod.positions[i], i < lod.normals.size() ? lod.normals[i] : glm::vec3(0, 1, 0)});
      d.lod_indices = lod.indices;
    }
    if (o.casts_shadow) {
      const scene::Mesh& cm = d.has_lod() ? *o.shadow_mesh : o.mesh;
      const scene::PreparedMesh pm = scene::prepare_mesh(cm);
      d.adjacency = scene::adjacency_in_mesh_vertices(pm, cm);
      d.closed = pm.edges.closed();
      const std::size_t n = d.adjacency.size() / 6;
      d.caster_triangles.resize(3 * n);
      for (std::size_t t = 0; t < n; ++t)
        for (std::size_t k = 0; k < 3; ++k) d.caster_triangles[3 * t + k] = d.adjacency[6 * t + 2 * k];
      d.edges = scene::build_edge_list(pm.triangles);
      for (auto& v : d.edges.ends) v = pm.first[v];
      d.two_sided = pm.edges.open_slots > 0;
      if (d.two_sided) {
        d.adjacency.reserve(12 * n);
        for (std::size_t t = 0; t < n; ++t) {
          const std::uint32_t* a = d.adjacency.data() + 6 * t;
          const std::uint32_t r[6] = {a[0], a[5], a[4], a[3], a[2], a[1]};
          d.adjacency.insert(d.adjacency.end(), r, r + 6);
        }
      }
      d.silhouette_candidates = d.adjacency.size() / 6;
    }
    p.objects.push_back(std::move(d));
  }
  p.camera = s.camera;
  p.light = s.light;
  p.ambient = s.ambient;
  rebase_origin(p, s);
  return p;
}

CameraMatrices camera_matrices(const scene::Camera& c, int width, int height) {
  CameraMatrices m;
  m.view = glm::lookAt(c.eye, c.target, c.up);
  // Reversed Z in GL_ZERO_TO_ONE (shaders/camera_depth.h): glm's zero-to-one projection with
  // near and far swapped maps the near plane to 1 and the far plane to 0.
  m.projection = glm::perspectiveRH_ZO(glm::radians(c.fov_y_degrees), static_cast<float>(width) / static_cast<float>(height),
                                       c.far, c.near);
  m.view_projection = m.projection * m.view;
  m.ndc_near_z = 1.0f;
  m.ndc_far_z = 0.0f;
  return m;
}

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

double PassTimes::total() const {
  double t = 0.0;
  for (const auto& entry : ms) t += entry.second;
  return t;
}

Framebuffer make_frame_buffer(int width, int height) {
  FramebufferDesc d;
  d.width = width;
  d.height = height;
  d.color = {ColorFormat::RGBA8, ColorFormat::R32F, ColorFormat::RGBA32F};
  return Framebuffer(d);
}

void resolve_display(Pipeline& p, Framebuffer& fb, const FrameOptions&) {
  const draw_profile::Scope prof(draw_profile::kResolve);
  ColorTarget& lin = fb.color(2);
  ColorTarget& out = fb.color(0);
  // One task per 64x64 tile on the pipeline's threads: each pixel is converted on its own, so
  // the split changes no byte; at 1920x1080 the serial loop was 5 % of a 1-thread sv-zpass
  // frame (bench/RESULTS.md, thread scaling outside the draw). A direct write: the tiles of
  // target 0 it stores to are marked for touched-only clears, after the tasks, in tile order.
  constexpr int T = Framebuffer::kTouchTile;
  const int tw = (fb.width() + T - 1) / T, th = (fb.height() + T - 1) / T;
  std::vector<std::uint8_t> wrote(static_cast<std::size_t>(tw) * static_cast<std::size_t>(th), 0);
  p.parallel_for(wrote.size(), [&](std::size_t i) {
    const int tx = static_cast<int>(i % static_cast<std::size_t>(tw)), ty = static_cast<int>(i / static_cast<std::size_t>(tw));
    for (int y = ty * T; y < std::min(fb.height(), ty * T + T); ++y)
      for (int x = tx * T; x < std::min(fb.width(), tx * T + T); ++x) {
        const glm::vec4 c = lin.load(x, y);
        if (c.a > 0.0f) {
          out.store(x, y, glm::vec4(shaders::encode_display(glm::vec3(c)), 1.0f));
          wrote[i] = 1;
        }
      }
  }, draw_profile::kResolve);
  for (std::size_t i = 0; i < wrote.size(); ++i)
    if (wrote[i]) fb.mark_touched(1u, static_cast<int>(i % static_cast<std::size_t>(tw)), static_cast<int>(i / static_cast<std::size_t>(tw)));
  if (DrawObserver* obs = p.observer()) obs->after_command(&fb, "display resolve: radiance (target 2) encoded into colour 0 where covered");
}

void write_stencil_png(const std::string& path, const Framebuffer& fb) {
  if (!fb.has_stencil()) throw std::invalid_argument("write_stencil_png: the framebuffer has no stencil buffer");
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(fb.width()) * fb.height() * 4);
  for (std::size_t i = 0; i < fb.stencil_data().size(); ++i) {
    const bool zero = fb.stencil_data()[i] == 0;
    rgba[4 * i + 0] = zero ? 0 : 220;
    rgba[4 * i + 1] = zero ? 200 : 0;
    rgba[4 * i + 2] = 0;
    rgba[4 * i + 3] = 255;
  }
  write_png(path, rgba.data(), fb.width(), fb.height());
}

void render_unshadowed(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const FrameOptions& o, PassTimes& t) {
  FrameSkeleton f(p, fb, o, t, 0, "the unshadowed frame");
  f.pass("lit", [&] {
    const CameraMatrices cam = f.camera(s.camera);
    f.clear(kColor | kVisibility | kDepth);
    DrawState st = shaders::camera_depth::camera_state();
    st.depth.test = true;
    st.raster.cull = CullMode::Back;
    for (const auto& obj : s.objects) {
      shaders::LitVS vs{obj.model, cam.view_projection, obj.normal_matrix};
      shaders::LambertFS fs{s.light.position, s.light.color * s.light.intensity, obj.albedo, s.ambient};
      p.draw(fb, st, obj.view(), vs, fs);
    }
  });
}

namespace {
struct NoSettings {};

// `--algo none`.
class UnshadowedTechnique final : public TechniqueWith<NoSettings> {
 public:
  UnshadowedTechnique() : TechniqueWith(knobs()) {}
  static const KnobList<NoSettings>& knobs() {
    static const KnobList<NoSettings> k;
    return k;
  }
  void prepare(const PreparedScene&) override {}
  void render(TechniqueFrame& f) override { render_unshadowed(f.pipeline, f.fb, f.scene, f.options, f.times); }
};
}  // namespace

TechniqueInfo unshadowed_technique() {
  return describe<UnshadowedTechnique>("none", "no shadows: one Lambert-lit pass", {}, {{"lit", "clear, then the lit pass with depth test", ""}});
}

}  // namespace penumbra::shadows
