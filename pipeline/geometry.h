// The geometry stage: EmitVertex / EndPrimitive for C++ geometry shaders (GL 4.6 §11.3).
//
// A geometry shader is a struct with
//   static constexpr Topology input;          // Points, Lines, LinesAdjacency, Triangles, TrianglesAdjacency
//   static constexpr GeometryOutput output;   // Points, LineStrip, TriangleStrip
//   static constexpr int max_vertices;        // layout(max_vertices = N)
//   using Output = SomeVaryings;              // optional; defaults to the input varyings
//   void operator()(std::span<const In, N> in, Emitter<Output>& out) const;
//   // or (span, Emitter&, std::uint32_t primitive_id) to read gl_PrimitiveIDIn
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "pipeline/error.h"
#include "pipeline/topology.h"
#include "pipeline/varyings.h"

namespace penumbra {

enum class GeometryOutput : std::uint8_t { Points, LineStrip, TriangleStrip };

template <class Out>
class Emitter {
 public:
  explicit Emitter(int max_vertices) : max_vertices_(max_vertices) {}

  // EmitVertex(): emits past max_vertices have no effect (GL 4.6 §11.3.4.1 leaves them
  // undefined; we drop them and count them).
  void emit(const Out& v) {
    if (emitted_ >= max_vertices_) { ++dropped_; return; }
    ++emitted_;
    vertices_.push_back(v);
    ++open_;
  }
  // EndPrimitive(): closes the current strip; an empty one is nothing.
  void end_primitive() {
    if (open_ > 0) strips_.push_back({static_cast<std::uint32_t>(vertices_.size()) - open_, open_});
    open_ = 0;
  }

  struct Strip { std::uint32_t first, count; };
  const std::vector<Out>& vertices() const { return vertices_; }
  const std::vector<Strip>& strips() const { return strips_; }
  int emitted() const { return emitted_; }
  int dropped() const { return dropped_; }

  // Start a new invocation, keeping capacity (no allocation per primitive).
  void reset() { vertices_.clear(); strips_.clear(); open_ = 0; emitted_ = 0; dropped_ = 0; }
  void finish() { end_primitive(); }

 private:
  int max_vertices_;
  int emitted_ = 0, dropped_ = 0;
  std::uint32_t open_ = 0;
  std::vector<Out> vertices_;
  std::vector<Strip> strips_;
};

template <class GS, class In>
struct GeometryOutputType { using type = In; };
template <class GS, class In>
  requires requires { typename GS::Output; }
struct GeometryOutputType<GS, In> { using type = typename GS::Output; };
template <class GS, class In>
using geometry_output_t = typename GeometryOutputType<GS, In>::type;

// The draw topologies a geometry shader's input type accepts (GL 4.6 table 11.1).
constexpr bool geometry_input_accepts(Topology gs_input, Topology draw) {
  switch (gs_input) {
    case Topology::Points: return draw == Topology::Points;
    case Topology::Lines:
      return draw == Topology::Lines || draw == Topology::LineStrip || draw == Topology::LineLoop;
    case Topology::LinesAdjacency:
      return draw == Topology::LinesAdjacency || draw == Topology::LineStripAdjacency;
    case Topology::Triangles:
      return draw == Topology::Triangles || draw == Topology::TriangleStrip || draw == Topology::TriangleFan;
    case Topology::TrianglesAdjacency:
      return draw == Topology::TrianglesAdjacency || draw == Topology::TriangleStripAdjacency;
    default: return false;
  }
}

constexpr PrimitiveKind kind_of(GeometryOutput o) {
  switch (o) {
    case GeometryOutput::Points: return PrimitiveKind::Point;
    case GeometryOutput::LineStrip: return PrimitiveKind::Line;
    case GeometryOutput::TriangleStrip: return PrimitiveKind::Triangle;
  }
  return PrimitiveKind::Triangle;
}

// Invokes gs once on `in` (exactly vertices_per_primitive(GS::input) vertices).
template <class GS, class In>
void invoke_geometry_shader(const GS& gs, std::span<const In> in, Emitter<geometry_output_t<GS, In>>& out,
                            std::uint32_t primitive_id) {
  constexpr int N = vertices_per_primitive(GS::input);
  if (in.size() != static_cast<std::size_t>(N))
    throw PipelineError("geometry shader expects " + std::to_string(N) + " input vertices, got " +
                        std::to_string(in.size()));
  std::span<const In, N> fixed(in.data(), N);
  if constexpr (requires { gs(fixed, out, primitive_id); }) gs(fixed, out, primitive_id);
  else gs(fixed, out);
  out.finish();
}

// Calls f(i0, i1, i2, provoking) for each triangle of each emitted strip, in emission order.
// Strip triangle i is (i, i+1, i+2) for even i and (i+1, i, i+2) for odd i, so every
// triangle keeps the strip's facing (GL 4.6 §10.1.8); incomplete strips yield nothing.
template <class Out, class F>
void for_each_emitted_primitive(const Emitter<Out>& e, GeometryOutput output, F&& f) {
  for (const auto& s : e.strips()) {
    const std::uint32_t b = s.first;
    switch (output) {
      case GeometryOutput::Points:
        for (std::uint32_t i = 0; i < s.count; ++i) f(b + i, b + i, b + i, b + i);
        break;
      case GeometryOutput::LineStrip:
        for (std::uint32_t i = 0; i + 1 < s.count; ++i) f(b + i, b + i + 1, b + i + 1, b + i + 1);
        break;
      case GeometryOutput::TriangleStrip:
        for (std::uint32_t i = 0; i + 2 < s.count; ++i) {
          if (i % 2 == 0) f(b + i, b + i + 1, b + i + 2, b + i + 2);
          else f(b + i + 1, b + i, b + i + 2, b + i + 2);
        }
        break;
    }
  }
}

// The geometry stage on its own, for unit tests: what one invocation emitted, as strips and
// as the points / lines / triangles they decompose into.
template <class Out>
struct GeometryResult {
  std::vector<Out> vertices;
  std::vector<std::vector<Out>> strips;
  std::vector<std::vector<Out>> primitives;  // 1, 2 or 3 vertices each
  int dropped = 0;
};

template <class GS, class In>
GeometryResult<geometry_output_t<GS, In>> run_geometry_stage(const GS& gs, std::span<const In> in,
                                                             std::uint32_t primitive_id = 0) {
  using Out = geometry_output_t<GS, In>;
  Emitter<Out> e(GS::max_vertices);
  invoke_geometry_shader(gs, in, e, primitive_id);
  GeometryResult<Out> r;
  r.vertices = e.vertices();
  r.dropped = e.dropped();
  for (const auto& s : e.strips())
    r.strips.emplace_back(e.vertices().begin() + s.first, e.vertices().begin() + s.first + s.count);
  for_each_emitted_primitive(e, GS::output, [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t) {
    const auto& v = e.vertices();
    switch (GS::output) {
      case GeometryOutput::Points: r.primitives.push_back({v[a]}); break;
      case GeometryOutput::LineStrip: r.primitives.push_back({v[a], v[b]}); break;
      case GeometryOutput::TriangleStrip: r.primitives.push_back({v[a], v[b], v[c]}); break;
    }
  });
  return r;
}

}  // namespace penumbra
