// `penumbra bench --peer` (issue 8): penumbra's frame times against Mesa llvmpipe's for every
// algorithm both have, at equal settings, measured in alternation in one run. The peer is the
// optional program bench/peer/penumbra_peer (built only when EGL and GL are found), spawned
// once per measurement; penumbra's rows run in-process through run_bench.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace penumbra::app {

// The algorithms both implement, at penumbra's default settings (app/render_algo.h): `depth`
// (a depth-only pass of the scene at the output resolution), `shadowmap`, `pcf` (2048^2, 3x3),
// `pcss` (6x6 blocker search, 8x8 filter), `sv-zfail` (GS extrusion, infinite far plane).
const std::vector<std::string>& peer_algorithms();

struct PeerBenchOptions {
  std::vector<std::string> algorithms;   // empty: peer_algorithms()
  std::string scene_name = "bunny";      // passed to the peer as --scene
  int width = 640, height = 480;
  int threads = 2;                       // penumbra's workers and LP_NUM_THREADS
  int frames = 20;                       // timed frames per measurement (after warm-up)
  int rounds = 3;                        // A B A B ...: penumbra then the peer, per round
  std::string peer_exe;                  // empty: find_peer_exe's default
  std::function<void(const std::string&)> progress;   // one line per measurement
};

struct PeerRow {
  std::string algo;
  std::vector<double> penumbra_ms, peer_ms;   // each round's median frame time
  double penumbra_median_ms = 0, peer_median_ms = 0;  // medians over the rounds
  double ratio = 0;                           // peer / penumbra: penumbra's speed-up
  double ratio_min = 0, ratio_max = 0;        // over the rounds (round k's peer / penumbra)
  std::string renderer;                       // the peer's GL_RENDERER
};

// `given` when non-empty, else bench/penumbra_peer next to the running penumbra binary. Throws
// std::runtime_error saying how the peer is built when the file does not exist.
std::string find_peer_exe(const std::string& given);

// Runs the alternation. `sc` is the scene penumbra renders (the peer loads scene_name itself).
// Throws std::runtime_error when the peer fails (its own message is on standard error).
std::vector<PeerRow> run_peer_bench(const scene::Scene& sc, const PeerBenchOptions& o);

// The table: algo, res, threads, penumbra ms, llvmpipe ms, ratio (range), target >= 2.
std::string peer_table_markdown(const std::vector<PeerRow>& rows, const PeerBenchOptions& o);

}  // namespace penumbra::app
