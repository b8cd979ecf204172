// One-line draws for shader tests: a triangle, a full-screen quad, a small mesh, through a
// testkit::Frame (which owns the vertex data, so the draws can be replayed for a history).
//
//   testkit::Frame f(32, 32);
//   testkit::draw_fullscreen_quad(f, DrawState{}, MyFS{});                 // uv 0..1 over the screen
//   testkit::draw_triangle(f, DrawState{}, {{{-1, -1, 0}}, {{1, -1, 0}}, {{0, 1, 0}}}, MyFS{});
//   testkit::draw_mesh(f, state, testkit::box_mesh({0, 0, 0}, {1, 1, 1}), mvp, MyFS{});
//
// The fragment shader receives TestVaryings: clip position, world position, normal, colour, uv.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/draw.h"
#include "testing/frame.h"

namespace penumbra::testkit {

struct TestVertex {
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f, 0.0f, 1.0f};
  glm::vec4 color{1.0f};
  glm::vec2 uv{0.0f};
};

struct TestVaryings {
  glm::vec4 position;        // clip space
  glm::vec3 world;           // model * position
  glm::vec3 normal;          // mat3(model) * normal (uniform scale assumed), not normalized
  glm::vec4 color;
  glm::vec2 uv;
};

// The vertex shader of the one-line draws.
struct TestVS {
  glm::mat4 mvp{1.0f};
  glm::mat4 model{1.0f};
  TestVaryings operator()(const TestVertex& v) const {
    const glm::vec4 p(v.position, 1.0f);
    return {mvp * p, glm::vec3(model * p), glm::mat3(model) * v.normal, v.color, v.uv};
  }
};

struct TestMesh {
  std::vector<TestVertex> vertices;
  std::vector<std::uint32_t> indices;
  Topology topology = Topology::Triangles;
};

// An axis-aligned box, outward normals, counter-clockwise from outside (12 triangles).
TestMesh box_mesh(glm::vec3 centre, glm::vec3 half);
// A square in the plane y = height, facing +y, from -half to +half in x and z (2 triangles).
TestMesh plane_mesh(float height, float half);
// Two triangles covering clip space at depth z (NDC), uv (0, 0) bottom-left to (1, 1) top-right.
TestMesh fullscreen_quad_mesh(float z = 0.0f);

template <class GS, class FS>
DrawStats draw_mesh(Frame& f, const DrawState& st, const TestMesh& mesh, const glm::mat4& mvp, const GS& gs,
                    const FS& fs, const glm::mat4& model = glm::mat4(1.0f), std::string label = "mesh") {
  MeshView<TestVertex> view;
  view.vertices = f.keep(mesh.vertices);
  view.indices = f.keep(mesh.indices);
  view.topology = mesh.topology;
  return f.draw(std::move(label), st, view, TestVS{mvp, model}, gs, fs);
}

template <class FS>
DrawStats draw_mesh(Frame& f, const DrawState& st, const TestMesh& mesh, const glm::mat4& mvp, const FS& fs,
                    const glm::mat4& model = glm::mat4(1.0f), std::string label = "mesh") {
  return draw_mesh(f, st, mesh, mvp, NoGeometryShader{}, fs, model, std::move(label));
}

// One triangle; positions are clip space unless `mvp` says otherwise.
template <class FS>
DrawStats draw_triangle(Frame& f, const DrawState& st, const std::array<TestVertex, 3>& v, const FS& fs,
                        const glm::mat4& mvp = glm::mat4(1.0f)) {
  TestMesh m;
  m.vertices.assign(v.begin(), v.end());
  m.indices = {0, 1, 2};
  return draw_mesh(f, st, m, mvp, fs, glm::mat4(1.0f), "triangle");
}

template <class FS>
DrawStats draw_fullscreen_quad(Frame& f, const DrawState& st, const FS& fs, float z = 0.0f) {
  return draw_mesh(f, st, fullscreen_quad_mesh(z), glm::mat4(1.0f), fs, glm::mat4(1.0f), "full-screen quad");
}

}  // namespace penumbra::testkit
