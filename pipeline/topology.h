// Primitive topologies (glDrawElements modes) and what one assembled primitive holds.
#pragma once

#include <array>
#include <cstdint>

namespace penumbra {

enum class Topology : std::uint8_t {
  Points,
  Lines,
  LineStrip,
  LineLoop,
  Triangles,
  TriangleStrip,
  TriangleFan,
  LinesAdjacency,
  LineStripAdjacency,
  TrianglesAdjacency,
  TriangleStripAdjacency,
};

// What reaches clipping and rasterization: the "base" primitive kind.
enum class PrimitiveKind : std::uint8_t { Point, Line, Triangle };

const char* to_string(Topology t);

// Vertices one assembled primitive of this topology delivers to the geometry stage:
// 1, 2, 3, 4 (lines with adjacency) or 6 (triangles with adjacency).
constexpr int vertices_per_primitive(Topology t) {
  switch (t) {
    case Topology::Points: return 1;
    case Topology::Lines: case Topology::LineStrip: case Topology::LineLoop: return 2;
    case Topology::Triangles: case Topology::TriangleStrip: case Topology::TriangleFan: return 3;
    case Topology::LinesAdjacency: case Topology::LineStripAdjacency: return 4;
    case Topology::TrianglesAdjacency: case Topology::TriangleStripAdjacency: return 6;
  }
  return 0;
}

constexpr PrimitiveKind kind_of(Topology t) {
  switch (t) {
    case Topology::Points: return PrimitiveKind::Point;
    case Topology::Lines: case Topology::LineStrip: case Topology::LineLoop:
    case Topology::LinesAdjacency: case Topology::LineStripAdjacency: return PrimitiveKind::Line;
    default: return PrimitiveKind::Triangle;
  }
}

constexpr bool has_adjacency(Topology t) {
  return t == Topology::LinesAdjacency || t == Topology::LineStripAdjacency ||
         t == Topology::TrianglesAdjacency || t == Topology::TriangleStripAdjacency;
}

// One assembled primitive: vertex ids (indices into the vertex array) in the order the
// geometry stage sees them. For triangles with adjacency that is (v0, a01, v1, a12, v2, a20).
struct Primitive {
  std::array<std::uint32_t, 6> v{};
  std::uint8_t count = 0;
  // Position (in v) of the provoking vertex used for flat shading: GL's default
  // GL_LAST_VERTEX_CONVENTION (GL 4.6 §13.5, table 13.2).
  std::uint8_t provoking = 0;
};

}  // namespace penumbra
