// Penumbra wedges, the soft shadow volumes of Akenine-Möller and Assarsson (report 3.2, 4.5), for
// spherical and rectangular lights: the hard shadow of the light centre as the umbra estimate,
// one wedge per silhouette edge, and per wedge fragment the signed coverage of the light by the
// edge's hard-shadow quad, summed into a float visibility buffer. Wedges are built on the CPU
// or in a geometry shader; both give the same triangles in the same order, so the visibility
// buffers are bit-identical.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec2.hpp>

#include "pipeline/draw.h"
#include "shaders/penumbra_wedge_shaders.h"
#include "shadows/area_light.h"
#include "shadows/explain.h"
#include "shadows/frame.h"
#include "shadows/shadow_volume.h"
#include "shadows/wedge_coverage.h"

namespace penumbra::shadows {

enum class WedgeCoverage : std::uint8_t { Exact, Lut };

struct PenumbraWedgeSettings {
  LightShape light_shape = LightShape::Sphere;
  float light_radius = 0.2f;               // Sphere
  glm::vec2 light_size{0.4f, 0.4f};        // Rect: width x height
  Extrusion extrusion = Extrusion::Gs;     // wedges (and the umbra's hard volumes) on the CPU or in a GS
  WedgeCoverage coverage = WedgeCoverage::Exact;
  // The visibility buffer's resolution relative to the frame, in (0, 1] (report 3.2.4: the
  // quality / speed knob). Below 1 the umbra and wedges run in a smaller buffer that the lit
  // pass reads with bilinear filtering.
  float visibility_scale = 1.0f;
  // The wedge-plane test before any coverage work (design contract 4: a switchable skip; the
  // image is bit-identical with it off).
  bool wedge_plane_rejection = true;
  // Skip the umbra volumes and wedges of casters none of whose primitives can produce a fragment
  // in the viewport (shadows/wedge_culling.h; design contract 4: the image is identical).
  bool cull_casters = true;
};

// The knobs of PenumbraWedgeSettings (the light's shape and size come from the scene light).
inline const KnobList<PenumbraWedgeSettings>& penumbra_wedge_knobs() {
  using S = PenumbraWedgeSettings;
  static const KnobList<S> k = {
      extrusion_knob<S>(&S::extrusion),
      choice_knob<S, WedgeCoverage>("--coverage", &S::coverage, {{"exact", WedgeCoverage::Exact}, {"lut", WedgeCoverage::Lut}},
                                    "wedges: light coverage by exact clipping or the report's lookup table"),
      float_knob<S>("--visibility-scale", &S::visibility_scale, "wedges: visibility buffer resolution / frame, in (0, 1]", 0.0625f, 1.0f),
      switch_knob<S>("--no-wedge-plane-rejection", &S::wedge_plane_rejection, false,
                     "wedges: run the coverage for every wedge fragment (the skip's image is identical)"),
      cull_casters_knob<S>(&S::cull_casters),
  };
  return k;
}

// Throws std::invalid_argument naming the bad setting.
void validate(const PenumbraWedgeSettings& s);

// The area light the technique uses for a scene: area_light_from(scene light, the settings'
// shape, radius and size, aimed at the casters' centre), the same light the accumulated
// reference (accumulation.h) is given in comparisons.
AreaLight wedge_area_light(const PreparedScene& s, const PenumbraWedgeSettings& cfg);

struct PenumbraWedgeStats {
  std::uint64_t silhouette_edges = 0;   // of the light centre (the umbra quads)
  std::uint64_t wedges = 0;             // drawn (both passes)
  std::uint64_t wedges_near_eye = 0;    // drawn by back faces because the eye may be inside
  std::uint64_t wedges_clamped = 0;     // light (nearly) touching the edge's line
  std::uint64_t wedge_triangles = 0;    // 16 per wedge
  std::uint64_t wedge_fragments = 0;    // rasterized wedge fragments
  std::uint64_t wedge_fragments_shaded = 0;   // that passed the depth test and ran the shader
  bool umbra_zpass = false;             // the umbra was counted z-pass (eye outside every volume)
  std::uint64_t culled_casters = 0;     // casters whose umbra and wedges were skipped (cull_casters)
};

// The coverage shape of an area light and the light as the shaders see it.
shaders::WedgeLight wedge_light(const AreaLight& light);
// Radius of the sphere around the light centre that contains the emitter (the wedge planes touch it).
float light_bound(const AreaLight& light);

// CPU wedge extrusion (report 3.2.2): the wedges of one object's silhouette edges that belong to
// `pass`, as an indexed triangle list (10 vertices, 48 indices per wedge) in the order the
// geometry shader emits them. Appends; returns the silhouette edges. `wedges` / `clamped` count.
std::size_t extrude_wedges_cpu(const DrawableObject& o, const shaders::WedgeSetup& setup, shaders::WedgePass pass,
                               std::vector<shaders::WedgeMeshVertex>& vertices, std::vector<std::uint32_t>& indices,
                               std::uint64_t* wedges = nullptr, std::uint64_t* clamped = nullptr);

// CPU extrusion of the umbra's z-fail volumes (shaders::umbra_volume_of_triangle): the caps or
// the quads of one object as a triangle list, in the geometry shader's order. Appends; returns
// the silhouette edges.
std::size_t extrude_umbra_cpu(const DrawableObject& o, const shaders::UmbraSetup& setup,
                              std::vector<shaders::UmbraMeshVertex>& out);

// One part of a split light (shadows/wedges_split.h): the part as a light of its own (its own
// centre, silhouette and wedges) and its share of the whole light's visibility.
struct WedgeLightPart {
  AreaLight light;
  float weight = 1.0f;
};

// The wedge statistics as --stats keys (both wedge techniques).
void add_wedge_stats(FrameStats& out, const PenumbraWedgeStats& w);

class PenumbraWedgeTechnique {
 public:
  PenumbraWedgeTechnique();
  ~PenumbraWedgeTechnique();

  // Full frame into fb (make_frame_buffer). Passes: "depth_prepass" (depth only), "umbra" (the
  // z-fail volumes of the light centre counted into the visibility buffer, V = 1 - count),
  // "wedges" (wedges whose eye side is clear: front faces in front of the scene; wedges that may
  // hold the eye: back faces behind it), "lit" (clamp to [0, 1], lighting, display resolve).
  // Target 1 ends as the visibility in [0, 1]. The stencil buffer is not used.
  void render(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const PenumbraWedgeSettings& cfg,
              const FrameOptions& o, PassTimes& t);
  // The same with the area light given (the settings' light shape, radius and size are ignored).
  void render(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const AreaLight& light,
              const PenumbraWedgeSettings& cfg, const FrameOptions& o, PassTimes& t);
  // The light split into parts (shadows/wedges_split.h): the passes "umbra" and "wedges" run once
  // per part with the part as the light, and after each part's wedges its visibility, clamped to
  // [0, 1] and times its weight, is added to the accumulated visibility (the first part's term,
  // then + each next part's, in part order: the same float operations at every pixel, on any
  // thread). The lit pass reads the sum (clamped again, for weights whose float sum passes 1) and
  // lights with `light`, the whole light, from its centre. PassTimes holds one "umbra" and one
  // "wedges" entry, each the sum over the parts; the observer sees every part's passes.
  void render_parts(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const AreaLight& light,
                    std::span<const WedgeLightPart> parts, const PenumbraWedgeSettings& cfg, const FrameOptions& o,
                    PassTimes& t);

  // What the lit pass read, of the last frame: raw_visibility() after render, the accumulated
  // visibility after render_parts (both at the visibility buffer's size).
  const std::vector<float>& lit_visibility() const { return split_ ? accumulated_ : raw_; }
  // The visibility buffer before the final clamp (target 1 of the buffer the wedges ran in), of
  // the last frame, and the umbra estimate alone (1 - the z-fail count of the light centre).
  const std::vector<float>& raw_visibility() const { return raw_; }
  const std::vector<float>& umbra() const { return umbra_; }
  int visibility_width() const { return vis_w_; }
  int visibility_height() const { return vis_h_; }

  const PenumbraWedgeStats& stats() const { return stats_; }

  // Switches of two skips, for the tests that they change nothing (design contract 4): count the
  // umbra z-fail even where z-pass is proven equal; let wedges reach to infinity instead of
  // cutting them at the scene's box.
  void set_force_zfail(bool on) { force_zfail_ = on; }
  void set_unbounded_wedges(bool on) { unbounded_wedges_ = on; }

 private:
  void umbra_pass(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const AreaLight& light,
                  const CameraMatrices& cam, const PenumbraWedgeSettings& cfg);
  // The wedge uniforms of this frame (after umbra_pass has set the receivers' box).
  shaders::WedgeSetup wedge_setup(const PreparedScene& s, const AreaLight& light) const;
  void wedge_passes(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const AreaLight& light,
                    const CameraMatrices& cam, const PenumbraWedgeSettings& cfg);
  // render and render_parts: `split` false runs the one part unweighted (the lit pass reads its
  // raw sum and clamps it), true accumulates the parts' clamped and weighted visibilities.
  void render_impl(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const AreaLight& light,
                   std::span<const WedgeLightPart> parts, bool split, const PenumbraWedgeSettings& cfg, const FrameOptions& o,
                   PassTimes& t);

  PenumbraWedgeStats stats_;
  Framebuffer vis_fb_;
  std::unique_ptr<CoverageTable> table_;
  ExtrudedMesh<shaders::WedgeMeshVertex> cpu_wedges_;
  ExtrudedMesh<shaders::UmbraMeshVertex> cpu_umbra_;
  std::vector<float> raw_, umbra_;
  std::vector<float> accumulated_;   // render_parts: the sum of the parts' weighted visibilities
  bool split_ = false;               // the last frame was render_parts
  int vis_w_ = 0, vis_h_ = 0;
  float eye_margin_ = 0.0f;
  shaders::ScenePoints scene_;
  glm::vec3 box_lo_{0.0f}, box_hi_{0.0f};   // every object (receiver) of the last frame
  bool force_zfail_ = false;
  bool unbounded_wedges_ = false;
  std::vector<char> culled_;   // per object of the last frame: umbra and wedges skipped
};

// The account of the wedge passes at a pixel (Technique::account of wedges and wedges-split),
// from the visibility target's steps. Each clear of the visibility in pass "umbra" begins a part;
// per part: the umbra's count, each wedge's signed coverage in the order the blend added it.
// Without `parts` (wedges): the lit pass's clamp of the one part's sum. With them (one per umbra
// pass, in order): each part's clamp times its weight, summed as render_parts sums them, and the
// lit pass's clamp of the sum. `visibility_scale` < 1: the passes ran in the reduced buffer,
// which the account does not follow (it says so and reports the buffer's value).
PixelAccount wedge_account(const PixelHistory& h, const PreparedScene& s, float visibility_scale,
                           std::span<const WedgeLightPart> parts = {});

// The registry's `--algo wedges`: the scene light as an area light aimed at the casters' centre
// (the emitter accum and the ground truth see).
TechniqueInfo penumbra_wedge_technique();

}  // namespace penumbra::shadows
