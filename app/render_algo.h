// `penumbra render --algo ...`: the algorithm options of the command line and the one place
// that turns them into a technique's settings and runs a frame (the bench uses it too).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "pipeline/draw.h"
#include "scene/scene.h"
#include "shadows/frame.h"

namespace penumbra::app {

struct AlgoArgs {
  std::string algo = "pcf";        // none|shadowmap|pcf|pcss|sv-zpass|sv-zfail|accum|wedges
  int shadow_res = 2048;
  int pcf = 3;
  bool pcf_bilinear = false;
  int blocker_grid = 6;
  int filter_grid = 8;
  bool poisson = false;
  bool adaptive = false;
  bool no_early_out = false;
  float offset_factor = 1.5f;
  float offset_units = 64.0f;
  std::string shadow_projection = "auto";   // auto|frustum|cube
  std::string extrude = "gs";               // cpu|gs
  std::string sv_far = "infinite";          // infinite|clamp
  int samples = 64;                         // accum
  std::string accum_source = "volumes";     // volumes|maps
  std::string coverage = "exact";           // wedges: exact|lut
  float visibility_scale = 1.0f;            // wedges: visibility buffer / frame, (0, 1]
  bool no_wedge_plane_rejection = false;    // wedges: disable the wedge-plane skip (same image)
  bool no_light_facing_rejection = false;  // shadow maps: look up the map for fragments facing away from the light too (same image)
  bool no_touched_clears = false;          // every algorithm: full clears rewrite every tile (same image)
  bool no_caster_culling = false;          // sv-*, accum, shadow maps, wedges: draw every caster (same image)
  std::uint32_t seed = 1;
};

// Algorithm names `--algo` accepts.
const std::vector<std::string>& algorithm_names();

void add_algo_options(CLI::App* cmd, AlgoArgs& a);

// The algorithm options of `--algo algo` followed by `knobs` (e.g. {"--pcf", "5"}), parsed as
// the command line would; throws std::invalid_argument starting with `context` on a bad knob.
AlgoArgs parse_algo_args(const std::string& algo, const std::vector<std::string>& knobs, const std::string& context);

// Statistics beyond the pass times (silhouette edges, volume triangles, ...), as JSON keys.
struct FrameStats {
  std::vector<std::pair<std::string, double>> values;
};

// What the techniques keep from frame to frame (shadow-map framebuffers and textures, volume
// and wedge buffers), each made on its first use. A caller that renders the same algorithm
// through two pipelines side by side (the thread-scaling bench) gives each its own, so neither
// side reuses, or is slowed by, the other's buffers.
class TechniqueState {
 public:
  TechniqueState();
  ~TechniqueState();
  TechniqueState(const TechniqueState&) = delete;
  TechniqueState& operator=(const TechniqueState&) = delete;
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Renders one frame of `algo` into fb (made by shadows::make_frame_buffer). Every technique
// reads the prepared scene only (its camera and light carry the floating origin of
// shadows::prepare); `sc`, the scene ps was prepared from, is kept for callers' symmetry.
// Without `state` the calling thread's own TechniqueState is used.
void render_algorithm(Pipeline& p, Framebuffer& fb, const shadows::PreparedScene& ps, const scene::Scene& sc,
                      const AlgoArgs& a, const shadows::FrameOptions& o, shadows::PassTimes& t, FrameStats& stats);
void render_algorithm(Pipeline& p, Framebuffer& fb, const shadows::PreparedScene& ps, const scene::Scene& sc,
                      const AlgoArgs& a, const shadows::FrameOptions& o, shadows::PassTimes& t, FrameStats& stats,
                      TechniqueState& state);

// One JSON line: {"algo":..,"total_ms":..,"<pass>_ms":.., <stats>}.
std::string stats_json(const std::string& algo, const shadows::PassTimes& t, const FrameStats& s, const std::string& extra = "");

}  // namespace penumbra::app
