// Micro-benchmarks of the raw pipeline at 1 and 2 threads: vertex rate, triangle rate for
// small (about 10 px) and large triangles, a shadow-map-like depth pass (2048^2, polygon
// offset, triangles of about 400 px: mostly 8x8 blocks an edge crosses), fill rate for
// depth-only, shaded and stencil-only passes. Run: build/bench/bench_pipeline --benchmark_min_time=0.5
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "pipeline/draw.h"
#include "shaders/basic.h"

using namespace penumbra;

namespace {

struct Vtx { glm::vec4 pos; glm::vec3 color; };
struct ColorVaryings { glm::vec4 position; glm::vec3 color; };
struct PassVS { ColorVaryings operator()(const Vtx& v) const { return {v.pos, v.color}; } };
struct ColorFS { glm::vec4 operator()(const ColorVaryings& v, const FragCoord&) const { return glm::vec4(v.color, 1.0f); } };
struct NullFS { void operator()(const ColorVaryings&, const FragCoord&) const {} };

constexpr int kW = 640, kH = 480;

// Random triangles of roughly `area_px` pixels each, spread over the screen, both windings
// removed (all CCW) so culling does not skew the numbers.
std::vector<Vtx> make_triangles(int count, double area_px, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> ux(-1.0f, 1.0f), ua(0.0f, 6.2831853f);
  const float r = static_cast<float>(std::sqrt(area_px / 1.3));  // radius in px of the vertex circle
  std::vector<Vtx> v;
  for (int i = 0; i < count; ++i) {
    const float cx = ux(rng), cy = ux(rng), a0 = ua(rng);
    const glm::vec3 c(ux(rng) * 0.5f + 0.5f, 0.5f, 0.5f);
    for (int k = 0; k < 3; ++k) {
      const float a = a0 + static_cast<float>(k) * 2.0943951f;
      v.push_back({glm::vec4(cx + r * std::cos(a) * 2.0f / kW, cy + r * std::sin(a) * 2.0f / kH, ux(rng) * 0.5f, 1.0f), c});
    }
  }
  return v;
}

// Full-screen quads stacked `layers` deep.
std::vector<Vtx> make_layers(int layers) {
  std::vector<Vtx> v;
  for (int l = 0; l < layers; ++l) {
    const float z = 0.9f - 0.8f * static_cast<float>(l) / static_cast<float>(layers);
    const glm::vec3 c(0.2f, 0.4f, 0.6f);
    v.push_back({{-1, -1, z, 1}, c}); v.push_back({{1, -1, z, 1}, c}); v.push_back({{1, 1, z, 1}, c});
    v.push_back({{-1, -1, z, 1}, c}); v.push_back({{1, 1, z, 1}, c}); v.push_back({{-1, 1, z, 1}, c});
  }
  return v;
}

void BM_Vertices(benchmark::State& state) {
  // Degenerate-free triangles entirely off-screen after culling: measures vertex + setup work.
  const auto verts = make_triangles(20000, 10.0, 1);
  std::vector<std::uint32_t> idx(verts.size());
  for (std::uint32_t i = 0; i < idx.size(); ++i) idx[i] = i;
  Pipeline p({.threads = static_cast<int>(state.range(0))});
  Framebuffer fb(kW, kH);
  DrawState st;
  st.raster.cull = CullMode::FrontAndBack;
  MeshView<Vtx> m;
  m.vertices = verts;
  m.indices = idx;
  for (auto _ : state) benchmark::DoNotOptimize(p.draw(fb, st, m, PassVS{}, ColorFS{}));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(verts.size()));
  state.counters["verts/s"] = benchmark::Counter(static_cast<double>(verts.size()), benchmark::Counter::kIsIterationInvariantRate);
}

template <class FS>
void run_triangles(benchmark::State& state, double area, int count, bool depth) {
  const auto verts = make_triangles(count, area, 2);
  Pipeline p({.threads = static_cast<int>(state.range(0))});
  Framebuffer fb(kW, kH);
  DrawState st;
  st.depth.test = depth;
  MeshView<Vtx> m;
  m.vertices = verts;
  DrawStats s;
  for (auto _ : state) {
    fb.clear_depth(1.0f);
    s = p.draw(fb, st, m, PassVS{}, FS{});
  }
  state.counters["tris/s"] = benchmark::Counter(static_cast<double>(count), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(s.fragments) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_SmallTriangles(benchmark::State& state) { run_triangles<ColorFS>(state, 10.0, 20000, true); }

// The shadow-map pass of the bunny scene in miniature (bench/RESULTS.md, issue 8): depth only,
// glPolygonOffset(1.5, 64), no culling, into a 2048^2 D32F target; 4000 triangles of about
// 400 px at random depths, so about half the fragments fail the depth test.
void BM_ShadowMapDepth(benchmark::State& state) {
  constexpr int kMap = 2048;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), ua(0.0f, 6.2831853f);
  const float r = static_cast<float>(std::sqrt(400.0 / 1.3)) * 2.0f / kMap;
  std::vector<Vtx> verts;
  for (int i = 0; i < 4000; ++i) {
    const float cx = u(rng) * 0.5f, cy = u(rng) * 0.5f, a0 = ua(rng);   // the central quarter, overlapping
    for (int k = 0; k < 3; ++k) {
      const float a = a0 + static_cast<float>(k) * 2.0943951f;
      verts.push_back({glm::vec4(cx + r * std::cos(a), cy + r * std::sin(a), u(rng) * 0.5f, 1.0f), glm::vec3(0.5f)});
    }
  }
  Pipeline p({.threads = static_cast<int>(state.range(0))});
  FramebufferDesc d;
  d.width = d.height = kMap;
  d.color = {};
  d.stencil = false;
  Framebuffer fb(d);
  DrawState st;
  st.depth.test = true;
  st.raster.polygon_offset = true;
  st.raster.offset_factor = 1.5f;
  st.raster.offset_units = 64.0f;
  MeshView<Vtx> m;
  m.vertices = verts;
  DrawStats s;
  for (auto _ : state) {
    fb.clear_depth(1.0f);
    s = p.draw(fb, st, m, PassVS{}, NullFS{});
  }
  state.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(s.fragments) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}
void BM_LargeTriangles(benchmark::State& state) { run_triangles<ColorFS>(state, 20000.0, 200, true); }

template <class FS>
void run_fill(benchmark::State& state, bool color, bool stencil_only) {
  const auto verts = make_layers(8);
  Pipeline p({.threads = static_cast<int>(state.range(0))});
  Framebuffer fb(kW, kH);
  DrawState st;
  if (stencil_only) {
    st.stencil.test = true;
    st.stencil.front.dppass = StencilOp::IncrWrap;
    st.stencil.back.dppass = StencilOp::DecrWrap;
    st.color_mask[0] = ColorMask::none();
  } else {
    st.depth.test = true;
    st.depth.func = CompareFunc::Always;   // every layer passes: pure fill
    if (!color) st.color_mask[0] = ColorMask::none();
  }
  MeshView<Vtx> m;
  m.vertices = verts;
  DrawStats s;
  for (auto _ : state) s = p.draw(fb, st, m, PassVS{}, FS{});
  state.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(s.fragments) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_FillDepthOnly(benchmark::State& state) { run_fill<NullFS>(state, false, false); }
void BM_FillShaded(benchmark::State& state) { run_fill<ColorFS>(state, true, false); }
void BM_FillStencilOnly(benchmark::State& state) { run_fill<NullFS>(state, false, true); }

}  // namespace

BENCHMARK(BM_Vertices)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SmallTriangles)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LargeTriangles)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ShadowMapDepth)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FillDepthOnly)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FillShaded)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FillStencilOnly)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
