// `penumbra bench --blocks skips` (issue 8 target 5, design contract 4): every switchable skip
// timed on and off on the bunny, alternating, with whether the frame's bytes are identical.
// One row of the table is one switch on one algorithm (skip_switches()); adding a skip is
// adding a row there.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "app/bench_sweep.h"

namespace penumbra::app {

struct SkipSwitch {
  std::string name;                 // e.g. "skip_empty_tiles"
  std::string what;                 // one line: what is skipped
  std::string algo;                 // the algorithm it is timed on
  shadows::KnobSequence knobs;      // algorithm knobs (both sides), in the order after --algo
  // Turns the skip off (pipeline option or algorithm flag); the other side keeps the defaults.
  std::function<void(PipelineOptions&, AlgoArgs&)> off;
  std::string off_text;             // how to turn it off, for the table (e.g. "--no-caster-culling")
  // The scene (skips_scene): "bunny", or "bunny-offscreen", the bunny with copies of it out of
  // view whose shadows fall away from it (for caster culling, which the bunny alone never fires).
  std::string scene = "bunny";
};

// The skips of design contract 4 that have a switch, in table order.
const std::vector<SkipSwitch>& skip_switches();

struct SkipRow {
  std::string name, what, algo, knobs, off_text, scene;
  int width = 0, height = 0, threads = 2, frames = 0;
  double ms_on = 0, ms_off = 0;     // medians of the timed frames
  double ratio = 0;                 // ms_off / ms_on: > 1 means the skip saves time
  bool image_identical = false;     // colour (target 0) and visibility (target 1) bytes equal
  std::vector<std::pair<std::string, double>> stats_on, stats_off;  // the technique's counters
  std::string failure;
};

struct SkipsResult {
  std::vector<SkipRow> rows;
  std::string load_before, load_after;
  double seconds = 0;
};

// The scene of a skips row by name (SkipSwitch::scene); the medium light (sphere radius 0.3).
scene::Scene skips_scene(const std::string& name);

// The bunny (medium light) at 640x480, 2 threads (quick: 320x240; o.width/o.height when set),
// o.frames timed frames per side after one warm-up each, on and off alternating (the order of
// the pair alternates too). Honours o.algorithms (rows of other algorithms are left out).
SkipsResult run_skips(const SweepOptions& o);

// skips.csv and skips.md into o.out_dir; returns the paths.
std::vector<std::string> write_skips_outputs(const SweepOptions& o, const SkipsResult& r);
std::string skips_csv_header();
std::string skips_markdown(const SweepOptions& o, const SkipsResult& r);

}  // namespace penumbra::app
