// `penumbra stress` (issue 9): a matrix of numerically hostile scenes (scale, light distance and
// elevation, camera placement, projection, degenerate geometry, resolution) run through every
// algorithm by the same code as `penumbra render`, with invariants checked at every point, plus
// the studies that say where each algorithm degrades (shadow-map acne against scale and bias,
// wedge error against light size, the infinite projection's depth precision).
//
// Invariants at every (point, algorithm):
//   finite       no NaN / Inf in colour targets 1 (R32F) and 2 (RGBA32F) and in depth
//   range        visibility (target 1) in [0, 1], depth in [0, 1]
//   determinism  every buffer byte-identical at 1, 2 and 3 threads
//   cpu=gs       sv-*, accum (volumes), wedges: CPU and geometry-shader extrusion bit-identical
//   zpass=zfail  sv-zpass: stencil mask equal to z-fail's where the eye and its near rectangle
//                lie outside every volume (decided geometrically: segment to the light against
//                the casters' light-facing triangles, in double)
//   truth        sv-zpass (where valid), sv-zfail: at the points marked `truth`, the fraction of
//                pixels off the ray-traced point-light truth by more than 0.5 stays under 2 %
//                plus the silhouette pixels (exact algorithms); the others' errors are reported
//   time         each (point, algorithm) under the command's time limit (StressOptions::
//                time_limit_s, `penumbra stress --time-limit`); a watchdog aborts on a hang. The
//                limit is the command's, not the tests': with a limit of 0 neither runs.
// Per point, independent of the algorithms:
//   watertight   a closed caster drawn with front faces +1 and back faces -1 (wrapping stencil)
//                leaves 0 everywhere when it lies in front of the near plane; two different
//                fans of one convex polygon cover the same pixels, each at most once.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/render_algo.h"
#include "scene/scene.h"
#include "shadows/error_metrics.h"

namespace penumbra::app {

struct StressOptions {
  bool quick = false;                   // the reduced matrix (tests, CI)
  int threads = 2;                      // the main render; determinism also runs 1 and 3
  std::vector<std::string> algos;       // empty: every algorithm_names()
  // Seconds per (point, algorithm), growing with the pixels beyond 1001x733; unset: 30 s quick,
  // 120 s full; 0: no limit and no watchdog.
  std::optional<double> time_limit_s;
  bool studies = true;                  // acne / wedge light size / depth precision tables
  std::function<void(const std::string&)> progress;   // one line per point, optional
  std::string dump_dir;                 // non-empty: PNGs of every main render (colour, stencil, visibility)
  // `penumbra stress --assets DIR`: instead of the matrix, every glTF file under DIR (.gltf and
  // .glb, recursively, in path order) that loads, at 320x240 with the file's own camera and
  // light (a floor and a light added when it has none: scene::FloorMode::Auto), through every
  // algorithm and the same invariants; no truth and no studies. Real files' tiny near planes
  // are the known depth-precision limit of z-pass against z-fail (issue 22), reported, not failed.
  std::string assets;
};

// One point of the matrix.
struct StressPoint {
  std::string axis;                     // scale, light, camera, projection, geometry, resolution
  std::string label;                    // e.g. "scale=1e-3"
  scene::Scene scene;
  int width = 96, height = 72;
  std::string sv_far = "infinite";      // infinite | clamp
  bool truth = false;                   // compare against the ray-traced truth here
  float unit = 1.0f;                    // scene scale (world units per base unit)
  int shadow_res = 1024;
  int samples = 16;                     // accum
  // The infinite projection's depth precision is the limit (near = 1e-4: a depth step is 0.09
  // units at the scene, see the depth study): z-pass = z-fail is reported, not failed.
  bool depth_limit = false;
};

struct StressResult {
  std::string axis, label, algo;        // algo "coverage" for the per-point watertight checks
  std::vector<std::string> failures;    // invariant: what, where, by how much
  std::vector<std::string> notes;       // graceful degradation, expected algorithm limits
  double ms = 0.0;                      // the main render
  bool zpass_valid = false;
  std::optional<shadows::ErrorMetrics> error;
  // Soft techniques: the error over the penumbra region (shadows::penumbra_mask), which must
  // stay within penumbra_region_bound(algo).
  std::optional<shadows::ErrorMetrics> penumbra_error;
  bool ok() const { return failures.empty(); }
};

// A study table: a title, a note on how it was measured, a header and rows of cells.
struct StressTable {
  std::string title, note;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

struct StressReport {
  std::vector<StressResult> results;
  std::vector<std::string> refused;     // --assets: the files that did not load, with the loader's reason
  std::vector<StressTable> studies;
  double seconds = 0.0;
  int points = 0;
  std::size_t failures() const;
};

// The points of the matrix (quick: the reduced form).
std::vector<StressPoint> stress_matrix(bool quick);
// The points of `penumbra stress --assets DIR` (StressOptions::assets): one per file that loads,
// labelled by its path under DIR; the files that do not load go to `refused` with the reason.
// Throws std::invalid_argument when DIR is not a folder.
std::vector<StressPoint> asset_points(const std::string& dir, std::vector<std::string>* refused);

// Runs one point through one algorithm and checks its invariants (threads: the main render).
// time_limit_s > 0: a "time:" failure past it and a watchdog at 4x (at least 60 s) that aborts
// the process; 0: no wall clock is consulted for the outcome (the tests' form).
StressResult run_stress_point(const StressPoint& pt, const std::string& algo, int threads, double time_limit_s = 0.0);
// The algorithm-independent coverage checks of one point (no time limit, no watchdog).
StressResult run_coverage_point(const StressPoint& pt, int threads);

StressReport run_stress(const StressOptions& o);

// The report: Markdown (bench/STRESS.md), text (failures and a summary), JSON (one object per
// result and line, then a summary line).
std::string stress_markdown(const StressReport& r, const std::string& command);
// The report of `stress --assets` (bench/ASSETS.md): a row per file, a column per algorithm.
std::string assets_markdown(const StressReport& r, const std::string& command);
std::string stress_text(const StressReport& r);
std::string stress_json(const StressReport& r);

// The largest penumbra-region mean error (shadows::penumbra_mask, at least 50 pixels) a stress
// point `point` (its label) of a soft technique may have against the 64-ray area-light truth:
// above it the run fails. Negative: not checked (hard techniques, and the points where the
// truth itself is off). Derived from the matrix's own measurement (bench/RESULTS.md,
// "Penumbra-region error").
double penumbra_region_bound(const std::string& algo, const std::string& point);
// Fewer penumbra pixels than this say too little about a penumbra to fail a point.
inline constexpr std::size_t kMinPenumbraPixels = 50;
// The failure of a point whose region error (at least kMinPenumbraPixels, a bound to check) is
// above the bound or not finite; nothing otherwise.
std::optional<std::string> penumbra_region_failure(const std::string& algo, const std::string& point,
                                                   const shadows::ErrorMetrics& region);

// Geometry helpers, public for the tests.
// True when the segment from p towards the light (to the light position, or to infinity for a
// directional light) crosses a triangle of a caster: p lies in a shadow volume. (On a closed
// caster such a segment always crosses a light-facing triangle; open casters extrude both
// sides, DrawableObject::two_sided, so any triangle bounds a volume.)
// The casters are traced with Embree (shadows::GroundTruth::occluded); VolumeProbe builds them
// once for many points, in_shadow_volume for one.
class VolumeProbe {
 public:
  explicit VolumeProbe(const scene::Scene& s);
  ~VolumeProbe();
  bool inside(const glm::dvec3& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
bool in_shadow_volume(const scene::Scene& s, const glm::dvec3& p);

}  // namespace penumbra::app
