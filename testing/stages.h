// Stage helpers for unit tests: the vertex stage, primitive assembly (with adjacency) and the
// geometry stage run alone over a small mesh, with every output captured in order.
//
//   auto post_vs = testkit::vertex_stage(MyVS{mvp}, vertices);
//   auto prims   = testkit::assembled_vertices(Topology::TrianglesAdjacency, adjacency, post_vs);
//   auto gs      = testkit::geometry_stage(MySilhouetteGS{light}, Topology::TrianglesAdjacency, adjacency, post_vs);
//   EXPECT_EQ(gs.primitives.size(), 4u);
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "pipeline/assembly.h"
#include "pipeline/draw.h"
#include "pipeline/error.h"
#include "pipeline/geometry.h"

namespace penumbra::testkit {

// vs applied to each vertex, in order (the pipeline's run_vertex_stage over any container).
template <class VS, class Vertices>
auto vertex_stage(const VS& vs, const Vertices& vertices) {
  using Vertex = typename Vertices::value_type;
  return run_vertex_stage(vs, std::span<const Vertex>(vertices.data(), vertices.size()));
}

// The primitives `indices` assemble into for `topology` (GL's assembly rules, pipeline/
// assembly.h), each as its vertices in the order a geometry shader sees them: for triangles
// with adjacency (v0, a01, v1, a12, v2, a20). Throws PipelineError naming an index out of range.
template <class V>
std::vector<std::vector<V>> assembled_vertices(Topology topology, std::span<const std::uint32_t> indices,
                                               std::span<const V> vertices, const AssemblyOptions& options = {}) {
  std::vector<std::vector<V>> out;
  for (const Primitive& p : assemble(topology, indices, options)) {
    std::vector<V> prim;
    for (int k = 0; k < p.count; ++k) {
      const std::uint32_t id = p.v[static_cast<std::size_t>(k)];
      if (id >= vertices.size())
        throw PipelineError("assembled_vertices: index " + std::to_string(id) + " is out of range for " +
                            std::to_string(vertices.size()) + " vertices");
      prim.push_back(vertices[id]);
    }
    out.push_back(std::move(prim));
  }
  return out;
}
template <class V>
std::vector<std::vector<V>> assembled_vertices(Topology topology, const std::vector<std::uint32_t>& indices,
                                               const std::vector<V>& vertices, const AssemblyOptions& options = {}) {
  return assembled_vertices(topology, std::span<const std::uint32_t>(indices), std::span<const V>(vertices), options);
}

// What the geometry stage made of a whole index stream: one GeometryResult per invocation
// (primitive id = its index), and all emitted points / lines / triangles in emission order.
template <class Out>
struct GeometryCapture {
  std::vector<GeometryResult<Out>> invocations;
  std::vector<std::vector<Out>> primitives;
  int dropped = 0;   // emits past max_vertices, summed
};

// Runs gs once per assembled primitive, as Pipeline::draw does before clipping. Throws
// PipelineError when the shader's input type does not accept `topology` (GL 4.6 table 11.1).
template <class GS, class V>
GeometryCapture<geometry_output_t<GS, V>> geometry_stage(const GS& gs, Topology topology,
                                                         const std::vector<std::uint32_t>& indices,
                                                         const std::vector<V>& vertices) {
  if (!geometry_input_accepts(GS::input, topology))
    throw PipelineError(std::string("geometry_stage: geometry shader input ") + to_string(GS::input) +
                        " does not accept topology " + to_string(topology));
  GeometryCapture<geometry_output_t<GS, V>> c;
  std::uint32_t id = 0;
  for (const auto& prim : assembled_vertices(topology, indices, vertices)) {
    auto r = run_geometry_stage(gs, std::span<const V>(prim), id++);
    c.dropped += r.dropped;
    c.primitives.insert(c.primitives.end(), r.primitives.begin(), r.primitives.end());
    c.invocations.push_back(std::move(r));
  }
  return c;
}

}  // namespace penumbra::testkit
