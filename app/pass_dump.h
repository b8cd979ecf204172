// `penumbra render --dump-passes DIR`: after each pass of a frame, a picture of every buffer the
// pass changed (depth normalized with a colour bar, stencil counts graded as in the report's
// figure 2.6, the visibility buffer, the radiance and colour targets, the technique's shadow
// map), then the frame as shown, and DIR/index.html, a contact sheet captioned with each pass's
// name, what it does (the registry's PassInfo) and the report's section or figure.
//
// Overdraw: after each pass, a heat map per buffer its draws rasterized into (the frame's, and
// the technique's own such as the shadow map): how many triangle fragments the rasterizer
// generated at each pixel, before any depth or stencil test (the triangles the draws set up,
// walked by the pipeline's own coverage rule). Its total equals the draws' DrawStats::fragments;
// a difference is reported in warnings().
//
// A buffer is pictured after a pass when its bytes differ from what they were before it, so a
// picture shows what that pass wrote. The observer only reads the buffers: a frame rendered with
// it has the same bytes as one without.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <array>

#include "pipeline/draw.h"
#include "pipeline/framebuffer.h"
#include "pipeline/record.h"
#include "pipeline/texture.h"
#include "shadows/frame.h"
#include "shadows/technique.h"

namespace penumbra::app {

// One picture of the contact sheet.
struct PassPicture {
  std::string pass;      // the pass that wrote it ("volumes", "shadow_map"; "frame" for the result)
  std::string buffer;    // "depth", "stencil", "visibility", "radiance", "colour", "shadow map", ...
  std::string file;      // file name inside the folder
  std::string caption;   // what the picture shows, its scale and the report's figure or section
};

class PassDump : public shadows::PassObserver, public DrawObserver {
 public:
  // Pictures go to `dir` (created). `initial` is the frame buffer the frame renders into, before
  // the frame (what the first pass is compared against); `font` labels the colour bars (missing: no labels, with a
  // warning in warnings()).
  PassDump(std::string dir, const Framebuffer& initial, std::string font);

  // With the scene: the frame's volume and wedge geometry as wireframes after their passes
  // (attach() makes this the pipeline's observer with a record of every draw) and the casters'
  // silhouette edges from the light over the frame (finish()).
  void attach(Pipeline& p, const shadows::PreparedScene& scene);
  void detach();

  void after_pass(const std::string& pass, const Framebuffer& fb) override;
  void after_draw(const Framebuffer& fb, const DrawState& st, const DrawInfo& d, const DrawStats& s) override;
  void show_depth(const std::string& pass, const std::string& what, const Texture2D& depth) override;
  void show_buffer(const std::string& pass, const std::string& what, const Framebuffer& fb) override;

  // The frame as shown (colour target 0) and index.html for technique `t` on `title` (the
  // scene and settings). Returns every file written, index.html last.
  std::vector<std::string> finish(const Framebuffer& fb, const shadows::TechniqueInfo& t, const std::string& title);

  const std::vector<PassPicture>& pictures() const { return pictures_; }
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  struct Snapshot {
    std::vector<std::vector<std::uint8_t>> colors;   // each colour target's bytes (empty: absent)
    std::vector<float> depth;
    std::vector<std::uint8_t> stencil;
  };
  static Snapshot take(const Framebuffer& fb);
  std::string next_file(const std::string& pass, const std::string& buffer);
  void add(const std::string& pass, const std::string& buffer, const std::string& file, const std::string& caption);

  struct Overdraw {
    const Framebuffer* fb = nullptr;
    int width = 0, height = 0;
    std::vector<std::uint32_t> count;   // rows bottom-up
    std::uint64_t fragments = 0;        // the draws' DrawStats::fragments
    int draws = 0;
  };
  void count_overdraw(const Framebuffer& fb, const DrawStats& s);
  void picture_overdraw(const std::string& pass);

  std::string dir_, font_;
  std::vector<Overdraw> overdraw_;   // this pass's, in the order the buffers were first drawn
  Snapshot before_;
  const Framebuffer* frame_;
  Pipeline* pipeline_ = nullptr;
  const shadows::PreparedScene* scene_ = nullptr;
  DrawRecord record_;
  std::vector<std::array<glm::vec4, 3>> wire_;   // this pass's extruded triangles (post-clip)
  bool wire_gs_ = false, wire_cpu_ = false;
  int serial_ = 0;
  std::vector<PassPicture> pictures_;
  std::vector<std::string> files_, warnings_;
};

// The pictures by themselves, for tests and other tools. Each returns width x height x 4 bytes,
// rows bottom-up like the buffers (write_png turns them upright), and may be wider than the
// buffer: the colour bar is on the right.
struct Rgba8Picture {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
};
// Depth in [0, 1], rows bottom-up: normalized between the smallest and largest depth other than
// `clear` (the clear value: black; 1 for light-space maps, camera_depth::kClear = 0 for the
// camera's reversed Z), OpenImageIO's "viridis" map, with a bar labelled by the range.
Rgba8Picture depth_picture(const float* depth, int width, int height, const std::string& font, std::string* range = nullptr,
                           float clear = 1.0f);
// Stencil counts, rows bottom-up: 0 green (lit), k = 1..127 red graded by k / max, wrapped
// counts (128..255, a z-pass count below zero) blue; `range` gets "0 to max".
Rgba8Picture stencil_picture(const std::uint8_t* stencil, int width, int height, std::string* range = nullptr);
// Lines of `segments` (window coordinates, y up) drawn in `colour` over `base` (RGBA8 bytes,
// rows bottom-up, w x h) scaled by `dim`; an opaque picture of the same size.
Rgba8Picture lines_over(const std::vector<std::uint8_t>& base, int w, int h, const std::vector<std::array<glm::vec2, 2>>& segments,
                        const float colour[4], float dim = 0.45f);
// Overdraw counts (one per pixel, rows bottom-up): 0 black, 1..max OpenImageIO's "inferno" by
// count / max, with a bar labelled 0 and max; `range` gets the figures for a caption.
Rgba8Picture overdraw_picture(const std::uint32_t* count, int width, int height, const std::string& font, std::string* range = nullptr);
// A visibility buffer (one float per pixel, rows bottom-up): grey clamp(v, 0, 1); v below 0
// blue, above 1 orange (a sum of wedge coverages outside the valid range), NaN magenta.
Rgba8Picture visibility_picture(const float* v, int width, int height, const std::string& font, std::string* range = nullptr);

}  // namespace penumbra::app
