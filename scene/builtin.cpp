// The built-in scenes. Each sets its own camera and light (no framing heuristics), so images of
// a built-in scene only change when this file does.
#include "scene/builtin.h"

#include <algorithm>
#include <array>
#include <string>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "scene/bunny.h"
#include "scene/error.h"
#include "scene/framing.h"
#include "scene/procedural.h"
#include "scene/simplify.h"

namespace penumbra::scene {

namespace {

constexpr std::array<std::string_view, 8> kNames = {"bunny", "sphere", "torus", "knot", "fence", "boxes", "slabs", "shapes"};

[[noreturn]] void fail(std::string_view name, const std::string& problem) {
  throw SceneError("built-in scene '" + std::string(name) + "'", "", problem);
}

int resolution_or(std::string_view name, int resolution, int fallback, int minimum, int maximum) {
  if (resolution == 0) return fallback;
  if (resolution < minimum || resolution > maximum)
    fail(name, "resolution must be in " + std::to_string(minimum) + ".." + std::to_string(maximum) + ", got " +
                   std::to_string(resolution));
  return resolution;
}

Object floor_object(float size) {
  Object f;
  f.mesh = make_plane(size, 8);
  f.mesh.name = "floor";
  f.albedo = glm::vec3(0.75f, 0.75f, 0.72f);
  f.casts_shadow = false;
  return f;
}

Object caster(Mesh m, glm::mat4 transform, glm::vec3 albedo) {
  Object o;
  o.mesh = std::move(m);
  o.transform = transform;
  o.albedo = albedo;
  o.casts_shadow = true;
  return o;
}

void point_light(Scene& s, glm::vec3 position, glm::vec3 aim, float radius) {
  s.light.type = LightType::Point;
  s.light.position = position;
  s.light.direction = glm::normalize(aim - position);
  s.light.right = perpendicular_right(s.light.direction);
  s.light.radius = radius;
  s.light.shape = LightShape::Sphere;
  s.light.size = glm::vec2(2.0f * radius);
}

void camera(Scene& s, glm::vec3 eye, glm::vec3 target, float near, float far) {
  s.camera.eye = eye;
  s.camera.target = target;
  s.camera.up = {0.0f, 1.0f, 0.0f};
  s.camera.fov_y_degrees = 45.0f;
  s.camera.near = near;
  s.camera.far = far;
}

const glm::mat4 I(1.0f);

// `triangles` = 0: the full bunny; otherwise the bunny casts its shadow with a mesh simplified
// by meshoptimizer toward that many triangles (silhouette LOD, report 1.3; the second mesh
// resolution of table 5.2) and receives light on its full mesh.
Scene bunny_scene(int triangles) {
  Scene s;
  s.name = "bunny";
  s.objects.push_back(floor_object(40.0f));
  Mesh m = make_bunny_mesh();
  std::optional<Mesh> lod;
  if (triangles > 0) {
    const float ratio = static_cast<float>(triangles) / static_cast<float>(m.triangle_count());
    lod = simplify_caster(m, ratio).mesh;
  }
  s.objects.push_back(caster(std::move(m), I, glm::vec3(0.82f, 0.78f, 0.70f)));
  s.objects.back().shadow_mesh = std::move(lod);
  camera(s, {1.5f, 6.5f, 13.0f}, {0.0f, 2.0f, 0.0f}, 0.5f, 60.0f);
  point_light(s, {-6.0f, 12.0f, 5.0f}, {0.0f, 2.5f, 0.0f}, 0.3f);
  return s;
}

Scene sphere_scene(int n) {
  Scene s;
  s.name = "sphere";
  s.objects.push_back(floor_object(40.0f));
  s.objects.push_back(caster(make_sphere(1.5f, 2 * n, n), glm::translate(I, {0.0f, 2.5f, 0.0f}), glm::vec3(0.85f, 0.3f, 0.25f)));
  camera(s, {0.0f, 6.0f, 12.0f}, {0.0f, 1.5f, 0.0f}, 0.5f, 60.0f);
  point_light(s, {-5.0f, 11.0f, 4.0f}, {0.0f, 2.5f, 0.0f}, 0.3f);
  return s;
}

Scene torus_scene(int n) {
  Scene s;
  s.name = "torus";
  s.objects.push_back(floor_object(40.0f));
  const glm::mat4 t = glm::rotate(glm::translate(I, {0.0f, 2.4f, 0.0f}), glm::radians(35.0f), {1.0f, 0.0f, 0.0f});
  s.objects.push_back(caster(make_torus(2.0f, 0.6f, 2 * n, n), t, glm::vec3(0.9f, 0.72f, 0.25f)));
  camera(s, {0.0f, 6.5f, 12.0f}, {0.0f, 1.5f, 0.0f}, 0.5f, 60.0f);
  point_light(s, {-5.0f, 11.0f, 4.0f}, {0.0f, 2.4f, 0.0f}, 0.3f);
  return s;
}

Scene knot_scene(int n) {
  Scene s;
  s.name = "knot";
  s.objects.push_back(floor_object(40.0f));
  // The knot's curve lies in its x-y plane; turned to lie flat, floating above the floor.
  const glm::mat4 t = glm::rotate(glm::translate(I, {0.0f, 2.5f, 0.0f}), glm::radians(-90.0f), {1.0f, 0.0f, 0.0f});
  s.objects.push_back(caster(make_torus_knot(1.3f, 0.4f, 2, 3, 8 * n, n), t, glm::vec3(0.3f, 0.6f, 0.85f)));
  camera(s, {0.0f, 7.0f, 11.0f}, {0.0f, 1.5f, 0.0f}, 0.5f, 60.0f);
  point_light(s, {-4.0f, 12.0f, 3.0f}, {0.0f, 2.5f, 0.0f}, 0.3f);
  return s;
}

Scene fence_scene(int n) {
  Scene s;
  s.name = "fence";
  s.objects.push_back(floor_object(40.0f));
  s.objects.push_back(caster(make_fence(n, std::max(2, n / 4), 8.0f, 3.0f, 0.08f), glm::translate(I, {0.0f, 0.0f, -2.0f}),
                             glm::vec3(0.6f, 0.45f, 0.3f)));
  // Light low behind the fence, so the bars' shadows stretch toward the camera.
  camera(s, {0.0f, 7.0f, 12.0f}, {0.0f, 0.8f, 0.0f}, 0.5f, 60.0f);
  point_light(s, {-1.5f, 7.0f, -9.0f}, {0.0f, 0.0f, 2.0f}, 0.3f);
  return s;
}

Scene boxes_scene() {
  Scene s;
  s.name = "boxes";
  s.objects.push_back(floor_object(40.0f));
  s.objects.push_back(caster(make_box_faceted(BoxesLayout::half), glm::translate(I, BoxesLayout::centre),
                             glm::vec3(0.25f, 0.55f, 0.85f)));
  camera(s, {0.0f, 4.0f, 7.5f}, {0.0f, 1.4f, 0.0f}, 0.5f, 60.0f);
  point_light(s, BoxesLayout::light_position, BoxesLayout::centre, BoxesLayout::light_radius);
  return s;
}

// Two square slabs whose penumbrae overlap on the floor (SlabsLayout). Faceted boxes, as the
// boxes scene's: closed once welded, with per-face normals for the lit pass. The camera looks
// from the +x, +z side, where the overlapping penumbrae of the +x edges and the crossing of the
// upper slab's +z edge fall, so neither slab hides them.
Scene slabs_scene() {
  Scene s;
  s.name = "slabs";
  s.objects.push_back(floor_object(40.0f));
  s.objects.push_back(caster(make_box_faceted(SlabsLayout::half), glm::translate(I, SlabsLayout::upper_centre),
                             glm::vec3(0.85f, 0.45f, 0.25f)));
  s.objects.back().mesh.name = "upper slab";
  s.objects.push_back(caster(make_box_faceted(SlabsLayout::half), glm::translate(I, SlabsLayout::lower_centre),
                             glm::vec3(0.25f, 0.55f, 0.85f)));
  s.objects.back().mesh.name = "lower slab";
  camera(s, {5.5f, 4.5f, 6.0f}, {0.0f, 1.1f, 0.0f}, 0.5f, 60.0f);
  const glm::vec3 mid = 0.5f * (SlabsLayout::upper_centre + SlabsLayout::lower_centre);
  point_light(s, SlabsLayout::light_position, mid, SlabsLayout::light_radius);
  return s;
}

}  // namespace

std::span<const std::string_view> builtin_scene_names() { return kNames; }

bool is_builtin_scene(std::string_view name) { return std::find(kNames.begin(), kNames.end(), name) != kNames.end(); }

Scene make_builtin_scene(std::string_view name, int resolution) {
  auto no_resolution = [&] {
    if (resolution != 0) fail(name, "has no resolution parameter (only bunny, sphere, torus, knot and fence do)");
  };
  if (name == "bunny") {
    if (resolution == 0) return bunny_scene(0);
    const int full = static_cast<int>(make_bunny_mesh().triangle_count());
    if (resolution < 64 || resolution > full)
      fail(name, "resolution " + std::to_string(resolution) + " is a target triangle count and must be in 64.." +
                     std::to_string(full) + " (the full bunny); omit it for the full bunny");
    return bunny_scene(resolution);
  }
  if (name == "sphere") return sphere_scene(resolution_or(name, resolution, 32, 2, 2048));
  if (name == "torus") return torus_scene(resolution_or(name, resolution, 32, 3, 2048));
  if (name == "knot") return knot_scene(resolution_or(name, resolution, 16, 3, 2048));
  if (name == "fence") return fence_scene(resolution_or(name, resolution, 16, 1, 100000));
  if (name == "boxes") { no_resolution(); return boxes_scene(); }
  if (name == "slabs") { no_resolution(); return slabs_scene(); }
  if (name == "shapes") {
    no_resolution();
    Scene s = make_default_scene();
    s.name = "shapes";
    // The same point light, with the direction and rect axis a soft-shadow technique reads.
    point_light(s, s.light.position, s.camera.target, s.light.radius);
    return s;
  }
  std::string known;
  for (auto k : kNames) known += (known.empty() ? "" : ", ") + std::string(k);
  fail(name, "unknown scene (built-in scenes: " + known + ")");
}

}  // namespace penumbra::scene
