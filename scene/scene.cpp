// The shapes scene of the frame golden test, and light-shape names.
#include "scene/scene.h"

#include <glm/gtc/matrix_transform.hpp>

#include "scene/procedural.h"

namespace penumbra::scene {

const char* to_string(LightShape s) {
  switch (s) {
    case LightShape::Sphere: return "sphere";
    case LightShape::Rect: return "rect";
  }
  return "?";
}

Scene make_default_scene() {
  Scene s;
  s.name = "default";
  Object floor{make_plane(16.0f, 8), glm::mat4(1.0f), glm::vec3(0.75f, 0.75f, 0.72f), false};
  s.objects.push_back(floor);
  s.objects.push_back({make_sphere(1.0f, 48, 24), glm::translate(glm::mat4(1.0f), {-2.2f, 1.0f, 0.0f}),
                       glm::vec3(0.85f, 0.25f, 0.2f), true});
  s.objects.push_back({make_box_faceted(glm::vec3(0.8f)),
                       glm::rotate(glm::translate(glm::mat4(1.0f), {0.6f, 0.8f, -1.2f}), glm::radians(30.0f), {0, 1, 0}),
                       glm::vec3(0.25f, 0.55f, 0.85f), true});
  s.objects.push_back({make_torus(0.9f, 0.3f, 48, 24),
                       glm::rotate(glm::translate(glm::mat4(1.0f), {2.4f, 0.9f, 1.2f}), glm::radians(70.0f), {1, 0, 0}),
                       glm::vec3(0.9f, 0.75f, 0.25f), true});
  s.camera.eye = {0.0f, 5.0f, 9.0f};
  s.camera.target = {0.0f, 0.6f, 0.0f};
  s.light.position = {-3.0f, 7.0f, 4.0f};
  return s;
}

}  // namespace penumbra::scene
