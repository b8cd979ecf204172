// Position welding through a hash table keyed by the bit patterns of the coordinates.
#include "scene/weld.h"

#include <bit>
#include <stdexcept>
#include <vector>

namespace penumbra::scene {

namespace {

struct Key {
  std::uint32_t x, y, z;
  bool operator==(const Key&) const = default;
};

std::uint32_t bits(float f) {
  if (f == 0.0f) f = 0.0f;  // -0 and +0 are the same place
  return std::bit_cast<std::uint32_t>(f);
}

struct KeyHash {
  std::size_t operator()(const Key& k) const {
    // 64-bit mix (splitmix64 finaliser) of the three words: cheap, and spreads the low bits that
    // nearby float values share.
    std::uint64_t h = (static_cast<std::uint64_t>(k.x) << 32) ^ k.y;
    h ^= static_cast<std::uint64_t>(k.z) * 0x9E3779B97F4A7C15ull;
    h ^= h >> 30; h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 27; h *= 0x94D049BB133111EBull;
    h ^= h >> 31;
    return static_cast<std::size_t>(h);
  }
};

}  // namespace

Weld weld_by_position(std::span<const glm::vec3> positions) {
  if (positions.size() >= 0xFFFFFFFFull) throw std::length_error("weld: 2^32 or more vertices");
  Weld w;
  w.remap.resize(positions.size());
  // Open addressing with linear probing over a power-of-two table at most half full; slots hold
  // welded vertex numbers. No per-entry allocation, so a million vertices weld in milliseconds.
  std::size_t cap = 16;
  while (cap < 2 * positions.size()) cap *= 2;
  constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;
  std::vector<std::uint32_t> table(cap, kEmpty);
  std::vector<Key> keys;
  keys.reserve(positions.size());
  const KeyHash hash;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const glm::vec3 p = positions[i];
    const Key k{bits(p.x), bits(p.y), bits(p.z)};
    std::size_t h = hash(k) & (cap - 1);
    while (table[h] != kEmpty && !(keys[table[h]] == k)) h = (h + 1) & (cap - 1);
    if (table[h] == kEmpty) {
      table[h] = static_cast<std::uint32_t>(w.positions.size());
      keys.push_back(k);
      w.positions.push_back(p);
      w.first.push_back(static_cast<std::uint32_t>(i));
    }
    w.remap[i] = table[h];
  }
  return w;
}

}  // namespace penumbra::scene
