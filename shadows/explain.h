// Why a pixel has its value (`penumbra explain`): PixelWatch follows one pixel through a frame,
// as the pipeline's command observer with a record of that pixel and as the frame's pass
// observer, and keeps every draw into the frame's buffer with the fragments that reached the
// pixel (their tests, stencil before and after, the colour targets before and after the writes,
// the shader's inputs and outputs) and every clear, each under the pass it ran in. A technique's
// account (Technique::account) reads that history and reasons in its own terms (taps lit,
// volumes crossed, wedge coverages, samples lit) down to one number: the visibility the frame's
// visibility buffer holds at the pixel.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/draw.h"
#include "pipeline/history.h"
#include "pipeline/record.h"
#include "shadows/frame.h"

namespace penumbra::shadows {

// Where a draw's vertices came from: an object's mesh (as the receiver, as the caster, or its
// triangles with adjacency) or the technique's own geometry (CPU-extruded volumes or wedges).
enum class DrawSource : std::uint8_t { Receiver, Caster, Adjacency, Own };
const char* to_string(DrawSource s);

// One draw into the frame's buffer, as the pixel saw it.
struct PixelDraw {
  std::string pass;                 // the pass it ran in (PassInfo name)
  int index = 0;                    // the draw's number in the frame (every draw, any buffer)
  DrawInfo info;
  DrawSource source = DrawSource::Own;
  int object = -1;                  // into PreparedScene::objects, unless source is Own
  DrawState state;
  PixelValue before, after;
  DrawStats stats;
  std::vector<RecordedFragment> fragments;       // at the pixel, in the order they were tested
  std::vector<RecordedPrimitive> primitives;     // post-clip primitives of those fragments (by id)
  std::string why;                  // what happened to each primitive at the pixel (describe_draw)

  // The mesh triangle primitive `id` of this draw stands for: for Receiver and Caster draws the
  // triangle of the object's index list, for Adjacency the input triangle (its second copy,
  // reversed, maps to the same triangle: two-sided casters); -1 for Own geometry.
  long source_triangle(std::uint32_t id, const PreparedScene& s) const;
  // "object 1 triangle 4077", "object 0 triangle 12 (reversed copy)", "CPU geometry primitive 9".
  std::string describe_primitive(std::uint32_t id, const PreparedScene& s) const;
};

// A clear or copy of the frame's buffer.
struct PixelCommand {
  std::string pass;
  std::string what;
  std::size_t draws_before = 0;     // how many PixelDraws came before it
  PixelValue after;
};

// What the geometry stage emitted for one input primitive in one draw (PixelWatch::focus).
struct EmittedPrimitives {
  std::string pass;
  int draw = 0;
  std::vector<RecordedPrimitive> primitives;   // post-geometry, in emission order
};

struct PixelHistory {
  glm::ivec2 pixel{0};
  std::vector<EmittedPrimitives> emitted;      // for the focused primitive, every GS draw of its object
  int width = 0, height = 0;
  std::vector<PixelDraw> draws;
  std::vector<PixelCommand> commands;
  std::vector<std::pair<std::string, int>> other_draws;   // (pass, count) of draws into other buffers
  PixelValue final_state;

  // The value of colour target `target` at the pixel, step by step: (pass, what, value) after
  // each clear and each written fragment, in order. The last is the final value.
  struct Step {
    std::string pass, what;
    float value = 0.0f;
    const PixelDraw* draw = nullptr;
    const RecordedFragment* fragment = nullptr;   // null for a clear
  };
  std::vector<Step> target_steps(int target, const PreparedScene& s) const;
};

// Follows `pixel` of `frame` through the frame rendered while it lives: attach it to the
// pipeline (it sets itself as the pipeline's observer, with its own record) and set
// FrameOptions::observer to it. Restores the pipeline's record and observer when destroyed.
class PixelWatch final : public DrawObserver, public PassObserver {
 public:
  PixelWatch(Pipeline& p, const Framebuffer& frame, const PreparedScene& s, glm::ivec2 pixel);
  ~PixelWatch() override;
  PixelWatch(const PixelWatch&) = delete;
  PixelWatch& operator=(const PixelWatch&) = delete;

  void before_draw(const Framebuffer& fb, const DrawState& st, const DrawInfo& d) override;
  void after_draw(const Framebuffer& fb, const DrawState& st, const DrawInfo& d, const DrawStats& s) override;
  void after_command(const Framebuffer* fb, const std::string& what) override;
  void after_pass(const std::string& pass, const Framebuffer& fb) override;

  // Also keep what the geometry shader emits for input triangle `triangle` of object `object`'s
  // triangles with adjacency, in every draw of it.
  void focus(int object, std::uint32_t triangle) {
    focus_object_ = object;
    focus_triangle_ = triangle;
  }

  // The history so far (the final state is read from the frame buffer now).
  PixelHistory history() const;

 private:
  Pipeline& p_;
  const Framebuffer& frame_;
  const PreparedScene& scene_;
  DrawRecord record_;
  DrawRecord* old_record_;
  DrawObserver* old_observer_;
  PixelHistory h_;
  std::size_t pass_draws_ = 0, pass_commands_ = 0;   // the first draw / command of the pass in progress
  std::vector<std::pair<std::string, int>> pending_other_;
  int other_in_pass_ = 0;
  int draws_ = 0;
  PixelValue before_;
  std::vector<std::size_t> emitted_in_pass_;
  int focus_object_ = -1;
  std::uint32_t focus_triangle_ = 0;
};

// A technique's reasoning about one pixel: lines of text, in order, the last of which names the
// visibility; `visibility` is the number it computes (equal, to the last bit, to the visibility
// buffer when the account is right); `values` the account's numbers by name, for JSON.
struct PixelAccount {
  std::vector<std::string> lines;
  float visibility = 1.0f;
  std::vector<std::pair<std::string, double>> values;
  void add(std::string key, double v) { values.emplace_back(std::move(key), v); }
};

// The last fragment of pass `pass` that was written at the pixel (null: none was).
const RecordedFragment* last_written(const PixelHistory& h, const std::string& pass, const PixelDraw** draw = nullptr);

// One input triangle of an object's triangles with adjacency, as the silhouette test sees it:
// its six vertices (v0, a01, v1, a12, v2, a20) in world space, how much it faces the light
// (shaders::light_facing), and per edge its neighbour's facing and whether the edge is a
// silhouette (the triangle faces the light and the neighbour does not).
struct AdjacencyPrimitive {
  int object = -1;
  std::uint32_t triangle = 0;
  std::array<std::uint32_t, 6> indices{};
  std::array<glm::vec3, 6> world{};
  float facing = 0.0f;
  std::array<float, 3> neighbour_facing{};
  std::array<bool, 3> silhouette{};
  bool reversed_copy = false;   // the second, reversed copy of a two-sided caster
};
// Throws std::invalid_argument naming the object or triangle when out of range or not a caster.
AdjacencyPrimitive adjacency_primitive(const PreparedScene& s, int object, std::uint32_t triangle);

// The account every technique has: the visibility buffer's value step by step (each clear and
// each write, blended or not) to its last value.
PixelAccount visibility_steps_account(const PixelHistory& h, const PreparedScene& s);

// A stencil change at the pixel: one fragment of a volume draw, its test and its step.
struct StencilStep {
  const PixelDraw* draw = nullptr;
  const RecordedFragment* fragment = nullptr;
  int delta = 0;   // stencil after - before, as a signed 8-bit step (wrapping ops: -1 is 255 - 0)
};
// The fragments of `draws` that changed (or could have changed) the stencil at the pixel, in
// order, and the text of one: "object 1 triangle 80 (GS volume), back face, depth 0.97 fails
// against 0.95: stencil 0 -> 1 (+1)".
std::vector<StencilStep> stencil_steps(const std::vector<const PixelDraw*>& draws);
std::string describe(const StencilStep& s, const PreparedScene& scene);
// The draws of one pass, in order.
std::vector<const PixelDraw*> draws_of(const PixelHistory& h, const std::string& pass);

// The account of stencil shadow volumes: the volume faces the pixel's ray crossed (+1 / -1),
// the final count, and the lit pass's stencil test (EQUAL 0) deciding between the lit pass's
// visibility and the depth pre-pass's.
PixelAccount stencil_volume_account(const PixelHistory& h, const PreparedScene& s, bool zfail);

// "(0.25, 1, 0.5, 1)" and the shortest decimal that reads back as the same float ("0.5625",
// "0.33333334").
std::string float_text(float v);
std::string vec_text(const glm::vec4& v);

}  // namespace penumbra::shadows
