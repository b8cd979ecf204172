// Adjacency by sorting half-edges on their undirected edge: groups of equal edges come out
// contiguous and in (triangle, edge) order, which makes the pairing deterministic.
#include "scene/adjacency.h"

#include <algorithm>
#include <stdexcept>

namespace penumbra::scene {

namespace {

struct HalfEdge {
  std::uint64_t edge;  // (min << 32) | max of the two vertex indices
  std::uint32_t slot;  // triangle * 3 + edge number
};

}  // namespace

Adjacency build_adjacency(std::span<const std::uint32_t> tri) {
  if (tri.size() % 3 != 0) throw std::invalid_argument("build_adjacency: index count is not a multiple of 3");
  if (tri.size() >= 0xFFFFFFFFull) throw std::length_error("build_adjacency: more than 2^32 half-edges");
  const std::size_t n = tri.size() / 3;
  Adjacency out;
  out.indices.resize(n * 6);
  // Every slot starts with the boundary marker: the triangle's own opposite vertex.
  for (std::size_t t = 0; t < n; ++t)
    for (std::size_t e = 0; e < 3; ++e) {
      out.indices[t * 6 + 2 * e] = tri[t * 3 + e];
      out.indices[t * 6 + 2 * e + 1] = tri[t * 3 + (e + 2) % 3];
    }

  std::vector<HalfEdge> half;
  half.reserve(tri.size());
  std::size_t collapsed = 0;
  for (std::size_t s = 0; s < tri.size(); ++s) {
    const std::uint32_t a = tri[s], b = tri[s - s % 3 + (s + 1) % 3];
    if (a == b) { ++collapsed; continue; }  // a degenerate triangle's collapsed edge: no edge at all
    const std::uint64_t lo = std::min(a, b), hi = std::max(a, b);
    half.push_back({(lo << 32) | hi, static_cast<std::uint32_t>(s)});
  }
  std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.edge != y.edge ? x.edge < y.edge : x.slot < y.slot;
  });

  EdgeStats& st = out.edges;
  st.open_slots = collapsed;
  std::vector<std::uint32_t> forward, backward;  // a->b with a < b, and b->a
  for (std::size_t i = 0; i < half.size();) {
    std::size_t j = i;
    forward.clear();
    backward.clear();
    for (; j < half.size() && half[j].edge == half[i].edge; ++j) {
      const std::uint32_t s = half[j].slot;
      (tri[s] < tri[s - s % 3 + (s + 1) % 3] ? forward : backward).push_back(s);
    }
    const std::size_t count = j - i;
    ++st.edges;
    if (count == 1) ++st.boundary_edges;
    else if (count > 2) ++st.nonmanifold_edges;
    else if (forward.size() == 1) ++st.manifold_edges;
    else ++st.misoriented_edges;

    const std::size_t pairs = std::min(forward.size(), backward.size());
    for (std::size_t k = 0; k < pairs; ++k) {
      const std::uint32_t s = forward[k], r = backward[k];
      // The far vertex of a triangle across its edge e is its vertex (e + 2) mod 3.
      out.indices[(s / 3) * 6 + 2 * (s % 3) + 1] = tri[r - r % 3 + (r % 3 + 2) % 3];
      out.indices[(r / 3) * 6 + 2 * (r % 3) + 1] = tri[s - s % 3 + (s % 3 + 2) % 3];
    }
    st.open_slots += count - 2 * pairs;
    i = j;
  }
  return out;
}

}  // namespace penumbra::scene
