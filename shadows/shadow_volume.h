// Stencil shadow volumes (report 2.3, 2.3.2, 4.4): a depth pre-pass, the volumes of each
// light counted in the stencil buffer (z-pass or z-fail, two-sided, wrapping), then the lit
// pass where the stencil is 0. Volumes are extruded on the CPU or in a geometry shader; both
// give the same triangles in the same order, so the stencil masks are bit-identical.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec4.hpp>

#include "pipeline/draw.h"
#include "shaders/shadow_volume_shaders.h"
#include "shadows/frame.h"
#include "shadows/settings.h"
#include "shadows/technique.h"

namespace penumbra::shadows {

enum class VolumeCounting : std::uint8_t { ZPass, ZFail };
enum class Extrusion : std::uint8_t { Cpu, Gs };
// How volumes reaching infinity survive the far plane: the infinite far-plane projection
// (report eq. 2.3, with Everitt and Kilgard's epsilon), or GL_DEPTH_CLAMP during the volume pass.
enum class VolumeFar : std::uint8_t { Infinite, DepthClamp };

struct ShadowVolumeSettings {
  VolumeCounting counting = VolumeCounting::ZFail;
  Extrusion extrusion = Extrusion::Gs;
  VolumeFar far = VolumeFar::Infinite;
  // Skip (contract 4): no volume for a caster whose volume cannot reach the camera's view
  // (shadows/caster_culling.h); the stencil and the image are identical either way.
  bool cull_casters = true;
};

// `--extrude`, shared by the volumes, the accumulated volumes and the wedges.
template <class S>
Knob<S> extrusion_knob(Extrusion S::*m) {
  return choice_knob<S, Extrusion>("--extrude", m, {{"cpu", Extrusion::Cpu}, {"gs", Extrusion::Gs}},
                                   "Shadow volume extrusion: cpu or gs (geometry shader)");
}

// The knobs of ShadowVolumeSettings (`counting` is the technique's: sv-zpass or sv-zfail).
inline const KnobList<ShadowVolumeSettings>& shadow_volume_knobs() {
  using S = ShadowVolumeSettings;
  static const KnobList<S> k = {
      extrusion_knob<S>(&S::extrusion),
      choice_knob<S, VolumeFar>("--sv-far", &S::far, {{"infinite", VolumeFar::Infinite}, {"clamp", VolumeFar::DepthClamp}},
                                "Volumes at infinity: infinite far plane or depth clamp"),
      cull_casters_knob<S>(&S::cull_casters),
  };
  return k;
}

// Extruded geometry built on the CPU: a triangle list, indexed when `indices` is non-empty.
template <class V>
struct ExtrudedMesh {
  std::vector<V> vertices;
  std::vector<std::uint32_t> indices;
  void clear() {
    vertices.clear();
    indices.clear();
  }
  bool empty() const { return vertices.empty(); }
};

// The one CPU-or-GS switch of extruded geometry (shadow volumes, the wedges and their umbra
// volumes): on the CPU, `build(cpu)` fills `cpu` (cleared first) with one caster's triangles in
// the geometry shader's order, drawn through `cpu_vs`; in the geometry stage, the caster's
// adjacency is drawn through `vs` and `gs`. Both give the same triangles in the same order. An
// empty CPU build draws nothing.
template <class V, class Build, class CpuVS, class VS, class GS, class FS>
DrawStats draw_extruded(Pipeline& p, Framebuffer& fb, const DrawState& st, Extrusion how, const DrawableObject& obj,
                        ExtrudedMesh<V>& cpu, Build&& build, const CpuVS& cpu_vs, const VS& vs, const GS& gs, const FS& fs) {
  if (how == Extrusion::Gs) return p.draw(fb, st, obj.adjacency_view(), vs, gs, fs);
  cpu.clear();
  build(cpu);
  if (cpu.empty()) return {};
  MeshView<V> m;
  m.vertices = cpu.vertices;
  m.indices = cpu.indices;
  return p.draw(fb, st, m, cpu_vs, fs);
}

struct ShadowVolumeStats {
  std::uint64_t silhouette_edges = 0;
  std::uint64_t volume_triangles = 0;
  std::uint64_t stencil_fragments = 0;
  std::uint64_t culled_casters = 0;   // casters whose volume was skipped (cull_casters)
};

// The homogeneous light position (see shaders/shadow_volume_shaders.h).
glm::vec4 homogeneous_light(const scene::Light& l);

// The camera with an infinite far plane (eq. 2.3): used by every pass of the technique so the
// depths of the pre-pass, the volumes and the lit pass agree.
// Polygon offset units (GL's r: one step of the float depth buffer at the primitive's depth)
// that the volume pass adds to every volume triangle, so that a depth tie between a volume face
// and the surface it lies on resolves as "behind the surface" in both countings. Without it the
// front cap of a light-facing triangle seen from behind (at the camera silhouette of the caster)
// can interpolate one ulp in front of the visible triangle it lies behind, z-fail skips it and
// the pixel counts -1 (regression test ShadowVolume.CapTieAtCameraSilhouetteCountsBehind).
// Interpolated depths of two triangles at one pixel differ by a few ulps of rounding (three
// products and two sums in float, each half an ulp); 4 covers it and moves shadow boundaries
// by 4 depth steps, far below the depth-precision limit of the infinite projection.
inline constexpr float kVolumeOffsetUnits = 4.0f;
CameraMatrices camera_matrices_infinite(const scene::Camera& c, int width, int height);

// CPU extrusion (report 2.3), the `--extrusion cpu` path: the volume of one object as a
// triangle list of homogeneous world positions, built from its edge list as the report's CPU
// path does: each triangle's facing once, the caps of the triangles facing the light, then per
// edge its silhouette multiplicity (DrawableObject::edges) and that many side quads. A
// construction of its own, not the geometry shader's: it shares only the facing test and the
// extrusion to infinity (shaders/shadow_volume_shaders.h), emits caps before quads, and gives the same
// triangles as the geometry shader up to order (stencil counting is order-free) on closed and
// two-sided casters; on a non-manifold edge it emits the net quads where the geometry shader's
// pairing may emit opposite pairs. `front_cap`, when given, receives one flag per output
// triangle: 1 for a front cap's. Returns the silhouette edges (with multiplicity).
std::size_t extrude_volume_from_edges(const DrawableObject& o, const glm::vec4& light, shaders::Caps caps, std::vector<glm::vec4>& out,
                                      std::vector<std::uint8_t>* front_cap = nullptr);

// The reference: the geometry shader's own per-triangle extrusion (shaders::extrude_triangle)
// run on the CPU over the adjacency, in the geometry shader's exact order.
std::size_t extrude_volume_per_triangle(const DrawableObject& o, const glm::vec4& light, shaders::Caps caps, std::vector<glm::vec4>& out,
                                        std::vector<std::uint8_t>* front_cap = nullptr);

struct VolumeCount {
  std::uint64_t light_facing = 0;
  std::uint64_t silhouette_edges = 0;
};
// Light-facing triangles and possible silhouette edges of one object (report 2.3).
VolumeCount count_volume(const DrawableObject& o, const glm::vec4& light);

class ShadowVolumeTechnique {
 public:
  // Full frame into fb (make_frame_buffer): passes "depth_prepass", "volumes", "lit".
  // Several lights add up; the visibility target holds light 0's mask (0 or 1).
  void render(Pipeline& p, Framebuffer& fb, const PreparedScene& s, std::span<const scene::Light> lights,
              const ShadowVolumeSettings& cfg, const FrameOptions& o, PassTimes& t);

  // The building block of accumulated shadows (the depth pre-pass is depth_prepass of
  // frame_skeleton.h, Prepass::AmbientRadiance). Clears the stencil and counts the volumes of `light` into it.
  void stencil_volumes(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const glm::vec4& light,
                       const CameraMatrices& cam, const ShadowVolumeSettings& cfg);

  const ShadowVolumeStats& stats() const { return stats_; }

 private:
  ShadowVolumeStats stats_;
  ExtrudedMesh<glm::vec4> cpu_volume_;
  std::vector<std::uint8_t> cpu_front_cap_;
};

// The registry's `--algo sv-zpass` and `sv-zfail`: the scene light's volumes.
TechniqueInfo shadow_volume_technique(VolumeCounting counting);

}  // namespace penumbra::shadows
