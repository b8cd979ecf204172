// The small meshes of the one-line draws.
#include "testing/draws.h"

namespace penumbra::testkit {

TestMesh box_mesh(glm::vec3 c, glm::vec3 h) {
  TestMesh m;
  // Per face: normal and two tangents u, v with u x v = n, so (-u-v, u-v, u+v, -u+v) is CCW
  // seen from outside.
  const glm::vec3 n[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const glm::vec3 u[6] = {{0, 1, 0}, {0, 0, 1}, {0, 0, 1}, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (int f = 0; f < 6; ++f) {
    const glm::vec3 v = glm::cross(n[f], u[f]);
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    const float s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (int k = 0; k < 4; ++k) {
      TestVertex t;
      t.position = c + h * (n[f] + s[k][0] * u[f] + s[k][1] * v);
      t.normal = n[f];
      t.uv = glm::vec2((s[k][0] + 1) * 0.5f, (s[k][1] + 1) * 0.5f);
      m.vertices.push_back(t);
    }
    for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + i);
  }
  return m;
}

TestMesh plane_mesh(float y, float half) {
  TestMesh m;
  const float s[4][2] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};  // (x, z): CCW seen from +y
  for (int k = 0; k < 4; ++k) {
    TestVertex t;
    t.position = {s[k][0] * half, y, s[k][1] * half};
    t.normal = {0, 1, 0};
    t.uv = glm::vec2((s[k][0] + 1) * 0.5f, (s[k][1] + 1) * 0.5f);
    m.vertices.push_back(t);
  }
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

TestMesh fullscreen_quad_mesh(float z) {
  TestMesh m;
  const float s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (int k = 0; k < 4; ++k) {
    TestVertex t;
    t.position = {s[k][0], s[k][1], z};
    t.uv = glm::vec2((s[k][0] + 1) * 0.5f, (s[k][1] + 1) * 0.5f);
    m.vertices.push_back(t);
  }
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

}  // namespace penumbra::testkit
