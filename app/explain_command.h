// `penumbra explain --scene S --algo A --pixel X,Y [--format text|json]`: one pixel's whole
// history across the technique's passes (every draw that reached it, each fragment's tests,
// stencil before and after, blending from what to what, the shader's outputs, and for the
// primitives that left no fragment why: clipped, culled, degenerate, not covering), then the
// technique's own account ending in the visibility the frame's visibility buffer holds there;
// with --truth, the ray-traced truth's rays at the pixel, samples lit of samples.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <glm/vec2.hpp>
#include <nlohmann/json.hpp>

#include "app/render_algo.h"
#include "scene/scene.h"
#include "shadows/explain.h"
#include "shadows/ground_truth.h"

namespace penumbra::app {

struct ExplainOptions {
  AlgoArgs algo;
  int width = 640, height = 480;
  int threads = 1;
  glm::ivec2 pixel{0};
  // --primitive N [--object K]: also the geometry stage of input triangle N of object K's
  // triangles with adjacency (K: the first caster when -1).
  std::optional<std::uint32_t> primitive;
  int object = -1;
  // --truth [--truth-samples N]: also the ray-traced truth at the pixel, the pixel's own camera
  // ray and its shadow rays, as `bench --truth` and `render --truth-visibility` trace it.
  bool truth = false;
  int truth_samples = shadows::kDefaultGroundTruthSamples;
};

struct ExplainResult {
  shadows::PreparedScene scene;     // what the frame drew (object indices of the history)
  shadows::PixelHistory history;
  shadows::PixelAccount account;
  float visibility = 1.0f;          // what the visibility buffer holds at the pixel
  bool reached = false;             // some draw's primitive covered the pixel
  std::string technique_summary;
  std::vector<shadows::PassInfo> passes;
  std::optional<shadows::AdjacencyPrimitive> primitive;
  std::optional<shadows::PixelTruth> truth;
};

// Parses "X,Y" (whole numbers); throws std::invalid_argument naming the value.
glm::ivec2 parse_pixel(const std::string& s);

// Renders one frame of o.algo on `sc` watching o.pixel. Throws std::invalid_argument for a pixel
// outside the image (naming the pixel and the size).
ExplainResult explain_pixel(const scene::Scene& sc, const ExplainOptions& o);

std::string explain_text(const ExplainResult& r, const ExplainOptions& o);
nlohmann::ordered_json explain_json(const ExplainResult& r, const ExplainOptions& o);

}  // namespace penumbra::app
