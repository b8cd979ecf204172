// Primitive assembly for every GL topology, including both adjacency forms and restart.
#include "pipeline/assembly.h"

#include <numeric>

namespace penumbra {

const char* to_string(Topology t) {
  switch (t) {
    case Topology::Points: return "points";
    case Topology::Lines: return "lines";
    case Topology::LineStrip: return "line_strip";
    case Topology::LineLoop: return "line_loop";
    case Topology::Triangles: return "triangles";
    case Topology::TriangleStrip: return "triangle_strip";
    case Topology::TriangleFan: return "triangle_fan";
    case Topology::LinesAdjacency: return "lines_adjacency";
    case Topology::LineStripAdjacency: return "line_strip_adjacency";
    case Topology::TrianglesAdjacency: return "triangles_adjacency";
    case Topology::TriangleStripAdjacency: return "triangle_strip_adjacency";
  }
  return "?";
}

namespace {

Primitive make(std::initializer_list<std::uint32_t> ids, std::uint8_t provoking) {
  Primitive p;
  for (std::uint32_t id : ids) p.v[p.count++] = id;
  p.provoking = provoking;
  return p;
}

// Assembles one run of indices that contains no restart index.
void assemble_run(Topology t, std::span<const std::uint32_t> s, std::vector<Primitive>& out) {
  const std::size_t n = s.size();
  switch (t) {
    case Topology::Points:
      for (std::size_t i = 0; i < n; ++i) out.push_back(make({s[i]}, 0));
      break;
    case Topology::Lines:
      for (std::size_t i = 0; i + 1 < n; i += 2) out.push_back(make({s[i], s[i + 1]}, 1));
      break;
    case Topology::LineStrip:
      for (std::size_t i = 0; i + 1 < n; ++i) out.push_back(make({s[i], s[i + 1]}, 1));
      break;
    case Topology::LineLoop:
      if (n < 2) break;
      for (std::size_t i = 0; i + 1 < n; ++i) out.push_back(make({s[i], s[i + 1]}, 1));
      out.push_back(make({s[n - 1], s[0]}, 1));
      break;
    case Topology::Triangles:
      for (std::size_t i = 0; i + 2 < n; i += 3) out.push_back(make({s[i], s[i + 1], s[i + 2]}, 2));
      break;
    case Topology::TriangleStrip:
      // GL 4.6 §10.1.8: odd triangles swap their first two vertices to keep the winding;
      // the provoking vertex is always vertex i + 2.
      for (std::size_t i = 0; i + 2 < n; ++i) {
        if (i % 2 == 0) out.push_back(make({s[i], s[i + 1], s[i + 2]}, 2));
        else out.push_back(make({s[i + 1], s[i], s[i + 2]}, 2));
      }
      break;
    case Topology::TriangleFan:
      // GL 4.6 §10.1.9: triangle i is (v0, v_{i+1}, v_{i+2}); provoking vertex v_{i+2}.
      for (std::size_t i = 1; i + 1 < n; ++i) out.push_back(make({s[0], s[i], s[i + 1]}, 2));
      break;
    case Topology::LinesAdjacency:
      // (a0, v0, v1, a1): the line is v0-v1; provoking vertex v1 (GL 4.6 §10.1.11).
      for (std::size_t i = 0; i + 3 < n; i += 4) out.push_back(make({s[i], s[i + 1], s[i + 2], s[i + 3]}, 2));
      break;
    case Topology::LineStripAdjacency:
      for (std::size_t i = 0; i + 3 < n; ++i) out.push_back(make({s[i], s[i + 1], s[i + 2], s[i + 3]}, 2));
      break;
    case Topology::TrianglesAdjacency:
      // (v0, a01, v1, a12, v2, a20); provoking vertex v2 at position 4 (GL 4.6 §10.1.13).
      for (std::size_t i = 0; i + 5 < n; i += 6)
        out.push_back(make({s[i], s[i + 1], s[i + 2], s[i + 3], s[i + 4], s[i + 5]}, 4));
      break;
    case Topology::TriangleStripAdjacency: {
      // GL 4.6 §10.1.14, table 10.1, written with 1-based vertex numbers k(j) = s[j - 1].
      // Primitive i of T = (n - 4) / 2 triangles: vertices (1st, 2nd, 3rd) and adjacent
      // vertices across edges 1-2, 2-3, 3-1. Odd middle/last primitives swap their first two
      // vertices, as plain strips do.
      if (n < 6) break;
      const std::size_t T = (n - 4) / 2;
      auto k = [&](std::size_t j) { return s[j - 1]; };
      for (std::size_t i = 0; i < T; ++i) {
        std::uint32_t a, b, c, ab, bc, ca;
        if (T == 1) {
          a = k(1); b = k(3); c = k(5); ab = k(2); bc = k(6); ca = k(4);
        } else if (i == 0) {
          a = k(1); b = k(3); c = k(5); ab = k(2); bc = k(7); ca = k(4);
        } else if (i == T - 1) {
          if (i % 2) { a = k(2 * i + 3); b = k(2 * i + 1); c = k(2 * i + 5); ab = k(2 * i - 1); bc = k(2 * i + 4); ca = k(2 * i + 6); }
          else { a = k(2 * i + 1); b = k(2 * i + 3); c = k(2 * i + 5); ab = k(2 * i - 1); bc = k(2 * i + 6); ca = k(2 * i + 4); }
        } else {
          if (i % 2) { a = k(2 * i + 3); b = k(2 * i + 1); c = k(2 * i + 5); ab = k(2 * i - 1); bc = k(2 * i + 4); ca = k(2 * i + 7); }
          else { a = k(2 * i + 1); b = k(2 * i + 3); c = k(2 * i + 5); ab = k(2 * i - 1); bc = k(2 * i + 7); ca = k(2 * i + 4); }
        }
        out.push_back(make({a, ab, b, bc, c, ca}, 4));
      }
      break;
    }
  }
}

}  // namespace

std::vector<Primitive> assemble(Topology topology, std::span<const std::uint32_t> indices,
                                const AssemblyOptions& options) {
  std::vector<Primitive> out;
  out.reserve(indices.size());
  if (!options.restart_index) {
    assemble_run(topology, indices, out);
    return out;
  }
  std::size_t start = 0;
  for (std::size_t i = 0; i <= indices.size(); ++i) {
    if (i == indices.size() || indices[i] == *options.restart_index) {
      assemble_run(topology, indices.subspan(start, i - start), out);
      start = i + 1;
    }
  }
  return out;
}

std::vector<Primitive> assemble_arrays(Topology topology, std::uint32_t first, std::uint32_t count) {
  std::vector<std::uint32_t> ids(count);
  std::iota(ids.begin(), ids.end(), first);
  return assemble(topology, ids);
}

Primitive strip_adjacency(const Primitive& p, Topology topology) {
  switch (topology) {
    case Topology::LinesAdjacency:
    case Topology::LineStripAdjacency: return make({p.v[1], p.v[2]}, 1);
    case Topology::TrianglesAdjacency:
    case Topology::TriangleStripAdjacency: return make({p.v[0], p.v[2], p.v[4]}, 2);
    default: return p;
  }
}

}  // namespace penumbra
