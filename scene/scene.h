// A scene: meshes placed by transforms with a base colour, a camera and one light.
// Built-in scenes are made here and in builtin.h; glTF loading (gltf.h) fills the same structure.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "scene/mesh.h"

namespace penumbra::scene {

struct Object {
  Mesh mesh;
  glm::mat4 transform{1.0f};
  glm::vec3 albedo{0.8f};
  bool casts_shadow = true;
  // Shadow-only silhouette LOD (report 1.3): when set, a simplified mesh (scene/simplify.h) that
  // the shadow passes draw in place of `mesh` (shadow maps, volumes, wedges); the camera's passes
  // and the ray-traced truth keep `mesh`, so a receiver keeps its full surface.
  std::optional<Mesh> shadow_mesh{};
};

struct Camera {
  glm::vec3 eye{0.0f, 4.0f, 10.0f};
  glm::vec3 target{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fov_y_degrees = 45.0f;
  float near = 0.1f;
  float far = 100.0f;
};

enum class LightType { Point, Directional, Spot };

// The emitting shape of the area light that soft-shadow techniques sample (report 2.2): glTF's
// punctual lights have none, so it comes from scene defaults, the node's `extras` (gltf.h) or
// the command line, in increasing precedence.
enum class LightShape { Sphere, Rect };

const char* to_string(LightShape s);

struct Light {
  LightType type = LightType::Point;
  glm::vec3 position{4.0f, 8.0f, 4.0f};   // point / spot; directional: a stand-in far up-light
  glm::vec3 direction{-0.4f, -1.0f, -0.4f};  // directional / spot / rect: where the light travels
  glm::vec3 color{1.0f};
  float intensity = 1.0f;
  float radius = 0.2f;                    // Sphere: area-light radius for soft shadows
  LightShape shape = LightShape::Sphere;
  glm::vec2 size{0.4f, 0.4f};             // Rect: width along `right`, height along cross(right, direction)
  glm::vec3 right{1.0f, 0.0f, 0.0f};      // Rect: in-plane axis of the width, perpendicular to direction
  float inner_cone_degrees = 0.0f;        // Spot: full intensity inside this half angle
  float outer_cone_degrees = 45.0f;       // Spot: no light outside this half angle
  float range = 0.0f;                     // glTF range; 0 = unlimited
};

struct Scene {
  std::string name;
  std::vector<Object> objects;
  Camera camera;
  Light light;
  glm::vec3 ambient{0.12f};
  std::vector<std::string> warnings;      // what the loader skipped or assumed, for the user
};

// The shapes scene: a few lit shapes (sphere, box, torus) on a floor. It stays the scene of the
// frame golden test; `penumbra render` defaults to the bunny scene (builtin.h).
Scene make_default_scene();

}  // namespace penumbra::scene
