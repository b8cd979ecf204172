// The technique interface and the registry: a technique is one type with its settings (each
// knob declared once, settings.h), its traits, its named passes, `prepare` for per-scene work and
// `render` for a frame; the registry lists them by their `--algo` names. The command line, the
// bench and the stress matrix read the registry (pbrt-v4's per-class Create() is the model: one
// place reads a technique's parameters).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/draw.h"
#include "shadows/explain.h"
#include "shadows/frame.h"
#include "shadows/frame_skeleton.h"
#include "shadows/settings.h"

namespace penumbra::shadows {

struct TechniqueTraits {
  bool exact = false;       // hard shadows equal to the geometric answer (no map resolution, no bias)
  bool soft = false;        // an area light's penumbra
  bool extrusion = false;   // has volumes or wedges extruded on the CPU or in a geometry shader (--extrude)
  unsigned writes = kColor | kVisibility | kDepth;   // BufferBits
};

// One pass, as PassTimes and --stats name it ("<name>_ms").
struct PassInfo {
  std::string name;
  std::string what;
  std::string report;   // the report's section or figure it follows ("2.3.2, fig. 2.6"), for captions
};

// Statistics beyond the pass times (silhouette edges, volume triangles, ...), as JSON keys.
struct FrameStats {
  std::vector<std::pair<std::string, double>> values;
  void add(const std::string& key, double v) { values.emplace_back(key, v); }
};

// What one frame is rendered with. The frame buffer comes from make_frame_buffer; the options
// are the caller's with the frame knobs (frame_knobs()) applied.
struct TechniqueFrame {
  Pipeline& pipeline;
  Framebuffer& fb;
  const PreparedScene& scene;
  const FrameOptions& options;
  PassTimes& times;
  FrameStats& stats;
};

class Technique {
 public:
  virtual ~Technique() = default;
  // Stores the knob values given (the others keep their defaults); throws
  // std::invalid_argument naming the knob on a bad value.
  virtual void configure(const KnobValues& values) = 0;
  // Per-scene work (what depends on the scene but not on the frame: the area light, the light's
  // size). Call again whenever the scene changes.
  virtual void prepare(const PreparedScene& scene) = 0;
  // One frame of the prepared scene.
  virtual void render(TechniqueFrame& frame) = 0;
  // After a frame rendered with a PixelWatch: why its pixel has its visibility, in the
  // technique's own terms (shadows/explain.h). The default follows the visibility buffer's
  // writes.
  virtual PixelAccount account(const PixelHistory& h, const PreparedScene& s) const { return visibility_steps_account(h, s); }
};

// A technique with settings struct S and its knob list: configure() is written once here.
template <class S>
class TechniqueWith : public Technique {
 public:
  using Settings = S;
  explicit TechniqueWith(const KnobList<S>& knobs) : knobs_(&knobs) {}
  void configure(const KnobValues& values) override {
    settings_ = S{};
    apply_knobs(*knobs_, values, settings_);
  }
  const S& settings() const { return settings_; }

 protected:
  S settings_{};

 private:
  const KnobList<S>* knobs_;
};

// What the bench sweep's knob block runs of a technique (app/bench_sweep.h). `quality` are its
// quality knobs: every sweep row spells them out, at their defaults unless a point sets them, so
// the knob block's default point and the other blocks' default rows are one configuration. Each
// point of `full` (the full sweep) and `quick` (the reduced one) sets some knobs: a quality knob
// keeps its place in the spelling, any other follows them. No points: the knob block runs the
// default point alone.
struct SweepGrid {
  std::vector<std::string> quality;
  std::vector<KnobSequence> full, quick;
};

// A registry entry.
struct TechniqueInfo {
  std::string name;      // the `--algo` name
  std::string summary;   // one line: what runs (report section)
  TechniqueTraits traits;
  std::vector<PassInfo> passes;
  std::vector<KnobInfo> knobs;        // in help order
  std::vector<KnobValue> defaults;    // each knob's default (a switch: false)
  std::function<std::unique_ptr<Technique>()> make;
  SweepGrid sweep;                    // the bench sweep's knob block
};

// The entry of technique type T: T has a constructor taking nothing, static `knobs()` (a
// KnobList of its Settings), and the caller gives the rest.
template <class T>
TechniqueInfo describe(std::string name, std::string summary, TechniqueTraits traits, std::vector<PassInfo> passes,
                       SweepGrid sweep = {}) {
  TechniqueInfo info{std::move(name), std::move(summary), traits, std::move(passes), {}, {}, [] { return std::make_unique<T>(); },
                     std::move(sweep)};
  const typename T::Settings defaults{};
  for (const auto& k : T::knobs()) {
    info.knobs.push_back(k.info);
    info.defaults.push_back(k.get(defaults));
  }
  return info;
}

// Every technique: the built-in ones in their order, then any registered.
const std::deque<TechniqueInfo>& techniques();
// The technique named `name`, or nullptr.
const TechniqueInfo* find_technique(const std::string& name);
// Adds a technique (a test's, a user's); throws std::invalid_argument if the name is taken.
// Returns true, so that `static const bool r = register_technique(...)` registers at load time;
// register before any thread renders (the registry is not locked).
bool register_technique(TechniqueInfo info);

// `--algo none`: the frame without shadows (render_unshadowed).
TechniqueInfo unshadowed_technique();

// Knobs of every frame, whatever the technique: the FrameOptions switches.
const KnobList<FrameOptions>& frame_knobs();

// Every knob of every technique and of the frame once, by flag, in help order (the first
// description of a shared flag stands for all), with its default text.
struct KnobEntry {
  KnobInfo info;
  KnobValue default_value;
};
std::vector<KnobEntry> all_knobs();

}  // namespace penumbra::shadows
