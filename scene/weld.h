// Welding vertices by position: glTF and faceted meshes split vertices at normal and UV seams,
// and adjacency (report 4.3) must see through those seams to the shared edge behind them.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

namespace penumbra::scene {

struct Weld {
  std::vector<glm::vec3> positions;   // the distinct positions, in order of first appearance
  std::vector<std::uint32_t> remap;   // input vertex -> welded vertex
  std::vector<std::uint32_t> first;   // welded vertex -> the first input vertex at that position
};

// Vertices weld when their positions are bit-for-bit equal after -0 is read as +0. Exact
// equality is deliberate: seam copies of one vertex are written from the same float values, while
// a tolerance would make the result depend on hashing order near cell borders and could merge
// distinct features of fine meshes. Expected O(n) (one hash map insertion per vertex).
Weld weld_by_position(std::span<const glm::vec3> positions);

}  // namespace penumbra::scene
