// The example project's own shaders: a toon (cel) fragment shader and an outline geometry shader
// that finds silhouette edges from triangles with adjacency.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <span>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/draw.h"
#include "testing/draws.h"

namespace consumer {

// [readme:toon-fs]
// Lambert quantized to `bands` flat tones: N.L in [0, 1] -> floor(N.L * bands) / bands, so a
// face lit at N.L = 0.8 with 4 bands gets tone 0.75.
struct ToonFS {
  glm::vec3 light_dir{0.0f, 0.0f, 1.0f};   // towards the light, normalized
  glm::vec3 color{1.0f, 0.5f, 0.2f};
  int bands = 4;

  glm::vec4 operator()(const penumbra::testkit::TestVaryings& v, const penumbra::FragCoord&) const {
    const float ndl = std::max(0.0f, glm::dot(glm::normalize(v.normal), light_dir));
    const float b = static_cast<float>(bands);
    const float tone = std::min(std::floor(ndl * b), b - 1.0f) / b;
    return glm::vec4(color * tone, 1.0f);
  }
};
// [/readme:toon-fs]

// [readme:toon-lanes]
// The same shader written once over lanes (pipeline/fragment_lanes.h): the pipeline calls it
// once per 2x2 quad (N = 4) or once per fragment (N = 1), and each lane does the operations
// of ToonFS above in the same order (glm::normalize is v * (1 / sqrt(dot(v, v)))), so the
// bytes are the same.
struct ToonLanesFS : ToonFS {
  template <int N>
  std::array<penumbra::lanes::Vec4<N>, 1> shade(const penumbra::FragmentLanes<penumbra::testkit::TestVaryings, N>& f) const {
    namespace L = penumbra::lanes;
    using F = L::Float<N>;
    const L::Vec3<N> v = f.in(&penumbra::testkit::TestVaryings::normal);
    const L::Vec3<N> n = v * (F(1.0f) / L::sqrt(L::dot(v, v)));
    const F ndl = L::max(F(0.0f), L::dot(n, L::Vec3<N>(light_dir)));
    const float b = static_cast<float>(bands);
    const F tone = L::min(L::floor(ndl * F(b)), F(b - 1.0f)) / F(b);
    return {L::Vec4<N>(L::Vec3<N>(color) * tone, F(1.0f))};
  }
};
// [/readme:toon-lanes]

struct OutlineVertex { glm::vec3 position; };
struct OutlineVaryings { glm::vec4 position; };

struct OutlineVS {
  glm::mat4 mvp{1.0f};
  OutlineVaryings operator()(const OutlineVertex& v) const { return {mvp * glm::vec4(v.position, 1.0f)}; }
};

// Twice the signed area of the projected triangle (a, b, c): > 0 is counter-clockwise, front.
inline float facing(const glm::vec4& a, const glm::vec4& b, const glm::vec4& c) {
  const glm::vec2 p = glm::vec2(a) / a.w, q = glm::vec2(b) / b.w, r = glm::vec2(c) / c.w;
  return (q.x - p.x) * (r.y - p.y) - (r.x - p.x) * (q.y - p.y);
}

// For a front-facing triangle, emits each edge whose neighbour faces away as a line: the
// silhouette outline. Input (v0, a01, v1, a12, v2, a20): the neighbour across edge i is
// (in[2i], in[2i+1], in[2i+2 mod 6]) in its own counter-clockwise order.
struct OutlineGS {
  static constexpr penumbra::Topology input = penumbra::Topology::TrianglesAdjacency;
  static constexpr penumbra::GeometryOutput output = penumbra::GeometryOutput::LineStrip;
  static constexpr int max_vertices = 6;

  void operator()(std::span<const OutlineVaryings, 6> in, penumbra::Emitter<OutlineVaryings>& out) const {
    if (facing(in[0].position, in[2].position, in[4].position) <= 0.0f) return;
    for (int e = 0; e < 3; ++e) {
      const auto& a = in[static_cast<std::size_t>(2 * e)];
      const auto& adj = in[static_cast<std::size_t>(2 * e + 1)];
      const auto& b = in[static_cast<std::size_t>((2 * e + 2) % 6)];
      if (facing(a.position, adj.position, b.position) > 0.0f) continue;
      out.emit(a);
      out.emit(b);
      out.end_primitive();
    }
  }
};

struct OutlineFS {
  glm::vec4 operator()(const OutlineVaryings&, const penumbra::FragCoord&) const { return {1, 1, 1, 1}; }
};

}  // namespace consumer
