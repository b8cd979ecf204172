// `penumbra render --algo ...`: the algorithm options of the command line, generated from the
// technique registry (shadows/technique.h), and the one place that runs a frame of the chosen
// technique with them (the bench and the stress matrix use it too).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "pipeline/draw.h"
#include "scene/scene.h"
#include "shadows/frame.h"
#include "shadows/technique.h"

namespace penumbra::app {

struct AlgoArgs;

// A typed view of one knob of an AlgoArgs, for callers that set or read a knob by name
// (`a.shadow_res = 512`): reading gives the value given or else the registry's default. It holds
// no value of its own: the knob lives in AlgoArgs::knobs like every other.
template <class T>
class KnobView {
 public:
  KnobView(AlgoArgs* owner, const char* flag) : owner_(owner), flag_(flag) {}
  KnobView(const KnobView&) = delete;
  KnobView& operator=(const KnobView&) = delete;
  KnobView& operator=(const T& v);
  operator T() const;
  friend bool operator==(const KnobView& a, const T& b) { return T(a) == b; }
  friend bool operator==(const KnobView& a, const char* b) requires std::is_same_v<T, std::string> { return T(a) == b; }

 private:
  AlgoArgs* owner_;
  const char* flag_;
};

struct AlgoArgs {
  std::string algo = "pcf";        // a technique's name (shadows::techniques())
  shadows::KnobValues knobs;       // the knobs given, by flag; the others keep their defaults

  // The knob given for `flag`, or its default (throws std::invalid_argument for an unknown flag).
  shadows::KnobValue get(const std::string& flag) const;
  template <class T>
  T get_as(const std::string& flag) const { return std::get<T>(get(flag)); }
  // The value as the command line spells it ("" for a switch that is off, as for one that is on).
  std::string text(const std::string& flag) const { return shadows::knob_text(get(flag)); }
  // Sets a knob, checked against its descriptor (std::invalid_argument on an unknown flag, a
  // value of the wrong kind or out of range).
  void set(const std::string& flag, shadows::KnobValue v);

  KnobView<int> shadow_res{this, "--shadow-res"};
  KnobView<int> samples{this, "--samples"};
  KnobView<std::string> extrude{this, "--extrude"};
  KnobView<bool> no_touched_clears{this, "--no-touched-clears"};

  AlgoArgs() = default;
  AlgoArgs(const AlgoArgs& o) : algo(o.algo), knobs(o.knobs) {}
  AlgoArgs& operator=(const AlgoArgs& o) {
    algo = o.algo;
    knobs = o.knobs;
    return *this;
  }
};

template <class T>
KnobView<T>& KnobView<T>::operator=(const T& v) {
  owner_->set(flag_, shadows::KnobValue(v));
  return *this;
}
template <class T>
KnobView<T>::operator T() const {
  return owner_->get_as<T>(flag_);
}

// Algorithm names `--algo` accepts: the registry's, in its order (a new vector each call: keep one
// before taking iterators).
std::vector<std::string> algorithm_names();

// `--algo` and every technique's knobs, with the help, range and default of their descriptors.
void add_algo_options(CLI::App* cmd, AlgoArgs& a);

// The algorithm options of `--algo algo` followed by `knobs` (e.g. {"--pcf", "5"}), read as the
// command line reads them; throws std::invalid_argument starting with `context` on a bad knob.
AlgoArgs parse_algo_args(const std::string& algo, const std::vector<std::string>& knobs, const std::string& context);

// The algorithm options of `--algo algo` with `knobs` set in their order, each checked against
// its descriptor by AlgoArgs::set; throws std::invalid_argument starting with `context` on an
// unknown algorithm or a bad knob.
AlgoArgs algo_args(const std::string& algo, const shadows::KnobSequence& knobs, const std::string& context);

using FrameStats = shadows::FrameStats;

// What the techniques keep from frame to frame (shadow-map framebuffers and textures, volume
// and wedge buffers): one instance per technique, each made on its first use. A caller that
// renders the same algorithm through two pipelines side by side (the thread-scaling bench)
// gives each its own, so neither side reuses, or is slowed by, the other's buffers.
class TechniqueState {
 public:
  TechniqueState();
  ~TechniqueState();
  TechniqueState(const TechniqueState&) = delete;
  TechniqueState& operator=(const TechniqueState&) = delete;
  struct Impl;
  Impl& impl() { return *impl_; }
  // The instance of technique `name` that rendered with this state, or null before its first frame.
  const shadows::Technique* find(const std::string& name) const;

 private:
  std::unique_ptr<Impl> impl_;
};

// Renders one frame of `a.algo` into fb (made by shadows::make_frame_buffer): the technique is
// configured with a's knobs, prepared for ps and rendered. Every technique reads the prepared
// scene only (its camera and light carry the floating origin of shadows::prepare); `sc`, the
// scene ps was prepared from, is kept for callers' symmetry. Without `state` the calling
// thread's own TechniqueState is used.
void render_algorithm(Pipeline& p, Framebuffer& fb, const shadows::PreparedScene& ps, const scene::Scene& sc,
                      const AlgoArgs& a, const shadows::FrameOptions& o, shadows::PassTimes& t, FrameStats& stats);
void render_algorithm(Pipeline& p, Framebuffer& fb, const shadows::PreparedScene& ps, const scene::Scene& sc,
                      const AlgoArgs& a, const shadows::FrameOptions& o, shadows::PassTimes& t, FrameStats& stats,
                      TechniqueState& state);

// One JSON line: {"algo":..,"total_ms":..,"<pass>_ms":.., <stats>}.
std::string stats_json(const std::string& algo, const shadows::PassTimes& t, const FrameStats& s, const std::string& extra = "");

}  // namespace penumbra::app
