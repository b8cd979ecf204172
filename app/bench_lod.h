// `penumbra bench --blocks lod`: shadow-only silhouette LOD (report 1.3). The bunny casts with
// meshes simplified toward a few triangle counts (`bunny --resolution N`, scene::Object::
// shadow_mesh) while it receives on its full mesh; each row is the visibility error of the LOD
// caster against the full caster (the same algorithm, camera and depth buffer), over the
// surface pixels, and split into the floor's pixels (the cast shadow) and the bunny's (its
// self-shadowing: the full surface under the LOD's shadow). Error only, no timing.
#pragma once

#include <string>
#include <vector>

#include "app/bench_sweep.h"
#include "shadows/error_metrics.h"

namespace penumbra::app {

struct LodRow {
  std::string algo, knobs;
  int target = 0;                        // --resolution N: the LOD's target triangle count
  std::size_t caster_triangles = 0;      // what the simplifier produced
  std::size_t full_triangles = 0;
  int width = 0, height = 0;
  shadows::ErrorMetrics error;           // LOD visibility against the full caster's, every surface pixel
  shadows::ErrorMetrics floor;           // the floor's pixels: the cast shadow
  shadows::ErrorMetrics self;            // the bunny's own pixels: its self-shadowing
  std::size_t pixels_differ = 0;         // surface pixels whose visibility changed at all
  bool depth_identical = false;          // the camera's depth buffer equals the full mesh's
  std::string failure;
};

struct LodResult {
  std::vector<LodRow> rows;
  double seconds = 0;
};

// The LOD targets of the block (quick: fewer).
std::vector<int> lod_targets(bool quick);
// The bunny (medium light) at 640x480, 2 threads (quick: 320x240; o.width/o.height when set),
// for shadowmap, pcf, pcss, sv-zfail, wedges and accum (16 samples), honouring o.algorithms.
LodResult run_lod(const SweepOptions& o);
// lod.csv and lod.md into o.out_dir; returns the paths.
std::vector<std::string> write_lod_outputs(const SweepOptions& o, const LodResult& r);

}  // namespace penumbra::app
