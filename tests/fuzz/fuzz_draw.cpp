// libFuzzer target: a few draws on a small framebuffer (17x13: RGBA8 + RGBA32F + R32F colour,
// D32F depth, 8-bit stencil) whose topology, vertices, indices, draw state, shader and pipeline
// switches are decoded from the fuzzer's bytes. Invariants (each violation is __builtin_trap(),
// which libFuzzer reports as a crash):
//   - no NaN or Inf in the depth buffer or the float colour targets (design contract 3);
//   - the same bytes and fragment statistics at 1 and 3 threads (contract 1), and the same
//     bytes with every skip switched as the input says as with the defaults (contract 4);
//   - statistics that add up: every fragment is passed, stencil-failed, depth-failed, discarded
//     or dropped for a non-finite depth (counted in values_sanitized), shaded <= fragments;
//   - a draw refused with PipelineError exactly when an index (other than the restart index)
//     or a vertex range is out of range, or the viewport has one zero side (pipeline/clip.h),
//     refused the same way by every pipeline; never a crash.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <fuzzer/FuzzedDataProvider.h>

#include "pipeline/draw.h"

using namespace penumbra;

namespace {

constexpr int kW = 17, kH = 13;

struct In {
  glm::vec4 pos;
  glm::vec4 color;
};
struct V {
  glm::vec4 position;
  glm::vec4 color;
};
struct PassVS {
  V operator()(const In& i) const { return {i.pos, i.color}; }
};

// Three colour outputs, one of them overflowing and one a quotient (NaN and Inf reach the
// stores and must be sanitized); discards where alpha < -0.5.
struct ColorFS {
  std::optional<FragmentOutput> operator()(const V& v, const FragCoord& f) const {
    if (v.color.a < -0.5f) return std::nullopt;
    FragmentOutput o;
    o.color[0] = v.color;
    o.color[1] = v.color * 1e30f + glm::vec4(f.coord.z);
    o.color[2] = glm::vec4(v.color.x / v.color.y);
    return o;
  }
};
// Derivatives: the quad form of the fragment stage.
struct QuadFS {
  glm::vec4 operator()(const V& v, const FragCoord&, const Quad<V>& q) const {
    return v.color + q.dfdx().color * 4.0f - q.dfdy().color;
  }
};
// gl_FragDepth from a varying: NaN, Inf and values outside [0, 1] included.
struct DepthWriteFS {
  static constexpr bool writes_depth = true;
  FragmentOutput operator()(const V& v, const FragCoord&) const {
    FragmentOutput o;
    o.color[0] = v.color;
    o.depth = v.color.z;
    return o;
  }
};
// No colour output: the depth / stencil-only path (fast_no_shader, hierarchical depth).
struct NoColorFS {
  void operator()(const V&, const FragCoord&) const {}
};
// A lane shader (one 2x2 quad per call at Simd::Sse2).
struct LaneFS {
  template <int N>
  std::array<lanes::Vec4<N>, 2> shade(const FragmentLanes<V, N>& f) const {
    const lanes::Vec4<N> c = f.in(&V::color);
    const lanes::Float<N> k(3.0f);
    return {c, lanes::Vec4<N>(c.x * k, c.y * k, c.z / c.w, c.w - c.x)};
  }
};
// Adjacency through a geometry shader: the triangle (0, 2, 4) of each primitive, then a
// second one that swaps the winding.
struct AdjacencyGS {
  static constexpr Topology input = Topology::TrianglesAdjacency;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 6;
  void operator()(std::span<const V, 6> in, Emitter<V>& out) const {
    out.emit(in[0]);
    out.emit(in[2]);
    out.emit(in[4]);
    out.end_primitive();
    out.emit(in[1]);
    out.emit(in[5]);
    out.emit(in[3]);
  }
};
constexpr int kShaders = 6;

float pick_float(FuzzedDataProvider& d) {
  static constexpr float kInf = std::numeric_limits<float>::infinity();
  static const float table[] = {0.0f, 1.0f, -1.0f, 0.5f, -0.5f, 0.25f, 2.0f, -2.0f, 0.999f, 1e30f, -1e30f,
                                kInf, -kInf, std::numeric_limits<float>::quiet_NaN(), 1e-30f, -1e-30f,
                                std::numeric_limits<float>::max(), std::numeric_limits<float>::denorm_min(),
                                -0.0f, 3.0f, 1e-7f, 0.75f};
  constexpr std::uint8_t n = sizeof(table) / sizeof(table[0]);
  const std::uint8_t k = d.ConsumeIntegral<std::uint8_t>();
  if (k < n) return table[k];
  if (k < 200) return static_cast<float>(k - 150) / 16.0f;   // small values on the grid
  std::uint32_t bits = d.ConsumeIntegral<std::uint32_t>();
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

template <class E>
E pick_enum(FuzzedDataProvider& d, int count) {
  return static_cast<E>(d.ConsumeIntegralInRange<int>(0, count - 1));
}

StencilFaceState pick_stencil_face(FuzzedDataProvider& d) {
  StencilFaceState s;
  s.func = pick_enum<CompareFunc>(d, 8);
  s.ref = d.ConsumeIntegral<std::uint8_t>();
  s.read_mask = d.ConsumeBool() ? 0xFF : d.ConsumeIntegral<std::uint8_t>();
  s.write_mask = d.ConsumeBool() ? 0xFF : d.ConsumeIntegral<std::uint8_t>();
  s.sfail = pick_enum<StencilOp>(d, 8);
  s.dpfail = pick_enum<StencilOp>(d, 8);
  s.dppass = pick_enum<StencilOp>(d, 8);
  return s;
}

DrawState pick_state(FuzzedDataProvider& d) {
  DrawState st;
  st.depth.test = d.ConsumeBool();
  st.depth.write = d.ConsumeBool();
  st.depth.func = pick_enum<CompareFunc>(d, 8);
  st.stencil.test = d.ConsumeBool();
  st.stencil.front = pick_stencil_face(d);
  st.stencil.back = d.ConsumeBool() ? st.stencil.front : pick_stencil_face(d);
  for (int t = 0; t < 3; ++t) {
    BlendState& b = st.blend[t];
    b.enable = d.ConsumeBool();
    if (!b.enable) continue;
    b.equation_rgb = pick_enum<BlendEquation>(d, 5);
    b.equation_alpha = pick_enum<BlendEquation>(d, 5);
    b.src_rgb = pick_enum<BlendFactor>(d, 14);
    b.dst_rgb = pick_enum<BlendFactor>(d, 14);
    b.src_alpha = pick_enum<BlendFactor>(d, 14);
    b.dst_alpha = pick_enum<BlendFactor>(d, 14);
  }
  if (d.ConsumeBool()) st.blend_constant = {pick_float(d), pick_float(d), pick_float(d), pick_float(d)};
  for (int t = 0; t < 3; ++t)
    if (d.ConsumeBool()) st.color_mask[t].bits = d.ConsumeIntegral<std::uint8_t>() & 0xF;
  st.raster.cull = pick_enum<CullMode>(d, 4);
  st.raster.front_face = pick_enum<FrontFace>(d, 2);
  st.raster.polygon_offset = d.ConsumeBool();
  if (st.raster.polygon_offset) {
    st.raster.offset_factor = pick_float(d);
    st.raster.offset_units = pick_float(d);
  }
  st.raster.depth_clamp = d.ConsumeBool();
  st.viewport.clip_depth = d.ConsumeBool() ? ClipDepth::ZeroToOne : ClipDepth::NegativeOneToOne;
  st.raster.scissor_test = d.ConsumeBool();
  if (st.raster.scissor_test)
    st.raster.scissor = {d.ConsumeIntegralInRange(-20, 30), d.ConsumeIntegralInRange(-20, 30),
                         d.ConsumeIntegralInRange(-5, 40), d.ConsumeIntegralInRange(-5, 40)};
  if (d.ConsumeBool()) {
    st.viewport.x = d.ConsumeIntegralInRange(-40, 40);
    st.viewport.y = d.ConsumeIntegralInRange(-40, 40);
    st.viewport.width = d.ConsumeIntegralInRange(0, 64);
    st.viewport.height = d.ConsumeIntegralInRange(0, 64);
  }
  if (d.ConsumeBool()) {
    static const float ranges[] = {0.0f, 1.0f, 0.5f, 0.25f, 0.75f, -0.5f, 1.5f};
    st.viewport.near = ranges[d.ConsumeIntegralInRange(0, 6)];
    st.viewport.far = ranges[d.ConsumeIntegralInRange(0, 6)];
  }
  // Sizes around 1, wide ones, and the hostile ones the rasterizer clamps (pipeline/raster.h,
  // clamp_point_size): Inf, NaN, huge, negative.
  static const float hostile[] = {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                                  std::numeric_limits<float>::quiet_NaN(), 1e30f, 4096.0f, -1e30f};
  switch (d.ConsumeIntegralInRange(0, 2)) {
    case 0: st.raster.point_size = 1.0f; break;
    case 1: st.raster.point_size = static_cast<float>(d.ConsumeIntegralInRange(-4, 64)) * 0.5f; break;
    default: st.raster.point_size = hostile[d.ConsumeIntegralInRange(0, 5)]; break;
  }
  return st;
}

struct Command {
  DrawState state;
  int shader = 0;
  MeshView<In> mesh;
  bool expect_error = false;
};

// One frame: clear, then the commands in order. Returns the framebuffer and the stats.
struct Result {
  std::vector<std::uint8_t> bytes;
  std::vector<DrawStats> stats;
  std::vector<std::string> errors;
};

void append(std::vector<std::uint8_t>& out, const void* p, std::size_t n) {
  const auto* b = static_cast<const std::uint8_t*>(p);
  out.insert(out.end(), b, b + n);
}

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_draw: invariant violated: %s\n", what);
  __builtin_trap();
}

template <class FS>
DrawStats draw_with(Pipeline& p, Framebuffer& fb, const Command& c, const FS& fs) {
  return p.draw(fb, c.state, c.mesh, PassVS{}, fs);
}

Result run(Pipeline& p, const std::vector<Command>& cmds, glm::vec4 clear_color, float clear_depth, std::uint8_t clear_stencil) {
  FramebufferDesc desc{kW, kH};
  desc.color = {ColorFormat::RGBA8, ColorFormat::RGBA32F, ColorFormat::R32F, std::nullopt};
  Framebuffer fb(desc);
  for (int t = 0; t < 3; ++t) p.clear_color(fb, t, clear_color);
  p.clear_depth(fb, clear_depth);
  p.clear_stencil(fb, clear_stencil);
  Result r;
  for (const Command& c : cmds) {
    DrawStats s;
    try {
      switch (c.shader) {
        case 0: s = draw_with(p, fb, c, ColorFS{}); break;
        case 1: s = draw_with(p, fb, c, QuadFS{}); break;
        case 2: s = draw_with(p, fb, c, DepthWriteFS{}); break;
        case 3: s = draw_with(p, fb, c, NoColorFS{}); break;
        case 4: s = draw_with(p, fb, c, LaneFS{}); break;
        default: s = p.draw(fb, c.state, c.mesh, PassVS{}, AdjacencyGS{}, ColorFS{}); break;
      }
      if (c.expect_error) fail("an out-of-range index was drawn without a PipelineError");
      r.errors.emplace_back();
    } catch (const PipelineError& e) {
      if (!c.expect_error) {
        std::fprintf(stderr, "fuzz_draw: unexpected PipelineError: %s\n", e.what());
        fail("PipelineError on a valid draw");
      }
      r.errors.emplace_back(e.what());
    }
    // Every fragment has exactly one fate; a depth that could not be made finite is dropped
    // and counted in values_sanitized, as are sanitized colour stores (at most 3 per fragment).
    const std::uint64_t fates = s.fragments_passed + s.stencil_failed + s.depth_failed + s.discarded;
    if (fates > s.fragments) fail("passed + stencil_failed + depth_failed + discarded > fragments");
    if (s.fragments - fates > s.values_sanitized) fail("fragments without a fate exceed values_sanitized");
    if (s.values_sanitized > 4 * s.fragments) fail("values_sanitized > 4 x fragments");
    if (s.fragments_shaded > s.fragments) fail("fragments_shaded > fragments");
    r.stats.push_back(s);
  }
  for (float z : fb.depth_data())
    if (!std::isfinite(z)) fail("non-finite depth in the depth buffer");
  for (int t = 1; t < 3; ++t)
    for (float f : fb.color(t).floats())
      if (!std::isfinite(f)) fail("non-finite value in a float colour target");
  for (int t = 0; t < 3; ++t) {
    append(r.bytes, fb.color(t).rgba8().data(), fb.color(t).rgba8().size());
    append(r.bytes, fb.color(t).floats().data(), fb.color(t).floats().size() * sizeof(float));
  }
  append(r.bytes, fb.depth_data().data(), fb.depth_data().size() * sizeof(float));
  append(r.bytes, fb.stencil_data().data(), fb.stencil_data().size());
  return r;
}

bool same_fragment_stats(const DrawStats& a, const DrawStats& b) {
  return a.vertices_shaded == b.vertices_shaded && a.primitives_assembled == b.primitives_assembled &&
         a.fragments == b.fragments && a.fragments_passed == b.fragments_passed &&
         a.stencil_failed == b.stencil_failed && a.depth_failed == b.depth_failed && a.discarded == b.discarded &&
         a.values_sanitized == b.values_sanitized && a.primitives_rasterized == b.primitives_rasterized;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider d(data, size);
  static Pipeline one({.threads = 1});
  static Pipeline three({.threads = 3});
  static Pipeline switched({.threads = 1});

  // Vertices shared by every command.
  std::vector<In> verts(d.ConsumeIntegralInRange<std::size_t>(0, 24));
  for (In& v : verts) {
    v.pos = {pick_float(d), pick_float(d), pick_float(d), d.ConsumeBool() ? 1.0f : pick_float(d)};
    v.color = {pick_float(d), pick_float(d), pick_float(d), pick_float(d)};
  }
  const glm::vec4 clear_color{pick_float(d), pick_float(d), pick_float(d), pick_float(d)};
  static const float depths[] = {1.0f, 0.0f, 0.5f, 0.999f};
  const float clear_depth = depths[d.ConsumeIntegralInRange(0, 3)];
  const std::uint8_t clear_stencil = d.ConsumeIntegral<std::uint8_t>();

  const int ncmd = d.ConsumeIntegralInRange(1, 3);
  std::vector<Command> cmds(static_cast<std::size_t>(ncmd));
  std::vector<std::vector<std::uint32_t>> index_store(cmds.size());
  for (std::size_t k = 0; k < cmds.size(); ++k) {
    Command& c = cmds[k];
    c.shader = d.ConsumeIntegralInRange(0, kShaders - 1);
    c.mesh.vertices = verts;
    c.mesh.topology = c.shader == kShaders - 1
                          ? (d.ConsumeBool() ? Topology::TrianglesAdjacency : Topology::TriangleStripAdjacency)
                          : pick_enum<Topology>(d, 11);
    c.state = pick_state(d);
    // A zero-sized viewport means the whole framebuffer; one zero side is refused (clip.h).
    if ((c.state.viewport.width == 0) != (c.state.viewport.height == 0)) c.expect_error = true;
    if (d.ConsumeBool()) {
      std::vector<std::uint32_t>& idx = index_store[k];
      idx.resize(d.ConsumeIntegralInRange<std::size_t>(1, 48));
      if (d.ConsumeBool()) c.mesh.restart_index = d.ConsumeBool() ? 0xFFFFFFFFu : d.ConsumeIntegralInRange<std::uint32_t>(0, 30);
      for (std::uint32_t& i : idx) {
        const std::uint8_t b = d.ConsumeIntegral<std::uint8_t>();
        i = b < 240 ? b % (static_cast<std::uint32_t>(verts.size()) + 1) : b < 250 ? 0xFFFFFFFFu : 0x80000000u + b;
        if ((!c.mesh.restart_index || i != *c.mesh.restart_index) && i >= verts.size()) c.expect_error = true;
      }
      c.mesh.indices = idx;
    } else {
      c.mesh.first = d.ConsumeIntegralInRange<std::uint32_t>(0, 4);
      c.mesh.count = d.ConsumeIntegralInRange<std::uint32_t>(0, 30);
      const std::uint64_t count = c.mesh.count ? c.mesh.count : (verts.size() > c.mesh.first ? verts.size() - c.mesh.first : 0);
      if (c.mesh.first + count > verts.size()) c.expect_error = true;
    }
  }
  PipelineOptions o;
  o.threads = 1;
  o.simd = d.ConsumeBool() ? Simd::Sse2 : Simd::Scalar;
  o.early_tests = d.ConsumeBool();
  o.skip_empty_tiles = d.ConsumeBool();
  o.skip_null_draws = d.ConsumeBool();
  o.hierarchical_reject = d.ConsumeBool();
  o.trivial_accept = d.ConsumeBool();
  o.fast_no_shader = d.ConsumeBool();
  o.hierarchical_depth = d.ConsumeBool();
  switched.set_options(o);
  // FUZZ_DRAW_VERBOSE: print the decoded input (to turn a finding into a regression test).
  if (std::getenv("FUZZ_DRAW_VERBOSE")) {
    for (std::size_t i = 0; i < verts.size(); ++i)
      std::fprintf(stderr, "vertex %zu: pos (%a, %a, %a, %a) color (%g, %g, %g, %g)\n", i, verts[i].pos.x, verts[i].pos.y,
                   verts[i].pos.z, verts[i].pos.w, verts[i].color.r, verts[i].color.g, verts[i].color.b, verts[i].color.a);
    for (const Command& c : cmds) {
      std::fprintf(stderr, "draw: shader %d topology %s, %zu indices, first %u count %u, viewport %d %d %d %d [%g, %g], clamp %d, zero-to-one %d\n",
                   c.shader, to_string(c.mesh.topology), c.mesh.indices.size(), c.mesh.first, c.mesh.count, c.state.viewport.x,
                   c.state.viewport.y, c.state.viewport.width, c.state.viewport.height, c.state.viewport.near,
                   c.state.viewport.far, c.state.raster.depth_clamp, c.state.viewport.clip_depth == ClipDepth::ZeroToOne);
      for (std::uint32_t i : c.mesh.indices) std::fprintf(stderr, " %u", i);
      std::fprintf(stderr, "\n");
    }
  }

  const Result a = run(one, cmds, clear_color, clear_depth, clear_stencil);
  const Result b = run(three, cmds, clear_color, clear_depth, clear_stencil);
  const Result c = run(switched, cmds, clear_color, clear_depth, clear_stencil);
  if (a.bytes != b.bytes) fail("1 and 3 threads draw different bytes");
  if (a.errors != b.errors || a.errors != c.errors) fail("PipelineError differs between pipelines");
  for (std::size_t k = 0; k < a.stats.size(); ++k)
    if (!same_fragment_stats(a.stats[k], b.stats[k])) fail("1 and 3 threads count different statistics");
  if (a.bytes != c.bytes) fail("the skip switches change the bytes");
  return 0;
}
