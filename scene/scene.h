// A scene: meshes placed by transforms with a base colour, a camera and one light.
// Built-in scenes are made here; glTF loading (issue 3) fills the same structure.
#pragma once

#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "scene/mesh.h"

namespace penumbra::scene {

struct Object {
  Mesh mesh;
  glm::mat4 transform{1.0f};
  glm::vec3 albedo{0.8f};
  bool casts_shadow = true;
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

struct Light {
  LightType type = LightType::Point;
  glm::vec3 position{4.0f, 8.0f, 4.0f};   // point / spot
  glm::vec3 direction{-0.4f, -1.0f, -0.4f};  // directional / spot: where the light travels
  glm::vec3 color{1.0f};
  float intensity = 1.0f;
  float radius = 0.2f;                    // area-light size for soft shadows
};

struct Scene {
  std::string name;
  std::vector<Object> objects;
  Camera camera;
  Light light;
  glm::vec3 ambient{0.12f};
};

// The built-in default scene: a few lit shapes (sphere, box, torus) on a floor.
Scene make_default_scene();

}  // namespace penumbra::scene
