// `penumbra walkthrough [--out DIR]`: DIR/walkthrough.md and its pictures in DIR/walkthrough/,
// generated from real output. It follows one bunny triangle through every stage of the pipeline
// (its input vertices and adjacency, the vertex stage's outputs, primitive assembly with
// adjacency, the geometry shader's silhouette test and what it emitted, clipping, the pixels
// rasterization gave it) and one shadowed floor pixel through every pass of stencil shadow
// volumes (z-fail, the volume faces extruded in the geometry shader), then asks every
// technique and the ray-traced truth about that pixel. The triangle is the one whose volume's
// face first changed the pixel's stencil count, so the two stories meet.
//
// Everything in it is a value the pipeline computed (no timings), so the same tree writes the
// same bytes; CI regenerates it and fails when docs/walkthrough.md is stale.
#pragma once

#include <string>
#include <vector>

namespace penumbra::app {

struct WalkthroughOptions {
  std::string out = "docs";
  int width = 320, height = 240;
  int threads = 2;
};

// Writes the walkthrough; returns every file written, walkthrough.md last. Throws
// std::runtime_error when the scene has no pixel or triangle of the kind it follows.
std::vector<std::string> write_walkthrough(const WalkthroughOptions& o);

}  // namespace penumbra::app
