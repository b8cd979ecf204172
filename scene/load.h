// One entry point from a scene name on the command line to a Scene: a built-in name
// (builtin.h) or a .gltf / .glb path (gltf.h), then the light overrides of the command line.
#pragma once

#include <optional>
#include <string>

#include <glm/vec2.hpp>

#include "scene/gltf.h"
#include "scene/scene.h"

namespace penumbra::scene {

// The command line's area-light flags; each one set overrides scene defaults and glTF extras.
struct LightOverrides {
  std::optional<LightShape> shape;
  std::optional<float> radius;      // sphere
  std::optional<glm::vec2> size;    // rect: width, height
};

struct SceneOptions {
  int resolution = 0;               // procedural built-ins only; 0 = the scene's default
  LightOverrides light;
  FloorMode floor = FloorMode::Auto;  // glTF only: built-in scenes always have their floor
  LoadLimits limits;
};

// `spec` is a built-in scene name, or a path ending in .gltf or .glb (case-insensitive).
// Anything else is refused with a SceneError that lists the choices.
Scene load_scene(const std::string& spec, const SceneOptions& options = {});

// Applies overrides to a light; throws SceneError for non-positive or non-finite sizes.
void apply_light_overrides(Light& light, const LightOverrides& o);

}  // namespace penumbra::scene
