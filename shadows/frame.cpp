// Scene preparation, camera matrices, and the unshadowed forward pass.
#include "shadows/frame.h"

#include "scene/prepare.h"

#include <chrono>
#include <stdexcept>

#include "pipeline/image_io.h"

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace penumbra::shadows {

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
    if (o.casts_shadow) {
      const scene::PreparedMesh pm = scene::prepare_mesh(o.mesh);
      d.adjacency = scene::adjacency_in_mesh_vertices(pm, o.mesh);
      d.closed = pm.edges.closed();
      d.silhouette_candidates = d.adjacency.size() / 6;
    }
    p.objects.push_back(std::move(d));
  }
  p.camera = s.camera;
  p.light = s.light;
  p.ambient = s.ambient;
  return p;
}

CameraMatrices camera_matrices(const scene::Camera& c, int width, int height) {
  CameraMatrices m;
  m.view = glm::lookAt(c.eye, c.target, c.up);
  m.projection = glm::perspective(glm::radians(c.fov_y_degrees), static_cast<float>(width) / static_cast<float>(height),
                                  c.near, c.far);
  m.view_projection = m.projection * m.view;
  return m;
}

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

void resolve_display(Framebuffer& fb, const FrameOptions&) {
  ColorTarget& lin = fb.color(2);
  ColorTarget& out = fb.color(0);
  for (int y = 0; y < fb.height(); ++y)
    for (int x = 0; x < fb.width(); ++x) {
      const glm::vec4 c = lin.load(x, y);
      if (c.a > 0.0f) out.store(x, y, glm::vec4(shaders::encode_display(glm::vec3(c)), 1.0f));
    }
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
  const auto start = std::chrono::steady_clock::now();
  const CameraMatrices cam = camera_matrices(s.camera, o.width, o.height);
  fb.clear_color(0, o.clear_color);
  if (fb.has_color(1)) fb.clear_color(1, glm::vec4(1.0f));
  fb.clear_depth(1.0f);
  DrawState st;
  st.depth.test = true;
  st.raster.cull = CullMode::Back;
  for (const auto& obj : s.objects) {
    shaders::LitVS vs{obj.model, cam.view_projection, obj.normal_matrix};
    shaders::LambertFS fs{s.light.position, s.light.color * s.light.intensity, obj.albedo, s.ambient};
    p.draw(fb, st, obj.view(), vs, fs);
  }
  t.ms.emplace_back("lit", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
}

}  // namespace penumbra::shadows
