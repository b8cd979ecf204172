// Why a pixel has its value: the fragment history of one pixel over a frame's draws, read from
// the pipeline's record (pipeline/record.h, Pipeline::set_record), as text: for the test kit's
// probe failures (testing/history.h) and for `penumbra explain` (shadows/explain.h).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "pipeline/framebuffer.h"
#include "pipeline/record.h"
#include "pipeline/state.h"

namespace penumbra {

// What the buffers held at one pixel.
struct PixelValue {
  std::array<std::optional<glm::vec4>, kMaxColorTargets> color;
  std::optional<float> depth;
  std::optional<std::uint8_t> stencil;
};
PixelValue pixel_value(const Framebuffer& fb, glm::ivec2 pixel);
std::string to_string(const PixelValue& v);

// One command of a frame as seen from one pixel.
struct CommandHistory {
  std::string label;                 // "draw 2 \"floor\"", "clear depth to 1"
  bool is_draw = false;
  DrawState state;                   // the draw's state
  DrawRecord record;                 // what the draw recorded for the pixel
  PixelValue before, after;
  int fb_width = 0, fb_height = 0;
};

// Why each primitive of one draw did or did not change `pixel`: every fragment the record
// kept for it (depth, facing, stencil / depth outcome, discard, colour written), and for the
// primitives without one whether they were clipped away entirely, culled, degenerate, outside
// the viewport or scissor, or simply did not cover the pixel centre (recomputed with the
// pipeline's own fixed-point setup). At most `max_lines` primitives are listed one by one.
// `before` (the pixel's value before the draw) words the depth and stencil failures.
std::string describe_draw(const DrawRecord& record, const DrawState& state, int fb_width, int fb_height,
                          glm::ivec2 pixel, const PixelValue& before = {}, std::size_t max_lines = 24);

// The whole history: each command, the pixel's value before and after it, and describe_draw.
std::string format_history(glm::ivec2 pixel, const std::vector<CommandHistory>& commands);

const char* to_string(CompareFunc f);
const char* to_string(TestOutcome o);

}  // namespace penumbra
