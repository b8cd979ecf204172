// Primitive assembly: turns an index stream and a topology into primitives (GL 4.6 §10.1).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "pipeline/topology.h"

namespace penumbra {

struct AssemblyOptions {
  // GL_PRIMITIVE_RESTART: an index equal to this value ends the current strip / fan / loop
  // and starts a new one (GL 4.6 §10.3.6). Indices are not compared when unset.
  std::optional<std::uint32_t> restart_index;
};

// Assembles `indices` (vertex ids) into primitives. Incomplete trailing primitives are
// dropped, as GL does. Pure: no vertex data is read.
std::vector<Primitive> assemble(Topology topology, std::span<const std::uint32_t> indices,
                                const AssemblyOptions& options = {});

// Non-indexed draw (glDrawArrays): vertex ids first .. first + count - 1.
std::vector<Primitive> assemble_arrays(Topology topology, std::uint32_t first, std::uint32_t count);

// The primitive that reaches the rasterizer when no geometry shader is bound: adjacency
// vertices are dropped, leaving (v0, v1, v2) or (v0, v1) (GL 4.6 §10.1.11-14).
Primitive strip_adjacency(const Primitive& p, Topology topology);

}  // namespace penumbra
