// What every technique shares: the scene prepared as vertex buffers, camera matrices,
// per-pass timings, and the unshadowed forward pass.
#pragma once

#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "pipeline/draw.h"
#include "scene/adjacency.h"
#include "scene/scene.h"
#include "shaders/basic.h"

namespace penumbra::shadows {

struct DrawableObject {
  std::vector<shaders::MeshVertex> vertices;
  std::vector<std::uint32_t> indices;
  glm::mat4 model{1.0f};
  glm::mat3 normal_matrix{1.0f};
  glm::vec3 albedo{0.8f};
  bool casts_shadow = true;
  // Shadow-only silhouette LOD (scene::Object::shadow_mesh, report 1.3): the simplified mesh the
  // shadow passes draw; empty when the object casts with its own mesh. Receivers (view()) keep
  // `vertices` and `indices`.
  std::vector<shaders::MeshVertex> lod_vertices;
  std::vector<std::uint32_t> lod_indices;
  // Triangles with adjacency (6 indices each, into caster_vertices()) for silhouette algorithms,
  // built for casters only (scene/adjacency.h documents the boundary policy), and whether the
  // mesh is a closed 2-manifold.
  std::vector<std::uint32_t> adjacency;
  bool closed = false;
  std::size_t silhouette_candidates = 0;  // triangles in `adjacency`
  // An open caster (some edge without a partner of opposite direction: a boundary, a
  // non-manifold surplus or a misoriented pair) bounds its shadow with both of its sides:
  // `adjacency` then holds every triangle a second time, reversed, with the reversed
  // neighbours ((v0, a01, v1, a12, v2, a20) -> (v0, a20, v2, a12, v1, a01)). The open edges
  // join the two sheets, which makes the caster a closed two-sheet surface: whichever side faces
  // the light extrudes, so a card facing away casts its shadow. Closed casters are not doubled.
  bool two_sided = false;
  // The caster's triangles as given (3 mesh vertex indices each, the corners of `adjacency`'s
  // first half) and their undirected edges (scene::build_edge_list over the welded triangles,
  // each end then named by the first mesh vertex at its position; a use's low bit still means
  // "runs from the second end to the first"): what the CPU silhouette path reads.
  std::vector<std::uint32_t> caster_triangles;
  scene::EdgeList edges;

  // Bounds of what casts (caster culling, the light's fit, the wedges' extents) still read
  // `vertices`: meshoptimizer's simplifier collapses edges onto existing vertices, so the LOD's
  // positions are a subset of the mesh's and its bounds lie within (the culls stay conservative).
  bool has_lod() const { return !lod_indices.empty(); }
  // What casts the shadow: the LOD mesh where there is one, else the object's own.
  const std::vector<shaders::MeshVertex>& caster_vertices() const { return has_lod() ? lod_vertices : vertices; }
  const std::vector<std::uint32_t>& caster_indices() const { return has_lod() ? lod_indices : indices; }

  MeshView<shaders::MeshVertex> adjacency_view() const {
    MeshView<shaders::MeshVertex> m;
    m.vertices = caster_vertices();
    m.indices = adjacency;
    m.topology = Topology::TrianglesAdjacency;
    return m;
  }

  // The triangles the shadow-map passes draw (the LOD mesh where there is one).
  MeshView<shaders::MeshVertex> caster_view() const {
    MeshView<shaders::MeshVertex> m;
    m.vertices = caster_vertices();
    m.indices = caster_indices();
    m.topology = Topology::Triangles;
    return m;
  }

  // The receiver's triangles: the object's full mesh (the camera's passes).
  MeshView<shaders::MeshVertex> view() const {
    MeshView<shaders::MeshVertex> m;
    m.vertices = vertices;
    m.indices = indices;
    m.topology = Topology::Triangles;
    return m;
  }
};

// The scene converted once into what draws consume.
struct PreparedScene {
  std::vector<DrawableObject> objects;
  scene::Camera camera;
  scene::Light light;
  glm::vec3 ambient{0.1f};
  // Where the prepared scene's origin lies in the scene's world (prepare moves the origin to
  // scenes far from it: a world point is a prepared point + origin). Techniques use only the
  // prepared camera and light, never the scene's.
  glm::dvec3 origin{0.0};
};

PreparedScene prepare(const scene::Scene& s);

struct CameraMatrices {
  glm::mat4 view{1.0f}, projection{1.0f}, view_projection{1.0f};
  // The normalized device z of the near and the far plane under this projection's depth
  // convention (-1 and 1: OpenGL's default clip volume -w <= z <= w). The ray-traced truth reads
  // them to cast each pixel's camera ray from the near plane to the far plane (or to infinity).
  float ndc_near_z = -1.0f, ndc_far_z = 1.0f;
};
CameraMatrices camera_matrices(const scene::Camera& c, int width, int height);

// The clock of pass times and of the bench: monotonic wall-clock time.
using Clock = std::chrono::steady_clock;
// Milliseconds from t to now.
double ms_since(Clock::time_point t);

// Wall-clock time of each pass of a frame, in submission order.
struct PassTimes {
  std::vector<std::pair<std::string, double>> ms;
  double total() const;
};

// Sees a frame's passes as they end (`penumbra render --dump-passes`): after each pass the frame
// buffer it rendered into, and the technique's own buffers (its shadow map, a reduced visibility
// buffer) by name. Called outside the passes' timed spans and never writes to what it is shown,
// so a frame rendered with an observer has the bytes and the pass times of one without.
class PassObserver {
 public:
  virtual ~PassObserver() = default;
  virtual void after_pass(const std::string& pass, const Framebuffer& fb) = 0;
  // A depth texture (a shadow map, a cube map's face) the pass wrote, called `what`.
  virtual void show_depth(const std::string& pass, const std::string& what, const Texture2D& depth) {
    (void)pass, (void)what, (void)depth;
  }
  // A frame buffer of the technique's own that the pass rendered into instead of the frame's.
  virtual void show_buffer(const std::string& pass, const std::string& what, const Framebuffer& fb) {
    (void)pass, (void)what, (void)fb;
  }
};

struct FrameOptions {
  int width = 640, height = 480;
  glm::vec4 clear_color{0.55f, 0.62f, 0.70f, 1.0f};
  // Clearing only what was touched (design contract 4): the frame buffer and the technique's
  // own render targets rewrite, on a full clear, only the 64x64 tiles written since the last
  // full clear to the same value (Framebuffer::set_clear_touched_only); the same bytes.
  bool clear_touched_only = true;
  // Not owned; nullptr: no one watches (the frame is the same either way).
  PassObserver* observer = nullptr;
};

// What every technique does first with the caller's frame buffer: applies the options' switches.
inline void begin_frame(Framebuffer& fb, const FrameOptions& o) { fb.set_clear_touched_only(o.clear_touched_only); }

// The frame buffer every technique renders into: target 0 RGBA8 lit image, target 1 R32F
// visibility of the light (1 = lit), target 2 RGBA32F linear radiance for multi-pass
// techniques (alpha 1 where geometry was drawn), D32F depth, 8-bit stencil.
Framebuffer make_frame_buffer(int width, int height);

// Target 2 (linear radiance) -> target 0 (display encoding) where target 2's alpha is
// non-zero; the clear colour stays elsewhere. A blit with a conversion, like glBlitFramebuffer,
// spread over the pipeline's threads (the same bytes for any thread count).
void resolve_display(Pipeline& p, Framebuffer& fb, const FrameOptions& o);

// The stencil buffer as a picture (report fig. 2.6): green where 0, red where non-zero.
void write_stencil_png(const std::string& path, const Framebuffer& fb);

// The frame without shadows: clear, then one lit pass with depth test.
void render_unshadowed(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const FrameOptions& o, PassTimes& t);

}  // namespace penumbra::shadows
