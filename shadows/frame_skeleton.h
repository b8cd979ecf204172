// The frame every technique renders: the frame buffer checked, the options' switches applied,
// the camera matrices, the clears, the depth pre-pass, each pass timed, and the display resolve,
// written once here and called by every technique.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include "pipeline/draw.h"
#include "shadows/frame.h"

namespace penumbra::shadows {

// The buffers of make_frame_buffer a technique reads or writes.
enum BufferBits : std::uint8_t {
  kColor = 1,        // target 0, the lit image (RGBA8)
  kVisibility = 2,   // target 1, visibility (R32F, 1 = lit)
  kRadiance = 4,     // target 2, linear radiance (RGBA32F)
  kDepth = 8,
  kStencil = 16,
};

// What the depth pre-pass leaves besides depth.
enum class Prepass : std::uint8_t {
  DepthOnly,         // nothing (no colour output: the pipeline skips the varyings)
  AmbientRadiance,   // the ambient term into target 2 and visibility 0 into target 1
};

// The depth of every object with LitVS's exact transform (world = model * p, then view-projection),
// so that a later lit pass's depths equal these bit for bit and its GEqual test
// (camera_depth::kNearerOrEqual) keeps exactly
// these surfaces; back faces culled.
void depth_prepass(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const CameraMatrices& cam, Prepass what);

class FrameSkeleton {
 public:
  // Checks that fb has every buffer of `needs` (BufferBits) and, with `same_size`, the options'
  // size (std::invalid_argument naming `who` otherwise), then begins the frame: the options'
  // switches go to fb (begin_frame).
  FrameSkeleton(Pipeline& p, Framebuffer& fb, const FrameOptions& o, PassTimes& t, unsigned needs, const std::string& who,
                bool same_size = false);

  // The camera of this frame: the finite projection, or the infinite far plane of eq. 2.3
  // (camera_matrices_infinite) that volumes and wedges need.
  CameraMatrices camera(const scene::Camera& c, bool infinite_far = false) const;

  // The clears of a frame, in this order, of the targets in `targets` (BufferBits): colour 0 to
  // the clear colour, visibility to 1 (where fb has it), radiance to 0, depth to 1, stencil to 0.
  void clear(unsigned targets);

  // Runs f() as the pass `name`: its wall-clock time is appended to the frame's PassTimes; then
  // the options' observer, if any, sees the frame buffer.
  template <class F>
  void pass(const std::string& name, F&& f) {
    const Clock::time_point t0 = Clock::now();
    std::forward<F>(f)();
    times_.ms.emplace_back(name, ms_since(t0));
    if (o_.observer) o_.observer->after_pass(name, fb_);
  }
  // The same, timing into `ms` (added to), for a pass split over several lights or samples;
  // the observer sees each part under `name`.
  template <class F>
  void time_into(double& ms, const std::string& name, F&& f) {
    const Clock::time_point t0 = Clock::now();
    std::forward<F>(f)();
    ms += ms_since(t0);
    if (o_.observer) o_.observer->after_pass(name, fb_);
  }
  // Shows the observer a buffer of the technique's own that pass `pass` wrote.
  void show_depth(const std::string& pass, const std::string& what, const Texture2D& depth) const {
    if (o_.observer) o_.observer->show_depth(pass, what, depth);
  }
  void show_buffer(const std::string& pass, const std::string& what, const Framebuffer& fb) const {
    if (o_.observer) o_.observer->show_buffer(pass, what, fb);
  }
  // Appends a pass time measured elsewhere.
  void add_pass(const std::string& name, double ms) { times_.ms.emplace_back(name, ms); }

  // Target 2 (linear radiance) to target 0 (resolve_display).
  void resolve() { resolve_display(p_, fb_, o_); }

  Pipeline& pipeline() { return p_; }
  Framebuffer& fb() { return fb_; }
  const FrameOptions& options() const { return o_; }

 private:
  Pipeline& p_;
  Framebuffer& fb_;
  const FrameOptions& o_;
  PassTimes& times_;
};

}  // namespace penumbra::shadows
