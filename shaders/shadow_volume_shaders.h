// The stencil shadow volume shader family (report 2.3, 4.4): silhouette detection on
// triangles with adjacency and extrusion to infinity (w = 0), shared by the CPU path and the
// geometry shader so both produce bit-identical volume geometry.
//
// The light is a homogeneous position: (x, y, z, 1) for a point light, (-d, 0) for a
// directional light travelling along d. A vertex p extrudes along p * L.w - L.xyz.
#pragma once

#include <array>
#include <span>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/draw.h"
#include "shaders/basic.h"

namespace penumbra::shaders {

struct VolumeVaryings {
  glm::vec4 position;   // clip space
  glm::vec4 world;      // homogeneous world position (w = 1 for mesh vertices)
};

// Vertex stage for volume drawing: world position kept for the geometry stage.
struct VolumeVS {
  glm::mat4 model{1.0f};
  glm::mat4 view_projection{1.0f};
  VolumeVaryings operator()(const MeshVertex& v) const {
    const glm::vec4 w = model * glm::vec4(v.position, 1.0f);
    return {view_projection * w, w};
  }
};

// Vertex stage for CPU-built volumes: the vertex already is a homogeneous world position.
struct HomogeneousVS {
  glm::mat4 view_projection{1.0f};
  VolumeVaryings operator()(const glm::vec4& world) const { return {view_projection * world, world}; }
};

// Vertex stage for volumes the CPU already took to clip space (volume_clip).
struct ClipSpaceVS {
  VolumeVaryings operator()(const glm::vec4& clip) const { return {clip, clip}; }
};

// Front caps lie on the caster's light-facing triangles. Where such a triangle is seen from
// behind, at the caster's camera silhouette, its cap can interpolate an ulp in front of the
// visible triangle it lies behind (a depth tie below float resolution); z-fail then does not
// count it and the pixel counts -1 (found by the stress matrix; regression test
// StressMatrix.ZPassEqualsZFailAtTheCameraSilhouetteTie). Exactly, a front cap
// is never in front of the visible surface of a closed caster, so the cap is pushed back. Under
// the camera's reversed Z (camera_depth.h) a finite point's clip z is near (the projection's z
// row is (0, 0, 0, near)) and its window depth near / distance, so scaling clip z by
// kFrontCapDepthScale = 1 - 2^-20 scales the cap's window depth by that factor everywhere on
// it: 8 to 16 ulps of the depth at every pixel, above the few-ulp rounding of two
// interpolations, and one millionth of the distance (1.4e-3 units at 1500; the old constant
// window offset of 2^-22 was 13.7 units there with a near plane of 0.05). Side faces and the
// back cap (w = 0, clip z = 0) are untouched, so no shadow boundary moves.
inline constexpr float kFrontCapDepthScale = 1.0f - 0x1p-20f;
inline glm::vec4 volume_clip(const glm::mat4& view_projection, const glm::vec4& p, bool front_cap) {
  glm::vec4 c = view_projection * p;
  if (front_cap) c.z *= kFrontCapDepthScale;
  return c;
}

// How much a triangle faces the light: the dot of its (counter-clockwise) normal with the
// direction to the light, > 0 facing it. The value depends on the triangle only, not on which
// corner it is given from: the corners are rotated so the lexicographically smallest comes
// first. A silhouette test reads a triangle's facing twice, once for itself and once as a
// neighbour seen from the far side of an edge (given from another corner), and both readings
// must agree or a grazing triangle's edge extrudes once or three times and the volume cracks.
// Reversing the corners negates the value exactly (the cross product's operands swap).
inline bool lex_less(const glm::vec3& p, const glm::vec3& q) {
  return p.x != q.x ? p.x < q.x : p.y != q.y ? p.y < q.y : p.z < q.z;
}
inline float light_facing(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec4& light) {
  const glm::vec3* p[3] = {&a, &b, &c};
  int k = lex_less(b, a) ? 1 : 0;
  if (lex_less(c, *p[k])) k = 2;
  const glm::vec3& o = *p[k];
  const glm::vec3 n = glm::cross(*p[(k + 1) % 3] - o, *p[(k + 2) % 3] - o);
  const glm::vec3 to_light = glm::vec3(light) - o * light.w;
  return glm::dot(n, to_light);
}

// A triangle faces the light when light_facing > 0; exactly zero (degenerate, or the light in
// its plane) counts as not facing (scene/prepare.h).
inline bool faces_light(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec4& light) {
  return light_facing(a, b, c, light) > 0.0f;
}

inline glm::vec4 extrude_to_infinity(const glm::vec3& p, const glm::vec4& light) {
  return glm::vec4(p * light.w - glm::vec3(light), 0.0f);
}

// The side quad of a silhouette edge e0 -> e1 (the quad faces out of the volume when the edge
// runs this way) as a 4-vertex strip. Its diagonal does not depend on the direction: the strip
// is (e0, e0 at infinity, e1, e1 at infinity) when e0 comes first in (x, y, z) order, else
// (e1, e0, e1 at infinity, e0 at infinity), the same two triangles as the quad of e1 -> e0
// reversed. So the two quads of an edge used in both directions (a non-manifold edge, a fold
// of a two-sided caster) rasterize to the same fragments with opposite facing and cancel in
// the stencil exactly, as the CPU's edge multiplicity cancels them before drawing.
inline bool before(const glm::vec3& a, const glm::vec3& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}
template <class Emit, class End>
void emit_side_quad(const glm::vec3& e0, const glm::vec3& e1, const glm::vec4& light, Emit&& emit, End&& end) {
  if (before(e1, e0)) {
    emit(glm::vec4(e1, 1.0f), false); emit(glm::vec4(e0, 1.0f), false);
    emit(extrude_to_infinity(e1, light), false); emit(extrude_to_infinity(e0, light), false);
  } else {
    emit(glm::vec4(e0, 1.0f), false); emit(extrude_to_infinity(e0, light), false);
    emit(glm::vec4(e1, 1.0f), false); emit(extrude_to_infinity(e1, light), false);
  }
  end();
}

// Which caps a volume gets. Z-fail needs both. Z-pass needs none on a closed caster, whose
// visible surface hides its front cap anyway; a two-sided caster (DrawableObject::two_sided)
// needs its front caps in z-pass too, because the side of it that faces the light may be the
// side the lit pass culls, so nothing else stops a view ray entering the volume through it.
// Back caps lie at infinity, behind every finite receiver, and never count in z-pass.
enum class Caps : std::uint8_t { None = 0, Front = 1, Both = 3 };
inline bool has_front_cap(Caps c) { return (static_cast<unsigned>(c) & 1u) != 0; }
inline bool has_back_cap(Caps c) { return (static_cast<unsigned>(c) & 2u) != 0; }

// The volume geometry of one triangle with adjacency (world positions in the 6-index order
// (v0, a01, v1, a12, v2, a20)), as triangle strips handed to `strip(first, count)` through
// `emit(vertex, front_cap)`: nothing unless the triangle faces the light; else the front cap (if asked),
// one quad per silhouette edge (report listing 4.3: e0, e0 at infinity, e1, e1 at infinity, or
// the same quad from the other end: emit_side_quad),
// and the back cap (if asked): the triangle at infinity, reversed so it faces out of the volume. Open
// edges carry the triangle's own opposite vertex (scene/adjacency.h), so their "neighbour"
// faces away and they always extrude: the volume of an open caster stays closed. An open
// caster's adjacency also holds every triangle reversed (DrawableObject::two_sided), so the
// side facing the light extrudes whichever side that is.
// Returns the number of silhouette edges.
template <class Emit, class End>
int extrude_triangle(std::span<const glm::vec3, 6> w, const glm::vec4& light, Caps caps, Emit&& emit, End&& end) {
  if (!faces_light(w[0], w[2], w[4], light)) return 0;
  if (has_front_cap(caps)) {
    emit(glm::vec4(w[0], 1.0f), true); emit(glm::vec4(w[2], 1.0f), true); emit(glm::vec4(w[4], 1.0f), true);
    end();
  }
  int edges = 0;
  for (int e = 0; e < 3; ++e) {
    const glm::vec3& e0 = w[static_cast<std::size_t>(2 * e)];
    const glm::vec3& adj = w[static_cast<std::size_t>(2 * e + 1)];
    const glm::vec3& e1 = w[static_cast<std::size_t>((2 * e + 2) % 6)];
    if (faces_light(e0, adj, e1, light)) continue;   // the neighbour faces the light too
    ++edges;
    emit_side_quad(e0, e1, light, emit, end);
  }
  if (has_back_cap(caps)) {
    emit(extrude_to_infinity(w[0], light), false); emit(extrude_to_infinity(w[4], light), false);
    emit(extrude_to_infinity(w[2], light), false);
    end();
  }
  return edges;
}

// The geometry-shader path (report listings 4.2 and 4.3): no mesh triangle passes through.
struct ShadowVolumeGS {
  static constexpr Topology input = Topology::TrianglesAdjacency;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 18;   // front cap 3 + three quads 12 + back cap 3

  glm::mat4 view_projection{1.0f};
  glm::vec4 light{0.0f, 10.0f, 0.0f, 1.0f};
  Caps caps = Caps::Both;                   // z-fail needs both; see Caps

  void operator()(std::span<const VolumeVaryings, 6> in, Emitter<VolumeVaryings>& out) const {
    std::array<glm::vec3, 6> w;
    for (std::size_t i = 0; i < 6; ++i) w[i] = glm::vec3(in[i].world);
    extrude_triangle(std::span<const glm::vec3, 6>(w), light, caps,
                     [&](const glm::vec4& p, bool front_cap) { out.emit({volume_clip(view_projection, p, front_cap), p}); },
                     [&] { out.end_primitive(); });
  }
};

// Writes nothing but the stencil (colour masks off in the volume pass).
struct StencilOnlyFS {
  void operator()(const VolumeVaryings&, const FragCoord&) const {}
};

}  // namespace penumbra::shaders
