// The draw call: vertex stage -> primitive assembly -> geometry stage -> clipping ->
// tile binning -> rasterization in 2x2 quads -> fragment stage -> per-fragment operations.
//
// Shaders are template parameters, so they inline into the loops:
//   struct VS { Out operator()(const Vertex&) const; };                 // Out is Varyings
//   struct FS { R operator()(const In&, const FragCoord&) const; };     // or (In, FragCoord, Quad<In>)
// where R is void (no colour), glm::vec4, FragmentOutput, or std::optional of either
// (nullopt = discard); or a lane shader (pipeline/fragment_lanes.h), called once per 2x2 quad:
//   struct FS { template <int N> std::array<lanes::Vec4<N>, T> shade(const FragmentLanes<In, N>&) const; };
// A fragment shader that writes gl_FragDepth returns FragmentOutput and declares
// `static constexpr bool writes_depth = true;` (lane shaders neither discard nor write depth).
//
// Determinism (design contract 1): the front end runs in parallel chunks of consecutive
// primitives, and each chunk bins its own output into per-tile lists; a tile walks chunk 0's
// list, then chunk 1's, ..., so its primitives come in submission order (chunk-major, then
// index) for any chunking. The screen is split into 64x64 tiles, each tile is rasterized by
// one thread; tiles are disjoint, so the order in which threads take them changes nothing.
// Every pixel therefore sees its primitives in submission order for any thread count.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cassert>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "pipeline/assembly.h"
#include "pipeline/clip.h"
#include "pipeline/draw_profile.h"
#include "pipeline/error.h"
#include "pipeline/fragment_lanes.h"
#include "pipeline/fragment_ops.h"
#include "pipeline/framebuffer.h"
#include "pipeline/geometry.h"
#include "pipeline/hiz.h"
#include "pipeline/raster.h"
#include "pipeline/record.h"
#include "pipeline/scratch.h"
#include "pipeline/state.h"
#include "pipeline/thread_pool.h"
#include "pipeline/topology.h"
#include "pipeline/varyings.h"

namespace penumbra {

class Texture2D;   // pipeline/texture.h (Pipeline::copy_depth)

inline constexpr int kTileSize = 64;

template <class Vertex>
struct MeshView {
  std::span<const Vertex> vertices;
  std::span<const std::uint32_t> indices;   // empty: non-indexed (glDrawArrays)
  Topology topology = Topology::Triangles;
  std::optional<std::uint32_t> restart_index;
  std::uint32_t first = 0;                  // non-indexed: first vertex
  std::uint32_t count = 0;                  // non-indexed: vertex count, 0 = all from first
};

// gl_FragCoord (origin lower-left, centres at +0.5), gl_FrontFacing, gl_PrimitiveID.
struct FragCoord {
  glm::vec4 coord{0};          // (x + 0.5, y + 0.5, window z, 1 / w_clip)
  glm::ivec2 pixel{0};
  bool front_facing = true;
  std::uint32_t primitive_id = 0;
};

// A 2x2 quad of interpolated inputs: lanes (x, y), (x+1, y), (x, y+1), (x+1, y+1).
// Lanes outside the primitive are helper lanes: interpolated (extrapolated) so derivatives
// exist, but nothing they compute is written. Derivatives are GL's coarse ones (GLSL 4.60
// §8.14.1): one per quad.
template <Varyings V>
struct Quad {
  std::array<V, 4> lane;
  int index = 0;               // which lane this invocation is
  V dfdx() const { return combine_varyings(lane[1], lane[0], lane[0], 1.0f, -1.0f, 0.0f); }
  V dfdy() const { return combine_varyings(lane[2], lane[0], lane[0], 1.0f, -1.0f, 0.0f); }
};

struct FragmentOutput {
  std::array<glm::vec4, kMaxColorTargets> color{};
  float depth = 0.0f;          // used only when the shader declares writes_depth
};

// Pass as the geometry shader to draw without one.
struct NoGeometryShader {};

// Statistics of one draw: integers summed over threads, so deterministic too.
struct DrawStats {
  std::uint64_t vertices_shaded = 0;
  std::uint64_t primitives_assembled = 0;
  std::uint64_t gs_invocations = 0;
  std::uint64_t gs_vertices_emitted = 0;
  std::uint64_t gs_vertices_dropped = 0;
  std::uint64_t primitives_clipped = 0;      // needed real clipping
  std::uint64_t primitives_rejected = 0;     // entirely outside, or non-finite
  std::uint64_t triangles_degenerate = 0;
  std::uint64_t triangles_culled = 0;
  std::uint64_t primitives_rasterized = 0;   // set up and binned
  std::uint64_t tiles_touched = 0;
  std::uint64_t tiles_skipped = 0;           // empty tiles never visited
  std::uint64_t quads = 0;
  std::uint64_t fragments = 0;               // covered samples
  std::uint64_t fragments_shaded = 0;
  std::uint64_t stencil_failed = 0;
  std::uint64_t depth_failed = 0;
  std::uint64_t discarded = 0;
  std::uint64_t fragments_passed = 0;
  std::uint64_t values_sanitized = 0;        // NaN / Inf outputs replaced (contract 3)
  // PipelineOptions::hierarchical_depth: 8x8 blocks decided as a whole (their fragments are
  // still counted above, as if rasterized): all failing the depth test, or all passing it.
  std::uint64_t blocks_depth_rejected = 0;
  std::uint64_t blocks_depth_passed = 0;
  bool fragment_work_skipped = false;        // the draw could write nothing

  DrawStats& operator+=(const DrawStats& o);
};

// What a draw was, for a DrawObserver: the identity of its vertex array (the mesh it draws),
// its sizes and topology, and whether a geometry shader runs.
struct DrawInfo {
  const void* vertices = nullptr;
  std::size_t vertex_count = 0, index_count = 0;
  Topology topology = Topology::Triangles;
  bool geometry_shader = false;
};

// Sees every command of a pipeline (Pipeline::set_observer): each draw just before and just after
// it runs, with the frame buffer it writes, and the other commands that change buffers (clears,
// copies) after they ran. For pixel histories (shadows/explain.h); it must not write to what it
// is shown, so an observed frame has the bytes of one that is not.
class DrawObserver {
 public:
  virtual ~DrawObserver() = default;
  virtual void before_draw(const Framebuffer& fb, const DrawState& st, const DrawInfo& d) { (void)fb, (void)st, (void)d; }
  virtual void after_draw(const Framebuffer& fb, const DrawState& st, const DrawInfo& d, const DrawStats& s) {
    (void)fb, (void)st, (void)d, (void)s;
  }
  virtual void after_command(const Framebuffer* fb, const std::string& what) { (void)fb, (void)what; }
};

// Skips are switchable (design contract 4); each has a test that the image is identical.
// How a lane fragment shader (pipeline/fragment_lanes.h) is run: Scalar calls shade<1> once
// per fragment (the reference); Sse2 calls shade<4> once per 2x2 quad, four lanes in one SSE2
// register. The same bytes either way (tests/shadows/test_shadow_lanes.cpp,
// tests/app/test_frame_threads.cpp). Per-fragment
// shaders are called once per fragment whatever this says.
enum class Simd : std::uint8_t { Scalar, Sse2 };

struct PipelineOptions {
  int threads = 0;                 // 0 = hardware concurrency
  Simd simd = Simd::Sse2;          // lane width of lane fragment shaders
  bool early_tests = true;         // depth/stencil before the fragment shader where GL allows
  bool skip_empty_tiles = true;    // visit only tiles whose bin is non-empty
  bool skip_null_draws = true;     // no fragment work when colour, depth and stencil writes are all off
  // Hierarchical rejection: a triangle is binned only to the 64x64 tiles and rasterized only in
  // the 8x8 blocks whose pixel centres its edge functions can reach (exact: an edge function is
  // linear, so over a rectangle of pixel centres its maximum is at a corner).
  bool hierarchical_reject = true;
  // Trivial accept: an 8x8 block whose pixel centres all lie inside the triangle (every edge's
  // minimum over the block, at a corner, passes the top-left test) is rasterized without
  // per-pixel edge tests. Exact for the same reason as hierarchical_reject; needs it on.
  bool trivial_accept = true;
  // Draws whose fragment shader cannot change anything (no colour output, no discard, no
  // gl_FragDepth) with early tests: the rasterizer runs the depth / stencil test inline,
  // without perspective weights or a fragment-stage call (shadow-map, pre-pass and stencil
  // volume passes). Same depth z, same tests, same counts.
  bool fast_no_shader = true;
  // Hierarchical depth (pipeline/hiz.h): an 8x8 block whose every covered fragment provably
  // fails the depth test (or passes it) is skipped when that outcome writes nothing: no
  // stencil op on it, no colour or depth write (for passing). Exact: the per-block depth
  // bounds are the buffer's own min / max, the triangle's are conservative with a written
  // precision argument, and the skipped fragments are still counted. Needs
  // hierarchical_reject and early tests; triangles only. A tile whose first 32 queries in a
  // draw skip under 1 in 8 stops querying for that draw (the cost side; see bench/RESULTS.md).
  bool hierarchical_depth = true;
  // Scheduling only, not a skip (the image cannot depend on it: tiles are disjoint): hand out
  // the tiles of a draw heaviest first (estimated from their bins: pixels of the primitives'
  // bounds plus 64 per entry) instead of in row order. Off: with 32x32 sub-tiles the profile's
  // 2-thread estimate was equal or worse than row order for every algorithm (the estimate
  // does not see the fragment shader's cost; bench/RESULTS.md, thread scaling).
  bool largest_tiles_first = false;
  // Scheduling only, not a skip: with 2 or more threads, rasterize each 64x64 tile as four
  // 32x32 tasks (finer load balance; pixels are rasterized identically).
  bool split_tiles = true;
  // Scheduling only, not a skip: with 2 or more threads, worker w first takes the tasks of
  // its own contiguous band of the (row-order) work list, cut by estimated cost, and only then
  // steals from the far end of the other bands. So a screen band stays with one thread draw
  // after draw and its depth / colour lines stay in that core's caches: with tiles handed out
  // in plain order, two threads on two cores spent more CPU than one thread for the same
  // frame (bench/RESULTS.md, the thread-scaling sections).
  // Ignored with largest_tiles_first.
  bool tile_affinity = true;
};

namespace detail {

template <class T> struct is_optional : std::false_type {};
template <class T> struct is_optional<std::optional<T>> : std::true_type {};

template <class FS, class V>
constexpr bool fs_takes_quad = requires(const FS& fs, const V& v, const FragCoord& f, const Quad<V>& q) { fs(v, f, q); };

template <class FS, class V>
auto fs_result_type() {
  if constexpr (fs_has_lanes<FS, V>) return std::type_identity<FragmentOutput>{};   // colours from shade<N>
  else if constexpr (fs_takes_quad<FS, V>) return std::type_identity<decltype(std::declval<const FS&>()(std::declval<const V&>(), std::declval<const FragCoord&>(), std::declval<const Quad<V>&>()))>{};
  else return std::type_identity<decltype(std::declval<const FS&>()(std::declval<const V&>(), std::declval<const FragCoord&>()))>{};
}
template <class FS, class V>
using fs_result_t = typename decltype(fs_result_type<FS, V>())::type;

template <class FS>
constexpr bool fs_writes_depth() {
  if constexpr (requires { FS::writes_depth; }) return FS::writes_depth;
  else return false;
}

template <class R>
constexpr int outputs_of() {
  if constexpr (std::is_void_v<R>) return 0;
  else if constexpr (is_optional<R>::value) return outputs_of<typename R::value_type>();
  else if constexpr (std::is_same_v<R, glm::vec4>) return 1;
  else if constexpr (std::is_same_v<R, FragmentOutput>) return kMaxColorTargets;
  else static_assert(sizeof(R) == 0, "fragment shader must return void, glm::vec4, FragmentOutput or std::optional of them");
}

struct Shaded {
  std::array<glm::vec4, kMaxColorTargets> color{};
  float depth = 0.0f;
  bool discard = false;
};

template <class R>
inline void normalize_output(R&& r, Shaded& s) {
  using T = std::decay_t<R>;
  if constexpr (is_optional<T>::value) {
    if (!r) { s.discard = true; return; }
    normalize_output(*r, s);
  } else if constexpr (std::is_same_v<T, glm::vec4>) {
    s.color[0] = r;
  } else {
    s.color = r.color;
    s.depth = r.depth;
  }
}

// Counts what the draw can write; with nothing, no fragment needs to run (GL semantics are
// unchanged: a fragment that cannot write has no visible effect).
inline bool stencil_can_write(const StencilState& s) {
  auto face = [](const StencilFaceState& f) {
    return f.write_mask != 0 && (f.sfail != StencilOp::Keep || f.dpfail != StencilOp::Keep || f.dppass != StencilOp::Keep);
  };
  return s.test && (face(s.front) || face(s.back));
}

template <Varyings V>
struct RasterTriangle {
  TriangleSetup s;
  std::array<V, 3> v;          // in setup order; flat floats hold the provoking vertex's values
  std::uint32_t primitive_id;
};

template <Varyings V>
struct RasterLine {
  LineSetup s;
  std::array<V, 2> v;
  std::uint32_t primitive_id;
};

template <Varyings V>
struct RasterPoint {
  WindowVertex w;
  V v;
  int x0, y0, x1, y1;
  std::uint32_t primitive_id;
};

template <Varyings V>
struct FrontEndOutput {
  ScratchVector<RasterTriangle<V>> triangles;
  ScratchVector<RasterLine<V>> lines;
  ScratchVector<RasterPoint<V>> points;
  DrawStats stats;
};

// The tile bins of one front-end chunk, built by the thread that set the chunk up (so
// binning runs in parallel, with no merge): a counting sort of (tile, primitive) pairs by
// tile, stable, so each tile's primitive indices stay ascending = in submission order.
struct ChunkBins {
  std::vector<std::uint32_t> offsets;   // ntiles + 1: tile t is entries[offsets[t], offsets[t + 1])
  std::vector<std::uint32_t> entries;   // primitive indices into the chunk's output
  std::vector<std::uint64_t> cost;      // per tile: an estimate of its raster work (scheduling only)
  std::vector<std::uint64_t> pairs;     // scratch: tile << 32 | index, in emission order

  void begin(std::size_t ntiles) {
    offsets.assign(ntiles + 1, 0);
    cost.assign(ntiles, 0);
    pairs.clear();
  }
  // Primitive `index` reaches tile t over a rectangle of `pixels` pixels.
  void add(std::uint32_t t, std::uint32_t index, std::uint64_t pixels) {
    pairs.push_back(std::uint64_t{t} << 32 | index);
    ++offsets[t + 1];
    // Each entry costs a setup and a block walk besides its pixels; 64 is about one 8x8 block.
    cost[t] += 64 + pixels;
  }
  void finish() {
    const std::size_t ntiles = cost.size();
    for (std::size_t t = 0; t < ntiles; ++t) offsets[t + 1] += offsets[t];
    entries.resize(pairs.size());
    for (const std::uint64_t p : pairs) entries[offsets[p >> 32]++] = static_cast<std::uint32_t>(p);
    // offsets[t] now holds the end of tile t = the start of tile t + 1: shift back.
    for (std::size_t t = ntiles; t > 0; --t) offsets[t] = offsets[t - 1];
    offsets[0] = 0;
  }
  std::uint32_t size(std::size_t t) const { return offsets[t + 1] - offsets[t]; }
};

}  // namespace detail

// The vertex stage on its own: vs applied to each vertex, in order.
template <class VS, class Vertex>
auto run_vertex_stage(const VS& vs, std::span<const Vertex> vertices) {
  using Out = std::decay_t<decltype(vs(vertices[0]))>;
  std::vector<Out> out;
  out.reserve(vertices.size());
  for (const auto& v : vertices) out.push_back(vs(v));
  return out;
}

class Pipeline {
 public:
  explicit Pipeline(PipelineOptions options = {});
  ~Pipeline();

  int threads() const;
  void set_threads(int threads);
  const PipelineOptions& options() const { return options_; }
  void set_options(const PipelineOptions& o);

  // Frame work outside draws that splits into disjoint pieces (clears, the display resolve of
  // shadows::resolve_display): f(i) for every i in [0, n) on this pipeline's threads; the
  // caller's result must not depend on which thread runs which i. Full-frame clears and the
  // resolve were a serial part of the frame before (bench/RESULTS.md, thread scaling outside
  // the draw). `profile_as`: the draw_profile phase its tasks are counted in.
  void parallel_for(std::size_t n, const std::function<void(std::size_t)>& f, draw_profile::Phase profile_as);
  // glClear as a command of the context: Framebuffer::clear_* with the rows spread over the
  // pipeline's threads; the same bytes, and the same touched-tile bookkeeping.
  void clear_color(Framebuffer& fb, int target, glm::vec4 c, const DrawState* state = nullptr);
  void clear_depth(Framebuffer& fb, float d, const DrawState* state = nullptr);
  // Texture2D::copy_depth on the pipeline's threads (the shadow map's "render to depth
  // texture" step; a 2048^2 map is 16 MiB).
  void copy_depth(Texture2D& texture, const Framebuffer& fb);
  // Texture2D::copy_color on the pipeline's threads (a colour target read back as a texture).
  void copy_color(Texture2D& texture, const ColorTarget& target);
  void clear_stencil(Framebuffer& fb, std::uint8_t s, const DrawState* state = nullptr);

  // Attach a record (or nullptr): each following draw replaces its contents with what that
  // draw produced. Recording runs the front end in one chunk; the image is unchanged.
  void set_record(DrawRecord* record) { record_ = record; }
  DrawRecord* record() const { return record_; }
  // Attach an observer of every command (or nullptr); see DrawObserver.
  void set_observer(DrawObserver* o) { observer_ = o; }
  DrawObserver* observer() const { return observer_; }

  template <class Vertex, class VS, class FS>
  DrawStats draw(Framebuffer& fb, const DrawState& st, const MeshView<Vertex>& mesh, const VS& vs, const FS& fs) {
    return draw(fb, st, mesh, vs, NoGeometryShader{}, fs);
  }
  template <class Vertex, class VS, class GS, class FS>
  DrawStats draw(Framebuffer& fb, const DrawState& st, const MeshView<Vertex>& mesh, const VS& vs, const GS& gs,
                 const FS& fs) {
    if (!observer_) [[likely]] return draw_impl(fb, st, mesh, vs, gs, fs);
    const DrawInfo info{mesh.vertices.data(), mesh.vertices.size(), mesh.indices.size(), mesh.topology,
                        !std::is_same_v<GS, NoGeometryShader>};
    observer_->before_draw(fb, st, info);
    const DrawStats s = draw_impl(fb, st, mesh, vs, gs, fs);
    observer_->after_draw(fb, st, info, s);
    return s;
  }

 private:
  template <class Vertex, class VS, class GS, class FS>
  DrawStats draw_impl(Framebuffer& fb, const DrawState& st, const MeshView<Vertex>& mesh, const VS& vs,
                      const GS& gs, const FS& fs);

  PipelineOptions options_;
  std::unique_ptr<ThreadPool> pool_;
  DrawRecord* record_ = nullptr;
  DrawObserver* observer_ = nullptr;
  // Reused across draws (see scratch.h): per-chunk tile bins, the tile work list, vertex-stage
  // slots, shaded vertices and three stores (triangles, lines, points) per front-end chunk.
  std::vector<detail::ChunkBins> chunk_bins_;
  std::vector<std::uint32_t> work_;
  std::vector<std::uint64_t> tile_cost_;
  std::vector<std::uint32_t> slot_, ids_;
  ScratchStore shaded_store_;
  std::vector<ScratchStore> chunk_stores_;
  HierarchicalDepth hiz_;      // per-block depth bounds, rebuilt lazily in each draw
};

// ---------------------------------------------------------------------------------------
// Implementation.

namespace detail {

struct DrawContext {
  const DrawState* st;
  Framebuffer* fb;
  Viewport vp;
  ClipConfig clip;
  Rect rect;                   // viewport ∩ framebuffer ∩ scissor
};

// Clips one triangle and appends its set-up sub-triangles. a, b, c in input order;
// `provoking` is 0, 1 or 2.
template <Varyings V>
void emit_triangle(const DrawContext& ctx, const V& a, const V& b, const V& c, int provoking, std::uint32_t prim_id,
                   FrontEndOutput<V>& out, DrawRecord* rec) {
  const std::array<glm::vec4, 3> pos = {a.position, b.position, c.position};
  ClippedPolygon poly;
  clip_triangle(pos, ctx.clip, poly);
  if (poly.count < 3) { ++out.stats.primitives_rejected; return; }
  const V* in[3] = {&a, &b, &c};
  const V& prov = *in[provoking];
  auto store = [&](const WindowVertex w[3], const V* verts[3], std::int64_t facing) {
    RasterTriangle<V> t;
    const SetupResult r = setup_triangle(w, facing, ctx.st->raster, ctx.rect, t.s);
    if (r == SetupResult::Degenerate) { ++out.stats.triangles_degenerate; return; }
    if (r == SetupResult::Culled) { ++out.stats.triangles_culled; return; }
    if (r == SetupResult::Empty) return;
    for (int k = 0; k < 3; ++k) {
      t.v[k] = *verts[t.s.order[k]];
      apply_flat(t.v[k], prov);
    }
    t.primitive_id = prim_id;
    ++out.stats.primitives_rasterized;
    if (rec) rec->rasterized.push_back(t.s);
    out.triangles.push_back(t);
  };
  if (!poly.clipped) {
    const WindowVertex w[3] = {to_window(pos[0], ctx.vp), to_window(pos[1], ctx.vp), to_window(pos[2], ctx.vp)};
    if (rec) rec->post_clip.push_back({PrimitiveKind::Triangle, prim_id, {record_vertex(a), record_vertex(b), record_vertex(c)}});
    store(w, in, signed_area2(w));
    return;
  }
  ++out.stats.primitives_clipped;
  std::array<V, ClippedPolygon::kMaxVertices> pv;
  std::array<WindowVertex, ClippedPolygon::kMaxVertices> wv;
  for (int i = 0; i < poly.count; ++i) {
    const glm::vec3 wt = poly.v[i].weights;
    pv[i] = combine_varyings(a, b, c, wt.x, wt.y, wt.z);
    pv[i].position = poly.v[i].position;
    wv[i] = to_window(poly.v[i].position, ctx.vp);
  }
  std::int64_t area = 0;
  for (int i = 1; i + 1 < poly.count; ++i) {
    const WindowVertex w[3] = {wv[0], wv[i], wv[i + 1]};
    area += signed_area2(w);
  }
  for (int i = 1; i + 1 < poly.count; ++i) {
    const WindowVertex w[3] = {wv[0], wv[i], wv[i + 1]};
    const V* verts[3] = {&pv[0], &pv[i], &pv[i + 1]};
    if (rec) rec->post_clip.push_back({PrimitiveKind::Triangle, prim_id, {record_vertex(pv[0]), record_vertex(pv[i]), record_vertex(pv[i + 1])}});
    store(w, verts, area);
  }
}

template <Varyings V>
void emit_line(const DrawContext& ctx, const V& a, const V& b, int provoking, std::uint32_t prim_id,
               FrontEndOutput<V>& out, DrawRecord* rec) {
  float t0, t1;
  if (!clip_line(a.position, b.position, ctx.clip, t0, t1)) { ++out.stats.primitives_rejected; return; }
  RasterLine<V> l;
  l.v[0] = t0 > 0.0f ? lerp_varyings(a, b, t0) : a;
  l.v[1] = t1 < 1.0f ? lerp_varyings(a, b, t1) : b;
  if (t0 > 0.0f || t1 < 1.0f) ++out.stats.primitives_clipped;
  const V& prov = provoking == 0 ? a : b;
  // gl_Position is not a flat varying: a struct declared all-Flat (or a flat_mask covering
  // position) must not collapse the segment onto the provoking vertex (GL 4.6 §13.5).
  const glm::vec4 p0 = l.v[0].position, p1 = l.v[1].position;
  apply_flat(l.v[0], prov);
  apply_flat(l.v[1], prov);
  l.v[0].position = p0;
  l.v[1].position = p1;
  if (rec) rec->post_clip.push_back({PrimitiveKind::Line, prim_id, {record_vertex(l.v[0]), record_vertex(l.v[1])}});
  if (!setup_line(to_window(l.v[0].position, ctx.vp), to_window(l.v[1].position, ctx.vp), ctx.rect, l.s)) {
    ++out.stats.triangles_degenerate;
    return;
  }
  l.primitive_id = prim_id;
  ++out.stats.primitives_rasterized;
  out.lines.push_back(l);
}

template <Varyings V>
void emit_point(const DrawContext& ctx, const V& a, std::uint32_t prim_id, FrontEndOutput<V>& out, DrawRecord* rec) {
  // GL 4.6 §13.7: a point outside the clip volume is discarded, even a wide one whose square
  // would reach into the viewport; the guard band of point_inside is for triangles and lines.
  const glm::vec4& q = a.position;
  if (!point_inside(q, ctx.clip) || !(std::abs(q.x) <= q.w && std::abs(q.y) <= q.w)) {
    ++out.stats.primitives_rejected;
    return;
  }
  RasterPoint<V> p;
  p.w = to_window(a.position, ctx.vp);
  p.v = a;
  const double h = 0.5 * static_cast<double>(clamp_point_size(ctx.st->raster.point_size)) + 1.0;
  p.x0 = std::max(ctx.rect.x, static_cast<int>(std::floor(p.w.x - h)));
  p.y0 = std::max(ctx.rect.y, static_cast<int>(std::floor(p.w.y - h)));
  p.x1 = std::min(ctx.rect.x + ctx.rect.width - 1, static_cast<int>(std::floor(p.w.x + h)));
  p.y1 = std::min(ctx.rect.y + ctx.rect.height - 1, static_cast<int>(std::floor(p.w.y + h)));
  if (rec) rec->post_clip.push_back({PrimitiveKind::Point, prim_id, {record_vertex(a)}});
  if (p.x0 > p.x1 || p.y0 > p.y1) return;
  p.primitive_id = prim_id;
  ++out.stats.primitives_rasterized;
  out.points.push_back(p);
}

// Everything one tile needs to shade fragments.
template <Varyings V, class FS>
struct FragmentStage {
  using R = fs_result_t<FS, V>;
  // A lane shader (pipeline/fragment_lanes.h) is preferred where a shader offers both forms.
  static constexpr bool kLanes = fs_has_lanes<FS, V>;
  static constexpr int kOutputs = [] {
    if constexpr (kLanes) return std::min(lane_outputs_of<FS, V>(), kMaxColorTargets);
    else return outputs_of<R>();
  }();
  static constexpr bool kMayDiscard = !kLanes && is_optional<R>::value;
  static constexpr bool kWritesDepth = !kLanes && fs_writes_depth<FS>();
  static constexpr bool kWantsQuad = !kLanes && fs_takes_quad<FS, V>;

  const FS* fs;
  const DrawState* st;
  Framebuffer* fb;
  bool early;                  // tests before the shader
  bool fast_no_shader = false; // PipelineOptions::fast_no_shader applies to this draw
  bool scalar_lanes = false;   // PipelineOptions::simd == Simd::Scalar: shade<1> per fragment
  int targets;                 // colour targets to write (min of outputs and attachments)
  const DrawRecord* watch_rec; // non-null when one pixel is watched
  glm::ivec2 watch{-1, -1};
  std::vector<RecordedFragment>* watched = nullptr;
  // The watched pixel's fragment being recorded. A member, not a local: RecordedFragment holds
  // vectors and a few hundred bytes that a local would construct and destroy for every fragment
  // and quad of every draw (sv-zfail and wedges frames were 6 to 8 % slower with a local).
  RecordedFragment watch_rf;
  DrawStats* stats;
  HizContext* hiz = nullptr;   // non-null when hierarchical depth may skip blocks of this draw
  // Per output t: the target it writes, or null (t >= targets, no attachment t, or its colour
  // mask empty: write_color would write nothing). Set by bind_targets, once per task.
  std::array<ColorTarget*, kMaxColorTargets> color_target{};

  void bind_targets() {
    for (int t = 0; t < kMaxColorTargets; ++t)
      color_target[t] = t < targets && fb->has_color(t) && st->color_mask[t].any() ? &fb->color(t) : nullptr;
  }

  // The colour writes of a passing fragment, output by output as write_color does them, with
  // the output index a constant (a fold over kOutputs, not a loop to `targets`): so GCC keeps
  // the shader's returned colours in registers, where a loop indexed at run time made it store
  // the shader's FragmentOutput to the stack and load it back as a whole (a store-forwarding
  // stall after every lit-pass shader call).
  template <int T>
  PENUMBRA_HOT_INLINE void write_output(int x, int y, const glm::vec4& c) {
    if (ColorTarget* ct = color_target[T])
      if (write_color_to(*ct, *st, T, x, y, c)) ++stats->values_sanitized;
  }
  template <int... T>
  PENUMBRA_HOT_INLINE void write_colors(std::integer_sequence<int, T...>, [[maybe_unused]] int x, [[maybe_unused]] int y,
                                        [[maybe_unused]] const std::array<glm::vec4, kMaxColorTargets>& c) {
    (write_output<T>(x, y, c[T]), ...);
  }

  // The watched pixel's buffers around its test and its writes (only the watched pixel: off
  // the common path).
  void watch_before_test(RecordedFragment& rf, int x, int y) const {
    rf.tested = true;
    const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(fb->width()) + static_cast<std::size_t>(x);
    if (fb->has_depth()) rf.stored_depth = fb->depth_data()[i];
    if (fb->has_stencil()) rf.stencil_before = fb->stencil_data()[i];
  }
  void watch_after_test(RecordedFragment& rf, int x, int y) const {
    const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(fb->width()) + static_cast<std::size_t>(x);
    rf.stencil_after = fb->has_stencil() ? fb->stencil_data()[i] : 0;
  }
  void watch_targets(std::array<glm::vec4, kMaxColorTargets>& out, int x, int y) const {
    for (int t = 0; t < kMaxColorTargets; ++t)
      if (fb->has_color(t)) out[static_cast<std::size_t>(t)] = fb->color(t).load(x, y);
  }

  // One covered fragment. `quad` is null unless the shader takes derivatives.
  void fragment(int x, int y, float z, float inv_w, bool front, std::uint32_t prim, const V& in,
                const Quad<V>* quad, const glm::vec3& bary) {
    if constexpr (kLanes) {
      // A line or point fragment: a quad of four copies of it (derivatives 0), lane 0 used.
      const QuadInputs<V> q = QuadInputs<V>::broadcast(in);
      float zs[4] = {z, z, z, z};
      const float iws[4] = {inv_w, inv_w, inv_w, inv_w};
      const glm::vec3 barys[4] = {bary, bary, bary, bary};
      quad_lanes(x, y, 1u, q, zs, iws, front, prim, barys);
    } else {
      if (watched && x == watch.x && y == watch.y) [[unlikely]]
        fragment_impl<true>(x, y, z, inv_w, front, prim, in, quad, bary);
      else
        fragment_impl<false>(x, y, z, inv_w, front, prim, in, quad, bary);
    }
  }

  // kWatch: this is the recorded pixel; a template parameter so the common path carries no
  // recording code at all.
  template <bool kWatch>
  void fragment_impl(int x, int y, float z, float inv_w, bool front, std::uint32_t prim, const V& in,
                     const Quad<V>* quad, [[maybe_unused]] const glm::vec3& bary) {
    ++stats->fragments;
    constexpr bool watching = kWatch;
    RecordedFragment& rf = watch_rf;
    if (watching) {
      rf = RecordedFragment{};
      rf.pixel = {x, y};
      rf.primitive_id = prim;
      rf.barycentric = bary;
      rf.front_facing = front;
    }
    auto finish = [&] { if (watching) watched->push_back(rf); };
    if (!finalize_depth(z, *st)) { ++stats->values_sanitized; return; }
    if (early) {
      if (watching) watch_before_test(rf, x, y);
      const TestOutcome o = depth_stencil_test(*fb, *st, x, y, z, front);
      if (watching) { rf.depth = z; rf.outcome = o; watch_after_test(rf, x, y); }
      if (o != TestOutcome::Pass) {
        ++(o == TestOutcome::StencilFail ? stats->stencil_failed : stats->depth_failed);
        finish();
        return;
      }
      if constexpr (kOutputs == 0) {
        ++stats->fragments_passed;
        if (watching) rf.written = true;
        finish();
        return;
      }
    }
    FragCoord fc;
    fc.coord = glm::vec4(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f, z, inv_w);
    fc.pixel = {x, y};
    fc.front_facing = front;
    fc.primitive_id = prim;
    Shaded s;
    ++stats->fragments_shaded;
    if constexpr (kWantsQuad) {
      if constexpr (std::is_void_v<R>) (*fs)(in, fc, *quad);
      else normalize_output((*fs)(in, fc, *quad), s);
    } else {
      if constexpr (std::is_void_v<R>) (*fs)(in, fc);
      else normalize_output((*fs)(in, fc), s);
    }
    if (watching) {
      rf.shaded = true;
      rf.color = s.color[0];
      rf.outputs = s.color;
      const auto fv = as_floats(in);
      rf.inputs.assign(fv.f, fv.f + VaryingLayout<V>::floats);
      if constexpr (kWantsQuad)
        for (int l = 0; l < 4; ++l) {
          const auto qv = as_floats(quad->lane[l]);
          rf.quad_inputs.insert(rf.quad_inputs.end(), qv.f, qv.f + VaryingLayout<V>::floats);
        }
    }
    if (s.discard) {
      ++stats->discarded;
      if (watching) rf.discarded = true;
      finish();
      return;
    }
    if (!early) {
      if constexpr (kWritesDepth) {
        z = s.depth;
        if (!finalize_depth(z, *st)) { ++stats->values_sanitized; finish(); return; }
      }
      if (watching) watch_before_test(rf, x, y);
      const TestOutcome o = depth_stencil_test(*fb, *st, x, y, z, front);
      if (watching) { rf.depth = z; rf.outcome = o; watch_after_test(rf, x, y); }
      if (o != TestOutcome::Pass) {
        ++(o == TestOutcome::StencilFail ? stats->stencil_failed : stats->depth_failed);
        finish();
        return;
      }
    }
    ++stats->fragments_passed;
    if (watching) watch_targets(rf.target_before, x, y);
    write_colors(std::make_integer_sequence<int, std::min(kOutputs, kMaxColorTargets)>{}, x, y, s.color);
    if (watching) { rf.written = true; watch_targets(rf.target_after, x, y); }
    finish();
  }

  // A lane shader on one 2x2 quad at (qx, qy): lanes `mask` (bit l = pixel (qx + (l & 1),
  // qy + (l >> 1))) with inputs q, window depths z, 1 / w and barycentrics per lane. The same
  // per-fragment steps as fragment_impl (finalization, early tests, shading, late tests, colour
  // writes, statistics, the watched pixel's record), with the shader called once for the lanes
  // that passed the early tests (or once per such lane for Simd::Scalar). Within one primitive
  // each pixel is met once and its tests and writes touch only its own pixel, so doing every
  // lane's tests before the shader and every lane's writes after it changes no byte.
  PENUMBRA_HOT_INLINE void quad_lanes(int qx, int qy, unsigned mask, const QuadInputs<V>& q, float z[4], const float iw[4],
                                      bool front, std::uint32_t prim, const glm::vec3 bary[4]) {
    const bool watch_here = watched && watch.x - qx >= 0 && watch.x - qx <= 1 && watch.y - qy >= 0 && watch.y - qy <= 1;
    if (watch_here) [[unlikely]]
      quad_lanes_impl<true>(qx, qy, mask, q, z, iw, front, prim, bary);
    else
      quad_lanes_impl<false>(qx, qy, mask, q, z, iw, front, prim, bary);
  }
  // kWatch: the quad holds the recorded pixel; a template parameter, as for fragment_impl, so
  // the common path carries no recording code.
  template <bool kWatch>
  PENUMBRA_HOT_INLINE void quad_lanes_impl(int qx, int qy, unsigned mask, const QuadInputs<V>& q, float z[4], const float iw[4],
                                           bool front, std::uint32_t prim, const glm::vec3 bary[4]) {
    const int watch_lane = kWatch ? (watch.x - qx) | (watch.y - qy) << 1 : -1;
    const auto watched_lane = [&](int l) { return kWatch && l == watch_lane; };
    RecordedFragment& rf = watch_rf;
    auto watch_begin = [&](int l) {
      if (!watched_lane(l)) return;
      rf = RecordedFragment{};
      rf.pixel = {qx + (l & 1), qy + (l >> 1)};
      rf.primitive_id = prim;
      rf.barycentric = bary[l];
      rf.front_facing = front;
    };
    auto watch_finish = [&](int l) { if (watched_lane(l)) watched->push_back(rf); };
    unsigned active = 0;
    for (int l = 0; l < 4; ++l) {
      if (!(mask >> l & 1)) continue;
      ++stats->fragments;
      if constexpr (kWatch) watch_begin(l);
      if (!finalize_depth(z[l], *st)) { ++stats->values_sanitized; continue; }
      if (early) {
        if (watched_lane(l)) watch_before_test(rf, qx + (l & 1), qy + (l >> 1));
        const TestOutcome o = depth_stencil_test(*fb, *st, qx + (l & 1), qy + (l >> 1), z[l], front);
        if (watched_lane(l)) { rf.depth = z[l]; rf.outcome = o; watch_after_test(rf, qx + (l & 1), qy + (l >> 1)); }
        if (o != TestOutcome::Pass) {
          ++(o == TestOutcome::StencilFail ? stats->stencil_failed : stats->depth_failed);
          watch_finish(l);
          continue;
        }
        if constexpr (kOutputs == 0) {
          ++stats->fragments_passed;
          if (watched_lane(l)) rf.written = true;
          watch_finish(l);
          continue;
        }
      }
      active |= 1u << l;
    }
    if constexpr (kOutputs == 0) {
      if (early) return;
    }
    if (!active) return;
    // gl_FragCoord of the four lanes (inactive lanes' values are never used): float(x) + 0.5
    // per lane, as fragment_impl computes it.
    static constexpr std::int32_t kDx[4] = {0, 1, 0, 1}, kDy[4] = {0, 0, 1, 1};
    const lanes::Int<4> px = lanes::Int<4>(qx) + lanes::Int<4>::load(kDx), py = lanes::Int<4>(qy) + lanes::Int<4>::load(kDy);
    const lanes::Vec4<4> coord(lanes::to_float(px) + lanes::Float<4>(0.5f), lanes::to_float(py) + lanes::Float<4>(0.5f),
                               lanes::Float<4>::load(z), lanes::Float<4>::load(iw));
    std::array<glm::vec4, kMaxColorTargets> color[4];   // per lane: outputs 0 .. kOutputs - 1 are set
    stats->fragments_shaded += static_cast<std::uint64_t>((active & 1u) + (active >> 1 & 1u) + (active >> 2 & 1u) + (active >> 3 & 1u));
    if (scalar_lanes) {
      for (int l = 0; l < 4; ++l) {
        if (!(active >> l & 1)) continue;
        FragmentLanes<V, 1> f;
        f.quad = &q;
        f.first = l;
        f.active = lanes::Mask<1>(true);
        f.frag_coord = lanes::Vec4<1>(coord.lane(l));
        f.pixel_x = lanes::Int<1>(px[l]);
        f.pixel_y = lanes::Int<1>(py[l]);
        f.front_facing = front;
        f.primitive_id = prim;
        const auto out = fs->template shade<1>(f);
        for (int t = 0; t < kOutputs; ++t) color[l][static_cast<std::size_t>(t)] = out[static_cast<std::size_t>(t)].lane(0);
      }
    } else {
      FragmentLanes<V, 4> f;
      f.quad = &q;
      f.first = 0;
      f.active = lanes::Mask<4>::from_bits(active);
      f.frag_coord = coord;
      f.pixel_x = px;
      f.pixel_y = py;
      f.front_facing = front;
      f.primitive_id = prim;
      const auto out = fs->template shade<4>(f);
      for (int t = 0; t < kOutputs; ++t) {
        glm::vec4 c[4];
        lanes::transpose(out[static_cast<std::size_t>(t)], c);
        for (int l = 0; l < 4; ++l) color[l][static_cast<std::size_t>(t)] = c[l];
      }
    }
    for (int l = 0; l < 4; ++l) {
      if (!(active >> l & 1)) continue;
      const int x = qx + (l & 1), y = qy + (l >> 1);
      if (watched_lane(l)) {
        rf.shaded = true;
        rf.color = color[l][0];
        for (int t = 0; t < kOutputs; ++t) rf.outputs[static_cast<std::size_t>(t)] = color[l][static_cast<std::size_t>(t)];
        for (int k = 0; k < VaryingLayout<V>::floats; ++k) rf.inputs.push_back(q.f[k][l]);
        for (int m = 0; m < 4; ++m)
          for (int k = 0; k < VaryingLayout<V>::floats; ++k) rf.quad_inputs.push_back(q.f[k][m]);
      }
      if (!early) {
        if (watched_lane(l)) watch_before_test(rf, x, y);
        const TestOutcome o = depth_stencil_test(*fb, *st, x, y, z[l], front);
        if (watched_lane(l)) { rf.depth = z[l]; rf.outcome = o; watch_after_test(rf, x, y); }
        if (o != TestOutcome::Pass) {
          ++(o == TestOutcome::StencilFail ? stats->stencil_failed : stats->depth_failed);
          watch_finish(l);
          continue;
        }
      }
      ++stats->fragments_passed;
      if (watched_lane(l)) watch_targets(rf.target_before, x, y);
      write_colors(std::make_integer_sequence<int, kOutputs>{}, x, y, color[l]);
      if (watched_lane(l)) { rf.written = true; watch_targets(rf.target_after, x, y); }
      watch_finish(l);
    }
  }
};

// True when no pixel centre of [x0, x1] x [y0, y1] can be inside the triangle: some edge is
// negative (after the top-left bias) at all four corner centres.
inline bool rect_outside_triangle(const TriangleSetup& s, int x0, int y0, int x1, int y1) {
  const std::int64_t X0 = centre_fixed(x0), X1 = centre_fixed(x1), Y0 = centre_fixed(y0), Y1 = centre_fixed(y1);
  for (int k = 0; k < 3; ++k) {
    const std::int64_t mx = std::max(s.a[k] * X0, s.a[k] * X1) + std::max(s.b[k] * Y0, s.b[k] * Y1) + s.c[k] + s.bias[k];
    if (mx < 0) return true;
  }
  return false;
}

// Where the pixel centres of [x0, x1] x [y0, y1] lie: all outside (rect_outside_triangle),
// all inside (every edge's minimum over the four corner centres passes the top-left test:
// trivial accept, when `accept` asks for it), or some of each.
enum class RectCoverage : std::uint8_t { Outside, Partial, Inside };
inline RectCoverage classify_rect(const TriangleSetup& s, int x0, int y0, int x1, int y1, bool accept) {
  const std::int64_t X0 = centre_fixed(x0), X1 = centre_fixed(x1), Y0 = centre_fixed(y0), Y1 = centre_fixed(y1);
  bool inside = accept;
  for (int k = 0; k < 3; ++k) {
    const std::int64_t ax0 = s.a[k] * X0, ax1 = s.a[k] * X1, by0 = s.b[k] * Y0, by1 = s.b[k] * Y1;
    const std::int64_t base = s.c[k] + s.bias[k];
    if (std::max(ax0, ax1) + std::max(by0, by1) + base < 0) return RectCoverage::Outside;
    inside = inside && std::min(ax0, ax1) + std::min(by0, by1) + base >= 0;
  }
  return inside ? RectCoverage::Inside : RectCoverage::Partial;
}

// Rasterizes the triangle over the pixels [bx0, bx1] x [by0, by1] (inside its bounds).
// kFull: the caller proved every pixel centre of the rectangle inside (no edge tests).
template <bool kFull, Varyings V, class FS>
void raster_triangle_rect(const RasterTriangle<V>& t, int bx0, int by0, int bx1, int by1, FragmentStage<V, FS>& stage);

template <Varyings V, class FS>
void raster_triangle_in_tile(const RasterTriangle<V>& t, const Rect& tile, FragmentStage<V, FS>& stage, bool hierarchical,
                             bool trivial_accept) {
  const TriangleSetup& s = t.s;
  const int bx0 = std::max(s.x0, tile.x), by0 = std::max(s.y0, tile.y);
  const int bx1 = std::min(s.x1, tile.x + tile.width - 1), by1 = std::min(s.y1, tile.y + tile.height - 1);
  if (bx0 > bx1 || by0 > by1) return;
  if (!hierarchical) { raster_triangle_rect<false>(t, bx0, by0, bx1, by1, stage); return; }
  constexpr int kBlock = 8;   // even, so blocks hold whole 2x2 quads
  for (int y = by0 & ~(kBlock - 1); y <= by1; y += kBlock)
    for (int x = bx0 & ~(kBlock - 1); x <= bx1; x += kBlock) {
      const int x0 = std::max(x, bx0), y0 = std::max(y, by0);
      const int x1 = std::min(x + kBlock - 1, bx1), y1 = std::min(y + kBlock - 1, by1);
      const RectCoverage c = classify_rect(s, x0, y0, x1, y1, trivial_accept);
      if (c == RectCoverage::Outside) continue;
      if (stage.hiz && stage.hiz->cache->skip(s, x0, y0, x1, y1, c == RectCoverage::Inside, stage.hiz->policy, *stage.stats)) continue;
      if (c == RectCoverage::Inside) raster_triangle_rect<true>(t, x0, y0, x1, y1, stage);
      else raster_triangle_rect<false>(t, x0, y0, x1, y1, stage);
    }
}

// Edge values of the four lanes of the quad whose lane 0 has edge values e00 (exact int64),
// and the lanes inside [bx0, bx1] x [by0, by1] (and inside the triangle unless kFull) as bits.
template <bool kFull>
PENUMBRA_HOT_INLINE unsigned quad_lanes(const TriangleSetup& s, const std::int64_t e00[3], int qx, int qy, int bx0, int by0,
                                        int bx1, int by1, std::int64_t e[4][3]) {
  constexpr std::int64_t P = kSubPixelScale;
  unsigned mask = 0;
  for (int k = 0; k < 3; ++k) {
    e[0][k] = e00[k];
    e[1][k] = e00[k] + s.a[k] * P;
    e[2][k] = e00[k] + s.b[k] * P;
    e[3][k] = e00[k] + (s.a[k] + s.b[k]) * P;
  }
  for (int l = 0; l < 4; ++l) {
    const int x = qx + (l & 1), y = qy + (l >> 1);
    bool in = x >= bx0 && x <= bx1 && y >= by0 && y <= by1;
    if constexpr (!kFull) in = in && e[l][0] + s.bias[0] >= 0 && e[l][1] + s.bias[1] >= 0 && e[l][2] + s.bias[2] >= 0;
    mask |= static_cast<unsigned>(in) << l;
  }
  return mask;
}

// Coverage of one 8x8 block at once: the rows of the quad-aligned block at
// (qx0, qy0) = (bx0 & ~1, by0 & ~1) as 8-bit masks, bit i = pixel qx0 + i.
//
// Precision argument (32-bit steps inside a block, as llvmpipe's lp_rast_tri does): at the
// pixel centre (qx0 + i, qy0 + j) an edge value is E = E0 + 256 (a i + b j), E0 the exact
// int64 value at (qx0, qy0). With |a|, |b| < 2^25 (raster.h) and 0 <= i, j <= 7 the step
// r = a i + b j has |r| < 2^29, so it is exact in int32. The top-left test E + bias >= 0 is
// 256 r >= -(E0 + bias), i.e. (r an integer) r >= ceil(-(E0 + bias) / 256) = -floor((E0 + bias) / 256),
// exactly r > T with T = -((E0 + bias) >> 8) - 1 (arithmetic shift = floor). Clamping T to
// [-2^30 - 1, 2^30] changes no outcome (|r| < 2^29), so T fits int32 too, and T - b j as well.
struct BlockCoverage {
  int qx0 = 0, qy0 = 0;
  std::int64_t e0[3] = {};     // exact edge values at the centre of (qx0, qy0)
  std::uint8_t rows[8] = {};   // rows j outside [by0, by1] are 0
};

// Whether a rectangle lies in one quad-aligned 8x8 block and the triangle's steps meet the
// precision argument above (always true after guard-band clipping; checked, not assumed).
inline bool block_path_applies(const TriangleSetup& s, int bx0, int by0, int bx1, int by1) {
  constexpr std::int64_t kMax = std::int64_t{1} << 25;
  if (bx1 - (bx0 & ~1) > 7 || by1 - (by0 & ~1) > 7) return false;
  for (int k = 0; k < 3; ++k)
    if (s.a[k] <= -kMax || s.a[k] >= kMax || s.b[k] <= -kMax || s.b[k] >= kMax) return false;
  return true;
}

// kSimd false: the portable reference the SSE2 path is tested against (and the path on
// targets without SSE2). Requires block_path_applies.
template <bool kFull, bool kSimd = true>
inline void block_coverage(const TriangleSetup& s, int bx0, int by0, int bx1, int by1, BlockCoverage& b) {
  b.qx0 = bx0 & ~1;
  b.qy0 = by0 & ~1;
  for (int k = 0; k < 3; ++k) b.e0[k] = s.edge(k, centre_fixed(b.qx0), centre_fixed(b.qy0));
  const int lo = bx0 - b.qx0, hi = bx1 - b.qx0;
  const unsigned cols = ((2u << hi) - 1u) & ~((1u << lo) - 1u);
  const int j0 = by0 - b.qy0, j1 = by1 - b.qy0;
  for (int j = 0; j < 8; ++j) b.rows[j] = 0;
  if constexpr (kFull) {
    for (int j = j0; j <= j1; ++j) b.rows[j] = static_cast<std::uint8_t>(cols);
  } else {
    std::int32_t A[3], B[3], T[3];
    for (int k = 0; k < 3; ++k) {
      A[k] = static_cast<std::int32_t>(s.a[k]);
      B[k] = static_cast<std::int32_t>(s.b[k]);
      const std::int64_t t = -((b.e0[k] + s.bias[k]) >> kSubPixelBits) - 1;
      constexpr std::int64_t kLim = std::int64_t{1} << 30;
      T[k] = static_cast<std::int32_t>(std::clamp(t, -kLim - 1, kLim));
    }
#if defined(__SSE2__)
    if constexpr (kSimd) {
      __m128i alo[3], ahi[3];
      for (int k = 0; k < 3; ++k) {
        alo[k] = _mm_setr_epi32(0, A[k], 2 * A[k], 3 * A[k]);
        ahi[k] = _mm_add_epi32(alo[k], _mm_set1_epi32(4 * A[k]));
      }
      for (int j = j0; j <= j1; ++j) {
        __m128i lo_in = _mm_set1_epi32(-1), hi_in = lo_in;
        for (int k = 0; k < 3; ++k) {
          const __m128i t = _mm_set1_epi32(T[k] - B[k] * j);   // a i > T - b j
          lo_in = _mm_and_si128(lo_in, _mm_cmpgt_epi32(alo[k], t));
          hi_in = _mm_and_si128(hi_in, _mm_cmpgt_epi32(ahi[k], t));
        }
        const int m = _mm_movemask_ps(_mm_castsi128_ps(lo_in)) | _mm_movemask_ps(_mm_castsi128_ps(hi_in)) << 4;
        b.rows[j] = static_cast<std::uint8_t>(static_cast<unsigned>(m) & cols);
      }
      return;
    }
#endif
    for (int j = j0; j <= j1; ++j) {
      unsigned m = 0;
      for (int i = 0; i < 8; ++i) {
        bool in = true;
        for (int k = 0; k < 3; ++k) in = in && A[k] * i > T[k] - B[k] * j;
        m |= static_cast<unsigned>(in) << i;
      }
      b.rows[j] = static_cast<std::uint8_t>(m & cols);
    }
  }
}

// Set bits of an 8-bit mask, by table (baseline x86-64 has no popcnt instruction).
inline constexpr auto kPopcount8 = [] {
  std::array<std::uint8_t, 256> t{};
  for (unsigned i = 0; i < 256; ++i) t[i] = static_cast<std::uint8_t>(std::popcount(i));
  return t;
}();
PENUMBRA_HOT_INLINE unsigned popcount8(unsigned x) { return kPopcount8[x & 0xFFu]; }

// Covered 2x2 quads of a block: quad (i, j) is covered when any of its four lanes is.
inline std::uint64_t block_quads(const BlockCoverage& b) {
  std::uint64_t n = 0;
  for (int j = 0; j < 8; j += 2) {
    const unsigned m = b.rows[j] | b.rows[j + 1];
    n += popcount8((m | m >> 1) & 0x55u);
  }
  return n;
}

#if defined(__SSE2__)
// compare() on 8 lanes at once as a bit mask: the SSE2 compares are IEEE's ordered ones, as
// C++'s <, <=, >, >=, == (false on NaN), and cmpneq is unordered, as C++'s != (true on NaN).
PENUMBRA_HOT_INLINE unsigned compare8(CompareFunc f, __m128 z0, __m128 z1, __m128 d0, __m128 d1) {
  __m128 c0, c1;
  switch (f) {
    case CompareFunc::Never: return 0u;
    case CompareFunc::Less: c0 = _mm_cmplt_ps(z0, d0); c1 = _mm_cmplt_ps(z1, d1); break;
    case CompareFunc::Equal: c0 = _mm_cmpeq_ps(z0, d0); c1 = _mm_cmpeq_ps(z1, d1); break;
    case CompareFunc::LEqual: c0 = _mm_cmple_ps(z0, d0); c1 = _mm_cmple_ps(z1, d1); break;
    case CompareFunc::Greater: c0 = _mm_cmpgt_ps(z0, d0); c1 = _mm_cmpgt_ps(z1, d1); break;
    case CompareFunc::NotEqual: c0 = _mm_cmpneq_ps(z0, d0); c1 = _mm_cmpneq_ps(z1, d1); break;
    case CompareFunc::GEqual: c0 = _mm_cmpge_ps(z0, d0); c1 = _mm_cmpge_ps(z1, d1); break;
    case CompareFunc::Always: return 0xFFu;
    default: return 0u;
  }
  return static_cast<unsigned>(_mm_movemask_ps(c0) | _mm_movemask_ps(c1) << 4);
}

// std::clamp(z, lo, hi) as libstdc++ defines it, min(max(z, lo), hi) with max(a, b) = a < b ? b : a
// and min(a, b) = b < a ? b : a, lane by lane (so -0.0 and equal bounds come out the same).
PENUMBRA_HOT_INLINE __m128 clamp4(__m128 z, __m128 lo, __m128 hi) {
  const __m128 lt = _mm_cmplt_ps(z, lo);
  const __m128 m = _mm_or_ps(_mm_and_ps(lt, lo), _mm_andnot_ps(lt, z));
  const __m128 gt = _mm_cmplt_ps(hi, m);
  return _mm_or_ps(_mm_and_ps(gt, hi), _mm_andnot_ps(gt, m));
}

// Lanes of 4 whose bit is set in bits (bit 0 = lane 0), as all-ones.
PENUMBRA_HOT_INLINE __m128 lane_mask4(unsigned bits) {
  const __m128i sel = _mm_setr_epi32(1, 2, 4, 8);
  return _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(static_cast<int>(bits)), sel), sel));
}

// Stencil values of 8 pixels as the low 8 bytes of a register (the high 8 are don't-care).
// The byte lanes whose bit is set in bits (bit 0 = byte 0), as 0xFF.
PENUMBRA_HOT_INLINE __m128i byte_mask8(unsigned bits) {
  const __m128i sel = _mm_setr_epi8(1, 2, 4, 8, 16, 32, 64, static_cast<char>(128), 0, 0, 0, 0, 0, 0, 0, 0);
  return _mm_cmpeq_epi8(_mm_and_si128(_mm_set1_epi8(static_cast<char>(bits)), sel), sel);
}

// compare<unsigned>(f, a, b) on 8 byte lanes as a bit mask (a and b below 256, as the stencil
// test's masked reference and value): a <= b is min(a, b) == a, a >= b is max(a, b) == a.
PENUMBRA_HOT_INLINE unsigned compare8_u8(CompareFunc f, __m128i a, __m128i b) {
  const auto bits = [](__m128i m) { return static_cast<unsigned>(_mm_movemask_epi8(m)) & 0xFFu; };
  switch (f) {
    case CompareFunc::Never: return 0u;
    case CompareFunc::Less: return ~bits(_mm_cmpeq_epi8(_mm_max_epu8(a, b), a)) & 0xFFu;
    case CompareFunc::Equal: return bits(_mm_cmpeq_epi8(a, b));
    case CompareFunc::LEqual: return bits(_mm_cmpeq_epi8(_mm_min_epu8(a, b), a));
    case CompareFunc::Greater: return ~bits(_mm_cmpeq_epi8(_mm_min_epu8(a, b), a)) & 0xFFu;
    case CompareFunc::NotEqual: return ~bits(_mm_cmpeq_epi8(a, b)) & 0xFFu;
    case CompareFunc::GEqual: return bits(_mm_cmpeq_epi8(_mm_max_epu8(a, b), a));
    case CompareFunc::Always: return 0xFFu;
  }
  return 0u;
}

// apply_stencil_op on 8 byte lanes: Incr / Decr saturate (adds / subs), the wrap forms wrap.
PENUMBRA_HOT_INLINE __m128i stencil_op8(StencilOp op, __m128i s, __m128i ref) {
  const __m128i one = _mm_set1_epi8(1);
  switch (op) {
    case StencilOp::Keep: return s;
    case StencilOp::Zero: return _mm_setzero_si128();
    case StencilOp::Replace: return ref;
    case StencilOp::Incr: return _mm_adds_epu8(s, one);
    case StencilOp::Decr: return _mm_subs_epu8(s, one);
    case StencilOp::Invert: return _mm_xor_si128(s, _mm_set1_epi8(-1));
    case StencilOp::IncrWrap: return _mm_add_epi8(s, one);
    case StencilOp::DecrWrap: return _mm_sub_epi8(s, one);
  }
  return s;
}
#endif

// The per-fragment tail of PipelineOptions::fast_no_shader: FragmentStage::fragment_impl with
// early tests and no shader work (same finalization, tests and statistics), inline.
struct NoShaderTarget {
  Framebuffer& fb;
  const DrawState& st;
  bool stencil_on, depth_on, depth_write;
  float* depth;
  std::uint8_t* stencil;
  CompareFunc func;
  std::size_t width;
  std::uint64_t quads = 0, frags = 0, passed = 0, sfail = 0, dfail = 0, sanitized = 0;

  NoShaderTarget(Framebuffer& f, const DrawState& s)
      : fb(f), st(s), stencil_on(s.stencil.test && f.has_stencil()), depth_on(s.depth.test && f.has_depth()),
        depth_write(s.depth.write), depth(depth_on ? f.depth_data().data() : nullptr),
        stencil(stencil_on ? f.stencil_data().data() : nullptr), func(s.depth.func), width(static_cast<std::size_t>(f.width())) {
    // finalize_depth's clamp range.
    if (s.raster.depth_clamp) {
      lo = std::max(0.0f, std::min(s.viewport.near, s.viewport.far));
      hi = std::min(1.0f, std::max(s.viewport.near, s.viewport.far));
    }
  }
  float lo = 0.0f, hi = 1.0f;

#if defined(__SSE2__)
  // fragment() on the lanes `m` of 8 consecutive pixels (x0 .. x0 + 7, all inside the
  // framebuffer and one tile) with depth z, when the stencil test is off and the depth test
  // on: the same NaN check, clamp, compare and write, lane by lane, as bit masks. Lanes
  // outside m are stored back unchanged.
  PENUMBRA_HOT_INLINE void row8(int x0, int y, unsigned m, const float z[8]) {
    float* d = depth + static_cast<std::size_t>(y) * width + static_cast<std::size_t>(x0);
    __m128 z0 = _mm_loadu_ps(z), z1 = _mm_loadu_ps(z + 4);
    const unsigned nan = static_cast<unsigned>(_mm_movemask_ps(_mm_cmpunord_ps(z0, z0)) | _mm_movemask_ps(_mm_cmpunord_ps(z1, z1)) << 4) & m;
    const __m128 vlo = _mm_set1_ps(lo), vhi = _mm_set1_ps(hi);
    z0 = clamp4(z0, vlo, vhi);
    z1 = clamp4(z1, vlo, vhi);
    const __m128 d0 = _mm_loadu_ps(d), d1 = _mm_loadu_ps(d + 4);
    const unsigned live = m & ~nan;
    const unsigned pass = compare8(func, z0, z1, d0, d1) & live;
    const unsigned np = popcount8(pass), nl = popcount8(live);
    frags += popcount8(m);
    passed += np;
    dfail += nl - np;
    if (nan) [[unlikely]] sanitized += popcount8(nan);
    if (depth_write && pass) {
      const __m128 w0 = lane_mask4(pass & 15u), w1 = lane_mask4(pass >> 4);
      _mm_storeu_ps(d, _mm_or_ps(_mm_and_ps(w0, z0), _mm_andnot_ps(w0, d0)));
      _mm_storeu_ps(d + 4, _mm_or_ps(_mm_and_ps(w1, z1), _mm_andnot_ps(w1, d1)));
    }
  }

  // fragment() with the stencil test on, on 8 consecutive pixels as row8 takes them, for a
  // triangle whose facing selects `f`: the stencil test on the masked values, then the depth
  // test on the lanes that passed it, then each lane's one stencil op (sfail, dpfail or
  // dppass) through the write mask, as depth_stencil_test does lane by lane.
  PENUMBRA_HOT_INLINE void row8_stencil(int x0, int y, unsigned m, const float z[8], const StencilFaceState& f) {
    const std::size_t at = static_cast<std::size_t>(y) * width + static_cast<std::size_t>(x0);
    __m128 z0 = _mm_loadu_ps(z), z1 = _mm_loadu_ps(z + 4);
    const unsigned nan = static_cast<unsigned>(_mm_movemask_ps(_mm_cmpunord_ps(z0, z0)) | _mm_movemask_ps(_mm_cmpunord_ps(z1, z1)) << 4) & m;
    const __m128 vlo = _mm_set1_ps(lo), vhi = _mm_set1_ps(hi);
    z0 = clamp4(z0, vlo, vhi);
    z1 = clamp4(z1, vlo, vhi);
    const unsigned live = m & ~nan;
    std::uint8_t* sp = stencil + at;
    const __m128i sv = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(sp));
    const __m128i rm = _mm_set1_epi8(static_cast<char>(f.read_mask));
    const unsigned spass = compare8_u8(f.func, _mm_set1_epi8(static_cast<char>(f.ref & f.read_mask)), _mm_and_si128(sv, rm)) & live;
    const unsigned sfail_m = live & ~spass;
    unsigned pass = spass;
    if (depth_on) {
      float* d = depth + at;
      const __m128 d0 = _mm_loadu_ps(d), d1 = _mm_loadu_ps(d + 4);
      pass = compare8(func, z0, z1, d0, d1) & spass;
      if (depth_write && pass) {
        const __m128 w0 = lane_mask4(pass & 15u), w1 = lane_mask4(pass >> 4);
        _mm_storeu_ps(d, _mm_or_ps(_mm_and_ps(w0, z0), _mm_andnot_ps(w0, d0)));
        _mm_storeu_ps(d + 4, _mm_or_ps(_mm_and_ps(w1, z1), _mm_andnot_ps(w1, d1)));
      }
    }
    const unsigned dfail_m = spass & ~pass;
    frags += popcount8(m);
    passed += popcount8(pass);
    sfail += popcount8(sfail_m);
    dfail += popcount8(dfail_m);
    if (nan) [[unlikely]] sanitized += popcount8(nan);
    // Each live lane meets exactly one op, applied to its value before the draw touched it.
    const __m128i ref = _mm_set1_epi8(static_cast<char>(f.ref));
    __m128i nv = sv;
    bool touched = false;
    const auto apply = [&](StencilOp op, unsigned lanes_of_op) {
      if (op == StencilOp::Keep || !lanes_of_op) return;
      const __m128i sel = byte_mask8(lanes_of_op);
      nv = _mm_or_si128(_mm_and_si128(sel, stencil_op8(op, sv, ref)), _mm_andnot_si128(sel, nv));
      touched = true;
    };
    apply(f.sfail, sfail_m);
    apply(f.dpfail, dfail_m);
    apply(f.dppass, pass);
    if (!touched) return;
    const __m128i wm = _mm_set1_epi8(static_cast<char>(f.write_mask));
    nv = _mm_or_si128(_mm_and_si128(wm, nv), _mm_andnot_si128(wm, sv));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(sp), nv);
  }
#endif

  PENUMBRA_HOT_INLINE void fragment(int x, int y, float z, bool front) {
    ++frags;
    if (!finalize_depth(z, st)) { ++sanitized; return; }
    if (!stencil_on) {
      if (depth_on) {
        float& d = depth[static_cast<std::size_t>(y) * width + static_cast<std::size_t>(x)];
        if (!compare(func, z, d)) { ++dfail; return; }
        if (depth_write) d = z;
      }
      ++passed;
      return;
    }
    const TestOutcome o = depth_stencil_test(fb, st, x, y, z, front);
    if (o == TestOutcome::Pass) ++passed;
    else if (o == TestOutcome::StencilFail) ++sfail;
    else ++dfail;
  }

  void flush(DrawStats& ds) const {
    ds.quads += quads;
    ds.fragments += frags;
    ds.fragments_passed += passed;
    ds.stencil_failed += sfail;
    ds.depth_failed += dfail;
    ds.values_sanitized += sanitized;
  }
};

// The fast path of PipelineOptions::fast_no_shader: the same lanes, depth (z from the same
// linear barycentrics) and tests as FragmentStage::fragment_impl with early tests and no
// shader work, inline, with the same statistics. Within one triangle each pixel is met once
// and its tests touch only its own depth and stencil, so the visiting order (rows of a block
// here, quads in the int64 path) cannot change a byte.
template <bool kFull, Varyings V, class FS>
void raster_rect_no_shader(const TriangleSetup& s, int bx0, int by0, int bx1, int by1, FragmentStage<V, FS>& stage) {
  NoShaderTarget tgt(*stage.fb, *stage.st);
  constexpr std::int64_t P = kSubPixelScale;
  if (block_path_applies(s, bx0, by0, bx1, by1)) {
    BlockCoverage b;
    block_coverage<kFull>(s, bx0, by0, bx1, by1, b);
    tgt.quads = block_quads(b);
    // Depth of a whole row at once, the same operations per lane as linear_barycentrics and
    // interpolate_depth: double(E) is double(E0 + 256 b j) + double(256 a i), a sum of two
    // integers below 2^53 whose exact value E (|E| < 2^52) is a double, so the sum is exact.
    static constexpr double kLane[8] = {0, 1, 2, 3, 4, 5, 6, 7};
    double da[3][8];
    for (int k = 0; k < 3; ++k) {
      const double step = static_cast<double>(s.a[k] * P);   // |256 a i| < 2^36: exact products
      for (int i = 0; i < 8; ++i) da[k][i] = step * kLane[i];
    }
#if defined(__SSE2__)
    // Only for a block-aligned start: row8 loads and stores all 8 pixels, and from a start
    // inside a block they would reach into the next block, possibly the next tile, which
    // another thread owns (a lost-update race HierarchicalDepth's random soups caught).
    const bool whole8 = (b.qx0 & 7) == 0 && b.qx0 + 8 <= stage.fb->width();
    const bool rows8 = !tgt.stencil_on && tgt.depth_on && whole8;
    const bool rows8_stencil = tgt.stencil_on && whole8;
    const StencilFaceState& face = s.front_facing ? stage.st->stencil.front : stage.st->stencil.back;
#endif
    // Row starts: double(E0) + j double(256 b), exact for the same reason.
    double dr[3], db[3];
    for (int k = 0; k < 3; ++k) { dr[k] = static_cast<double>(b.e0[k]); db[k] = static_cast<double>(s.b[k] * P); }
    for (int j = 0; j < 8; ++j, dr[0] += db[0], dr[1] += db[1], dr[2] += db[2]) {
      unsigned m = b.rows[j];
      if (!m) continue;
      float lin[3][8];
      for (int k = 0; k < 3; ++k)
        for (int i = 0; i < 8; ++i) lin[k][i] = static_cast<float>((dr[k] + da[k][i]) * s.inv_area2);
      float z[8];
      for (int i = 0; i < 8; ++i) z[i] = lin[0][i] * s.z[0] + lin[1][i] * s.z[1] + lin[2][i] * s.z[2] + s.depth_offset;
      const int y = b.qy0 + j;
#if defined(__SSE2__)
      if (rows8) { tgt.row8(b.qx0, y, m, z); continue; }
      if (rows8_stencil) { tgt.row8_stencil(b.qx0, y, m, z, face); continue; }
#endif
      while (m) {
        const int i = std::countr_zero(m);
        m &= m - 1;
        tgt.fragment(b.qx0 + i, y, z[i], s.front_facing);
      }
    }
    tgt.flush(*stage.stats);
    return;
  }
  // Rectangles larger than a block (hierarchical_reject off): int64 edge values per quad.
  const int qx0 = bx0 & ~1, qy0 = by0 & ~1;
  std::int64_t row[3];
  for (int k = 0; k < 3; ++k) row[k] = s.edge(k, centre_fixed(qx0), centre_fixed(qy0));
  for (int qy = qy0; qy <= by1; qy += 2) {
    std::int64_t e00[3] = {row[0], row[1], row[2]};
    for (int qx = qx0; qx <= bx1; qx += 2) {
      std::int64_t e[4][3];
      const unsigned mask = quad_lanes<kFull>(s, e00, qx, qy, bx0, by0, bx1, by1, e);
      for (int k = 0; k < 3; ++k) e00[k] += 2 * s.a[k] * P;
      if (!mask) continue;
      ++tgt.quads;
      for (int l = 0; l < 4; ++l) {
        if (!(mask >> l & 1)) continue;
        float lin[3];
        linear_barycentrics(s, e[l], lin);
        tgt.fragment(qx + (l & 1), qy + (l >> 1), interpolate_depth(s, lin), s.front_facing);
      }
    }
    for (int k = 0; k < 3; ++k) row[k] += 2 * s.b[k] * P;
  }
  tgt.flush(*stage.stats);
}

// One covered quad (lanes `mask`, exact edge values e) through interpolation and the fragment stage.
template <Varyings V, class FS>
PENUMBRA_HOT_INLINE void shade_quad(const RasterTriangle<V>& t, int qx, int qy, unsigned mask, const std::int64_t e[4][3],
                                    FragmentStage<V, FS>& stage) {
  const TriangleSetup& s = t.s;
  ++stage.stats->quads;
  if constexpr (FragmentStage<V, FS>::kLanes) {
    // Every lane interpolated (helper lanes too: a lane shader may read any lane of its quad),
    // float by float over the four lanes: interpolate_varyings' formula in each lane.
    float z[4], iw[4];
    glm::vec3 bary[4];
    float pw[3][4], lw[3][4];
    for (int l = 0; l < 4; ++l) {
      float lin[3], persp[3];
      linear_barycentrics(s, e[l], lin);
      perspective_weights(lin, s.inv_w, persp);
      for (int k = 0; k < 3; ++k) { pw[k][l] = persp[k]; lw[k][l] = lin[k]; }
      z[l] = interpolate_depth(s, lin);
      iw[l] = lin[0] * s.inv_w[0] + lin[1] * s.inv_w[1] + lin[2] * s.inv_w[2];
      bary[l] = glm::vec3(persp[0], persp[1], persp[2]);
    }
    const lanes::Float<4> P[3] = {lanes::Float<4>::load(pw[0]), lanes::Float<4>::load(pw[1]), lanes::Float<4>::load(pw[2])};
    const lanes::Float<4> L[3] = {lanes::Float<4>::load(lw[0]), lanes::Float<4>::load(lw[1]), lanes::Float<4>::load(lw[2])};
    QuadInputs<V> q;
    interpolate_quad(t.v[0], t.v[1], t.v[2], P, L, q);
    stage.quad_lanes(qx, qy, mask, q, z, iw, s.front_facing, t.primitive_id, bary);
    return;
  }
  // Zeroed: only covered (or, for derivatives, all) lanes are computed and read, but GCC
  // cannot follow the mask and warns (-Wuninitialized) for all-flat varyings.
  float lin[4][3] = {}, persp[4][3] = {};
  for (int l = 0; l < 4; ++l) {
    if (!(mask >> l & 1) && !FragmentStage<V, FS>::kWantsQuad) continue;
    linear_barycentrics(s, e[l], lin[l]);
    perspective_weights(lin[l], s.inv_w, persp[l]);
  }
  if constexpr (FragmentStage<V, FS>::kOutputs == 0 && !FragmentStage<V, FS>::kMayDiscard && !FragmentStage<V, FS>::kWritesDepth) {
    // No colour output and no discard: the shader cannot change anything, skip the varyings.
    if (stage.early) {
      for (int l = 0; l < 4; ++l) {
        if (!(mask >> l & 1)) continue;
        const float z = interpolate_depth(s, lin[l]);
        const float iw = lin[l][0] * s.inv_w[0] + lin[l][1] * s.inv_w[1] + lin[l][2] * s.inv_w[2];
        stage.fragment(qx + (l & 1), qy + (l >> 1), z, iw, s.front_facing, t.primitive_id, t.v[0], nullptr,
                       glm::vec3(persp[l][0], persp[l][1], persp[l][2]));
      }
      return;
    }
  }
  if constexpr (FragmentStage<V, FS>::kWantsQuad) {
    Quad<V> q;
    for (int l = 0; l < 4; ++l) q.lane[l] = interpolate_varyings(t.v[0], t.v[1], t.v[2], persp[l], lin[l]);
    for (int l = 0; l < 4; ++l) {
      if (!(mask >> l & 1)) continue;
      q.index = l;
      const float z = interpolate_depth(s, lin[l]);
      const float iw = lin[l][0] * s.inv_w[0] + lin[l][1] * s.inv_w[1] + lin[l][2] * s.inv_w[2];
      stage.fragment(qx + (l & 1), qy + (l >> 1), z, iw, s.front_facing, t.primitive_id, q.lane[l], &q,
                     glm::vec3(persp[l][0], persp[l][1], persp[l][2]));
    }
  } else {
    for (int l = 0; l < 4; ++l) {
      if (!(mask >> l & 1)) continue;
      const V in = interpolate_varyings(t.v[0], t.v[1], t.v[2], persp[l], lin[l]);
      const float z = interpolate_depth(s, lin[l]);
      const float iw = lin[l][0] * s.inv_w[0] + lin[l][1] * s.inv_w[1] + lin[l][2] * s.inv_w[2];
      stage.fragment(qx + (l & 1), qy + (l >> 1), z, iw, s.front_facing, t.primitive_id, in, nullptr,
                     glm::vec3(persp[l][0], persp[l][1], persp[l][2]));
    }
  }
}

template <bool kFull, Varyings V, class FS>
void raster_triangle_rect(const RasterTriangle<V>& t, int bx0, int by0, int bx1, int by1, FragmentStage<V, FS>& stage) {
  const TriangleSetup& s = t.s;
  if constexpr (FragmentStage<V, FS>::kOutputs == 0 && !FragmentStage<V, FS>::kMayDiscard && !FragmentStage<V, FS>::kWritesDepth) {
    if (stage.fast_no_shader) { raster_rect_no_shader<kFull>(s, bx0, by0, bx1, by1, stage); return; }
  }
  // Quads are aligned to even pixel coordinates (GL derivatives are per aligned 2x2 quad),
  // visited row by row of quads. Inside one block the coverage comes from block_coverage
  // (no edge values for empty quads); otherwise, and for a block proved inside (kFull: no
  // edge tests to batch), from the int64 quad_lanes. One shade_quad call site either way, so
  // GCC keeps the fragment stage inlined as before.
  constexpr std::int64_t P = kSubPixelScale;
  if constexpr (kFull) {
    // Its own loop, not the shared one below with block = false: with that, GCC 12 stopped
    // inlining the fragment stage here (bench/RESULTS.md).
    const int qx0 = bx0 & ~1, qy0 = by0 & ~1;
    std::int64_t row[3];
    for (int k = 0; k < 3; ++k) row[k] = s.edge(k, centre_fixed(qx0), centre_fixed(qy0));
    for (int qy = qy0; qy <= by1; qy += 2) {
      std::int64_t e00[3] = {row[0], row[1], row[2]};
      for (int qx = qx0; qx <= bx1; qx += 2) {
        std::int64_t e[4][3];
        const unsigned mask = quad_lanes<kFull>(s, e00, qx, qy, bx0, by0, bx1, by1, e);
        for (int k = 0; k < 3; ++k) e00[k] += 2 * s.a[k] * P;
        if (!mask) continue;
        shade_quad(t, qx, qy, mask, e, stage);
      }
      for (int k = 0; k < 3; ++k) row[k] += 2 * s.b[k] * P;
    }
    return;
  }
  // Rectangles of a few quads (small triangles) are cheaper per quad than a block setup.
  const bool block = (bx1 - bx0 + 1) * (by1 - by0 + 1) > 16 && block_path_applies(s, bx0, by0, bx1, by1);
  BlockCoverage b;
  if (block) block_coverage<kFull>(s, bx0, by0, bx1, by1, b);
  const int qx0 = bx0 & ~1, qy0 = by0 & ~1;
  std::int64_t row[3];
  for (int k = 0; k < 3; ++k) row[k] = s.edge(k, centre_fixed(qx0), centre_fixed(qy0));
  for (int qy = qy0; qy <= by1; qy += 2) {
    std::int64_t e00[3] = {row[0], row[1], row[2]};
    const unsigned r0 = block ? b.rows[qy - qy0] : 0u, r1 = block ? b.rows[qy - qy0 + 1] : 0u;
    for (int k = 0; k < 3; ++k) row[k] += 2 * s.b[k] * P;
    if (block && !(r0 | r1)) continue;
    for (int qx = qx0; qx <= bx1; qx += 2) {
      std::int64_t e[4][3];
      unsigned mask;
      if (block) {
        const int i = qx - qx0;
        mask = (r0 >> i & 3u) | (r1 >> i & 3u) << 2;
        for (int k = 0; k < 3; ++k) {
          e[0][k] = e00[k];
          e[1][k] = e00[k] + s.a[k] * P;
          e[2][k] = e00[k] + s.b[k] * P;
          e[3][k] = e00[k] + (s.a[k] + s.b[k]) * P;
        }
      } else {
        mask = quad_lanes<kFull>(s, e00, qx, qy, bx0, by0, bx1, by1, e);
      }
      for (int k = 0; k < 3; ++k) e00[k] += 2 * s.a[k] * P;
      if (mask) shade_quad(t, qx, qy, mask, e, stage);
    }
  }
}

template <Varyings V, class FS>
void raster_line_in_tile(const RasterLine<V>& l, const Rect& tile, FragmentStage<V, FS>& stage) {
  rasterize_line(l.s, tile, [&](int x, int y, float t) {
    const float lin[3] = {1.0f - t, t, 0.0f};
    const float iw3[3] = {l.s.inv_w[0], l.s.inv_w[1], 1.0f};
    float persp[3];
    perspective_weights(lin, iw3, persp);
    const V in = interpolate_varyings(l.v[0], l.v[1], l.v[0], persp, lin);
    const float z = lin[0] * l.s.z[0] + lin[1] * l.s.z[1];
    const float iw = lin[0] * l.s.inv_w[0] + lin[1] * l.s.inv_w[1];
    if constexpr (FragmentStage<V, FS>::kWantsQuad) {
      Quad<V> q;
      q.lane.fill(in);  // lines and points have no neighbours in a quad: derivatives are 0
      stage.fragment(x, y, z, iw, true, l.primitive_id, in, &q, glm::vec3(persp[0], persp[1], 0.0f));
    } else {
      stage.fragment(x, y, z, iw, true, l.primitive_id, in, nullptr, glm::vec3(persp[0], persp[1], 0.0f));
    }
  });
}

template <Varyings V, class FS>
void raster_point_in_tile(const RasterPoint<V>& p, const Rect& tile, float size, FragmentStage<V, FS>& stage) {
  rasterize_point(p.w, size, tile, [&](int x, int y) {
    if constexpr (FragmentStage<V, FS>::kWantsQuad) {
      Quad<V> q;
      q.lane.fill(p.v);
      stage.fragment(x, y, p.w.z, p.w.inv_w, true, p.primitive_id, p.v, &q, glm::vec3(1, 0, 0));
    } else {
      stage.fragment(x, y, p.w.z, p.w.inv_w, true, p.primitive_id, p.v, nullptr, glm::vec3(1, 0, 0));
    }
  });
}

}  // namespace detail

template <class Vertex, class VS, class GS, class FS>
DrawStats Pipeline::draw_impl(Framebuffer& fb, const DrawState& st, const MeshView<Vertex>& mesh, const VS& vs,
                              const GS& gs, const FS& fs) {
  using VOut = std::decay_t<decltype(vs(std::declval<const Vertex&>()))>;
  static_assert(Varyings<VOut>, "vertex shader output must be a Varyings struct (floats, with glm::vec4 position)");
  constexpr bool kHasGS = !std::is_same_v<GS, NoGeometryShader>;
  using Prim = std::conditional_t<kHasGS, geometry_output_t<GS, VOut>, VOut>;
  static_assert(Varyings<Prim>, "geometry shader output must be a Varyings struct");

  DrawStats stats;
  DrawRecord* rec = record_;
  if (rec) rec->clear();
  namespace prof = draw_profile;
  struct ProfTotal {
    std::uint64_t t0 = prof::now_ns(), c0 = prof::mark_cpu();
    ~ProfTotal() {
      if constexpr (prof::kEnabled) {
        prof::lap(prof::kTotal, t0);
        prof::totals().cpu[prof::kTotal].fetch_add(prof::cpu_ns() - c0);
        prof::totals().draws.fetch_add(1);
      }
    }
  } prof_total;
  if constexpr (prof::kEnabled) prof::totals().threads.store(pool_->size());
  std::uint64_t prof_t = prof_total.t0;

  // --- Validation: every error names what and where (design contract 5).
  if (fb.width() == 0) throw PipelineError("draw: framebuffer has no storage");
  detail::DrawContext ctx;
  ctx.st = &st;
  ctx.fb = &fb;
  ctx.vp = st.viewport;
  if (ctx.vp.width == 0 && ctx.vp.height == 0) { ctx.vp.width = fb.width(); ctx.vp.height = fb.height(); }
  ctx.clip = make_clip_config(ctx.vp, st.raster.depth_clamp);
  ctx.rect = intersect(Rect{ctx.vp.x, ctx.vp.y, ctx.vp.width, ctx.vp.height}, fb.bounds());
  if (st.raster.scissor_test) ctx.rect = intersect(ctx.rect, st.raster.scissor);
  if constexpr (kHasGS) {
    if (!geometry_input_accepts(GS::input, mesh.topology))
      throw PipelineError(std::string("draw: geometry shader input ") + to_string(GS::input) +
                          " does not accept topology " + to_string(mesh.topology));
  }

  const std::size_t nverts = mesh.vertices.size();
  std::vector<Primitive> prims;
  if (mesh.indices.empty()) {
    const std::uint64_t count = mesh.count ? mesh.count : (nverts > mesh.first ? nverts - mesh.first : 0);
    if (std::uint64_t{mesh.first} + count > nverts)
      throw PipelineError("draw: vertices " + std::to_string(mesh.first) + ".." + std::to_string(mesh.first + count - 1) +
                          " are out of range for " + std::to_string(nverts) + " vertices");
    prims = assemble_arrays(mesh.topology, mesh.first, static_cast<std::uint32_t>(count));
  } else {
    for (std::size_t i = 0; i < mesh.indices.size(); ++i) {
      const std::uint32_t id = mesh.indices[i];
      if (mesh.restart_index && id == *mesh.restart_index) continue;
      if (id >= nverts)
        throw PipelineError("draw: index " + std::to_string(id) + " at position " + std::to_string(i) +
                            " is out of range for " + std::to_string(nverts) + " vertices");
    }
    prims = assemble(mesh.topology, mesh.indices, AssemblyOptions{mesh.restart_index});
  }
  stats.primitives_assembled = prims.size();
  prof_t = prof::lap(prof::kAssembly, prof_t);

  // --- Vertex stage: once per distinct vertex id, ascending, in parallel chunks.
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  std::vector<std::uint32_t>& slot = slot_;
  std::vector<std::uint32_t>& ids = ids_;
  slot.assign(nverts, kNone);
  ids.clear();
  for (const auto& p : prims)
    for (int k = 0; k < p.count; ++k) slot[p.v[k]] = 0;
  for (std::uint32_t i = 0; i < nverts; ++i)
    if (slot[i] != kNone) { slot[i] = static_cast<std::uint32_t>(ids.size()); ids.push_back(i); }
  ScratchVector<VOut> shaded(shaded_store_);
  shaded.resize_uninitialized(ids.size());
  prof_t = prof::lap(prof::kSlots, prof_t);
  {
    constexpr std::size_t kChunk = 1024;
    const std::size_t nvchunks = (ids.size() + kChunk - 1) / kChunk;
    prof::Tasks vtasks(nvchunks);
    pool_->parallel_for(nvchunks, [&](std::size_t c, int) {
      const prof::TaskTimer busy(prof::kVertex, vtasks, c);
      const std::size_t end = std::min(ids.size(), (c + 1) * kChunk);
      for (std::size_t j = c * kChunk; j < end; ++j) {
        const VOut o = vs(mesh.vertices[ids[j]]);
        std::memcpy(static_cast<void*>(&shaded[j]), &o, sizeof(VOut));
      }
    });
    vtasks.finish(prof::kVertex);
  }
  stats.vertices_shaded = ids.size();
  prof_t = prof::lap(prof::kVertex, prof_t);
  if (rec)
    for (std::size_t j = 0; j < ids.size(); ++j) rec->post_vertex.push_back(record_vertex(shaded[j], ids[j]));

  // What the draw can write (decided by state alone, so before the front end, which bins
  // only when fragments will run).
  using Stage = detail::FragmentStage<Prim, FS>;
  bool color_writes = false;
  for (int t = 0; t < std::min(Stage::kOutputs, kMaxColorTargets); ++t)
    color_writes = color_writes || (fb.has_color(t) && st.color_mask[t].any());
  const bool depth_writes = st.depth.test && st.depth.write && fb.has_depth();
  const bool stencil_writes = fb.has_stencil() && detail::stencil_can_write(st.stencil);
  const bool watching = rec && rec->pixel.has_value();
  const bool null_draw = options_.skip_null_draws && !color_writes && !depth_writes && !stencil_writes && !watching;
  const bool rasterize = !null_draw && !ctx.rect.empty();
  PrimitiveKind kind;
  if constexpr (kHasGS) kind = kind_of(GS::output);
  else kind = kind_of(mesh.topology);

  // Absolute 64x64 tiles covering the raster rect.
  const int tx0 = rasterize ? ctx.rect.x / kTileSize : 0, ty0 = rasterize ? ctx.rect.y / kTileSize : 0;
  const int tx1 = rasterize ? (ctx.rect.x + ctx.rect.width - 1) / kTileSize : -1;
  const int ty1 = rasterize ? (ctx.rect.y + ctx.rect.height - 1) / kTileSize : -1;
  const int tw = tx1 - tx0 + 1, th = ty1 - ty0 + 1;
  const std::size_t ntiles = rasterize ? static_cast<std::size_t>(tw) * th : 0;

  // --- Geometry stage, clipping, setup and binning, in chunks of consecutive primitives.
  // The image does not depend on the chunking (see the top of this file). Chunks of 128: the
  // geometry stage and clipping cost varies a lot between primitives (silhouette edges emit
  // and clip extruded quads, others nothing), and with 512 the profile showed one chunk
  // holding a thread for most of the stage; at most 64 chunks per draw so that walking every
  // chunk's list per tile stays cheap.
  const std::size_t kPrimChunk = rec ? std::max<std::size_t>(prims.size(), 1) : std::max<std::size_t>(128, (prims.size() + 63) / 64);
  const std::size_t nchunks = (prims.size() + kPrimChunk - 1) / kPrimChunk;
  if (chunk_stores_.size() < 3 * nchunks) chunk_stores_.resize(3 * nchunks);
  if (chunk_bins_.size() < nchunks) chunk_bins_.resize(nchunks);
  std::vector<detail::FrontEndOutput<Prim>> chunks(nchunks);
  for (std::size_t c = 0; c < nchunks; ++c) {
    chunks[c].triangles = ScratchVector<detail::RasterTriangle<Prim>>(chunk_stores_[3 * c]);
    chunks[c].lines = ScratchVector<detail::RasterLine<Prim>>(chunk_stores_[3 * c + 1]);
    chunks[c].points = ScratchVector<detail::RasterPoint<Prim>>(chunk_stores_[3 * c + 2]);
  }
  prof::Tasks ftasks(nchunks);
  pool_->parallel_for(nchunks, [&](std::size_t c, int) {
    const prof::TaskTimer busy(prof::kFrontEnd, ftasks, c);
    auto& out = chunks[c];
    const std::size_t end = std::min(prims.size(), (c + 1) * kPrimChunk);
    [[maybe_unused]] std::optional<Emitter<Prim>> emitter;
    if constexpr (kHasGS) emitter.emplace(GS::max_vertices);
    for (std::size_t pi = c * kPrimChunk; pi < end; ++pi) {
      const Primitive& p = prims[pi];
      const auto prim_id = static_cast<std::uint32_t>(pi);
      if constexpr (kHasGS) {
        std::array<VOut, 6> in;
        for (int k = 0; k < p.count; ++k) in[k] = shaded[slot[p.v[k]]];
        emitter->reset();
        invoke_geometry_shader(gs, std::span<const VOut>(in.data(), p.count), *emitter, prim_id);
        ++out.stats.gs_invocations;
        out.stats.gs_vertices_emitted += static_cast<std::uint64_t>(emitter->emitted());
        out.stats.gs_vertices_dropped += static_cast<std::uint64_t>(emitter->dropped());
        const auto& ev = emitter->vertices();
        for_each_emitted_primitive(*emitter, GS::output, [&](std::uint32_t a, std::uint32_t b, std::uint32_t cc, std::uint32_t pv) {
          switch (GS::output) {
            case GeometryOutput::Points:
              if (rec) rec->post_geometry.push_back({PrimitiveKind::Point, prim_id, {record_vertex(ev[a])}});
              detail::emit_point(ctx, ev[a], prim_id, out, rec);
              break;
            case GeometryOutput::LineStrip:
              if (rec) rec->post_geometry.push_back({PrimitiveKind::Line, prim_id, {record_vertex(ev[a]), record_vertex(ev[b])}});
              detail::emit_line(ctx, ev[a], ev[b], 1, prim_id, out, rec);
              break;
            case GeometryOutput::TriangleStrip:
              if (rec) rec->post_geometry.push_back({PrimitiveKind::Triangle, prim_id, {record_vertex(ev[a]), record_vertex(ev[b]), record_vertex(ev[cc])}});
              detail::emit_triangle(ctx, ev[a], ev[b], ev[cc], pv == a ? 0 : pv == b ? 1 : 2, prim_id, out, rec);
              break;
          }
        });
      } else {
        const Primitive q = strip_adjacency(p, mesh.topology);
        const VOut* v[3] = {&shaded[slot[q.v[0]]], q.count > 1 ? &shaded[slot[q.v[1]]] : nullptr,
                            q.count > 2 ? &shaded[slot[q.v[2]]] : nullptr};
        switch (q.count) {
          case 1:
            if (rec) rec->post_geometry.push_back({PrimitiveKind::Point, prim_id, {record_vertex(*v[0])}});
            detail::emit_point(ctx, *v[0], prim_id, out, rec);
            break;
          case 2:
            if (rec) rec->post_geometry.push_back({PrimitiveKind::Line, prim_id, {record_vertex(*v[0]), record_vertex(*v[1])}});
            detail::emit_line(ctx, *v[0], *v[1], q.provoking, prim_id, out, rec);
            break;
          default:
            if (rec) rec->post_geometry.push_back({PrimitiveKind::Triangle, prim_id, {record_vertex(*v[0]), record_vertex(*v[1]), record_vertex(*v[2])}});
            detail::emit_triangle(ctx, *v[0], *v[1], *v[2], q.provoking, prim_id, out, rec);
            break;
        }
      }
    }
    if (!rasterize) return;
    // --- Binning of this chunk's primitives.
    detail::ChunkBins& b = chunk_bins_[c];
    b.begin(ntiles);
    auto tile_index = [&](int tx, int ty) { return static_cast<std::uint32_t>((ty - ty0) * tw + (tx - tx0)); };
    auto bin = [&](std::uint32_t id, int x0, int y0, int x1, int y1) {
      for (int ty = y0 / kTileSize; ty <= y1 / kTileSize; ++ty)
        for (int tx = x0 / kTileSize; tx <= x1 / kTileSize; ++tx) {
          const int w = std::min(x1, tx * kTileSize + kTileSize - 1) - std::max(x0, tx * kTileSize) + 1;
          const int h = std::min(y1, ty * kTileSize + kTileSize - 1) - std::max(y0, ty * kTileSize) + 1;
          b.add(tile_index(tx, ty), id, static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h));
        }
    };
    if (kind == PrimitiveKind::Triangle)
      for (std::uint32_t i = 0; i < out.triangles.size(); ++i) {
        const auto& s = out.triangles[i].s;
        if (!options_.hierarchical_reject || (s.x1 / kTileSize == s.x0 / kTileSize && s.y1 / kTileSize == s.y0 / kTileSize)) {
          bin(i, s.x0, s.y0, s.x1, s.y1);
          continue;
        }
        for (int ty = s.y0 / kTileSize; ty <= s.y1 / kTileSize; ++ty)
          for (int tx = s.x0 / kTileSize; tx <= s.x1 / kTileSize; ++tx) {
            const int x0 = std::max(s.x0, tx * kTileSize), y0 = std::max(s.y0, ty * kTileSize);
            const int x1 = std::min(s.x1, tx * kTileSize + kTileSize - 1), y1 = std::min(s.y1, ty * kTileSize + kTileSize - 1);
            if (detail::rect_outside_triangle(s, x0, y0, x1, y1)) continue;
            b.add(tile_index(tx, ty), i, static_cast<std::uint64_t>(x1 - x0 + 1) * static_cast<std::uint64_t>(y1 - y0 + 1));
          }
      }
    else if (kind == PrimitiveKind::Line)
      for (std::uint32_t i = 0; i < out.lines.size(); ++i) { const auto& s = out.lines[i].s; bin(i, s.x0, s.y0, s.x1, s.y1); }
    else
      for (std::uint32_t i = 0; i < out.points.size(); ++i) { const auto& p = out.points[i]; bin(i, p.x0, p.y0, p.x1, p.y1); }
    b.finish();
  });
  ftasks.finish(prof::kFrontEnd);
  for (const auto& c : chunks) stats += c.stats;
  prof_t = prof::lap(prof::kFrontEnd, prof_t);

  // --- Nothing to write: skip all fragment work (GL-invisible).
  if (null_draw) {
    stats.fragment_work_skipped = true;
    return stats;
  }
  if (!rasterize) return stats;
  prof_t = prof::lap(prof::kBinning, prof_t);
  // --- The tile work list, in row order or (largest_tiles_first) heaviest first: threads
  // take tiles dynamically, so the draw ends when the last tile does; starting the big ones
  // first would leave small ones to fill the gaps (longest-processing-time order) if the
  // estimate were good. Ties keep ascending tile order.
  std::vector<std::uint32_t>& work = work_;
  work.clear();
  tile_cost_.assign(ntiles, 0);
  for (std::size_t c = 0; c < nchunks; ++c) {
    const detail::ChunkBins& b = chunk_bins_[c];
    for (std::size_t t = 0; t < ntiles; ++t) tile_cost_[t] += b.cost[t];
  }
  for (std::uint32_t i = 0; i < ntiles; ++i)
    if (!options_.skip_empty_tiles || tile_cost_[i] != 0) work.push_back(i);
  if (options_.largest_tiles_first && (pool_->size() > 1 || prof::kEnabled))
    std::sort(work.begin(), work.end(), [&](std::uint32_t a, std::uint32_t b) {
      return tile_cost_[a] != tile_cost_[b] ? tile_cost_[a] > tile_cost_[b] : a < b;
    });
  stats.tiles_touched = work.size();
  stats.tiles_skipped = ntiles - work.size();
  {   // Framebuffer::set_clear_touched_only: the tiles this draw may write (always tracked)
    static_assert(kTileSize == Framebuffer::kTouchTile);
    unsigned bits = (depth_writes ? Framebuffer::kTouchDepth : 0u) | (stencil_writes ? Framebuffer::kTouchStencil : 0u);
    for (int t = 0; t < std::min(Stage::kOutputs, kMaxColorTargets); ++t)
      if (fb.has_color(t) && st.color_mask[t].any()) bits |= 1u << t;
    for (const std::uint32_t ti : work) fb.mark_touched(bits, tx0 + static_cast<int>(ti % tw), ty0 + static_cast<int>(ti / tw));
  }

  // --- Rasterization and fragment work, one tile (or one sub-tile) per task.
  // With several threads each 64x64 tile is split into kSplit x kSplit sub-tiles of 32x32: a
  // draw ends when its last task does, and the profile in bench/RESULTS.md showed
  // whole tiles leave a thread idle for up to one heavy tile's time per draw. A sub-tile
  // boundary is a multiple of 32, hence of the 8x8 blocks and 2x2 quads, so every pixel is
  // rasterized exactly as in its whole tile, by one task walking the bins in submission order.
  // (A watched pixel keeps whole tiles: its record is one list per tile.)
  // (The profile build, draw_profile.h, splits at 1 thread too: its 2-thread estimate then
  // schedules the tasks a 2-thread run would.)
  const bool several = pool_->size() > 1 || prof::kEnabled;
  const int split = options_.split_tiles && several && !watching ? 2 : 1;
  const std::size_t per_tile = static_cast<std::size_t>(split) * static_cast<std::size_t>(split);
  const int nworkers = pool_->size();
  std::vector<DrawStats> wstats(static_cast<std::size_t>(nworkers));
  std::vector<std::vector<RecordedFragment>> watched(watching ? ntiles : 0);
  const bool early = options_.early_tests && !Stage::kMayDiscard && !Stage::kWritesDepth;
  // Hierarchical depth (pipeline/hiz.h): what this draw may skip, and a fresh block cache.
  HizContext hiz;
  if (options_.hierarchical_depth && options_.hierarchical_reject && early && !watching && kind == PrimitiveKind::Triangle) {
    hiz.policy = make_hiz_policy(st, fb, color_writes, Stage::kOutputs > 0);
    if (hiz.policy.any()) { hiz_.begin_draw(fb); hiz.cache = &hiz_; }
  }
  prof_t = prof::lap(prof::kWorkList, prof_t);
  prof::Tasks rtasks(work.size() * per_tile);
  if constexpr (prof::kEnabled) {
    rtasks.cost.resize(rtasks.d.size());
    for (std::size_t i = 0; i < rtasks.d.size(); ++i) { rtasks.key[i] = work[i / per_tile] * per_tile + i % per_tile; rtasks.cost[i] = tile_cost_[work[i / per_tile]]; }
  }
  // Tile affinity: band w of the work list (equal estimated cost, whole tiles) belongs to
  // worker w, which takes from its front and then steals from the back of the others
  // (ThreadPool::parallel_for with band cuts): a screen band stays with one thread draw after
  // draw. Without it the pool's equal-count bands.
  const std::size_t ntasks = work.size() * per_tile;
  const bool affinity = options_.tile_affinity && !options_.largest_tiles_first && nworkers > 1 && ntasks > 1;
  std::vector<std::size_t> cuts(affinity ? static_cast<std::size_t>(nworkers) + 1 : 0);
  if (affinity) {
    std::uint64_t total = 0;
    for (const std::uint32_t ti : work) total += tile_cost_[ti] + 1;
    std::size_t last = 0;
    std::uint64_t acc = 0;
    for (int w = 0; w < nworkers; ++w) {
      const std::uint64_t goal = total * static_cast<std::uint64_t>(w + 1) / static_cast<std::uint64_t>(nworkers);
      while (last < work.size() && (w == nworkers - 1 || acc + tile_cost_[work[last]] + 1 <= goal)) acc += tile_cost_[work[last++]] + 1;
      cuts[static_cast<std::size_t>(w) + 1] = last * per_tile;
    }
  }
  const auto raster_task = [&](std::size_t wi, int worker) {
    const prof::TaskTimer busy(prof::kRaster, rtasks, wi);
    const std::uint32_t ti = work[wi / per_tile];
    const int tx = tx0 + static_cast<int>(ti % tw), ty = ty0 + static_cast<int>(ti / tw);
    const int sub = kTileSize / split, sx = static_cast<int>(wi % per_tile) % split, sy = static_cast<int>(wi % per_tile) / split;
    const Rect tile = intersect(Rect{tx * kTileSize + sx * sub, ty * kTileSize + sy * sub, sub, sub}, ctx.rect);
    if (tile.empty()) return;
    Stage stage;
    stage.fs = &fs;
    stage.st = &st;
    stage.fb = &fb;
    stage.early = early;
    stage.fast_no_shader = options_.fast_no_shader && early && !watching;
    stage.scalar_lanes = options_.simd == Simd::Scalar;
    stage.targets = Stage::kOutputs;
    stage.bind_targets();
    stage.stats = &wstats[static_cast<std::size_t>(worker)];
    stage.hiz = hiz.cache ? &hiz : nullptr;
    if (watching) { stage.watch = *rec->pixel; stage.watched = &watched[ti]; }
    for (std::size_t c = 0; c < nchunks; ++c) {   // chunk-major, then index: submission order
      const auto& ch = chunks[c];
      const detail::ChunkBins& b = chunk_bins_[c];
      for (std::uint32_t k = b.offsets[ti]; k < b.offsets[ti + 1]; ++k) {
        const std::uint32_t i = b.entries[k];
        if (kind == PrimitiveKind::Triangle) detail::raster_triangle_in_tile(ch.triangles[i], tile, stage, options_.hierarchical_reject,
                                                                            options_.trivial_accept);
        else if (kind == PrimitiveKind::Line) detail::raster_line_in_tile(ch.lines[i], tile, stage);
        else detail::raster_point_in_tile(ch.points[i], tile, st.raster.point_size, stage);
      }
    }
  };
  if (affinity) pool_->parallel_for(std::span<const std::size_t>(cuts), raster_task);
  else pool_->parallel_for(ntasks, raster_task);
  prof_t = prof::lap(prof::kRaster, prof_t);
  rtasks.finish(prof::kRaster);
  for (const auto& w : wstats) stats += w;
  if (watching)
    for (auto& w : watched) rec->fragments.insert(rec->fragments.end(), w.begin(), w.end());
  return stats;
}

}  // namespace penumbra
