// Random clip-space triangles with a colour from their position: the scene of the fragment-
// shader hook tests (the prefetch hint, the per-quad scratch), which compare a shader with a
// hook against the same shader without it on many small, overlapping, perspective triangles.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/draw.h"

namespace penumbra::testing_support {

struct ClipVertex {
  glm::vec4 clip;
};
struct ColorVaryings {
  glm::vec4 position;
  glm::vec3 color;
};
// Passes the clip position through; the colour is the position mapped to [0, 1].
struct ClipColorVS {
  ColorVaryings operator()(const ClipVertex& v) const {
    return {v.clip, glm::vec3(v.clip.x * 0.5f + 0.5f, v.clip.y * 0.5f + 0.5f, v.clip.z * 0.5f + 0.5f)};
  }
};

// n triangles around random centres in [-1.2, 1.2]^2 (some cross the edges), of random size,
// depth and w (0.5 .. 2, so perspective-correct interpolation matters); the same for a seed.
inline std::vector<ClipVertex> random_clip_triangles(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-1.2f, 1.2f), size(0.02f, 0.6f), depth(-0.9f, 0.9f), w(0.5f, 2.0f);
  std::vector<ClipVertex> v;
  for (int i = 0; i < n; ++i) {
    const float cx = pos(rng), cy = pos(rng), r = size(rng);
    for (int k = 0; k < 3; ++k) {
      const float ww = w(rng);
      v.push_back({glm::vec4((cx + r * pos(rng)) * ww, (cy + r * pos(rng)) * ww, depth(rng) * ww, ww)});
    }
  }
  return v;
}

// Draws `verts` with ClipColorVS and a default-constructed FS into a 97x83 target (not a
// multiple of the tile, block or quad size) cleared to 0 with depth 1; the depth test off
// unless asked for (then every covered lane that passes it is shaded), points 3 pixels wide.
template <class FS>
Framebuffer render_clip_triangles(const std::vector<ClipVertex>& verts, int threads, DrawStats* stats = nullptr,
                                  Topology topo = Topology::Triangles, bool depth_test = false) {
  Framebuffer fb(97, 83);
  fb.clear_color(0, glm::vec4(0.0f));
  fb.clear_depth(1.0f);
  Pipeline p(PipelineOptions{.threads = threads});
  MeshView<ClipVertex> mesh;
  mesh.vertices = verts;
  mesh.topology = topo;
  DrawState st;
  st.depth.test = depth_test;
  st.raster.point_size = 3.0f;
  const DrawStats s = p.draw(fb, st, mesh, ClipColorVS{}, FS{});
  if (stats) *stats = s;
  return fb;
}

inline bool same_vec3(const glm::vec3& a, const glm::vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

}  // namespace penumbra::testing_support
