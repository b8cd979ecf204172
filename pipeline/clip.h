// Homogeneous clipping before the divide (GL 4.6 §13.7), with a guard band.
//
// Triangles that lie inside every plane pass untouched (the common case keeps exact
// coordinates). Others are clipped against: w >= kMinW (so the divide never meets 0; w = 0
// vertices of shadow volumes are ordinary input), the z planes -w <= z <= w
// (0 <= z <= w under ClipDepth::ZeroToOne; skipped under depth clamp), and a guard band |x|, |y| <= g w that is wider than the
// viewport, so x / y clipping only happens where window coordinates would overflow the
// fixed-point range; pixels inside the viewport are decided by the exact rasterizer.
#pragma once

#include <array>
#include <cstdint>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/state.h"

namespace penumbra {

// Smallest w a clipped vertex may have: every 1/w is then finite.
inline constexpr float kMinW = 1e-30f;
// How far (in pixels) the guard band reaches beyond the viewport on every side. With
// viewports up to 16384 px at |origin| <= 16384, window coordinates stay within 2^16 px,
// i.e. 2^24 in 8-bit fixed point: edge-function products fit int64 with room to spare.
inline constexpr float kGuardBandPixels = 16384.0f;
inline constexpr int kMaxViewportSize = 16384;

struct ClipConfig {
  bool clip_z = true;        // false under GL_DEPTH_CLAMP
  bool z_from_zero = false;  // ClipDepth::ZeroToOne: the near-side z plane is z >= 0, not z >= -w
  float guard_x = 1.0f;      // g in |x| <= g w (NDC units)
  float guard_y = 1.0f;
};

// Throws PipelineError for viewports outside the supported range.
ClipConfig make_clip_config(const Viewport& vp, bool depth_clamp);

struct ClipVertex {
  glm::vec4 position;
  glm::vec3 weights;         // barycentric weights relative to the input triangle's vertices
};

// A convex polygon: 0 vertices (clipped away) or 3 and more.
struct ClippedPolygon {
  static constexpr int kMaxVertices = 3 + 7;
  std::array<ClipVertex, kMaxVertices> v;
  int count = 0;
  bool clipped = false;      // false: the input triangle passed unchanged
};

// Bit i set: outside plane i. 0 means inside everything (trivial accept).
std::uint32_t outcode(const glm::vec4& p, const ClipConfig& c);

// Sutherland-Hodgman in homogeneous space. An intersection is always computed from the
// inside vertex toward the outside one, so two triangles sharing an edge get bit-identical
// new vertices on it (watertightness survives clipping).
void clip_triangle(const std::array<glm::vec4, 3>& p, const ClipConfig& c, ClippedPolygon& out);

// Liang-Barsky for a segment a->b: the kept parameter range [t0, t1]; false if nothing is left.
bool clip_line(const glm::vec4& a, const glm::vec4& b, const ClipConfig& c, float& t0, float& t1);

inline bool point_inside(const glm::vec4& p, const ClipConfig& c) { return outcode(p, c) == 0; }

}  // namespace penumbra
