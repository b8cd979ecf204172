// Scene preparation, camera matrices, and the unshadowed forward pass.
#include "shadows/frame.h"

#include <chrono>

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
  d.color = {ColorFormat::RGBA8, ColorFormat::R32F};
  return Framebuffer(d);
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
