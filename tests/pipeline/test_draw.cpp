// Tests of whole draws (pipeline/draw.h): switchable skips give identical images, results
// are independent of the thread count, vertex shading, records, statistics and errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/draw.h"

using namespace penumbra;

namespace {

struct In { glm::vec4 pos; glm::vec4 color; };
struct V { glm::vec4 position; glm::vec4 color; };

// Pass-through vertex shader; counts its invocations, in total and per vertex id, when
// given counters (std::atomic: vertices are shaded in parallel).
struct CountingVS {
  std::atomic<int>* calls = nullptr;
  std::atomic<int>* per_vertex = nullptr;  // indexed by In::color.w, the vertex id
  V operator()(const In& i) const {
    if (calls) calls->fetch_add(1, std::memory_order_relaxed);
    if (per_vertex) per_vertex[static_cast<int>(i.color.w)].fetch_add(1, std::memory_order_relaxed);
    return {i.pos, i.color};
  }
};

struct ColorFS {
  glm::vec4 operator()(const V& v, const FragCoord&) const { return glm::vec4(glm::vec3(v.color), 0.5f); }
};

// Output to two targets: the interpolated colour with alpha 0.5.
struct MrtColorFS {
  FragmentOutput operator()(const V& v, const FragCoord&) const {
    FragmentOutput o;
    o.color[0] = o.color[1] = glm::vec4(glm::vec3(v.color), 0.5f);
    return o;
  }
};

// A colour per primitive pair (one pixel-aligned quad), from a table: exact, no interpolation.
struct TableFS {
  const std::vector<glm::vec4>* table = nullptr;
  FragmentOutput operator()(const V&, const FragCoord& f) const {
    FragmentOutput o;
    o.color[0] = o.color[1] = (*table)[f.primitive_id / 2];
    return o;
  }
};

struct DepthOnlyFS {
  void operator()(const V&, const FragCoord&) const {}
};

PipelineOptions options(int threads = 1) {
  PipelineOptions o;
  o.threads = threads;
  return o;
}

FramebufferDesc desc(int w, int h) {
  FramebufferDesc d;
  d.width = w;
  d.height = h;
  return d;
}

// Deterministic counter-based generator (SplitMix64), so every run builds the same scene.
struct Rng {
  std::uint64_t state;
  std::uint64_t next_u64() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  float uniform() { return static_cast<float>(next_u64() >> 40) / 16777216.0f; }  // [0, 1)
  float range(float a, float b) { return a + (b - a) * uniform(); }
};

In vertex(float x, float y, float z, glm::vec3 c = glm::vec3(1.0f), float id = 0.0f) {
  return In{glm::vec4(x, y, z, 1.0f), glm::vec4(c, id)};
}

// Random overlapping triangles of both windings at assorted depths.
std::vector<In> random_triangles(int count, std::uint64_t seed) {
  Rng r{seed};
  std::vector<In> v;
  for (int i = 0; i < count; ++i) {
    const float cx = r.range(-1.1f, 1.1f), cy = r.range(-1.1f, 1.1f), size = r.range(0.05f, 0.8f);
    const glm::vec3 c(r.uniform(), r.uniform(), r.uniform());
    for (int k = 0; k < 3; ++k)
      v.push_back(vertex(cx + r.range(-size, size), cy + r.range(-size, size), r.range(-0.95f, 0.95f), c));
  }
  return v;
}

// Two triangles covering pixels [x0, x1) x [y0, y1) of a w x h viewport exactly (edges on
// pixel boundaries, never through a centre; the diagonal is owned by one triangle).
void push_pixel_quad(std::vector<In>& out, int w, int h, int x0, int y0, int x1, int y1, float z,
                     glm::vec3 c = glm::vec3(1.0f), bool ccw = true) {
  auto nx = [&](int x) { return 2.0f * static_cast<float>(x) / static_cast<float>(w) - 1.0f; };
  auto ny = [&](int y) { return 2.0f * static_cast<float>(y) / static_cast<float>(h) - 1.0f; };
  const In a = vertex(nx(x0), ny(y0), z, c), b = vertex(nx(x1), ny(y0), z, c), cc = vertex(nx(x1), ny(y1), z, c),
           d = vertex(nx(x0), ny(y1), z, c);
  if (ccw) out.insert(out.end(), {a, b, cc, a, cc, d});
  else out.insert(out.end(), {a, cc, b, a, d, cc});
}

std::vector<In> fullscreen(float z, glm::vec3 c = glm::vec3(1.0f)) {
  return {vertex(-1, -1, z, c), vertex(3, -1, z, c), vertex(-1, 3, z, c)};
}

template <class FS>
DrawStats draw_with(Pipeline& p, Framebuffer& fb, const DrawState& st, const std::vector<In>& verts, const FS& fs) {
  MeshView<In> mesh;
  mesh.vertices = verts;
  return p.draw(fb, st, mesh, CountingVS{}, fs);
}

void expect_same_buffers(const Framebuffer& a, const Framebuffer& b) {
  for (int t = 0; t < kMaxColorTargets; ++t) {
    ASSERT_EQ(a.has_color(t), b.has_color(t));
    if (!a.has_color(t)) continue;
    EXPECT_TRUE(a.color(t).rgba8() == b.color(t).rgba8()) << "colour target " << t << " differs";
    EXPECT_TRUE(a.color(t).floats() == b.color(t).floats()) << "colour target " << t << " differs";
  }
  EXPECT_TRUE(a.depth_data() == b.depth_data()) << "depth differs";
  EXPECT_TRUE(a.stencil_data() == b.stencil_data()) << "stencil differs";
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const PipelineError& e) {
    return e.what();
  } catch (...) {
    return "<not a PipelineError>";
  }
  return "<no exception>";
}

// A scene with depth, two-sided stencil and blending, used by several tests: a depth-tested
// stencil pass of random triangles, then a blended, stencil-tested colour pass.
void render_scene(Pipeline& p, Framebuffer& fb, int triangles, std::uint64_t seed) {
  fb.clear_color(0, glm::vec4(0.1f, 0.2f, 0.3f, 1.0f));
  if (fb.has_color(1)) fb.clear_color(1, glm::vec4(0.0f));
  fb.clear_depth(1.0f);
  fb.clear_stencil(0);
  DrawState st;
  st.depth.test = true;
  st.depth.func = CompareFunc::LEqual;
  st.raster.cull = CullMode::None;
  // Depth pre-pass of the first half.
  const std::vector<In> occluders = random_triangles(triangles / 4, seed ^ 0x5555);
  draw_with(p, fb, st, occluders, DepthOnlyFS{});
  // Stencil pass: count front faces up and back faces down where they pass the depth test.
  DrawState sp = st;
  sp.depth.write = false;
  sp.color_mask[0] = sp.color_mask[1] = ColorMask::none();
  sp.stencil.test = true;
  sp.stencil.front.dppass = StencilOp::IncrWrap;
  sp.stencil.back.dppass = StencilOp::DecrWrap;
  sp.stencil.back.dpfail = StencilOp::Invert;
  draw_with(p, fb, sp, random_triangles(triangles / 4, seed ^ 0xAAAA), ColorFS{});
  // Colour pass: blended, depth-tested, where the stencil count is not 3.
  DrawState cp = st;
  cp.stencil.test = true;
  cp.stencil.front.func = cp.stencil.back.func = CompareFunc::NotEqual;
  cp.stencil.front.ref = cp.stencil.back.ref = 3;
  for (int t = 0; t < 2; ++t) {
    cp.blend[t].enable = true;
    cp.blend[t].src_rgb = BlendFactor::SrcAlpha;
    cp.blend[t].dst_rgb = BlendFactor::OneMinusSrcAlpha;
    cp.blend[t].src_alpha = BlendFactor::One;
    cp.blend[t].dst_alpha = BlendFactor::OneMinusSrcAlpha;
  }
  MeshView<In> mesh;
  const std::vector<In> tris = random_triangles(triangles, seed);
  mesh.vertices = tris;
  p.draw(fb, cp, mesh, CountingVS{}, MrtColorFS{});
}

}  // namespace

// =======================================================================================
// Skips are switchable and change nothing (design contract 4).

TEST(Skips, EarlyAndLateTestsGiveIdenticalImages) {
  FramebufferDesc d = desc(96, 80);
  d.color[1] = ColorFormat::RGBA32F;
  const std::vector<In> tris = random_triangles(120, 42);
  DrawState st;
  st.depth.test = true;
  st.stencil.test = true;
  st.stencil.front.func = CompareFunc::LEqual;
  st.stencil.front.ref = 2;
  st.stencil.front.dppass = StencilOp::Incr;
  st.stencil.front.dpfail = StencilOp::IncrWrap;
  st.stencil.back.dppass = StencilOp::DecrWrap;
  st.stencil.back.sfail = StencilOp::Invert;
  st.blend[0].enable = true;
  st.blend[0].src_rgb = BlendFactor::SrcAlpha;
  st.blend[0].dst_rgb = BlendFactor::OneMinusSrcAlpha;
  DrawStats stats[2];
  Framebuffer fbs[2] = {Framebuffer(d), Framebuffer(d)};
  for (int e = 0; e < 2; ++e) {
    PipelineOptions o = options(2);
    o.early_tests = e == 1;
    Pipeline p(o);
    MeshView<In> mesh;
    mesh.vertices = tris;
    stats[e] = p.draw(fbs[e], st, mesh, CountingVS{}, MrtColorFS{});
  }
  expect_same_buffers(fbs[0], fbs[1]);
  EXPECT_EQ(stats[0].fragments, stats[1].fragments);
  EXPECT_EQ(stats[0].fragments_passed, stats[1].fragments_passed);
  EXPECT_EQ(stats[0].depth_failed, stats[1].depth_failed);
  EXPECT_EQ(stats[0].stencil_failed, stats[1].stencil_failed);
  // The skip did skip: early tests shade only the fragments that pass.
  EXPECT_GT(stats[0].depth_failed + stats[0].stencil_failed, 0u);
  EXPECT_EQ(stats[1].fragments_shaded, stats[1].fragments_passed);
  EXPECT_EQ(stats[0].fragments_shaded, stats[0].fragments);
  EXPECT_LT(stats[1].fragments_shaded, stats[0].fragments_shaded);
}

TEST(Skips, EarlyAndLateTestsIdenticalOnTheFullScene) {
  FramebufferDesc d = desc(100, 70);
  d.color[1] = ColorFormat::RGBA32F;
  Framebuffer a(d), b(d);
  PipelineOptions o = options(3);
  o.early_tests = true;
  Pipeline pa(o);
  o.early_tests = false;
  Pipeline pb(o);
  render_scene(pa, a, 160, 7);
  render_scene(pb, b, 160, 7);
  expect_same_buffers(a, b);
}

TEST(Skips, EmptyTileSkipIdenticalAndCounted) {
  // 256 x 192 is 4 x 3 tiles of 64; geometry touches only tile (0, 0) and tile (3, 2).
  const int W = 256, H = 192;
  std::vector<In> v;
  push_pixel_quad(v, W, H, 5, 5, 20, 30, 0.0f, glm::vec3(1, 0, 0));
  push_pixel_quad(v, W, H, 200, 150, 230, 180, 0.0f, glm::vec3(0, 1, 0));
  DrawState st;
  st.depth.test = true;
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::IncrWrap;
  DrawStats stats[2];
  Framebuffer fbs[2] = {Framebuffer(W, H), Framebuffer(W, H)};
  for (int k = 0; k < 2; ++k) {
    PipelineOptions o = options(2);
    o.skip_empty_tiles = k == 1;
    Pipeline p(o);
    stats[k] = draw_with(p, fbs[k], st, v, ColorFS{});
  }
  expect_same_buffers(fbs[0], fbs[1]);
  EXPECT_EQ(stats[0].tiles_skipped, 0u);
  EXPECT_EQ(stats[0].tiles_touched, 12u);
  EXPECT_EQ(stats[1].tiles_skipped, 10u);
  EXPECT_EQ(stats[1].tiles_touched, 2u);
  EXPECT_EQ(stats[0].fragments, stats[1].fragments);
  EXPECT_EQ(stats[1].fragments, 15u * 25u + 30u * 30u);
}

TEST(Skips, EmptyTileSkipIdenticalOnTheFullScene) {
  FramebufferDesc d = desc(200, 140);
  d.color[1] = ColorFormat::RGBA32F;
  Framebuffer a(d), b(d);
  PipelineOptions o = options(2);
  Pipeline pa(o);
  o.skip_empty_tiles = false;
  Pipeline pb(o);
  render_scene(pa, a, 40, 99);  // sparse: some tiles stay empty
  render_scene(pb, b, 40, 99);
  expect_same_buffers(a, b);
}

TEST(Skips, NullDrawIsSkippedAndHarmless) {
  // Colour masks off, depth writes off, stencil off: nothing can be written.
  FramebufferDesc d = desc(32, 32);
  d.color[1] = ColorFormat::RGBA32F;
  DrawState st;
  st.depth.test = true;
  st.depth.write = false;
  st.color_mask[0] = st.color_mask[1] = ColorMask::none();
  st.stencil.test = false;
  const std::vector<In> tris = random_triangles(30, 3);
  Framebuffer ref(d);
  ref.clear_color(0, glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));
  ref.clear_color(1, glm::vec4(3.0f));
  ref.clear_depth(0.5f);
  ref.clear_stencil(9);
  DrawStats stats[2];
  for (int k = 0; k < 2; ++k) {
    PipelineOptions o = options(2);
    o.skip_null_draws = k == 1;
    Pipeline p(o);
    Framebuffer fb = ref;
    MeshView<In> mesh;
    mesh.vertices = tris;
    stats[k] = p.draw(fb, st, mesh, CountingVS{}, MrtColorFS{});
    expect_same_buffers(fb, ref);
  }
  EXPECT_FALSE(stats[0].fragment_work_skipped);
  EXPECT_GT(stats[0].fragments, 0u);
  EXPECT_TRUE(stats[1].fragment_work_skipped);
  EXPECT_EQ(stats[1].fragments, 0u);
  EXPECT_EQ(stats[1].vertices_shaded, stats[0].vertices_shaded);
}

TEST(Skips, NullDrawSkipAlsoCoversStencilThatCannotWrite) {
  Framebuffer fb(16, 16);
  fb.clear_stencil(4);
  DrawState st;
  st.color_mask[0] = ColorMask::none();
  st.depth.test = false;
  st.stencil.test = true;
  st.stencil.front.func = CompareFunc::Always;
  st.stencil.front.dppass = StencilOp::Replace;
  st.stencil.front.write_mask = 0;            // write mask 0: nothing can change
  st.stencil.back.dppass = StencilOp::Keep;   // all Keep
  Pipeline p(options());
  EXPECT_TRUE(draw_with(p, fb, st, fullscreen(0.0f), ColorFS{}).fragment_work_skipped);
  for (std::uint8_t s : fb.stencil_data()) EXPECT_EQ(s, 4);
}

TEST(Skips, DrawsThatCanWriteAreNotSkipped) {
  Pipeline p(options());
  // Colour off but depth writes on.
  {
    Framebuffer fb(8, 8);
    DrawState st;
    st.color_mask[0] = ColorMask::none();
    st.depth.test = true;
    const DrawStats s = draw_with(p, fb, st, fullscreen(0.0f), ColorFS{});
    EXPECT_FALSE(s.fragment_work_skipped);
    EXPECT_NEAR(fb.depth(3, 3), 0.5f, 1e-6f);
  }
  // Colour and depth off but a stencil op that writes.
  {
    Framebuffer fb(8, 8);
    DrawState st;
    st.color_mask[0] = ColorMask::none();
    st.stencil.test = true;
    st.stencil.front.dppass = StencilOp::IncrWrap;
    const DrawStats s = draw_with(p, fb, st, fullscreen(0.0f), ColorFS{});
    EXPECT_FALSE(s.fragment_work_skipped);
    EXPECT_EQ(fb.stencil(3, 3), 1);
  }
  // Only a back-face stencil op writes: still not skipped (the mesh may have back faces).
  {
    Framebuffer fb(8, 8);
    DrawState st;
    st.color_mask[0] = ColorMask::none();
    st.stencil.test = true;
    st.stencil.back.dppass = StencilOp::IncrWrap;
    std::vector<In> cw = fullscreen(0.0f);
    std::swap(cw[1], cw[2]);
    const DrawStats s = draw_with(p, fb, st, cw, ColorFS{});
    EXPECT_FALSE(s.fragment_work_skipped);
    EXPECT_EQ(fb.stencil(3, 3), 1);
  }
}

// =======================================================================================
// Determinism (design contract 1).

TEST(Determinism, ByteIdenticalAcrossThreadCountsAndRuns) {
  FramebufferDesc d = desc(150, 130);
  d.color[1] = ColorFormat::RGBA32F;
  Framebuffer reference(d);
  {
    Pipeline p(options(1));
    EXPECT_EQ(p.threads(), 1);
    render_scene(p, reference, 700, 2024);
  }
  // The scene really exercises depth, stencil and blending.
  int stencil_nonzero = 0;
  for (std::uint8_t s : reference.stencil_data()) stencil_nonzero += s != 0;
  EXPECT_GT(stencil_nonzero, 100);
  int depth_written = 0;
  for (float z : reference.depth_data()) depth_written += z < 1.0f;
  EXPECT_GT(depth_written, 1000);
  for (int run = 0; run < 2; ++run)
    for (int threads : {1, 2, 3, 8}) {
      SCOPED_TRACE(testing::Message() << "threads " << threads << " run " << run);
      Pipeline p(options(threads));
      EXPECT_EQ(p.threads(), threads);
      Framebuffer fb(d);
      render_scene(p, fb, 700, 2024);
      expect_same_buffers(fb, reference);
    }
}

TEST(Determinism, StatsAreIdenticalAcrossThreadCounts) {
  const std::vector<In> tris = random_triangles(600, 11);
  DrawState st;
  st.depth.test = true;
  DrawStats first;
  for (int threads : {1, 2, 3, 8}) {
    Pipeline p(options(threads));
    Framebuffer fb(130, 70);
    const DrawStats s = draw_with(p, fb, st, tris, ColorFS{});
    if (threads == 1) { first = s; continue; }
    EXPECT_EQ(s.fragments, first.fragments);
    EXPECT_EQ(s.fragments_passed, first.fragments_passed);
    EXPECT_EQ(s.depth_failed, first.depth_failed);
    EXPECT_EQ(s.quads, first.quads);
    EXPECT_EQ(s.primitives_rasterized, first.primitives_rasterized);
    EXPECT_EQ(s.tiles_touched, first.tiles_touched);
  }
}

TEST(Determinism, SetThreadsKeepsTheImage) {
  FramebufferDesc d = desc(90, 90);
  d.color[1] = ColorFormat::RGBA32F;
  Framebuffer a(d), b(d);
  Pipeline p(options(1));
  render_scene(p, a, 200, 5);
  p.set_threads(4);
  EXPECT_EQ(p.threads(), 4);
  render_scene(p, b, 200, 5);
  expect_same_buffers(a, b);
}

TEST(Determinism, SubmissionOrderWithinAPixelMatchesASequentialBlend) {
  // dst = 0.5 src + 0.5 dst is order-dependent. Pixel-aligned quads overlap across tile
  // borders; 300 quads (600 triangles) also span several front-end chunks. A plain CPU loop
  // applying the blend quad by quad, in submission order, must give the same bits.
  const int W = 130, H = 100;
  FramebufferDesc d = desc(W, H);
  d.color[0] = ColorFormat::RGBA32F;
  d.color[1] = ColorFormat::RGBA8;
  Rng r{77};
  std::vector<In> verts;
  std::vector<glm::vec4> colors;
  struct Box { int x0, y0, x1, y1; };
  std::vector<Box> boxes;
  for (int i = 0; i < 300; ++i) {
    const int x0 = static_cast<int>(r.uniform() * (W - 1)), y0 = static_cast<int>(r.uniform() * (H - 1));
    const int x1 = std::min(W, x0 + 1 + static_cast<int>(r.uniform() * 50));
    const int y1 = std::min(H, y0 + 1 + static_cast<int>(r.uniform() * 50));
    boxes.push_back({x0, y0, x1, y1});
    colors.emplace_back(r.uniform(), r.uniform(), r.uniform(), r.uniform());
    push_pixel_quad(verts, W, H, x0, y0, x1, y1, 0.0f, glm::vec3(colors.back()), i % 3 != 0);
  }
  DrawState st;
  for (int t = 0; t < 2; ++t) {
    st.blend[t].enable = true;
    st.blend[t].src_rgb = st.blend[t].src_alpha = BlendFactor::ConstantAlpha;
    st.blend[t].dst_rgb = st.blend[t].dst_alpha = BlendFactor::OneMinusConstantAlpha;
  }
  st.blend_constant = glm::vec4(0.0f, 0.0f, 0.0f, 0.5f);

  // Reference: RGBA32F in float, the blend equation written out; RGBA8 with GL's unorm
  // conversions c / 255 and round(clamp(f) * 255) around each blend.
  std::vector<glm::vec4> ref_f(static_cast<std::size_t>(W) * H, glm::vec4(0.0f));
  std::vector<std::array<std::uint8_t, 4>> ref_8(static_cast<std::size_t>(W) * H, {0, 0, 0, 0});
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Box& b = boxes[i];
    const glm::vec4 s = colors[i];
    for (int y = b.y0; y < b.y1; ++y)
      for (int x = b.x0; x < b.x1; ++x) {
        const std::size_t p = static_cast<std::size_t>(y) * W + x;
        for (int c = 0; c < 4; ++c) {
          ref_f[p][c] = s[c] * 0.5f + ref_f[p][c] * 0.5f;
          const float dst = static_cast<float>(ref_8[p][c]) / 255.0f;
          const float o = std::clamp(s[c] * 0.5f + dst * 0.5f, 0.0f, 1.0f);
          ref_8[p][c] = static_cast<std::uint8_t>(std::floor(o * 255.0f + 0.5f));
        }
      }
  }
  for (int threads : {1, 8}) {
    SCOPED_TRACE(testing::Message() << "threads " << threads);
    Framebuffer fb(d);
    Pipeline p(options(threads));
    MeshView<In> mesh;
    mesh.vertices = verts;
    TableFS fs;
    fs.table = &colors;
    p.draw(fb, st, mesh, CountingVS{}, fs);
    int bad_f = 0, bad_8 = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const std::size_t pix = static_cast<std::size_t>(y) * W + x;
        const glm::vec4 got = fb.color(0).load(x, y);
        if (got != ref_f[pix] && bad_f++ < 5) ADD_FAILURE() << "RGBA32F differs at " << x << "," << y;
        for (int c = 0; c < 4; ++c) {
          const std::uint8_t g = fb.color(1).rgba8()[pix * 4 + static_cast<std::size_t>(c)];
          if (g != ref_8[pix][c] && bad_8++ < 5)
            ADD_FAILURE() << "RGBA8 differs at " << x << "," << y << " channel " << c << ": " << int{g} << " vs "
                          << int{ref_8[pix][c]};
        }
      }
    EXPECT_EQ(bad_f, 0);
    EXPECT_EQ(bad_8, 0);
  }
}

// =======================================================================================
// Vertex stage: once per distinct index (GL's post-transform reuse made exact).

TEST(VertexStage, ShadedExactlyOncePerDistinctIndex) {
  std::vector<In> verts;
  for (int i = 0; i < 10; ++i)
    verts.push_back(vertex(-0.5f + 0.1f * static_cast<float>(i), (i % 2) ? 0.5f : -0.5f, 0.0f, glm::vec3(1.0f),
                           static_cast<float>(i)));
  const std::vector<std::uint32_t> idx = {0, 1, 2, 2, 1, 3, 3, 1, 5, 5, 1, 0};
  for (int threads : {1, 8}) {
    std::atomic<int> calls{0};
    std::array<std::atomic<int>, 10> per{};
    CountingVS vs;
    vs.calls = &calls;
    vs.per_vertex = per.data();
    Pipeline p(options(threads));
    Framebuffer fb(16, 16);
    MeshView<In> mesh;
    mesh.vertices = verts;
    mesh.indices = idx;
    const DrawStats s = p.draw(fb, DrawState{}, mesh, vs, ColorFS{});
    EXPECT_EQ(calls.load(), 5);
    EXPECT_EQ(s.vertices_shaded, 5u);
    EXPECT_EQ(s.primitives_assembled, 4u);
    const int expected[10] = {1, 1, 1, 1, 0, 1, 0, 0, 0, 0};
    for (int i = 0; i < 10; ++i) EXPECT_EQ(per[static_cast<std::size_t>(i)].load(), expected[i]) << "vertex " << i;
  }
}

TEST(VertexStage, LargeIndexedMeshWithReuse) {
  // 3000 vertices (several shading chunks), triangles over the even ids only, each id used
  // by many triangles.
  const int N = 3000;
  std::vector<In> verts;
  Rng r{8};
  for (int i = 0; i < N; ++i)
    verts.push_back(vertex(r.range(-1, 1), r.range(-1, 1), r.range(-1, 1), glm::vec3(1.0f), static_cast<float>(i)));
  std::vector<std::uint32_t> idx;
  for (int t = 0; t < 4000; ++t)
    for (int k = 0; k < 3; ++k) idx.push_back(static_cast<std::uint32_t>(((t * 7 + k * 331) % (N / 2)) * 2));
  std::atomic<int> calls{0};
  std::vector<std::atomic<int>> per(N);
  CountingVS vs;
  vs.calls = &calls;
  vs.per_vertex = per.data();
  Pipeline p(options(8));
  Framebuffer fb(32, 32);
  MeshView<In> mesh;
  mesh.vertices = verts;
  mesh.indices = idx;
  const DrawStats s = p.draw(fb, DrawState{}, mesh, vs, ColorFS{});
  std::vector<bool> used(N, false);
  for (std::uint32_t i : idx) used[i] = true;
  int distinct = 0;
  for (int i = 0; i < N; ++i) {
    distinct += used[static_cast<std::size_t>(i)];
    ASSERT_EQ(per[static_cast<std::size_t>(i)].load(), used[static_cast<std::size_t>(i)] ? 1 : 0) << "vertex " << i;
  }
  EXPECT_EQ(calls.load(), distinct);
  EXPECT_EQ(s.vertices_shaded, static_cast<std::uint64_t>(distinct));
  EXPECT_EQ(distinct, N / 2);
}

TEST(VertexStage, NonIndexedFirstAndCount) {
  // Three triangles side by side in an 12 x 4 buffer: columns [0,4), [4,8), [8,12).
  const int W = 12, H = 4;
  std::vector<In> verts;
  for (int t = 0; t < 3; ++t) {
    std::vector<In> q;
    push_pixel_quad(q, W, H, 4 * t, 0, 4 * t + 4, 4, 0.0f, glm::vec3(1.0f));
    // Keep the quad's first triangle (its lower-right half) only.
    for (int k = 0; k < 3; ++k) {
      q[static_cast<std::size_t>(k)].color.w = static_cast<float>(3 * t + k);
      verts.push_back(q[static_cast<std::size_t>(k)]);
    }
  }
  auto covered_columns = [&](const Framebuffer& fb) {
    std::array<bool, 3> c{};
    for (int t = 0; t < 3; ++t)
      c[static_cast<std::size_t>(t)] = fb.color(0).rgba8()[fb.index(4 * t + 3, 0) * 4] == 255;
    return c;
  };
  struct Case { std::uint32_t first, count; std::array<bool, 3> drawn; std::array<int, 9> shaded; };
  const Case cases[] = {
      {3, 3, {false, true, false}, {0, 0, 0, 1, 1, 1, 0, 0, 0}},
      {3, 0, {false, true, true}, {0, 0, 0, 1, 1, 1, 1, 1, 1}},   // count 0: all from first
      {0, 9, {true, true, true}, {1, 1, 1, 1, 1, 1, 1, 1, 1}},
      {6, 3, {false, false, true}, {0, 0, 0, 0, 0, 0, 1, 1, 1}},
      {0, 0, {true, true, true}, {1, 1, 1, 1, 1, 1, 1, 1, 1}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(testing::Message() << "first " << c.first << " count " << c.count);
    std::atomic<int> calls{0};
    std::array<std::atomic<int>, 9> per{};
    CountingVS vs;
    vs.calls = &calls;
    vs.per_vertex = per.data();
    Pipeline p(options(2));
    Framebuffer fb(W, H);
    MeshView<In> mesh;
    mesh.vertices = verts;
    mesh.first = c.first;
    mesh.count = c.count;
    const DrawStats s = p.draw(fb, DrawState{}, mesh, vs, ColorFS{});
    EXPECT_EQ(covered_columns(fb), c.drawn);
    for (int i = 0; i < 9; ++i) EXPECT_EQ(per[static_cast<std::size_t>(i)].load(), c.shaded[static_cast<std::size_t>(i)]) << i;
    int n = 0;
    for (bool b : c.drawn) n += b;
    EXPECT_EQ(s.primitives_assembled, static_cast<std::uint64_t>(n));
    EXPECT_EQ(s.fragments, static_cast<std::uint64_t>(n) * 10u);  // 4x4 half-square: 10 centres
  }
}

TEST(VertexStage, NonIndexedIncompleteTrailingTriangleIsDropped) {
  std::vector<In> verts = fullscreen(0.0f);
  verts.push_back(vertex(0, 0, 0));
  verts.push_back(vertex(1, 0, 0));
  Pipeline p(options());
  Framebuffer fb(4, 4);
  MeshView<In> mesh;
  mesh.vertices = verts;
  mesh.first = 1;  // vertices 1..4: one complete triangle (1, 2, 3) and a leftover
  const DrawStats s = p.draw(fb, DrawState{}, mesh, CountingVS{}, ColorFS{});
  EXPECT_EQ(s.primitives_assembled, 1u);
}

// =======================================================================================
// DrawRecord contents.

TEST(Record, PostVertexHoldsEachShadedVertexOnce) {
  std::vector<In> verts;
  for (int i = 0; i < 6; ++i)
    verts.push_back(vertex(0.1f * static_cast<float>(i), -0.2f * static_cast<float>(i), 0.05f * static_cast<float>(i),
                           glm::vec3(0.5f, 0.25f, static_cast<float>(i)), static_cast<float>(i)));
  const std::vector<std::uint32_t> idx = {4, 0, 2, 2, 0, 4};
  DrawRecord rec;
  Pipeline p(options(2));
  p.set_record(&rec);
  Framebuffer fb(8, 8);
  MeshView<In> mesh;
  mesh.vertices = verts;
  mesh.indices = idx;
  p.draw(fb, DrawState{}, mesh, CountingVS{}, ColorFS{});
  ASSERT_EQ(rec.post_vertex.size(), 3u);
  const std::uint32_t ids[3] = {0, 2, 4};
  for (int k = 0; k < 3; ++k) {
    const RecordedVertex& rv = rec.post_vertex[static_cast<std::size_t>(k)];
    const In& in = verts[ids[k]];
    EXPECT_EQ(rv.vertex_id, ids[k]);
    EXPECT_EQ(rv.position, in.pos);
    ASSERT_EQ(rv.floats.size(), 8u);  // V is position + colour
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(rv.floats[static_cast<std::size_t>(c)], in.pos[c]);
      EXPECT_EQ(rv.floats[static_cast<std::size_t>(4 + c)], in.color[c]);
    }
  }
  EXPECT_EQ(rec.post_geometry.size(), 2u);
  // A second draw replaces the contents.
  mesh.indices = {};
  mesh.vertices = std::span<const In>(verts.data(), 3);
  p.draw(fb, DrawState{}, mesh, CountingVS{}, ColorFS{});
  EXPECT_EQ(rec.post_vertex.size(), 3u);
  EXPECT_EQ(rec.post_vertex[2].vertex_id, 2u);
  EXPECT_EQ(rec.post_geometry.size(), 1u);
  // Detached: no longer written.
  p.set_record(nullptr);
  mesh.vertices = verts;
  p.draw(fb, DrawState{}, mesh, CountingVS{}, ColorFS{});
  EXPECT_EQ(rec.post_vertex.size(), 3u);
}

TEST(Record, PostClipOfUnclippedClippedAndRejectedTriangles) {
  std::vector<In> verts = {
      // 0: inside everything, passes unchanged, vertices in input order.
      vertex(-0.5f, -0.5f, 0.0f, glm::vec3(1, 0, 0)), vertex(0.5f, -0.5f, 0.0f, glm::vec3(0, 1, 0)),
      vertex(0.0f, 0.5f, 0.0f, glm::vec3(0, 0, 1)),
      // 1: vertex C behind the near plane (z < -w): clipped into a quad, two sub-triangles.
      vertex(-0.75f, -0.5f, 0.0f, glm::vec3(1, 0, 0)), vertex(0.75f, -0.5f, 0.0f, glm::vec3(0, 1, 0)),
      vertex(0.0f, 0.5f, -3.0f, glm::vec3(0, 0, 1)),
      // 2: entirely beyond the far plane: rejected, no post-clip primitive.
      vertex(-0.5f, -0.5f, 2.0f), vertex(0.5f, -0.5f, 2.0f), vertex(0.0f, 0.5f, 2.0f),
  };
  DrawRecord rec;
  Pipeline p(options());
  p.set_record(&rec);
  Framebuffer fb(16, 16);
  MeshView<In> mesh;
  mesh.vertices = verts;
  const DrawStats s = p.draw(fb, DrawState{}, mesh, CountingVS{}, ColorFS{});
  EXPECT_EQ(s.primitives_clipped, 1u);
  EXPECT_EQ(s.primitives_rejected, 1u);
  ASSERT_EQ(rec.post_clip.size(), 3u);
  const RecordedPrimitive& t0 = rec.post_clip[0];
  EXPECT_EQ(t0.kind, PrimitiveKind::Triangle);
  EXPECT_EQ(t0.primitive_id, 0u);
  ASSERT_EQ(t0.vertices.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(t0.vertices[static_cast<std::size_t>(k)].position, verts[static_cast<std::size_t>(k)].pos);
    EXPECT_EQ(t0.vertices[static_cast<std::size_t>(k)].floats[4 + static_cast<std::size_t>(k)], 1.0f);
  }
  // The clipped polygon: A, B and the two intersections with z = -w. On A->C and B->C,
  // z + w = 1 - 3t = 0 at t = 1/3, so the new vertices are (-0.5, -1/6, -1, 1) with colour
  // (2/3, 0, 1/3) and (0.5, -1/6, -1, 1) with colour (0, 2/3, 1/3).
  std::vector<glm::vec4> positions;
  std::vector<glm::vec3> colours;
  for (int k = 1; k < 3; ++k) {
    const RecordedPrimitive& t = rec.post_clip[static_cast<std::size_t>(k)];
    EXPECT_EQ(t.primitive_id, 1u);
    ASSERT_EQ(t.vertices.size(), 3u);
    for (const RecordedVertex& v : t.vertices) {
      EXPECT_GE(v.position.z, -v.position.w - 1e-6f);
      positions.push_back(v.position);
      colours.emplace_back(v.floats[4], v.floats[5], v.floats[6]);
    }
  }
  const glm::vec4 expect_pos[4] = {{-0.75f, -0.5f, 0, 1}, {0.75f, -0.5f, 0, 1}, {-0.5f, -1.0f / 6, -1, 1},
                                   {0.5f, -1.0f / 6, -1, 1}};
  const glm::vec3 expect_col[4] = {{1, 0, 0}, {0, 1, 0}, {2.0f / 3, 0, 1.0f / 3}, {0, 2.0f / 3, 1.0f / 3}};
  for (int e = 0; e < 4; ++e) {
    bool found = false;
    for (std::size_t i = 0; i < positions.size(); ++i) {
      const glm::vec4 dp = positions[i] - expect_pos[e];
      if (std::abs(dp.x) < 1e-5f && std::abs(dp.y) < 1e-5f && std::abs(dp.z) < 1e-5f && std::abs(dp.w) < 1e-5f) {
        found = true;
        const glm::vec3 dc = colours[i] - expect_col[e];
        EXPECT_LT(std::abs(dc.x) + std::abs(dc.y) + std::abs(dc.z), 1e-5f) << "colour of clipped vertex " << e;
      }
    }
    EXPECT_TRUE(found) << "clipped polygon lacks vertex " << e;
  }
  // No vertex of the clipped triangles is the original C behind the near plane.
  for (const glm::vec4& q : positions) EXPECT_NE(q.z, -3.0f);
}

TEST(Record, WatchedPixelKeepsFragmentsInSubmissionOrder) {
  // Two full-screen triangles: the first at depth 0.25, the second behind it at 0.75.
  std::vector<In> verts = fullscreen(-0.5f, glm::vec3(1, 0, 0));
  const std::vector<In> back = fullscreen(0.5f, glm::vec3(0, 1, 0));
  verts.insert(verts.end(), back.begin(), back.end());
  DrawRecord rec;
  rec.pixel = glm::ivec2(2, 1);
  Pipeline p(options(2));
  p.set_record(&rec);
  Framebuffer fb(4, 4);
  DrawState st;
  st.depth.test = true;
  MeshView<In> mesh;
  mesh.vertices = verts;
  p.draw(fb, st, mesh, CountingVS{}, ColorFS{});
  ASSERT_EQ(rec.fragments.size(), 2u);
  const RecordedFragment& a = rec.fragments[0];
  const RecordedFragment& b = rec.fragments[1];
  EXPECT_EQ(a.pixel, glm::ivec2(2, 1));
  EXPECT_EQ(a.primitive_id, 0u);
  EXPECT_EQ(b.primitive_id, 1u);
  EXPECT_NEAR(a.depth, 0.25f, 1e-6f);
  EXPECT_NEAR(b.depth, 0.75f, 1e-6f);
  EXPECT_EQ(a.outcome, TestOutcome::Pass);
  EXPECT_EQ(b.outcome, TestOutcome::DepthFail);
  EXPECT_TRUE(a.written);
  EXPECT_FALSE(b.written);
  EXPECT_TRUE(a.shaded);
  EXPECT_TRUE(a.front_facing);
  EXPECT_NEAR(a.color.r, 1.0f, 1e-6f);
  EXPECT_NEAR(a.barycentric.x + a.barycentric.y + a.barycentric.z, 1.0f, 1e-6f);
}

// =======================================================================================
// Statistics on a crafted scene.

TEST(Stats, CountsOnACraftedScene) {
  const int W = 16, H = 16;
  std::vector<In> v;
  push_pixel_quad(v, W, H, 2, 2, 6, 5, 0.0f);  // two front-facing triangles, 4 x 3 pixels
  // Back-facing (clockwise), culled.
  v.insert(v.end(), {vertex(0.2f, 0.2f, 0), vertex(0.2f, 0.8f, 0), vertex(0.8f, 0.2f, 0)});
  // Degenerate: collinear.
  v.insert(v.end(), {vertex(-0.9f, 0.1f, 0), vertex(-0.5f, 0.5f, 0), vertex(-0.1f, 0.9f, 0)});
  // Beyond the far plane: rejected by clipping.
  v.insert(v.end(), {vertex(-0.5f, -0.5f, 1.5f), vertex(0.5f, -0.5f, 1.5f), vertex(0.0f, 0.5f, 1.5f)});
  // Crossing the near plane: clipped into a quad, two sub-triangles rasterized.
  v.insert(v.end(), {vertex(-0.75f, -0.5f, 0), vertex(0.75f, -0.5f, 0), vertex(0.0f, 0.5f, -3.0f)});
  // Inside one pixel without covering its centre: set up, but covers nothing.
  v.insert(v.end(), {vertex(0.0f + 0.01f, 0.0f + 0.01f, 0), vertex(0.0f + 0.05f, 0.0f + 0.01f, 0),
                     vertex(0.0f + 0.01f, 0.0f + 0.05f, 0)});
  // Off screen to the right (inside the guard band): covers nothing.
  v.insert(v.end(), {vertex(2.0f, 0.0f, 0), vertex(3.0f, 0.0f, 0), vertex(2.0f, 1.0f, 0)});
  DrawState st;
  st.raster.cull = CullMode::Back;
  Pipeline p(options(2));
  Framebuffer fb(W, H);
  MeshView<In> mesh;
  mesh.vertices = v;
  const DrawStats s = p.draw(fb, st, mesh, CountingVS{}, ColorFS{});
  EXPECT_EQ(s.vertices_shaded, 24u);
  EXPECT_EQ(s.primitives_assembled, 8u);
  EXPECT_EQ(s.triangles_culled, 1u);
  EXPECT_EQ(s.triangles_degenerate, 1u);
  EXPECT_EQ(s.primitives_rejected, 1u);
  EXPECT_EQ(s.primitives_clipped, 1u);
  EXPECT_EQ(s.primitives_rasterized, 4u);
  EXPECT_EQ(s.gs_invocations, 0u);
  EXPECT_EQ(s.fragments_passed, s.fragments);
}

TEST(Stats, FragmentAndQuadCountsOfAPixelAlignedQuad) {
  Pipeline p(options());
  Framebuffer fb(16, 16);
  std::vector<In> v;
  push_pixel_quad(v, 16, 16, 2, 2, 6, 5, 0.0f);  // 4 x 3 pixels from an even corner
  const DrawStats s = draw_with(p, fb, DrawState{}, v, ColorFS{});
  EXPECT_EQ(s.fragments, 12u);
  EXPECT_EQ(s.fragments_passed, 12u);
  EXPECT_EQ(s.primitives_rasterized, 2u);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x)
      EXPECT_EQ(fb.color(0).rgba8()[fb.index(x, y) * 4], (x >= 2 && x < 6 && y >= 2 && y < 5) ? 255 : 0);
  // Cull both faces: everything is culled, nothing drawn.
  DrawState st;
  st.raster.cull = CullMode::FrontAndBack;
  const DrawStats c = draw_with(p, fb, st, v, ColorFS{});
  EXPECT_EQ(c.triangles_culled, 2u);
  EXPECT_EQ(c.fragments, 0u);
}

// =======================================================================================
// Errors name the problem (design contract 5), and nothing runs before validation.

TEST(Errors, IndexOutOfRange) {
  const std::vector<In> verts = fullscreen(0.0f);
  const std::vector<std::uint32_t> idx = {0, 1, 2, 0, 2, 7};
  std::atomic<int> calls{0};
  CountingVS vs;
  vs.calls = &calls;
  Pipeline p(options());
  Framebuffer fb(4, 4);
  MeshView<In> mesh;
  mesh.vertices = verts;
  mesh.indices = idx;
  const std::string msg = error_of([&] { p.draw(fb, DrawState{}, mesh, vs, ColorFS{}); });
  EXPECT_NE(msg.find("index 7"), std::string::npos) << msg;
  EXPECT_NE(msg.find("position 5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("3 vertices"), std::string::npos) << msg;
  EXPECT_EQ(calls.load(), 0);
  for (std::uint8_t b : fb.color(0).rgba8()) EXPECT_EQ(b, 0);
  // The restart index is exempt from the range check.
  const std::vector<std::uint32_t> with_restart = {0, 1, 2, 0xFFFFFFFFu};
  mesh.indices = with_restart;
  mesh.restart_index = 0xFFFFFFFFu;
  EXPECT_NO_THROW(p.draw(fb, DrawState{}, mesh, vs, ColorFS{}));
}

TEST(Errors, NonIndexedRangeOutOfBounds) {
  std::vector<In> verts = fullscreen(0.0f);
  verts.push_back(vertex(0, 0, 0));  // 4 vertices
  Pipeline p(options());
  Framebuffer fb(4, 4);
  MeshView<In> mesh;
  mesh.vertices = verts;
  mesh.first = 2;
  mesh.count = 3;
  std::string msg = error_of([&] { p.draw(fb, DrawState{}, mesh, CountingVS{}, ColorFS{}); });
  EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
  EXPECT_NE(msg.find("4 vertices"), std::string::npos) << msg;
  EXPECT_NE(msg.find("2..4"), std::string::npos) << msg;
  mesh.first = 5;
  mesh.count = 0;
  msg = error_of([&] { p.draw(fb, DrawState{}, mesh, CountingVS{}, ColorFS{}); });
  EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
  // first == size with count 0 is an empty draw, not an error (glDrawArrays with count 0).
  mesh.first = 4;
  EXPECT_NO_THROW(p.draw(fb, DrawState{}, mesh, CountingVS{}, ColorFS{}));
}

TEST(Errors, FramebufferWithoutStorage) {
  Pipeline p(options());
  Framebuffer fb;
  const std::vector<In> verts = fullscreen(0.0f);
  MeshView<In> mesh;
  mesh.vertices = verts;
  const std::string msg = error_of([&] { p.draw(fb, DrawState{}, mesh, CountingVS{}, ColorFS{}); });
  EXPECT_NE(msg.find("framebuffer"), std::string::npos) << msg;
  EXPECT_NE(msg.find("storage"), std::string::npos) << msg;
}

TEST(Errors, BadViewport) {
  Pipeline p(options());
  Framebuffer fb(4, 4);
  const std::vector<In> verts = fullscreen(0.0f);
  MeshView<In> mesh;
  mesh.vertices = verts;
  struct Case { int x, y, w, h; std::string needle; };
  const Case cases[] = {
      {0, 0, -4, 4, "-4x4"}, {0, 0, 4, -2, "4x-2"}, {0, 0, 20000, 4, "20000x4"},
      {0, 0, 0, 4, "0x4"},   {0, 0, 4, 0, "4x0"},   {-20000, 0, 4, 4, "-20000"},
  };
  for (const Case& c : cases) {
    DrawState st;
    st.viewport.x = c.x;
    st.viewport.y = c.y;
    st.viewport.width = c.w;
    st.viewport.height = c.h;
    const std::string msg = error_of([&] { p.draw(fb, st, mesh, CountingVS{}, ColorFS{}); });
    EXPECT_NE(msg.find("viewport"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.needle), std::string::npos) << msg;
  }
  // A viewport partly outside the framebuffer is fine and draws the inside part.
  DrawState st;
  st.viewport.x = 2;
  st.viewport.y = -2;
  st.viewport.width = 4;
  st.viewport.height = 4;
  EXPECT_EQ(p.draw(fb, st, mesh, CountingVS{}, ColorFS{}).fragments, 4u);
}

// =======================================================================================
// Depth-only draws (a fragment shader returning void).

TEST(DepthOnly, WritesDepthAndNothingElse) {
  for (bool early : {true, false}) {
    SCOPED_TRACE(early ? "early tests" : "late tests");
    FramebufferDesc d = desc(8, 8);
    d.color[1] = ColorFormat::RGBA32F;
    Framebuffer fb(d);
    fb.clear_color(0, glm::vec4(0.2f, 0.4f, 0.6f, 0.8f));
    fb.clear_color(1, glm::vec4(-1.0f));
    fb.clear_stencil(6);
    fb.clear_depth(0.5f);
    const Framebuffer before = fb;
    DrawState st;
    st.depth.test = true;
    PipelineOptions o = options(2);
    o.early_tests = early;
    Pipeline p(o);
    std::vector<In> v;
    push_pixel_quad(v, 8, 8, 0, 0, 4, 8, -0.5f);  // left half at depth 0.25: passes
    push_pixel_quad(v, 8, 8, 4, 0, 8, 8, 0.5f);   // right half at depth 0.75: fails
    const DrawStats s = draw_with(p, fb, st, v, DepthOnlyFS{});
    EXPECT_FALSE(s.fragment_work_skipped);
    EXPECT_EQ(s.fragments_passed, 32u);
    EXPECT_EQ(s.depth_failed, 32u);
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        if (x < 4) {
          EXPECT_NEAR(fb.depth(x, y), 0.25f, 1e-6f);
        } else {
          EXPECT_EQ(fb.depth(x, y), 0.5f);
        }
      }
    EXPECT_TRUE(fb.color(0).rgba8() == before.color(0).rgba8());
    EXPECT_TRUE(fb.color(1).floats() == before.color(1).floats());
    EXPECT_TRUE(fb.stencil_data() == before.stencil_data());
  }
}

TEST(DepthOnly, EarlyAndLateDepthOnlyAgreeOnARandomScene) {
  const std::vector<In> tris = random_triangles(200, 123);
  DrawState st;
  st.depth.test = true;
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::IncrWrap;
  st.stencil.back.dpfail = StencilOp::DecrWrap;
  Framebuffer fbs[2] = {Framebuffer(70, 70), Framebuffer(70, 70)};
  for (int e = 0; e < 2; ++e) {
    PipelineOptions o = options(3);
    o.early_tests = e == 1;
    Pipeline p(o);
    draw_with(p, fbs[e], st, tris, DepthOnlyFS{});
  }
  expect_same_buffers(fbs[0], fbs[1]);
  for (std::uint8_t b : fbs[0].color(0).rgba8()) EXPECT_EQ(b, 0);
}

// =======================================================================================
// State that shapes the raster rect, and a pipeline reused across framebuffers.

TEST(RasterRect, ViewportOffsetDrawsExactlyTheViewport) {
  // A full-viewport triangle covers exactly the viewport's pixels (GL 4.6 §13.8), wherever
  // the viewport sits relative to the 64 x 64 tiles.
  Pipeline p(options(3));
  Framebuffer fb(128, 128);
  DrawState st;
  st.viewport.x = 70;
  st.viewport.y = 10;
  st.viewport.width = 50;
  st.viewport.height = 60;
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::IncrWrap;
  const DrawStats s = draw_with(p, fb, st, fullscreen(0.0f), ColorFS{});
  EXPECT_EQ(s.fragments, 3000u);
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) {
      const bool in = x >= 70 && x < 120 && y >= 10 && y < 70;
      ASSERT_EQ(fb.stencil(x, y), in ? 1 : 0) << x << "," << y;
    }
}

TEST(RasterRect, ScissoredDrawTouchesNothingOutside) {
  // The scissor test discards fragments outside the rectangle before any per-fragment
  // operation (GL 4.6 §14.9.2): no colour, depth or stencil changes there.
  Pipeline p(options(2));
  Framebuffer fb(80, 70);
  DrawState st;
  st.raster.scissor_test = true;
  st.raster.scissor.x = 60;
  st.raster.scissor.y = 5;
  st.raster.scissor.width = 10;
  st.raster.scissor.height = 62;
  st.depth.test = true;
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::Replace;
  st.stencil.front.ref = 2;
  const DrawStats s = draw_with(p, fb, st, fullscreen(-0.5f), ColorFS{});
  EXPECT_EQ(s.fragments, 620u);
  for (int y = 0; y < 70; ++y)
    for (int x = 0; x < 80; ++x) {
      const bool in = x >= 60 && x < 70 && y >= 5 && y < 67;
      ASSERT_EQ(fb.stencil(x, y), in ? 2 : 0) << x << "," << y;
      if (!in) {
        ASSERT_EQ(fb.depth(x, y), 1.0f);
      }
      ASSERT_EQ(fb.color(0).rgba8()[fb.index(x, y) * 4], in ? 255 : 0);
    }
}

TEST(RasterRect, PipelineReusedAcrossFramebufferSizes) {
  // The tile bins are reused between draws; a large, a small and a large framebuffer in turn
  // must give what fresh pipelines give.
  FramebufferDesc big = desc(200, 150), small = desc(30, 20);
  big.color[1] = small.color[1] = ColorFormat::RGBA32F;
  Pipeline shared(options(3));
  Framebuffer a1(big), b1(small), a2(big);
  render_scene(shared, a1, 150, 1);
  render_scene(shared, b1, 150, 2);
  render_scene(shared, a2, 150, 3);
  Framebuffer ra1(big), rb1(small), ra2(big);
  {
    Pipeline fresh(options(1));
    render_scene(fresh, ra1, 150, 1);
  }
  {
    Pipeline fresh(options(1));
    render_scene(fresh, rb1, 150, 2);
  }
  {
    Pipeline fresh(options(1));
    render_scene(fresh, ra2, 150, 3);
  }
  expect_same_buffers(a1, ra1);
  expect_same_buffers(b1, rb1);
  expect_same_buffers(a2, ra2);
}

// =======================================================================================
// The colour writes of a draw (FragmentStage::write_colors: one write per shader output with
// a constant index, to the targets bound once per task) equal the reference per-fragment
// operations (process_fragment / write_color): random target formats with absent targets,
// write masks, blend states and constants, and shader outputs with NaN, +-Inf, negatives and
// values above 1, over several draws that blend onto what the previous ones left, for shaders
// returning FragmentOutput, glm::vec4 and std::optional<FragmentOutput> (discards), at 1 and 2
// threads.

namespace {

// The outputs of pixel (x, y) in draw `seed`: a pure function, so the reference can rebuild them.
FragmentOutput hashed_outputs(std::uint64_t seed, int x, int y) {
  Rng r{seed ^ (static_cast<std::uint64_t>(x) * 0x9E3779B1ull) ^ (static_cast<std::uint64_t>(y) << 32)};
  FragmentOutput o;
  for (int t = 0; t < kMaxColorTargets; ++t)
    for (int c = 0; c < 4; ++c) {
      const std::uint64_t k = r.next_u64() % 16;
      o.color[t][c] = k == 0 ? std::nanf("") : k == 1 ? INFINITY : k == 2 ? -INFINITY : r.range(-0.5f, 1.5f);
    }
  return o;
}
bool hashed_discard(std::uint64_t seed, int x, int y) { return Rng{seed * 31u + static_cast<std::uint64_t>(x * 7919 + y)}.next_u64() % 8 == 0; }

struct HashedMrtFS {
  std::uint64_t seed;
  FragmentOutput operator()(const V&, const FragCoord& f) const { return hashed_outputs(seed, f.pixel.x, f.pixel.y); }
};
struct HashedVec4FS {
  std::uint64_t seed;
  glm::vec4 operator()(const V&, const FragCoord& f) const { return hashed_outputs(seed, f.pixel.x, f.pixel.y).color[0]; }
};
struct HashedDiscardFS {
  std::uint64_t seed;
  std::optional<FragmentOutput> operator()(const V&, const FragCoord& f) const {
    if (hashed_discard(seed, f.pixel.x, f.pixel.y)) return std::nullopt;
    return hashed_outputs(seed, f.pixel.x, f.pixel.y);
  }
};

}  // namespace

TEST(WritePath, RandomTargetsMasksAndBlendsEqualTheReferenceOperations) {
  constexpr int W = 37, H = 29;   // not a multiple of the tile, block or quad size
  const std::array<std::optional<ColorFormat>, 4> formats{ColorFormat::RGBA8, ColorFormat::RGBA32F, ColorFormat::R32F, std::nullopt};
  for (std::uint64_t scene = 0; scene < 24; ++scene) {
    Rng r{0x5EED0000u + scene};
    FramebufferDesc d = desc(W, H);
    for (int t = 0; t < kMaxColorTargets; ++t) d.color[static_cast<std::size_t>(t)] = formats[r.next_u64() % 4];
    d.color[0] = formats[r.next_u64() % 3];   // target 0 always exists
    const int shader = static_cast<int>(scene % 3);
    for (const int threads : {1, 2}) {
      SCOPED_TRACE(testing::Message() << "scene " << scene << ", shader " << shader << ", " << threads << " threads");
      Framebuffer fb(d), ref(d);
      for (int t = 0; t < kMaxColorTargets; ++t)
        if (fb.has_color(t)) {
          const glm::vec4 c(r.uniform(), r.uniform(), r.uniform(), r.uniform());
          fb.clear_color(t, c);
          ref.clear_color(t, c);
        }
      Pipeline p(options(threads));
      for (int draw = 0; draw < 3; ++draw) {
        DrawState st;
        st.depth.test = false;
        st.depth.write = false;
        st.blend_constant = glm::vec4(r.uniform(), r.uniform(), r.uniform(), r.uniform());
        for (int t = 0; t < kMaxColorTargets; ++t) {
          st.color_mask[t].bits = static_cast<std::uint8_t>(r.next_u64() % 16);
          BlendState& b = st.blend[t];
          b.enable = r.next_u64() % 3 != 0;
          b.equation_rgb = static_cast<BlendEquation>(r.next_u64() % 5);
          b.equation_alpha = static_cast<BlendEquation>(r.next_u64() % 5);
          b.src_rgb = static_cast<BlendFactor>(r.next_u64() % 14);
          b.dst_rgb = static_cast<BlendFactor>(r.next_u64() % 14);
          b.src_alpha = static_cast<BlendFactor>(r.next_u64() % 14);
          b.dst_alpha = static_cast<BlendFactor>(r.next_u64() % 14);
        }
        const std::uint64_t seed = scene * 1000u + static_cast<std::uint64_t>(draw);
        const std::vector<In> tri = fullscreen(0.0f);
        if (shader == 0) draw_with(p, fb, st, tri, HashedMrtFS{seed});
        else if (shader == 1) draw_with(p, fb, st, tri, HashedVec4FS{seed});
        else draw_with(p, fb, st, tri, HashedDiscardFS{seed});
        for (int y = 0; y < H; ++y)
          for (int x = 0; x < W; ++x) {
            if (shader == 2 && hashed_discard(seed, x, y)) continue;
            const FragmentOutput o = hashed_outputs(seed, x, y);
            process_fragment(ref, st, x, y, 0.5f, true, o.color.data(), shader == 1 ? 1 : kMaxColorTargets);
          }
      }
      expect_same_buffers(fb, ref);
    }
  }
}
