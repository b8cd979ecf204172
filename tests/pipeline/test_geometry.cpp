// The geometry stage (pipeline/geometry.h): EmitVertex / EndPrimitive, max_vertices, strip
// decomposition, input layouts and primitive ids, alone and inside Pipeline::draw.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "pipeline/draw.h"
#include "pipeline/geometry.h"

using namespace penumbra;

namespace {

struct In { glm::vec4 pos; glm::vec4 color; };
struct V { glm::vec4 position; glm::vec4 color; };
struct PassVS { V operator()(const In& i) const { return {i.pos, i.color}; } };
struct NoColorFS { void operator()(const V&, const FragCoord&) const {} };
struct ColorFS { glm::vec4 operator()(const V& v, const FragCoord&) const { return v.color; } };

constexpr int kW = 16, kH = 16;

// Window coordinates of the 16x16 viewport to NDC (exact for multiples of 1/256).
glm::vec4 at(float wx, float wy) { return {wx / 8.0f - 1.0f, wy / 8.0f - 1.0f, 0.0f, 1.0f}; }

V vtx(float id) { return V{glm::vec4(id, 0.0f, 0.0f, 1.0f), glm::vec4(0.0f)}; }

Pipeline make_pipeline(int threads = 2) {
  PipelineOptions o;
  o.threads = threads;
  return Pipeline(o);
}

DrawState counting_state() {
  DrawState st;
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::Incr;
  st.stencil.back.dppass = StencilOp::Incr;
  return st;
}

// One point to feed a geometry shader that ignores its input position.
const std::vector<In> kOnePoint = {{glm::vec4(0, 0, 0, 1), glm::vec4(1, 0, 0, 1)}};

MeshView<In> points_mesh(const std::vector<In>& v) {
  MeshView<In> m;
  m.vertices = v;
  m.topology = Topology::Points;
  return m;
}

int count_nonzero(const Framebuffer& fb) {
  int n = 0;
  for (auto s : fb.stencil_data()) n += s != 0;
  return n;
}

// Emits strips of the given lengths, vertex k at position (k, 0, 0, 1), calling
// end_primitive after each strip.
template <GeometryOutput O, int Max>
struct ScriptGS {
  static constexpr Topology input = Topology::Points;
  static constexpr GeometryOutput output = O;
  static constexpr int max_vertices = Max;
  std::vector<int> lengths;
  bool end_last = true;
  void operator()(std::span<const V, 1>, Emitter<V>& out) const {
    int k = 0;
    for (std::size_t s = 0; s < lengths.size(); ++s) {
      for (int i = 0; i < lengths[s]; ++i) out.emit(vtx(static_cast<float>(k++)));
      if (s + 1 < lengths.size() || end_last) out.end_primitive();
    }
  }
};

// Ids (position.x) of each decomposed primitive.
std::vector<std::vector<int>> prim_ids(const GeometryResult<V>& r) {
  std::vector<std::vector<int>> out;
  for (const auto& p : r.primitives) {
    std::vector<int> ids;
    for (const auto& v : p) ids.push_back(static_cast<int>(v.position.x));
    out.push_back(ids);
  }
  return out;
}

std::vector<int> strip_sizes(const GeometryResult<V>& r) {
  std::vector<int> out;
  for (const auto& s : r.strips) out.push_back(static_cast<int>(s.size()));
  return out;
}

// A screen-aligned quad from one point, as a 4-vertex strip BL, BR, TL, TR (window coords).
struct QuadGS {
  static constexpr Topology input = Topology::Points;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 4;
  float x0 = 2, y0 = 3, x1 = 10, y1 = 9;
  void operator()(std::span<const V, 1> in, Emitter<V>& out) const {
    out.emit({at(x0, y0), in[0].color});
    out.emit({at(x1, y0), in[0].color});
    out.emit({at(x0, y1), in[0].color});
    out.emit({at(x1, y1), in[0].color});
  }
};

// The same but with max_vertices = 3: the fourth emit is dropped.
struct TruncatedQuadGS : QuadGS {
  static constexpr int max_vertices = 3;
};

struct NothingGS {
  static constexpr Topology input = Topology::Triangles;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 3;
  void operator()(std::span<const V, 3>, Emitter<V>&) const {}
};

struct PassTriangleGS {
  static constexpr Topology input = Topology::Triangles;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 3;
  void operator()(std::span<const V, 3> in, Emitter<V>& out) const {
    for (const auto& v : in) out.emit(v);
  }
};

}  // namespace

// GL 4.6 §11.3.4: EmitVertex appends to the current strip, EndPrimitive closes it; the
// invocation's end closes the last one. A triangle strip of n vertices is n - 2 triangles,
// odd ones with their first two vertices swapped (GL 4.6 §10.1, triangle strips).
TEST(GeometryStage, StripsDecomposeIntoTriangles) {
  ScriptGS<GeometryOutput::TriangleStrip, 64> gs;
  gs.lengths = {3, 2, 4, 5};
  const std::array<V, 1> in = {vtx(0)};
  const auto r = run_geometry_stage(gs, std::span<const V>(in));
  EXPECT_EQ(r.vertices.size(), 14u);
  EXPECT_EQ(strip_sizes(r), (std::vector<int>{3, 2, 4, 5}));
  EXPECT_EQ(prim_ids(r), (std::vector<std::vector<int>>{
                             {0, 1, 2}, {5, 6, 7}, {7, 6, 8}, {9, 10, 11}, {11, 10, 12}, {11, 12, 13}}));
  EXPECT_EQ(r.dropped, 0);
}

// The last strip needs no explicit EndPrimitive; empty EndPrimitive calls add nothing.
TEST(GeometryStage, ImplicitEndAndEmptyEnds) {
  ScriptGS<GeometryOutput::TriangleStrip, 64> gs;
  gs.lengths = {0, 4, 0, 0, 3};
  gs.end_last = false;
  const std::array<V, 1> in = {vtx(0)};
  const auto r = run_geometry_stage(gs, std::span<const V>(in));
  EXPECT_EQ(strip_sizes(r), (std::vector<int>{4, 3}));
  EXPECT_EQ(prim_ids(r), (std::vector<std::vector<int>>{{0, 1, 2}, {2, 1, 3}, {4, 5, 6}}));
}

TEST(GeometryStage, LineStripsAndPoints) {
  ScriptGS<GeometryOutput::LineStrip, 64> lines;
  lines.lengths = {1, 3, 2};
  const std::array<V, 1> in = {vtx(0)};
  const auto l = run_geometry_stage(lines, std::span<const V>(in));
  // A one-vertex line strip is no line at all.
  EXPECT_EQ(prim_ids(l), (std::vector<std::vector<int>>{{1, 2}, {2, 3}, {4, 5}}));

  ScriptGS<GeometryOutput::Points, 64> points;
  points.lengths = {2, 1};
  const auto p = run_geometry_stage(points, std::span<const V>(in));
  EXPECT_EQ(prim_ids(p), (std::vector<std::vector<int>>{{0}, {1}, {2}}));
}

// layout(max_vertices = N): emits past N have no effect (GL 4.6 §11.3.4 leaves them
// undefined); they are counted in `dropped`, and a strip started only past the limit is
// not a strip.
TEST(GeometryStage, MaxVerticesDropsExtraEmits) {
  ScriptGS<GeometryOutput::TriangleStrip, 5> gs;
  gs.lengths = {3, 4};
  const std::array<V, 1> in = {vtx(0)};
  const auto r = run_geometry_stage(gs, std::span<const V>(in));
  EXPECT_EQ(r.vertices.size(), 5u);
  EXPECT_EQ(r.dropped, 2);
  EXPECT_EQ(strip_sizes(r), (std::vector<int>{3, 2}));
  EXPECT_EQ(prim_ids(r), (std::vector<std::vector<int>>{{0, 1, 2}}));

  gs.lengths = {6, 3};
  const auto r2 = run_geometry_stage(gs, std::span<const V>(in));
  EXPECT_EQ(r2.dropped, 4);
  EXPECT_EQ(strip_sizes(r2), (std::vector<int>{5}));
  EXPECT_EQ(prim_ids(r2), (std::vector<std::vector<int>>{{0, 1, 2}, {2, 1, 3}, {2, 3, 4}}));
  for (std::size_t k = 0; k < r2.vertices.size(); ++k) EXPECT_EQ(r2.vertices[k].position.x, static_cast<float>(k));
}

// The stage checks the input size against its declared input topology.
TEST(GeometryStage, WrongInputSizeThrows) {
  PassTriangleGS gs;
  const std::array<V, 2> two = {vtx(0), vtx(1)};
  EXPECT_THROW(run_geometry_stage(gs, std::span<const V>(two)), PipelineError);
}

// gl_PrimitiveIDIn: the optional third parameter.
namespace {
struct IdGS {
  static constexpr Topology input = Topology::Points;
  static constexpr GeometryOutput output = GeometryOutput::Points;
  static constexpr int max_vertices = 1;
  void operator()(std::span<const V, 1>, Emitter<V>& out, std::uint32_t primitive_id) const {
    out.emit(vtx(static_cast<float>(primitive_id)));
  }
};
}  // namespace

TEST(GeometryStage, PrimitiveIdReachesShader) {
  const std::array<V, 1> in = {vtx(0)};
  EXPECT_EQ(run_geometry_stage(IdGS{}, std::span<const V>(in), 7).vertices.at(0).position.x, 7.0f);
  EXPECT_EQ(run_geometry_stage(IdGS{}, std::span<const V>(in)).vertices.at(0).position.x, 0.0f);
}

// ---------------------------------------------------------------------------------------
// Inside Pipeline::draw.

// The strip's two triangles are both front-facing (the odd one is swapped back), so with
// back-face culling the quad covers each of its pixels exactly once and nothing else; with
// front-face culling it covers nothing.
TEST(GeometryDraw, StripDecompositionKeepsFacing) {
  Pipeline p = make_pipeline();
  const auto mesh = points_mesh(kOnePoint);
  for (CullMode cull : {CullMode::None, CullMode::Back, CullMode::Front}) {
    Framebuffer fb(kW, kH);
    fb.clear_stencil(0);
    DrawState st = counting_state();
    st.raster.cull = cull;
    const DrawStats s = p.draw(fb, st, mesh, PassVS{}, QuadGS{}, NoColorFS{});
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const bool inside = cull != CullMode::Front && x >= 2 && x <= 9 && y >= 3 && y <= 8;
        ASSERT_EQ(fb.stencil(x, y), inside ? 1 : 0) << "cull " << static_cast<int>(cull) << " at " << x << "," << y;
      }
    EXPECT_EQ(s.triangles_culled, cull == CullMode::Front ? 2u : 0u);
  }
}

// The fragment shader sees gl_FrontFacing true for both triangles of a CCW strip.
TEST(GeometryDraw, StripTrianglesReportFrontFacing) {
  struct FacingFS {
    glm::vec4 operator()(const V&, const FragCoord& f) const {
      return f.front_facing ? glm::vec4(0, 1, 0, 1) : glm::vec4(1, 0, 0, 1);
    }
  };
  Pipeline p = make_pipeline();
  Framebuffer fb(kW, kH);
  p.draw(fb, DrawState{}, points_mesh(kOnePoint), PassVS{}, QuadGS{}, FacingFS{});
  for (int y = 3; y <= 8; ++y)
    for (int x = 2; x <= 9; ++x) EXPECT_EQ(fb.color(0).load(x, y), glm::vec4(0, 1, 0, 1)) << x << "," << y;
}

// max_vertices inside a draw: only the first triangle (BL, BR, TL) of the 8x8 quad at (2, 2)
// survives. Its hypotenuse x + y = 12 passes through the pixel centres with i + j = 11; it is
// the triangle's right edge, so by the top-left rule those centres are not covered.
TEST(GeometryDraw, MaxVerticesTruncatesInDraw) {
  TruncatedQuadGS gs;
  gs.x0 = 2; gs.y0 = 2; gs.x1 = 10; gs.y1 = 10;
  Pipeline p = make_pipeline();
  Framebuffer fb(kW, kH);
  fb.clear_stencil(0);
  const std::vector<In> two = {kOnePoint[0], kOnePoint[0]};
  const DrawStats s = p.draw(fb, counting_state(), points_mesh(two), PassVS{}, gs, NoColorFS{});
  EXPECT_EQ(s.gs_invocations, 2u);
  EXPECT_EQ(s.gs_vertices_emitted, 6u);
  EXPECT_EQ(s.gs_vertices_dropped, 2u);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const bool inside = x >= 2 && y >= 2 && x + y <= 10;
      ASSERT_EQ(fb.stencil(x, y), inside ? 2 : 0) << x << "," << y;
    }
}

// Incomplete output primitives draw nothing: a 2-vertex triangle strip, a 1-vertex line strip.
namespace {
struct TwoVertexStripGS {
  static constexpr Topology input = Topology::Points;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 8;
  void operator()(std::span<const V, 1> in, Emitter<V>& out) const {
    out.emit({at(1, 1), in[0].color});
    out.emit({at(15, 1), in[0].color});
    out.end_primitive();
    out.emit({at(1, 15), in[0].color});
    out.emit({at(15, 15), in[0].color});
  }
};
struct OneVertexLineGS {
  static constexpr Topology input = Topology::Points;
  static constexpr GeometryOutput output = GeometryOutput::LineStrip;
  static constexpr int max_vertices = 8;
  void operator()(std::span<const V, 1> in, Emitter<V>& out) const {
    out.emit({at(1, 1), in[0].color});
    out.end_primitive();
    out.emit({at(1, 8), in[0].color});
  }
};
}  // namespace

TEST(GeometryDraw, IncompleteOutputDrawsNothing) {
  Pipeline p = make_pipeline();
  {
    Framebuffer fb(kW, kH);
    fb.clear_stencil(0);
    const DrawStats s = p.draw(fb, counting_state(), points_mesh(kOnePoint), PassVS{}, TwoVertexStripGS{}, NoColorFS{});
    EXPECT_EQ(s.gs_vertices_emitted, 4u);
    EXPECT_EQ(s.primitives_rasterized, 0u);
    EXPECT_EQ(s.fragments, 0u);
    EXPECT_EQ(count_nonzero(fb), 0);
  }
  {
    Framebuffer fb(kW, kH);
    fb.clear_stencil(0);
    const DrawStats s = p.draw(fb, counting_state(), points_mesh(kOnePoint), PassVS{}, OneVertexLineGS{}, NoColorFS{});
    EXPECT_EQ(s.gs_vertices_emitted, 2u);
    EXPECT_EQ(s.fragments, 0u);
    EXPECT_EQ(count_nonzero(fb), 0);
  }
}

// A geometry shader that emits nothing discards its input primitives.
TEST(GeometryDraw, EmptyShaderDrawsNothing) {
  Pipeline p = make_pipeline();
  Framebuffer fb(kW, kH);
  fb.clear_stencil(0);
  const std::vector<In> tri = {{at(0, 0), {}}, {at(16, 0), {}}, {at(0, 16), {}}, {at(16, 16), {}}};
  MeshView<In> mesh;
  mesh.vertices = tri;
  mesh.topology = Topology::TriangleStrip;
  const DrawStats s = p.draw(fb, counting_state(), mesh, PassVS{}, NothingGS{}, NoColorFS{});
  EXPECT_EQ(s.gs_invocations, 2u);
  EXPECT_EQ(s.gs_vertices_emitted, 0u);
  EXPECT_EQ(s.fragments, 0u);
  EXPECT_EQ(count_nonzero(fb), 0);
  // The same draw through a pass-through shader covers the whole viewport exactly once.
  const DrawStats s2 = p.draw(fb, counting_state(), mesh, PassVS{}, PassTriangleGS{}, NoColorFS{});
  EXPECT_EQ(s2.gs_vertices_emitted, 6u);
  for (auto v : fb.stencil_data()) ASSERT_EQ(v, 1);
}

// `using Output = OtherVaryings`: the stage changes the varyings type; the fragment shader
// takes the new type.
namespace {
struct W {
  glm::vec4 position;
  glm::vec2 uv;
  float tag;
  float pad;
};
struct ConvertGS {
  static constexpr Topology input = Topology::Points;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 4;
  using Output = W;
  void operator()(std::span<const V, 1> in, Emitter<W>& out) const {
    const float tag = in[0].color.g;
    out.emit({at(0, 0), {0.25f, 0.5f}, tag, 0.0f});
    out.emit({at(16, 0), {0.25f, 0.5f}, tag, 0.0f});
    out.emit({at(0, 16), {0.25f, 0.5f}, tag, 0.0f});
    out.emit({at(16, 16), {0.25f, 0.5f}, tag, 0.0f});
  }
};
struct WFS {
  glm::vec4 operator()(const W& w, const FragCoord&) const { return glm::vec4(w.uv, w.tag, 1.0f); }
};
}  // namespace

TEST(GeometryDraw, OutputTypeChangesVaryings) {
  static_assert(std::is_same_v<geometry_output_t<ConvertGS, V>, W>);
  FramebufferDesc d;
  d.width = kW;
  d.height = kH;
  d.color[0] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  Pipeline p = make_pipeline();
  const std::vector<In> pt = {{glm::vec4(0, 0, 0, 1), glm::vec4(0, 0.75f, 0, 1)}};
  DrawRecord rec;
  p.set_record(&rec);
  p.draw(fb, DrawState{}, points_mesh(pt), PassVS{}, ConvertGS{}, WFS{});
  p.set_record(nullptr);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const glm::vec4 c = fb.color(0).load(x, y);
      EXPECT_NEAR(c.r, 0.25f, 1e-6f);
      EXPECT_NEAR(c.g, 0.5f, 1e-6f);
      EXPECT_NEAR(c.b, 0.75f, 1e-6f);
    }
  // The record holds W's floats: position (4), uv (2), tag, pad.
  ASSERT_EQ(rec.post_geometry.size(), 2u);
  ASSERT_EQ(rec.post_geometry[0].vertices[0].floats.size(), 8u);
  EXPECT_EQ(rec.post_geometry[0].vertices[0].floats[6], 0.75f);
}

// Triangles with adjacency (GL 4.6 §10.1): the shader receives (v0, a01, v1, a12, v2,
// a20). The mesh is the report's layout: triangle 0, 1, 2 with neighbours 3, 4, 5 and index
// buffer (0, 3, 1, 4, 2, 5). Each adjacent vertex must lie across its edge.
namespace {
struct CaptureAdjGS {
  static constexpr Topology input = Topology::TrianglesAdjacency;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 3;
  std::vector<std::array<glm::vec4, 6>>* log;
  std::vector<std::uint32_t>* ids;
  void operator()(std::span<const V, 6> in, Emitter<V>& out, std::uint32_t primitive_id) const {
    std::array<glm::vec4, 6> p;
    for (int k = 0; k < 6; ++k) p[k] = in[k].position;
    log->push_back(p);
    ids->push_back(primitive_id);
    out.emit(in[0]);
    out.emit(in[2]);
    out.emit(in[4]);
  }
};
float cross2(glm::vec4 a, glm::vec4 b, glm::vec4 c) { return (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y); }
}  // namespace

TEST(GeometryDraw, TrianglesAdjacencyInputOrder) {
  const std::vector<In> verts = {{at(4, 4), {}},  {at(12, 4), {}},  {at(4, 12), {}},
                                 {at(8, -2), {}}, {at(13, 13), {}}, {at(-2, 8), {}}};
  const std::vector<std::uint32_t> idx = {0, 3, 1, 4, 2, 5};
  MeshView<In> mesh;
  mesh.vertices = verts;
  mesh.indices = idx;
  mesh.topology = Topology::TrianglesAdjacency;
  std::vector<std::array<glm::vec4, 6>> log;
  std::vector<std::uint32_t> ids;
  Pipeline p = make_pipeline(1);
  Framebuffer fb(kW, kH);
  fb.clear_stencil(0);
  p.draw(fb, counting_state(), mesh, PassVS{}, CaptureAdjGS{&log, &ids}, NoColorFS{});
  ASSERT_EQ(log.size(), 1u);
  const auto& in = log[0];
  EXPECT_EQ(in[0], verts[0].pos);
  EXPECT_EQ(in[1], verts[3].pos);
  EXPECT_EQ(in[2], verts[1].pos);
  EXPECT_EQ(in[3], verts[4].pos);
  EXPECT_EQ(in[4], verts[2].pos);
  EXPECT_EQ(in[5], verts[5].pos);
  // Geometric meaning: a01 across edge v0-v1 from v2, and so on.
  EXPECT_LT(cross2(in[0], in[2], in[1]) * cross2(in[0], in[2], in[4]), 0.0f);
  EXPECT_LT(cross2(in[2], in[4], in[3]) * cross2(in[2], in[4], in[0]), 0.0f);
  EXPECT_LT(cross2(in[4], in[0], in[5]) * cross2(in[4], in[0], in[2]), 0.0f);
  // Drawing (v0, v1, v2) covers the triangle's pixels: x, y >= 4 and x + y < 16 (the
  // hypotenuse x + y = 16 through centres with i + j = 15 is a right edge, not covered).
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const bool inside = x >= 4 && y >= 4 && x + y <= 14;
      ASSERT_EQ(fb.stencil(x, y), inside ? 1 : 0) << x << "," << y;
    }
}

// Triangle strip with adjacency into a geometry shader: the six vertices of each primitive
// in table 10.1's order, for 8 vertices: (1,2,3,7,5,4) and (5,1,3,6,7,8) (1-based).
TEST(GeometryDraw, TriangleStripAdjacencyInputOrder) {
  std::vector<In> verts;
  for (int k = 0; k < 8; ++k) verts.push_back({glm::vec4(static_cast<float>(k), 0, 0, 1), {}});
  MeshView<In> mesh;
  mesh.vertices = verts;
  mesh.topology = Topology::TriangleStripAdjacency;
  std::vector<std::array<glm::vec4, 6>> log;
  std::vector<std::uint32_t> ids;
  Pipeline p = make_pipeline(1);
  Framebuffer fb(kW, kH);
  p.draw(fb, DrawState{}, mesh, PassVS{}, CaptureAdjGS{&log, &ids}, NoColorFS{});
  ASSERT_EQ(log.size(), 2u);
  const int expected[2][6] = {{0, 1, 2, 6, 4, 3}, {4, 0, 2, 5, 6, 7}};
  for (int t = 0; t < 2; ++t)
    for (int k = 0; k < 6; ++k) EXPECT_EQ(log[t][k].x, static_cast<float>(expected[t][k])) << t << "," << k;
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0, 1}));
}

// gl_PrimitiveIDIn counts input primitives of the draw from 0, in order.
namespace {
struct TagByIdGS {
  static constexpr Topology input = Topology::Triangles;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 3;
  void operator()(std::span<const V, 3> in, Emitter<V>& out, std::uint32_t primitive_id) const {
    for (const auto& v : in) out.emit({v.position, glm::vec4(static_cast<float>(primitive_id), 0, 0, 1)});
  }
};
}  // namespace

TEST(GeometryDraw, PrimitiveIdInDraw) {
  FramebufferDesc d;
  d.width = kW;
  d.height = kH;
  d.color[0] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  fb.clear_color(0, glm::vec4(-1.0f));
  // Three separate triangles in the left, middle and right thirds.
  const std::vector<In> verts = {{at(0, 2), {}},  {at(5, 2), {}},  {at(0, 14), {}},
                                 {at(5, 2), {}},  {at(10, 2), {}}, {at(5, 14), {}},
                                 {at(10, 2), {}}, {at(16, 2), {}}, {at(10, 14), {}}};
  MeshView<In> mesh;
  mesh.vertices = verts;
  Pipeline p = make_pipeline();
  p.draw(fb, DrawState{}, mesh, PassVS{}, TagByIdGS{}, ColorFS{});
  EXPECT_NEAR(fb.color(0).load(1, 3).r, 0.0f, 1e-6f);
  EXPECT_NEAR(fb.color(0).load(6, 3).r, 1.0f, 1e-6f);
  EXPECT_NEAR(fb.color(0).load(11, 3).r, 2.0f, 2e-6f);
  EXPECT_EQ(fb.color(0).load(8, 14).r, -1.0f);
}

// GL 4.6 table 11.1: a geometry shader's input type must match the draw's topology.
namespace {
struct LinesGS {
  static constexpr Topology input = Topology::Lines;
  static constexpr GeometryOutput output = GeometryOutput::LineStrip;
  static constexpr int max_vertices = 2;
  void operator()(std::span<const V, 2> in, Emitter<V>& out) const { out.emit(in[0]); out.emit(in[1]); }
};
struct LinesAdjGS {
  static constexpr Topology input = Topology::LinesAdjacency;
  static constexpr GeometryOutput output = GeometryOutput::LineStrip;
  static constexpr int max_vertices = 2;
  void operator()(std::span<const V, 4> in, Emitter<V>& out) const { out.emit(in[1]); out.emit(in[2]); }
};
struct PointsGS {
  static constexpr Topology input = Topology::Points;
  static constexpr GeometryOutput output = GeometryOutput::Points;
  static constexpr int max_vertices = 1;
  void operator()(std::span<const V, 1> in, Emitter<V>& out) const { out.emit(in[0]); }
};
struct AdjGS {
  static constexpr Topology input = Topology::TrianglesAdjacency;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 3;
  void operator()(std::span<const V, 6> in, Emitter<V>& out) const { out.emit(in[0]); out.emit(in[2]); out.emit(in[4]); }
};
}  // namespace

TEST(GeometryDraw, InputTypeMismatchThrows) {
  Pipeline p = make_pipeline();
  Framebuffer fb(kW, kH);
  std::vector<In> verts;
  for (int k = 0; k < 12; ++k) verts.push_back({glm::vec4(0.01f * static_cast<float>(k), 0, 0, 1), {}});
  MeshView<In> mesh;
  mesh.vertices = verts;
  auto with = [&](Topology t) { MeshView<In> m = mesh; m.topology = t; return m; };
  EXPECT_THROW(p.draw(fb, DrawState{}, with(Topology::Lines), PassVS{}, PassTriangleGS{}, NoColorFS{}), PipelineError);
  EXPECT_THROW(p.draw(fb, DrawState{}, with(Topology::TrianglesAdjacency), PassVS{}, PassTriangleGS{}, NoColorFS{}), PipelineError);
  EXPECT_THROW(p.draw(fb, DrawState{}, with(Topology::Triangles), PassVS{}, AdjGS{}, NoColorFS{}), PipelineError);
  EXPECT_THROW(p.draw(fb, DrawState{}, with(Topology::LineStrip), PassVS{}, PointsGS{}, NoColorFS{}), PipelineError);
  EXPECT_THROW(p.draw(fb, DrawState{}, with(Topology::Points), PassVS{}, LinesGS{}, NoColorFS{}), PipelineError);
  EXPECT_THROW(p.draw(fb, DrawState{}, with(Topology::Lines), PassVS{}, LinesAdjGS{}, NoColorFS{}), PipelineError);
  EXPECT_THROW(p.draw(fb, DrawState{}, with(Topology::LinesAdjacency), PassVS{}, LinesGS{}, NoColorFS{}), PipelineError);
  // The message names the draw topology.
  try {
    p.draw(fb, DrawState{}, with(Topology::LineLoop), PassVS{}, PassTriangleGS{}, NoColorFS{});
    FAIL() << "expected PipelineError";
  } catch (const PipelineError& e) {
    EXPECT_NE(std::string(e.what()).find(to_string(Topology::LineLoop)), std::string::npos) << e.what();
  }
  // Accepted combinations.
  EXPECT_NO_THROW(p.draw(fb, DrawState{}, with(Topology::LineLoop), PassVS{}, LinesGS{}, NoColorFS{}));
  EXPECT_NO_THROW(p.draw(fb, DrawState{}, with(Topology::LineStrip), PassVS{}, LinesGS{}, NoColorFS{}));
  EXPECT_NO_THROW(p.draw(fb, DrawState{}, with(Topology::LineStripAdjacency), PassVS{}, LinesAdjGS{}, NoColorFS{}));
  EXPECT_NO_THROW(p.draw(fb, DrawState{}, with(Topology::TriangleFan), PassVS{}, PassTriangleGS{}, NoColorFS{}));
  EXPECT_NO_THROW(p.draw(fb, DrawState{}, with(Topology::TriangleStripAdjacency), PassVS{}, AdjGS{}, NoColorFS{}));
}

// A Lines geometry shader on a line loop sees the closing segment (last, first) too.
namespace {
struct CaptureLinesGS {
  static constexpr Topology input = Topology::Lines;
  static constexpr GeometryOutput output = GeometryOutput::LineStrip;
  static constexpr int max_vertices = 2;
  std::vector<std::pair<float, float>>* log;
  void operator()(std::span<const V, 2> in, Emitter<V>&) const { log->push_back({in[0].position.x, in[1].position.x}); }
};
}  // namespace

TEST(GeometryDraw, LineLoopFeedsClosingSegment) {
  std::vector<In> verts;
  for (int k = 0; k < 4; ++k) verts.push_back({glm::vec4(static_cast<float>(k), 0, 0, 1), {}});
  MeshView<In> mesh;
  mesh.vertices = verts;
  mesh.topology = Topology::LineLoop;
  std::vector<std::pair<float, float>> log;
  Pipeline p = make_pipeline(1);
  Framebuffer fb(kW, kH);
  p.draw(fb, DrawState{}, mesh, PassVS{}, CaptureLinesGS{&log}, NoColorFS{});
  EXPECT_EQ(log, (std::vector<std::pair<float, float>>{{0.f, 1.f}, {1.f, 2.f}, {2.f, 3.f}, {3.f, 0.f}}));
}

// GS point output, rasterized by the documented rule (raster.h, GL 4.6 §14.4): a pixel is
// covered when its centre lies in [x - s/2, x + s/2) x [y - s/2, y + s/2).
namespace {
struct ScatterPointsGS {
  static constexpr Topology input = Topology::Points;
  static constexpr GeometryOutput output = GeometryOutput::Points;
  static constexpr int max_vertices = 8;
  void operator()(std::span<const V, 1> in, Emitter<V>& out) const {
    out.emit({at(2.5f, 3.5f), in[0].color});   // on a centre: that pixel
    out.emit({at(7.5f, 1.5f), in[0].color});
    out.emit({at(12.0f, 12.0f), in[0].color}); // on a corner: [11.5, 12.5) holds centre 11.5
    out.end_primitive();
    out.emit({at(5.25f, 13.75f), in[0].color}); // [4.75, 5.75) x [13.25, 14.25): pixel (5, 13)
  }
};
struct BigPointsGS {
  static constexpr Topology input = Topology::Points;
  static constexpr GeometryOutput output = GeometryOutput::Points;
  static constexpr int max_vertices = 1;
  glm::vec4 where;
  void operator()(std::span<const V, 1> in, Emitter<V>& out) const { out.emit({where, in[0].color}); }
};
}  // namespace

TEST(GeometryDraw, PointOutputRasterizes) {
  Pipeline p = make_pipeline();
  Framebuffer fb(kW, kH);
  fb.clear_stencil(0);
  const DrawStats s = p.draw(fb, counting_state(), points_mesh(kOnePoint), PassVS{}, ScatterPointsGS{}, NoColorFS{});
  EXPECT_EQ(s.fragments, 4u);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const bool hit = (x == 2 && y == 3) || (x == 7 && y == 1) || (x == 11 && y == 11) || (x == 5 && y == 13);
      ASSERT_EQ(fb.stencil(x, y), hit ? 1 : 0) << x << "," << y;
    }
  // Size 3 centred on (5.5, 5.5): centres 4.5, 5.5, 6.5 in each direction, 9 pixels; size 2
  // centred on the corner (12, 4): [11, 13) x [3, 5), 4 pixels.
  Framebuffer fb2(kW, kH);
  fb2.clear_stencil(0);
  DrawState st = counting_state();
  st.raster.point_size = 3.0f;
  p.draw(fb2, st, points_mesh(kOnePoint), PassVS{}, BigPointsGS{at(5.5f, 5.5f)}, NoColorFS{});
  st.raster.point_size = 2.0f;
  p.draw(fb2, st, points_mesh(kOnePoint), PassVS{}, BigPointsGS{at(12.0f, 4.0f)}, NoColorFS{});
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const bool a = x >= 4 && x <= 6 && y >= 4 && y <= 6;
      const bool b = x >= 11 && x <= 12 && y >= 3 && y <= 4;
      ASSERT_EQ(fb2.stencil(x, y), (a || b) ? 1 : 0) << x << "," << y;
    }
}

// GS line-strip output, rasterized by raster.h's rule: an x-major segment covers each
// column whose centre is in [start, end), in the row holding the segment's y there; the end
// pixel is excluded so a strip touches its joint once.
namespace {
struct PolylineGS {
  static constexpr Topology input = Topology::Points;
  static constexpr GeometryOutput output = GeometryOutput::LineStrip;
  static constexpr int max_vertices = 8;
  void operator()(std::span<const V, 1> in, Emitter<V>& out) const {
    // Strip 1: (2, 5.25) -> (10, 5.25) -> (10, 12).
    out.emit({at(2.0f, 5.25f), in[0].color});
    out.emit({at(10.0f, 5.25f), in[0].color});
    out.emit({at(10.0f, 12.0f), in[0].color});
    out.end_primitive();
    // Strip 2: (1, 1) -> (9, 5), slope 1/2, never through a row boundary at a centre.
    out.emit({at(1.0f, 1.0f), in[0].color});
    out.emit({at(9.0f, 5.0f), in[0].color});
  }
};
}  // namespace

TEST(GeometryDraw, LineStripOutputRasterizes) {
  Pipeline p = make_pipeline();
  Framebuffer fb(kW, kH);
  fb.clear_stencil(0);
  const DrawStats s = p.draw(fb, counting_state(), points_mesh(kOnePoint), PassVS{}, PolylineGS{}, NoColorFS{});
  std::vector<std::pair<int, int>> expected;
  for (int x = 2; x <= 9; ++x) expected.push_back({x, 5});    // centres 2.5 .. 9.5 < 10
  for (int y = 5; y <= 11; ++y) expected.push_back({10, y});  // column floor(10.0), centres 5.5 .. 11.5 < 12
  // y = 1 + (x - 1) / 2 at centres 1.5 .. 8.5: 1.25, 1.75, 2.25, 2.75, 3.25, 3.75, 4.25, 4.75.
  const int diag_rows[8] = {1, 1, 2, 2, 3, 3, 4, 4};
  for (int x = 1; x <= 8; ++x) expected.push_back({x, diag_rows[x - 1]});
  EXPECT_EQ(s.fragments, expected.size());
  Framebuffer ref(kW, kH);
  ref.clear_stencil(0);
  for (auto [x, y] : expected) ++ref.stencil(x, y);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) ASSERT_EQ(fb.stencil(x, y), ref.stencil(x, y)) << x << "," << y;
}

// Statistics: one invocation per input primitive, vertices emitted summed over them.
TEST(GeometryDraw, StatsCountInvocationsAndVertices) {
  Pipeline p = make_pipeline();
  Framebuffer fb(kW, kH);
  const std::vector<In> pts(5, kOnePoint[0]);
  const DrawStats s = p.draw(fb, DrawState{}, points_mesh(pts), PassVS{}, QuadGS{}, ColorFS{});
  EXPECT_EQ(s.primitives_assembled, 5u);
  EXPECT_EQ(s.gs_invocations, 5u);
  EXPECT_EQ(s.gs_vertices_emitted, 20u);
  EXPECT_EQ(s.gs_vertices_dropped, 0u);
  EXPECT_EQ(s.primitives_rasterized, 10u);
  EXPECT_EQ(s.fragments, 5u * 48u);
  // Without a geometry shader nothing is counted for it.
  const DrawStats s0 = p.draw(fb, DrawState{}, points_mesh(pts), PassVS{}, ColorFS{});
  EXPECT_EQ(s0.gs_invocations, 0u);
  EXPECT_EQ(s0.gs_vertices_emitted, 0u);
}

// DrawRecord::post_geometry holds exactly what the shader emitted, decomposed into
// primitives, tagged with the input primitive's id.
namespace {
// Corner k of the 4x4 quad of input primitive `id`: bit 0 = right, bit 1 = top.
glm::vec4 corner(std::uint32_t id, int k) {
  const float o = 6.0f * static_cast<float>(id);
  return at(1.0f + o + ((k & 1) != 0 ? 4.0f : 0.0f), 1.0f + ((k & 2) != 0 ? 4.0f : 0.0f));
}
struct TwoQuadsGS {
  static constexpr Topology input = Topology::Points;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 4;
  void operator()(std::span<const V, 1> in, Emitter<V>& out, std::uint32_t id) const {
    for (int k = 0; k < 4; ++k)
      out.emit({corner(id, k), glm::vec4(in[0].color.r, static_cast<float>(id), static_cast<float>(k), 1.0f)});
    out.emit({at(15, 15), {}});  // past max_vertices: not recorded
  }
};
}  // namespace

TEST(GeometryDraw, RecordHoldsEmittedPrimitives) {
  Pipeline p = make_pipeline();
  Framebuffer fb(kW, kH);
  const std::vector<In> pts = {{glm::vec4(0, 0, 0, 1), glm::vec4(0.5f, 0, 0, 1)},
                               {glm::vec4(0, 0, 0, 1), glm::vec4(0.25f, 0, 0, 1)}};
  DrawRecord rec;
  p.set_record(&rec);
  const DrawStats s = p.draw(fb, DrawState{}, points_mesh(pts), PassVS{}, TwoQuadsGS{}, ColorFS{});
  p.set_record(nullptr);
  EXPECT_EQ(s.gs_vertices_dropped, 2u);
  ASSERT_EQ(rec.post_geometry.size(), 4u);
  // Strip (0, 1, 2, 3) -> (0, 1, 2), (2, 1, 3), for each input point.
  const int order[2][3] = {{0, 1, 2}, {2, 1, 3}};
  for (int i = 0; i < 4; ++i) {
    const auto& r = rec.post_geometry[i];
    const int id = i / 2;
    EXPECT_EQ(r.kind, PrimitiveKind::Triangle);
    EXPECT_EQ(r.primitive_id, static_cast<std::uint32_t>(id));
    ASSERT_EQ(r.vertices.size(), 3u);
    for (int j = 0; j < 3; ++j) {
      const int k = order[i % 2][j];
      EXPECT_EQ(r.vertices[j].position, corner(static_cast<std::uint32_t>(id), k)) << i << "," << j;
      ASSERT_EQ(r.vertices[j].floats.size(), 8u);
      EXPECT_EQ(r.vertices[j].floats[4], id == 0 ? 0.5f : 0.25f);
      EXPECT_EQ(r.vertices[j].floats[5], static_cast<float>(id));
      EXPECT_EQ(r.vertices[j].floats[6], static_cast<float>(k));
    }
  }
  // Line and point output are recorded as lines and points.
  p.set_record(&rec);
  p.draw(fb, DrawState{}, points_mesh(kOnePoint), PassVS{}, PolylineGS{}, ColorFS{});
  ASSERT_EQ(rec.post_geometry.size(), 3u);
  for (const auto& r : rec.post_geometry) {
    EXPECT_EQ(r.kind, PrimitiveKind::Line);
    EXPECT_EQ(r.vertices.size(), 2u);
  }
  EXPECT_EQ(rec.post_geometry[1].vertices[0].position, at(10.0f, 5.25f));
  EXPECT_EQ(rec.post_geometry[1].vertices[1].position, at(10.0f, 12.0f));
  p.draw(fb, DrawState{}, points_mesh(kOnePoint), PassVS{}, ScatterPointsGS{}, ColorFS{});
  p.set_record(nullptr);
  ASSERT_EQ(rec.post_geometry.size(), 4u);
  for (const auto& r : rec.post_geometry) EXPECT_EQ(r.kind, PrimitiveKind::Point);
  EXPECT_EQ(rec.post_geometry[2].vertices[0].position, at(12.0f, 12.0f));
}

// Amplified output lands in emission order within a pixel, across strips and invocations.
namespace {
// Two full-viewport layers per input point: the whole viewport in the point's colour, then
// the central half (NDC +-0.5) in half that colour.
struct LayersGS {
  static constexpr Topology input = Topology::Points;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 8;
  void operator()(std::span<const V, 1> in, Emitter<V>& out) const {
    const glm::vec4 c1 = in[0].color, c2 = in[0].color * 0.5f + glm::vec4(0, 0, 0, 0.5f);
    for (float r : {1.0f, 0.5f}) {
      const glm::vec4 c = r == 1.0f ? c1 : c2;
      out.emit({{-r, -r, 0, 1}, c});
      out.emit({{r, -r, 0, 1}, c});
      out.emit({{-r, r, 0, 1}, c});
      out.emit({{r, r, 0, 1}, c});
      out.end_primitive();
    }
  }
};
bool near4(glm::vec4 a, glm::vec4 b) {
  for (int k = 0; k < 4; ++k)
    if (!(std::abs(a[k] - b[k]) <= 1e-6f)) return false;
  return true;
}
}  // namespace

TEST(GeometryDraw, EmissionOrderIsSubmissionOrder) {
  FramebufferDesc d;
  d.width = 144;  // several 64x64 tiles, split over several threads
  d.height = 80;
  d.color[0] = ColorFormat::RGBA32F;
  for (int threads : {1, 4}) {
    Framebuffer fb(d);
    Pipeline p = make_pipeline(threads);
    const std::vector<In> pts = {{glm::vec4(0, 0, 0, 1), glm::vec4(1, 0, 0, 1)},
                                 {glm::vec4(0, 0, 0, 1), glm::vec4(0, 1, 0, 1)}};
    p.draw(fb, DrawState{}, points_mesh(pts), PassVS{}, LayersGS{}, ColorFS{});
    // The second point's layers come last: its outer quad everywhere, its inner one inside.
    for (int y = 0; y < d.height; ++y)
      for (int x = 0; x < d.width; ++x) {
        const bool inner = x >= 36 && x < 108 && y >= 20 && y < 60;
        const glm::vec4 want = inner ? glm::vec4(0, 0.5f, 0, 1) : glm::vec4(0, 1, 0, 1);
        ASSERT_TRUE(near4(fb.color(0).load(x, y), want)) << threads << " threads at " << x << "," << y;
      }
  }
}
