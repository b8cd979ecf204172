// The stress matrix's scenes (issue 9), built in code: a base scene (sphere and box over a floor)
// scaled, moved, relit and re-viewed, and the degenerate-geometry casters.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "app/cli_common.h"
#include "app/stress_command.h"
#include "scene/builtin.h"
#include "scene/procedural.h"

namespace penumbra::app {

namespace {

constexpr glm::vec3 kSphereCentre{0.0f, 1.5f, 0.0f};
constexpr float kLightDistance = 8.0f;
constexpr float kElevation = 55.0f, kAzimuth = 35.0f;

scene::Object floor_object(float size) {
  scene::Object o;
  o.mesh = scene::make_plane(size, 4);
  o.mesh.name = "floor";
  o.casts_shadow = false;
  return o;
}

scene::Object caster(scene::Mesh m, const glm::mat4& t, glm::vec3 albedo = glm::vec3(0.7f)) {
  if (m.normals.size() != m.positions.size()) scene::compute_normals(m);
  scene::Object o;
  o.mesh = std::move(m);
  o.transform = t;
  o.albedo = albedo;
  return o;
}

glm::mat4 translate(glm::vec3 v) { return glm::translate(glm::mat4(1.0f), v); }

glm::vec3 light_direction(float elevation_deg, float azimuth_deg) {
  const float e = glm::radians(elevation_deg), a = glm::radians(azimuth_deg);
  return glm::vec3(std::cos(e) * std::cos(a), std::sin(e), std::cos(e) * std::sin(a));
}

scene::Scene base_scene() {
  scene::Scene s;
  s.name = "stress-base";
  s.objects.push_back(floor_object(24.0f));
  s.objects.push_back(caster(scene::make_sphere(1.0f, 24, 12), translate(kSphereCentre), glm::vec3(0.8f, 0.4f, 0.3f)));
  s.objects.push_back(caster(scene::make_box(glm::vec3(0.5f, 0.4f, 0.5f)), translate(glm::vec3(2.2f, 0.4f, -0.8f)),
                             glm::vec3(0.3f, 0.5f, 0.8f)));
  s.light.position = kSphereCentre + kLightDistance * light_direction(kElevation, kAzimuth);
  s.light.radius = 0.25f;
  s.camera.eye = glm::vec3(0.0f, 6.0f, 11.0f);
  s.camera.target = glm::vec3(0.0f, 1.0f, 0.0f);
  s.camera.near = 0.1f;
  s.camera.far = 60.0f;
  return s;
}

// world' = scale * world + offset, for every object, the camera and the light.
void transform_scene(scene::Scene& s, float scale, glm::vec3 offset) {
  const glm::mat4 t = glm::scale(translate(offset), glm::vec3(scale));
  for (auto& o : s.objects) o.transform = t * o.transform;
  s.camera.eye = s.camera.eye * scale + offset;
  s.camera.target = s.camera.target * scale + offset;
  s.camera.near *= scale;
  s.camera.far *= scale;
  s.light.position = s.light.position * scale + offset;
  s.light.radius *= scale;
  s.light.size *= scale;
  s.light.range *= scale;
}

// Replaces the casters of the base scene (the floor stays).
scene::Scene with_casters(std::vector<scene::Object> casters) {
  scene::Scene s = base_scene();
  s.objects.resize(1);
  for (auto& c : casters) s.objects.push_back(std::move(c));
  return s;
}

// A closed triangular prism along a -> b with a triangle of circumradius r as its section.
scene::Mesh make_prism(glm::vec3 a, glm::vec3 b, float r) {
  const glm::vec3 axis = glm::normalize(b - a);
  glm::vec3 u = glm::cross(axis, std::abs(axis.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0));
  u = glm::normalize(u);
  const glm::vec3 v = glm::cross(axis, u);
  scene::Mesh m;
  m.name = "prism";
  for (const glm::vec3& end : {a, b})
    for (int k = 0; k < 3; ++k) {
      const float t = 2.0f * std::numbers::pi_v<float> * static_cast<float>(k) / 3.0f;
      m.positions.push_back(end + r * (std::cos(t) * u + std::sin(t) * v));
    }
  // End caps facing -axis (at a) and +axis (at b); the ring (k, k+1) around the axis is
  // counter-clockwise seen from +axis, so the sides are (k, k+1, 3+k+1), (k, 3+k+1, 3+k) ... outward.
  m.indices = {0, 2, 1, 3, 4, 5};
  for (std::uint32_t k = 0; k < 3; ++k) {
    const std::uint32_t k1 = (k + 1) % 3;
    m.indices.insert(m.indices.end(), {k, k1, 3 + k1, k, 3 + k1, 3 + k});
  }
  return m;
}

}  // namespace

std::vector<StressPoint> stress_matrix(bool quick) {
  const int w = quick ? 64 : 320, h = quick ? 48 : 240;
  std::vector<StressPoint> pts;
  auto add = [&](const std::string& axis, const std::string& label, scene::Scene s, bool truth = false, float unit = 1.0f) {
    StressPoint p;
    p.axis = axis;
    p.label = label;
    p.scene = std::move(s);
    p.scene.name = axis + ":" + label;
    p.width = w;
    p.height = h;
    p.truth = truth;
    p.unit = unit;
    p.shadow_res = quick ? 512 : 1024;
    p.samples = quick ? 4 : 16;
    pts.push_back(std::move(p));
    return &pts.back();
  };

  // Scale: the same scene uniformly scaled with its camera and light.
  const std::vector<float> scales = quick ? std::vector<float>{1e-3f, 1.0f, 1e4f}
                                          : std::vector<float>{1e-3f, 1e-2f, 1e-1f, 1.0f, 10.0f, 1e2f, 1e3f, 1e4f};
  for (float sc : scales) {
    scene::Scene s = base_scene();
    transform_scene(s, sc, glm::vec3(0.0f));
    add("scale", fmt("%g", double(sc)), std::move(s), true, sc);
  }

  // Light distance from the sphere's centre (radius 1): almost touching .. 1e4 x the scene.
  const std::vector<float> dists = quick ? std::vector<float>{1.15f, 2e4f}
                                         : std::vector<float>{1.15f, 1.5f, 3.0f, 80.0f, 1e3f, 2e4f};
  for (float d : dists) {
    scene::Scene s = base_scene();
    s.light.position = kSphereCentre + d * light_direction(kElevation, kAzimuth);
    if (d < 2.0f) s.light.radius = 0.05f;
    add("light", fmt("distance=%g", double(d)), std::move(s), !quick || d > 2.0f);
  }
  const std::vector<float> elevs = quick ? std::vector<float>{1.0f, 90.0f} : std::vector<float>{1.0f, 5.0f, 20.0f, 45.0f, 90.0f};
  for (float e : elevs) {
    scene::Scene s = base_scene();
    s.light.position = kSphereCentre + kLightDistance * light_direction(e, kAzimuth);
    add("light", fmt("elevation=%g", double(e)), std::move(s), true);
  }
  {
    scene::Scene s = base_scene();
    s.light.type = scene::LightType::Directional;
    s.light.direction = -light_direction(kElevation, kAzimuth);
    add("light", "directional", std::move(s));
  }

  // Camera placements.
  {
    const scene::Scene b = base_scene();
    const glm::vec3 c = kSphereCentre;
    const glm::vec3 back = glm::normalize(b.camera.eye - b.camera.target);
    const glm::vec3 L = b.light.position;
    const glm::vec3 u = glm::normalize(c - L);          // the volume's axis behind the sphere
    const float dl = glm::length(c - L);
    const glm::vec3 perp = glm::normalize(glm::cross(u, glm::vec3(0, 1, 0)));
    scene::Scene s = b;
    s.camera.eye = b.camera.target + 2000.0f * back;
    s.camera.near = 1.0f;
    s.camera.far = 5000.0f;
    add("camera", "far", std::move(s), !quick);
    s = b;
    s.camera.eye = c + 2.5f * back;
    s.camera.target = c;
    s.camera.near = 0.05f;
    add("camera", "close", std::move(s), true);
    s = b;
    s.camera.eye = c + 1.1f * back;
    s.camera.target = c;
    s.camera.near = 0.3f;
    add("camera", "near-cuts-caster", std::move(s), true);
    s = b;
    const glm::vec3 axis_pt = c + 1.3f * u;
    const float cone_r = (dl + 1.3f) * std::tan(std::asin(1.0f / dl));
    s.camera.eye = axis_pt + (cone_r + 0.15f) * perp;
    s.camera.target = axis_pt;
    s.camera.near = 0.4f;
    add("camera", "near-cuts-volume", std::move(s), true);
    s = b;
    s.camera.eye = axis_pt;
    s.camera.target = glm::vec3(3.0f, 0.0f, 3.0f);
    s.camera.near = 0.05f;
    add("camera", "inside-volume", std::move(s), true);
    s = b;
    s.camera.eye = c + glm::vec3(0.2f, 0.0f, 0.1f);
    s.camera.target = glm::vec3(3.0f, 0.0f, 3.0f);
    s.camera.near = 0.05f;
    add("camera", "inside-caster", std::move(s), true);
  }

  // Projection: far plane cutting the scene, depth clamp, near from 1e-4 to 10.
  {
    scene::Scene s = base_scene();
    s.camera.far = 9.0f;
    add("projection", "far=9", std::move(s), true);
    add("projection", "sv-far=clamp", base_scene(), true)->sv_far = "clamp";
    // Depth clamp disables near clipping too: the near plane through the volumes.
    scene::Scene nc = pts[0].scene;   // placeholder replaced below
    for (const auto& p : pts)
      if (p.label == "near-cuts-volume") nc = p.scene;
    add("projection", "clamp+near-cuts-volume", std::move(nc), true)->sv_far = "clamp";
    const std::vector<float> nears = quick ? std::vector<float>{1e-4f, 10.0f} : std::vector<float>{1e-4f, 1e-2f, 1.0f, 10.0f};
    for (float n : nears) {
      s = base_scene();
      s.camera.near = n;
      add("projection", fmt("near=%g", double(n)), std::move(s), true)->depth_limit = n < 1e-3f;
    }
  }

  // Geometry.
  {
    const glm::mat4 at = translate(glm::vec3(0.0f, 1.5f, 0.0f));
    {  // zero-area triangles: repeated corners and collinear corners on a closed box
      scene::Mesh m = scene::make_box(glm::vec3(0.6f));
      m.positions.push_back(0.5f * (m.positions[0] + m.positions[1]));
      m.normals.push_back(glm::vec3(0, -1, 0));
      const auto mid = static_cast<std::uint32_t>(m.positions.size() - 1);
      m.indices.insert(m.indices.end(), {0, 0, 1, 2, 2, 2, 0, mid, 1, 3, 7, 3});
      add("geometry", "zero-area", with_casters({caster(m, at)}), true);
    }
    {  // coincident and duplicate vertices: split seams plus a second copy of every vertex
      scene::Mesh m = scene::make_box_faceted(glm::vec3(0.6f));
      const auto n = static_cast<std::uint32_t>(m.positions.size());
      for (std::uint32_t i = 0; i < n; ++i) {
        m.positions.push_back(m.positions[i]);
        m.normals.push_back(m.normals[i]);
      }
      for (std::size_t i = 0; i < m.indices.size(); i += 2) m.indices[i] += n;
      add("geometry", "duplicate-vertices", with_casters({caster(m, at)}), true);
    }
    {  // T-junction: the top face split at the midpoint M of its edge 6-7; the +z face not
      scene::Mesh m = scene::make_box(glm::vec3(0.6f));
      m.positions.push_back(0.5f * (m.positions[6] + m.positions[7]));
      m.normals.push_back(glm::vec3(0, 1, 0));
      const std::uint32_t M = 8;
      // make_box's +y face is indices 18..23: (2, 6, 7), (2, 7, 3).
      m.indices.erase(m.indices.begin() + 18, m.indices.begin() + 24);
      m.indices.insert(m.indices.end(), {2, 6, M, 2, M, 3, 3, M, 7});
      add("geometry", "t-junction-open", with_casters({caster(m, at)}), true);
      m.indices.insert(m.indices.end(), {6, 7, M});   // the zero-area triangle that closes it
      add("geometry", "t-junction-filled", with_casters({caster(m, at)}), true);
    }
    {  // needles: a prism 1e-3 thick and 4 long, and one 1e-6 thick
      std::vector<scene::Object> cs;
      cs.push_back(caster(make_prism(glm::vec3(-2.0f, 1.0f, -1.0f), glm::vec3(2.0f, 1.6f, 1.0f), 1e-3f), glm::mat4(1.0f)));
      cs.push_back(caster(make_prism(glm::vec3(-2.0f, 1.5f, 1.0f), glm::vec3(2.0f, 1.2f, -1.0f), 1e-6f), glm::mat4(1.0f)));
      cs.push_back(caster(scene::make_sphere(0.5f, 12, 6), translate(glm::vec3(0.0f, 2.5f, 0.0f))));
      add("geometry", "needles", with_casters(std::move(cs)), true);
    }
    {  // an edge pointing straight at the light: the box's edge x = z = 0 under a light on the y axis
      scene::Scene s = with_casters({caster(scene::make_box(glm::vec3(0.5f)), translate(glm::vec3(0.5f, 1.0f, 0.5f)))});
      s.light.position = glm::vec3(0.0f, 9.0f, 0.0f);
      add("geometry", "edge-at-light", std::move(s), true);
    }
    {  // very long edges, one end next to the light and the other 60 units away
      scene::Scene s = base_scene();
      s.objects.resize(1);
      const glm::vec3 L = s.light.position;
      s.objects.push_back(caster(make_prism(L - glm::vec3(0.3f, 0.5f, 0.2f), glm::vec3(-40.0f, 0.4f, -40.0f), 0.08f), glm::mat4(1.0f)));
      s.objects.push_back(caster(scene::make_sphere(1.0f, 24, 12), translate(kSphereCentre)));
      add("geometry", "long-edges", std::move(s), true);
    }
    {  // open meshes: a single quad and a hemisphere
      scene::Mesh q = scene::make_plane(1.5f, 1);
      add("geometry", "open-quad", with_casters({caster(q, at)}), true);
      scene::Mesh hs = scene::make_sphere(1.0f, 24, 12);
      std::vector<std::uint32_t> keep;
      for (std::size_t i = 0; i + 2 < hs.indices.size(); i += 3) {
        const float cy = hs.positions[hs.indices[i]].y + hs.positions[hs.indices[i + 1]].y + hs.positions[hs.indices[i + 2]].y;
        if (cy > 0.0f) keep.insert(keep.end(), {hs.indices[i], hs.indices[i + 1], hs.indices[i + 2]});
      }
      hs.indices = keep;
      add("geometry", "open-hemisphere", with_casters({caster(hs, at)}), true);
    }
    {  // an edge shared by three triangles: a fin on the box's top edge 6-7
      scene::Mesh m = scene::make_box(glm::vec3(0.6f));
      m.positions.push_back(glm::vec3(0.0f, 1.4f, 0.9f));
      m.normals.push_back(glm::vec3(0, 0, 1));
      m.indices.insert(m.indices.end(), {6, 7, 8});
      add("geometry", "three-triangle-edge", with_casters({caster(m, at)}), true);
    }
    {  // coordinates near 1e6: float spacing 1/16 there; exact algorithms must stay exact (the
       // prepared scene's floating origin, shadows::prepare)
      scene::Scene s = base_scene();
      transform_scene(s, 1.0f, glm::vec3(1e6f, 0.0f, 1e6f));
      add("geometry", "coords-1e6", std::move(s), true);
    }
    if (!quick) add("geometry", "bunny", scene::make_builtin_scene("bunny"), true);
  }

  // Resolutions, odd sizes.
  {
    struct R { int w, h; };
    const std::vector<R> rs = quick ? std::vector<R>{{16, 16}, {17, 13}, {131, 67}}
                                    : std::vector<R>{{16, 16}, {17, 13}, {640, 480}, {1001, 733}, {4096, 4096}};
    for (const R& r : rs) {
      StressPoint* p = add("resolution", std::to_string(r.w) + "x" + std::to_string(r.h), base_scene(), r.w <= 1024);
      p->width = r.w;
      p->height = r.h;
    }
  }
  return pts;
}

}  // namespace penumbra::app
