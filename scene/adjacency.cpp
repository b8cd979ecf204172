// Adjacency by bucketing half-edges on their undirected edge: groups of equal edges come out
// contiguous and in (triangle, edge) order, which makes the pairing deterministic.
#include "scene/adjacency.h"

#include <algorithm>
#include <stdexcept>

namespace penumbra::scene {

namespace {

struct HalfEdge {
  std::uint32_t hi;    // the larger vertex index of the edge (the smaller one is the bucket)
  std::uint32_t slot;  // triangle * 3 + edge number
  bool operator<(const HalfEdge& o) const { return hi != o.hi ? hi < o.hi : slot < o.slot; }
};

}  // namespace

Adjacency build_adjacency(std::span<const std::uint32_t> tri) {
  if (tri.size() % 3 != 0) throw std::invalid_argument("build_adjacency: index count is not a multiple of 3");
  if (tri.size() >= 0xFFFFFFFFull) throw std::length_error("build_adjacency: 2^32 or more half-edges");
  const std::size_t n = tri.size() / 3;
  Adjacency out;
  out.indices.resize(n * 6);
  // Every slot starts with the boundary marker: the triangle's own opposite vertex.
  std::uint32_t max_vertex = 0;
  for (std::size_t t = 0; t < n; ++t)
    for (std::size_t e = 0; e < 3; ++e) {
      out.indices[t * 6 + 2 * e] = tri[t * 3 + e];
      out.indices[t * 6 + 2 * e + 1] = tri[t * 3 + (e + 2) % 3];
      max_vertex = std::max(max_vertex, tri[t * 3 + e]);
    }
  if (n == 0) return out;

  // Bucket the half-edges by their smaller vertex (a counting sort, filled in slot order), then
  // order each bucket by (larger vertex, slot): equal edges become contiguous runs in
  // (triangle, edge) order. O(n) overall for bounded valence, O(n log n) at worst.
  auto next = [&](std::size_t s) { return tri[s - s % 3 + (s + 1) % 3]; };
  std::vector<std::uint32_t> start(static_cast<std::size_t>(max_vertex) + 2, 0);
  std::size_t collapsed = 0;
  for (std::size_t s = 0; s < tri.size(); ++s) {
    const std::uint32_t a = tri[s], b = next(s);
    if (a == b) { ++collapsed; continue; }  // a degenerate triangle's collapsed edge: no edge at all
    ++start[std::min(a, b) + 1];
  }
  for (std::size_t v = 1; v < start.size(); ++v) start[v] += start[v - 1];
  std::vector<HalfEdge> half(start.back());
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t s = 0; s < tri.size(); ++s) {
      const std::uint32_t a = tri[s], b = next(s);
      if (a != b) half[fill[std::min(a, b)]++] = {std::max(a, b), static_cast<std::uint32_t>(s)};
    }
  }
  for (std::size_t v = 0; v + 1 < start.size(); ++v) {
    HalfEdge* first = half.data() + start[v];
    HalfEdge* last = half.data() + start[v + 1];
    if (last - first <= 16) {
      for (HalfEdge* i = first + 1; i < last; ++i)  // insertion sort: buckets are small
        for (HalfEdge* j = i; j > first && *j < *(j - 1); --j) std::swap(*j, *(j - 1));
    } else {
      std::sort(first, last);
    }
  }

  EdgeStats& st = out.edges;
  st.open_slots = collapsed;
  std::vector<std::uint32_t> forward, backward;  // a->b with a < b, and b->a
  for (std::size_t v = 0; v + 1 < start.size(); ++v)
    for (std::size_t i = start[v]; i < start[v + 1];) {
      std::size_t j = i;
      forward.clear();
      backward.clear();
      for (; j < start[v + 1] && half[j].hi == half[i].hi; ++j) {
        const std::uint32_t s = half[j].slot;
        (tri[s] < next(s) ? forward : backward).push_back(s);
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

EdgeList build_edge_list(std::span<const std::uint32_t> tri) {
  if (tri.size() % 3 != 0) throw std::invalid_argument("build_edge_list: index count is not a multiple of 3");
  if (tri.size() >= 0x7FFFFFFFull) throw std::length_error("build_edge_list: 2^31 or more half-edges");
  struct Use {
    std::uint32_t lo, hi, code;
    bool operator<(const Use& o) const { return lo != o.lo ? lo < o.lo : hi != o.hi ? hi < o.hi : code < o.code; }
  };
  std::vector<Use> all;
  all.reserve(tri.size());
  for (std::size_t t = 0; t * 3 < tri.size(); ++t)
    for (std::size_t e = 0; e < 3; ++e) {
      const std::uint32_t a = tri[t * 3 + e], b = tri[t * 3 + (e + 1) % 3];
      if (a == b) continue;
      all.push_back({std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(2 * t + (a > b ? 1 : 0))});
    }
  std::sort(all.begin(), all.end());
  EdgeList out;
  out.uses.reserve(all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (i == 0 || all[i].lo != all[i - 1].lo || all[i].hi != all[i - 1].hi) {
      if (i > 0) out.first_use.push_back(static_cast<std::uint32_t>(out.uses.size()));
      out.ends.insert(out.ends.end(), {all[i].lo, all[i].hi});
    }
    out.uses.push_back(all[i].code);
  }
  if (!all.empty()) out.first_use.push_back(static_cast<std::uint32_t>(out.uses.size()));
  return out;
}

}  // namespace penumbra::scene
