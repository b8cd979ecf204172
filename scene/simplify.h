// Simplified shadow casters (report 1.3, silhouette level of detail): fewer triangles means fewer
// silhouette edges and cheaper shadow volumes and wedges, traded for silhouette accuracy.
#pragma once

#include "scene/mesh.h"

namespace penumbra::scene {

struct SimplifiedCaster {
  Mesh mesh;            // welded (one vertex per position), smooth normals recomputed
  float error = 0.0f;   // meshoptimizer's resulting error, in the mesh's own units
};

// Simplifies the welded mesh toward `ratio` (0..1] of its triangles with meshoptimizer's
// edge-collapse simplifier. `max_relative_error` bounds the deformation relative to the mesh
// extent (meshoptimizer's target_error); the default 1 lets the ratio decide. The simplifier
// stops short of the target when topology forbids further collapses, so the result may have more
// triangles than asked. Welding first matters: without it every UV/normal seam is a border that
// meshoptimizer keeps in place. Deterministic (meshoptimizer is single-threaded and order-stable).
SimplifiedCaster simplify_caster(const Mesh& m, float ratio, float max_relative_error = 1.0f);

}  // namespace penumbra::scene
