// `penumbra bench` without --algo: the sweep of run time against error (issue 7). Not the
// Cartesian product of every axis but blocks that each vary what they are about:
//   knobs        every algorithm over its quality knobs on the base configuration (bunny,
//                medium light, 640x480, 2 threads), with error: the Pareto plot's points; the
//                knobs and their values are the technique's registry entry's (shadows::SweepGrid);
//   scene-light  {bunny, fence, torus} x {small, medium, large} light, default knobs, with error;
//   res-threads  {640x480, 1024x768, 1920x1080} x {1, 2} threads on the bunny, default knobs, with error;
//   growth-tris  the torus from 1k to 1M triangles (--resolution 16 .. 512, 4 n^2 triangles), timing;
//   growth-px    the bunny at 320x240 .. 1920x1080, timing;
//   table-5.1    PCSS against wedges at 640x480, 1024x768, 1920x1080 (report 5.3);
//   table-5.2    CPU against GS extrusion, sv-zfail and wedges, builtin and simplified bunny (5.4).
//   skips        each switchable skip (design contract 4) on and off, alternating, with whether
//                the image is byte-identical (app/bench_skips.h; skips.csv, skips.md).
//   lod          shadow-only silhouette LOD: the bunny casting with simplified meshes, its
//                visibility error against the full caster (app/bench_lod.h; lod.csv, lod.md).
//   large-lights wedges, PCSS and accumulation against the truth at light radius / caster
//                distance 0.05 .. 0.5, sphere and rect, four scenes, with heat maps
//                (app/bench_large_lights.h; large_lights.csv, large_lights.md, large-lights/).
//                Only when named in --blocks (not in a run of every block).
// A configuration that several blocks share runs once. The ground truth is computed once per
// distinct input: it is a pure function of (scene, light, camera depth buffer, samples, seed),
// so the cache key holds the scene instance, the resolution and a 64-bit hash of the depth
// buffer's bytes. Techniques with the same camera draw the same depth (and the thread count
// never changes a byte, contract 1), so z-buffer techniques share one truth and the
// infinite-far-plane ones (volumes, accumulation, wedges) another, each exactly what run_bench
// would have computed for that row.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "app/bench_command.h"
#include "app/plot.h"

namespace penumbra::app {

// Light sizes of the sweep: sphere radii in scene units (the built-in scenes' own is 0.3).
struct LightSize {
  std::string name;
  float radius = 0.3f;
};
const std::vector<LightSize>& light_sizes();
// The block names above, in run order of the plan.
const std::vector<std::string>& sweep_blocks();

struct SweepOptions {
  bool quick = false;        // the reduced sweep (< 2 minutes on the 2-core machine)
  std::string out_dir = "out/bench";
  int frames = 5;            // timed frames per row, after one warm-up
  int truth_samples = shadows::kDefaultGroundTruthSamples;
  std::string font = plot::kDefaultFont;
  // When non-zero: every row at this output resolution (quick mode's growth-px block uses
  // half and twice it). For tests of the machinery on a tiny frame.
  int width = 0, height = 0;
  // When non-empty: only these algorithms (each must be one of algorithm_names()).
  std::vector<std::string> algorithms;
  // When non-empty: only these blocks (each one of sweep_blocks()), e.g. just the tables.
  std::vector<std::string> blocks;
  std::FILE* log = stderr;   // one progress line per row; nullptr: silent
};

// One configuration to run: `penumbra bench --scene S [--resolution R] --light-radius L
// --res WxH --threads T --algo A <knobs>` reproduces it alone.
struct SweepPoint {
  std::vector<std::string> groups;   // blocks (above) it belongs to
  std::string scene = "bunny";
  int scene_resolution = 0;          // 0: the scene's own mesh
  std::string light = "medium";
  float light_radius = 0.3f;
  int width = 640, height = 480, threads = 2;
  std::string algo;
  shadows::KnobSequence knobs;       // algorithm knobs after --algo in their order, e.g. {{"--pcf", 5}}
  bool truth = false;
  std::string knob_text() const;     // the knobs as the command line spells them: "--pcf 5"
  std::string key() const;           // identity of the configuration (not of its groups)
};

struct SweepRow {
  SweepPoint point;
  BenchRow bench;
  std::size_t triangles = 0;         // of the whole scene
  std::size_t caster_triangles = 0;  // of the shadow casters (the bunny, the torus, ...)
  double truth_ms = 0.0;             // time to trace the truth; 0 when it came from the cache
  std::string failure;               // non-empty: the row did not run, and why
};

struct SweepResult {
  std::vector<SweepRow> rows;
  int truths_traced = 0, truths_reused = 0;
  double seconds = 0.0;
  std::string load_before, load_after;  // /proc/loadavg
};

// The plan (deduplicated, in run order). Throws std::invalid_argument for an algorithm that
// is not one of algorithm_names() or a bad option.
std::vector<SweepPoint> sweep_plan(const SweepOptions& o);

// Runs the plan; a row that fails (a scene or knob the build does not support) is kept with
// its failure and the sweep goes on.
SweepResult run_sweep(const SweepOptions& o);

// Writes sweep.csv, sweep.md, pareto.png, growth.csv, growth.png and tables.md into
// o.out_dir (created), each to a temporary name first. Returns the files written; prints
// plot warnings to o.log.
std::vector<std::string> write_sweep_outputs(const SweepOptions& o, const SweepResult& r);

// The CSV's header and one row (csv_header() of the single bench with the sweep's columns around it).
std::string sweep_csv_header();
std::string sweep_csv_row(const SweepRow& r);

// `penumbra bench` without --algo: plan, run, write, print a summary. Returns the exit code:
// 0, or 1 when some rows failed (they are listed).
int sweep_command(const SweepOptions& o);

}  // namespace penumbra::app
