// Small casters of every topology the techniques must survive, shared by the technique fuzz
// target (tests/fuzz/fuzz_technique.cpp) and the regression tests of its findings
// (tests/app/test_fuzz_regressions.cpp), so that a finding is rebuilt from the same meshes.
#pragma once

#include <cmath>
#include <cstdint>
#include <utility>

#include <glm/vec3.hpp>

#include "scene/mesh.h"
#include "scene/scene.h"

namespace penumbra::testing_support {

inline scene::Mesh named_with_normals(scene::Mesh m, const char* name) {
  m.name = name;
  scene::compute_normals(m);
  return m;
}

// The unit cube [-0.5, 0.5]^3, counter-clockwise seen from outside; `open`: without its +y face
// (four open edges).
inline scene::Mesh hostile_box(bool open) {
  scene::Mesh m;
  for (int i = 0; i < 8; ++i) m.positions.emplace_back((i & 1) ? 0.5f : -0.5f, (i & 2) ? 0.5f : -0.5f, (i & 4) ? 0.5f : -0.5f);
  const std::uint32_t faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (int f = 0; f < 6; ++f) {
    if (open && f == 3) continue;   // +y
    const auto* q = faces[f];
    m.indices.insert(m.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
  }
  return named_with_normals(std::move(m), open ? "open box" : "box");
}

// Three quads sharing the edge (0, -0.5, 0)-(0, 0.5, 0), 120 degrees apart: a non-manifold edge
// of six triangles.
inline scene::Mesh hostile_fin() {
  scene::Mesh m;
  m.positions = {{0.0f, -0.5f, 0.0f}, {0.0f, 0.5f, 0.0f}};
  for (int k = 0; k < 3; ++k) {
    const float a = 2.0943951f * static_cast<float>(k);
    const glm::vec3 o(0.5f * std::cos(a), 0.0f, 0.5f * std::sin(a));
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    m.positions.push_back(o + glm::vec3(0.0f, -0.5f, 0.0f));
    m.positions.push_back(o + glm::vec3(0.0f, 0.5f, 0.0f));
    m.indices.insert(m.indices.end(), {0u, base, base + 1, 0u, base + 1, 1u});
  }
  return named_with_normals(std::move(m), "fin");
}

// A 24 x 24 floor at y = 0 that receives and does not cast.
inline scene::Object hostile_floor() {
  scene::Object o;
  o.mesh.positions = {{-12.0f, 0.0f, -12.0f}, {12.0f, 0.0f, -12.0f}, {12.0f, 0.0f, 12.0f}, {-12.0f, 0.0f, 12.0f}};
  o.mesh.indices = {0, 2, 1, 0, 3, 2};
  o.mesh = named_with_normals(std::move(o.mesh), "floor");
  o.casts_shadow = false;
  return o;
}

}  // namespace penumbra::testing_support
