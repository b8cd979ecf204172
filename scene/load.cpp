// Scene selection by name or path, and the command line's light overrides.
#include "scene/load.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "scene/builtin.h"
#include "scene/error.h"

namespace penumbra::scene {

namespace {

bool ends_with_ci(const std::string& s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  return std::equal(suffix.begin(), suffix.end(), s.end() - static_cast<std::ptrdiff_t>(suffix.size()),
                    [](char a, char b) { return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b)); });
}

}  // namespace

void apply_light_overrides(Light& l, const LightOverrides& o) {
  if (o.radius && !(std::isfinite(*o.radius) && *o.radius > 0.0f))
    throw SceneError("--light-radius", "", "must be a positive number");
  if (o.size && !(std::isfinite(o.size->x) && std::isfinite(o.size->y) && o.size->x > 0.0f && o.size->y > 0.0f))
    throw SceneError("--light-size", "", "width and height must be positive numbers");
  if (o.shape) l.shape = *o.shape;
  if (o.radius) l.radius = *o.radius;
  if (o.size) l.size = *o.size;
}

Scene load_scene(const std::string& spec, const SceneOptions& options) {
  Scene s;
  if (is_builtin_scene(spec)) {
    s = make_builtin_scene(spec, options.resolution);
  } else if (ends_with_ci(spec, ".gltf") || ends_with_ci(spec, ".glb")) {
    if (options.resolution != 0) throw SceneError(spec, "", "--resolution applies to procedural built-in scenes only");
    GltfOptions g;
    g.limits = options.limits;
    g.floor = options.floor;
    s = load_gltf(spec, g);
  } else {
    std::string known;
    for (auto k : builtin_scene_names()) known += std::string(k) + "|";
    throw SceneError(spec, "", "unknown scene: expected " + known + "PATH.gltf|PATH.glb");
  }
  apply_light_overrides(s.light, options.light);
  return s;
}

}  // namespace penumbra::scene
