// What a draw can record of each stage, for tests and teaching: post-vertex outputs,
// post-geometry and post-clip primitives, and every fragment that reached one pixel.
// Recording is off unless a DrawRecord is attached; when off it costs one branch per
// primitive and per covered fragment.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/fragment_ops.h"
#include "pipeline/raster.h"
#include "pipeline/topology.h"
#include "pipeline/varyings.h"

namespace penumbra {

struct RecordedVertex {
  std::uint32_t vertex_id = 0;   // index into the vertex array (post-vertex only)
  glm::vec4 position{0};         // clip space
  std::vector<float> floats;     // the whole varyings struct as floats, position included
};

struct RecordedPrimitive {
  PrimitiveKind kind = PrimitiveKind::Triangle;
  std::uint32_t primitive_id = 0;
  std::vector<RecordedVertex> vertices;
};

struct RecordedFragment {
  glm::ivec2 pixel{0};
  std::uint32_t primitive_id = 0;
  glm::vec3 barycentric{0};      // perspective-correct, over the post-clip triangle's vertices
  float depth = 0;               // window depth (clamped) that the tests saw
  bool front_facing = true;
  TestOutcome outcome = TestOutcome::Pass;
  bool shaded = false;           // the fragment shader ran
  bool discarded = false;
  bool written = false;          // passed everything and reached the colour targets
  glm::vec4 color{0};            // output 0 of the fragment shader, when shaded
  // What a pixel history needs beyond the outcome (explain, teaching): every output of the
  // shader; its inputs as floats in the varyings' layout (the interpolated values it was given)
  // and, for a shader that takes a quad, the four lanes' inputs one after another; the depth
  // buffer's value and the stencil before the test, and the stencil after it (its ops applied);
  // each colour target's value before and after the writes (blending), where written.
  std::array<glm::vec4, kMaxColorTargets> outputs{};
  std::vector<float> inputs;
  std::vector<float> quad_inputs;
  bool tested = false;           // the depth / stencil test ran (the values below are set)
  float stored_depth = 0;
  std::uint8_t stencil_before = 0, stencil_after = 0;
  std::array<glm::vec4, kMaxColorTargets> target_before{}, target_after{};
};

struct DrawRecord {
  std::optional<glm::ivec2> pixel;   // which pixel's fragments to keep
  std::vector<RecordedVertex> post_vertex;
  std::vector<RecordedPrimitive> post_geometry;
  std::vector<RecordedPrimitive> post_clip;
  std::vector<RecordedFragment> fragments;
  // Every triangle that passed setup (not culled, not degenerate, not empty in the raster
  // rect), in the order the draw set them up: the coverage the rasterizer walks, pixel by
  // pixel (covers()), for overdraw counts. Whether fragments ran is the draw's statistics'
  // business (DrawStats::fragment_work_skipped).
  std::vector<TriangleSetup> rasterized;

  void clear() { post_vertex.clear(); post_geometry.clear(); post_clip.clear(); fragments.clear(); rasterized.clear(); }
};

template <Varyings V>
RecordedVertex record_vertex(const V& v, std::uint32_t id = 0) {
  RecordedVertex r;
  r.vertex_id = id;
  r.position = v.position;
  const auto f = as_floats(v);
  r.floats.assign(f.f, f.f + VaryingLayout<V>::floats);
  return r;
}

}  // namespace penumbra
