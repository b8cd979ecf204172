// libFuzzer target: every registered technique on a small random scene, through the stress
// matrix's own checks (app::run_stress_point, app/stress_command.h). The bytes choose up to three
// casters, each a closed box, an open box (its top missing: open edges), a non-manifold fin
// (three quads on one edge) or a soup of up to eight triangles (degenerate ones included), each
// placed, scaled and turned; a floor; a sphere or rect light of any size; a camera, its near
// plane and the volumes' far convention. Invariants (a violation is __builtin_trap(), which
// libFuzzer reports as a crash):
//   finite       no NaN / Inf in the visibility, radiance and depth buffers (design contract 3)
//   range        visibility and depth in [0, 1]
//   determinism  every buffer byte-identical at 1, 2 and 3 threads (contract 1)
//   cpu=gs       the CPU and geometry-shader extrusions bit-identical (volumes, accum, wedges)
//   zpass=zfail  z-pass's stencil mask equal to z-fail's where the eye and its near rectangle lie
//                outside every volume
//   threw        no exception: the scene is valid by construction.
// Accuracy against the ray-traced truth is the stress matrix's and the benches' business, not
// an invariant of random scenes, so those findings are not checked here.
// FUZZ_TECHNIQUE_VERBOSE=1 prints the decoded scene and every failure.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fuzzer/FuzzedDataProvider.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "app/render_algo.h"
#include "app/stress_command.h"
#include "scene/mesh.h"
#include "scene/scene.h"
#include "tests/support/hostile_meshes.h"

using namespace penumbra;

namespace {

bool verbose() {
  static const bool v = std::getenv("FUZZ_TECHNIQUE_VERBOSE") != nullptr;
  return v;
}

template <class T, std::size_t N>
T pick(FuzzedDataProvider& d, const T (&table)[N]) {
  return table[d.ConsumeIntegralInRange<std::size_t>(0, N - 1)];
}

constexpr float kCoord[] = {-1.0f, -0.5f, -0.25f, 0.0f, 0.25f, 0.5f, 1.0f, 1e-3f, -1e-3f, 0.7071f};

// Up to eight triangles from a table of coordinates: repeated and collinear vertices included.
scene::Mesh soup(FuzzedDataProvider& d) {
  scene::Mesh m;
  const int n = d.ConsumeIntegralInRange(1, 8);
  for (int t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) {
      m.positions.emplace_back(pick(d, kCoord), pick(d, kCoord), pick(d, kCoord));
      m.indices.push_back(static_cast<std::uint32_t>(m.indices.size()));
    }
  return testing_support::named_with_normals(std::move(m), "soup");
}

app::StressPoint decode(FuzzedDataProvider& d) {
  app::StressPoint pt;
  pt.axis = "fuzz";
  pt.label = "fuzz";
  pt.width = 24;
  pt.height = 18;
  pt.shadow_res = 256;
  pt.samples = 4;
  pt.truth = false;
  scene::Scene& s = pt.scene;
  s.name = "fuzz";
  s.objects.push_back(testing_support::hostile_floor());
  const int casters = d.ConsumeIntegralInRange(1, 3);
  for (int c = 0; c < casters; ++c) {
    scene::Object o;
    switch (d.ConsumeIntegralInRange(0, 3)) {
      case 0: o.mesh = testing_support::hostile_box(false); break;
      case 1: o.mesh = testing_support::hostile_box(true); break;
      case 2: o.mesh = testing_support::hostile_fin(); break;
      default: o.mesh = soup(d); break;
    }
    static constexpr float kScale[] = {0.25f, 1.0f, 2.0f, 3.0f};
    static constexpr float kAngle[] = {0.0f, 0.3f, 0.7853982f, 1.5707964f, 2.5f};
    const glm::vec3 at(2.0f * pick(d, kCoord), 0.5f + 2.0f * std::fabs(pick(d, kCoord)), 2.0f * pick(d, kCoord));
    o.transform = glm::rotate(glm::scale(glm::translate(glm::mat4(1.0f), at), glm::vec3(pick(d, kScale))), pick(d, kAngle),
                              glm::normalize(glm::vec3(pick(d, kCoord), 1.0f, pick(d, kCoord))));
    s.objects.push_back(std::move(o));
  }
  static constexpr float kHeight[] = {3.0f, 6.0f, 9.0f, 20.0f};
  static constexpr float kRadius[] = {0.05f, 0.2f, 0.6f, 1.5f, 3.0f};
  s.light.type = scene::LightType::Point;
  s.light.position = glm::vec3(6.0f * pick(d, kCoord), pick(d, kHeight), 6.0f * pick(d, kCoord));
  s.light.shape = d.ConsumeBool() ? scene::LightShape::Rect : scene::LightShape::Sphere;
  s.light.radius = pick(d, kRadius);
  s.light.size = glm::vec2(2.0f * pick(d, kRadius), 2.0f * pick(d, kRadius));
  // A rect light faces the casters' neighbourhood; `right` is perpendicular to its direction.
  s.light.direction = glm::normalize(glm::vec3(0.0f, 1.0f, 0.0f) - s.light.position);
  glm::vec3 right = glm::cross(s.light.direction, glm::vec3(0.0f, 0.0f, 1.0f));
  if (glm::length(right) < 1e-3f) right = glm::cross(s.light.direction, glm::vec3(1.0f, 0.0f, 0.0f));
  s.light.right = glm::normalize(right);
  static constexpr float kEyeY[] = {0.5f, 2.0f, 5.0f, 10.0f};
  static constexpr float kDist[] = {4.0f, 8.0f, 14.0f};
  static constexpr float kNear[] = {0.01f, 0.1f, 0.5f, 2.0f};
  const float dist = pick(d, kDist);
  s.camera.eye = glm::vec3(dist * pick(d, kCoord), pick(d, kEyeY), dist * (d.ConsumeBool() ? 1.0f : -1.0f));
  s.camera.target = glm::vec3(pick(d, kCoord), 1.0f, pick(d, kCoord));
  s.camera.near = pick(d, kNear);
  s.camera.far = 100.0f;
  pt.sv_far = d.ConsumeBool() ? "infinite" : "clamp";
  return pt;
}

bool is_invariant(const std::string& failure) {
  for (const char* k : {"finite:", "range:", "determinism:", "cpu=gs:", "zpass=zfail:", "threw:"})
    if (failure.rfind(k, 0) == 0) return true;
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider d(data, size);
  const app::StressPoint pt = decode(d);
  if (verbose()) {
    std::fprintf(stderr, "fuzz_technique: %zu objects, light (%g, %g, %g) %s r %g, eye (%g, %g, %g), near %g, far %s\n",
                 pt.scene.objects.size(), pt.scene.light.position.x, pt.scene.light.position.y, pt.scene.light.position.z,
                 pt.scene.light.shape == scene::LightShape::Rect ? "rect" : "sphere", pt.scene.light.radius, pt.scene.camera.eye.x,
                 pt.scene.camera.eye.y, pt.scene.camera.eye.z, pt.scene.camera.near, pt.sv_far.c_str());
    // Exact values (C hex floats), so that a finding can be rebuilt in a regression test.
    const auto& L = pt.scene.light;
    const auto& C = pt.scene.camera;
    std::fprintf(stderr, "  light position {%a, %a, %a} radius %a size {%a, %a} direction {%a, %a, %a} right {%a, %a, %a}\n",
                 L.position.x, L.position.y, L.position.z, L.radius, L.size.x, L.size.y, L.direction.x, L.direction.y,
                 L.direction.z, L.right.x, L.right.y, L.right.z);
    std::fprintf(stderr, "  camera eye {%a, %a, %a} target {%a, %a, %a} near %a\n", C.eye.x, C.eye.y, C.eye.z, C.target.x, C.target.y,
                 C.target.z, C.near);
    for (const auto& o : pt.scene.objects) {
      std::fprintf(stderr, "  %s, %zu triangles, transform", o.mesh.name.c_str(), o.mesh.triangle_count());
      for (int c = 0; c < 4; ++c) std::fprintf(stderr, " {%a, %a, %a, %a}", o.transform[c].x, o.transform[c].y, o.transform[c].z, o.transform[c].w);
      std::fprintf(stderr, "\n");
      if (o.mesh.name == "soup")
        for (const auto& v : o.mesh.positions) std::fprintf(stderr, "    {%a, %a, %a}\n", v.x, v.y, v.z);
    }
  }
  for (const std::string& algo : app::algorithm_names()) {
    const app::StressResult r = app::run_stress_point(pt, algo, 2);
    for (const std::string& f : r.failures) {
      if (verbose()) std::fprintf(stderr, "  %s: %s\n", algo.c_str(), f.c_str());
      if (is_invariant(f)) {
        std::fprintf(stderr, "fuzz_technique: %s broke an invariant: %s\n", algo.c_str(), f.c_str());
        __builtin_trap();
      }
    }
  }
  return 0;
}
