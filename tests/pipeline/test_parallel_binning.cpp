// The parallel front end (pipeline/draw.h): each chunk of primitives is set up and binned by
// whichever thread takes it, tiles are handed out heaviest first and, with several threads,
// as four 32x32 sub-tiles each. Per pixel the primitives must
// still land in submission order (design contract 1) however tiles are handed out (in row
// order, heaviest first, or in per-worker bands with stealing), so a soup of thousands of overlapping,
// order-dependent (alpha-blended, stencil-inverting) primitives, with a geometry shader and
// near / far / guard-band clipping, must give the same bytes for any thread count, with the tile
// order and split options on and off, and as with one front-end chunk (a DrawRecord forces one).
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <random>
#include <span>
#include <thread>
#include <vector>

#include "pipeline/draw.h"
#include "pipeline/geometry.h"
#include "tests/support/frame_bytes.h"

using namespace penumbra;

namespace {

struct CV {
  glm::vec4 position;
  glm::vec4 color;
};
struct PassVS { CV operator()(const CV& v) const { return v; } };
struct ColorFS { glm::vec4 operator()(const CV& v, const FragCoord&) const { return v.color; } };

// Two triangles per input triangle: the input, and a copy pushed by a colour-dependent offset
// and scaled by 3 about its first vertex, so many copies reach past the guard band or the
// near and far planes and are clipped into several sub-triangles.
struct SplitGS {
  static constexpr Topology input = Topology::Triangles;
  static constexpr GeometryOutput output = GeometryOutput::TriangleStrip;
  static constexpr int max_vertices = 6;
  void operator()(std::span<const CV, 3> in, Emitter<CV>& out) const {
    for (const auto& v : in) out.emit(v);
    out.end_primitive();
    for (const auto& v : in) {
      CV c = v;
      c.position = in[0].position + 3.0f * (v.position - in[0].position);
      c.position.z += (v.color.r - 0.5f) * 2.0f * c.position.w;
      c.color = glm::vec4(v.color.b, v.color.r, v.color.g, 0.5f * v.color.a);
      out.emit(c);
    }
    out.end_primitive();
  }
};

struct Soup {
  std::vector<CV> triangles, lines, points;
};

// Seeded (mt19937 raw outputs: the same on every standard library). Triangles from a few
// pixels to several screens wide, w in [0.25, 2.25], z across the near and far planes.
Soup make_soup() {
  std::mt19937 g(20261217u);
  auto unit = [&] { return static_cast<float>(g() >> 8) * (1.0f / 16777216.0f); };
  auto color = [&] { return glm::vec4(unit(), unit(), unit(), 0.15f + 0.85f * unit()); };
  Soup s;
  for (int i = 0; i < 6000; ++i) {
    const float cx = unit() * 2.6f - 1.3f, cy = unit() * 2.6f - 1.3f;
    const float size = i % 50 == 0 ? 4.0f : i % 7 == 0 ? 0.6f : 0.08f;
    for (int k = 0; k < 3; ++k) {
      const float w = 0.25f + 2.0f * unit();
      const float x = cx + size * (unit() - 0.5f), y = cy + size * (unit() - 0.5f), z = unit() * 2.4f - 1.2f;
      s.triangles.push_back({glm::vec4(x * w, y * w, z * w, w), color()});
    }
  }
  for (int i = 0; i < 1500; ++i) {
    const float w = 0.5f + unit();
    s.lines.push_back({glm::vec4((unit() * 2.4f - 1.2f) * w, (unit() * 2.4f - 1.2f) * w, (unit() * 1.8f - 0.9f) * w, w), color()});
    s.points.push_back({glm::vec4((unit() * 2.2f - 1.1f) * w, (unit() * 2.2f - 1.1f) * w, (unit() * 1.8f - 0.9f) * w, w), color()});
  }
  return s;
}

struct Frame {
  testing_support::FrameBytes bytes;
  DrawStats stats;
};

Frame render(const Soup& soup, const PipelineOptions& opt, bool one_chunk) {
  constexpr int W = 333, H = 211;   // not a multiple of 64: partial tiles on two sides
  Framebuffer fb = testing_support::make_mrt_frame(W, H);
  DrawState st;
  st.depth.test = true;
  st.depth.func = CompareFunc::LEqual;
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::Invert;   // order-dependent with the blend below
  st.stencil.back.dppass = StencilOp::IncrWrap;
  st.stencil.front.dpfail = StencilOp::DecrWrap;
  st.blend[0].enable = true;
  st.blend[0].src_rgb = BlendFactor::SrcAlpha;
  st.blend[0].dst_rgb = BlendFactor::OneMinusSrcAlpha;
  st.blend[1].enable = true;
  st.blend[1].src_rgb = BlendFactor::SrcAlpha;
  st.blend[1].dst_rgb = BlendFactor::OneMinusSrcAlpha;
  st.blend[1].src_alpha = st.blend[1].dst_alpha = BlendFactor::One;
  Pipeline p(opt);
  DrawRecord rec;   // no pixel watched: it changes only the chunking of the front end
  if (one_chunk) p.set_record(&rec);
  Frame f;
  auto mesh = [](const std::vector<CV>& v, Topology t) {
    MeshView<CV> m;
    m.vertices = v;
    m.topology = t;
    return m;
  };
  f.stats += p.draw(fb, st, mesh(soup.triangles, Topology::Triangles), PassVS{}, ColorFS{});
  f.stats += p.draw(fb, st, mesh(soup.triangles, Topology::Triangles), PassVS{}, SplitGS{}, ColorFS{});
  st.raster.point_size = 3.0f;
  f.stats += p.draw(fb, st, mesh(soup.lines, Topology::LineStrip), PassVS{}, ColorFS{});
  f.stats += p.draw(fb, st, mesh(soup.points, Topology::Points), PassVS{}, ColorFS{});
  st.color_mask[0] = ColorMask::none();   // a depth + stencil-only draw takes the no-shader path
  st.color_mask[1] = ColorMask::none();
  st.depth.func = CompareFunc::Less;
  f.stats += p.draw(fb, st, mesh(soup.triangles, Topology::Triangles), PassVS{}, ColorFS{});
  f.bytes = testing_support::FrameBytes::of(fb);
  return f;
}

::testing::AssertionResult same_frame(const Frame& a, const Frame& b) {
  if (auto r = testing_support::same_bytes(a.bytes, b.bytes); !r) return r;
  const DrawStats &x = a.stats, &y = b.stats;
  if (x.fragments != y.fragments || x.fragments_passed != y.fragments_passed || x.depth_failed != y.depth_failed ||
      x.primitives_rasterized != y.primitives_rasterized || x.primitives_clipped != y.primitives_clipped ||
      x.tiles_touched != y.tiles_touched || x.quads != y.quads)
    return ::testing::AssertionFailure() << "statistics differ";
  return ::testing::AssertionSuccess();
}

}  // namespace

TEST(ParallelBinning, SubmissionOrderForAnyThreadCountAndChunking) {
  const Soup soup = make_soup();
  PipelineOptions o;
  o.threads = 1;
  const Frame ref = render(soup, o, /*one_chunk=*/true);
  // The soup exercises what it claims: many front-end chunks, a geometry shader, real clipping,
  // and enough overdraw that order matters.
  EXPECT_GT(ref.stats.primitives_assembled, 8u * 512u);
  EXPECT_GT(ref.stats.gs_invocations, 8u * 256u);
  EXPECT_GT(ref.stats.primitives_clipped, 500u);
  EXPECT_GT(ref.stats.fragments_passed, 200000u);
  EXPECT_GT(ref.stats.depth_failed, 10000u);
  // Three tile schedules: heaviest first (tile_affinity is then ignored), row order with
  // per-worker bands (tile_affinity), and plain row order.
  for (const int threads : {1, 2, 3, 8})
    for (const int schedule : {0, 1, 2})
      for (const bool split : {true, false})
        for (const bool one_chunk : {false, true}) {
          SCOPED_TRACE(testing::Message() << threads << " threads, schedule " << schedule << ", split_tiles " << split
                                          << ", one chunk " << one_chunk);
          o.threads = threads;
          o.largest_tiles_first = schedule == 0;
          o.tile_affinity = schedule == 1;
          o.split_tiles = split;
          EXPECT_TRUE(same_frame(render(soup, o, one_chunk), ref));
        }
}

TEST(ParallelBinning, TaskBandsHandOutEveryItemExactlyOnce) {
  // The claim behind PipelineOptions::tile_affinity and every ThreadPool::parallel_for: one
  // item from the front of the claimer's own band, else from the back of another band. Under
  // contention (more threads than bands' owners, empty and one-item bands) every item is
  // claimed once, and each claim made while items remain finds one.
  for (const std::vector<std::uint32_t>& cuts : {std::vector<std::uint32_t>{0, 5000, 5001, 5001, 9000, 12000},
                                                 std::vector<std::uint32_t>{0, 0, 0, 7}, std::vector<std::uint32_t>{0, 3000, 3000}}) {
    const int bands_n = static_cast<int>(cuts.size()) - 1;
    const std::uint32_t items = cuts.back();
    std::vector<TaskBand> bands(static_cast<std::size_t>(bands_n));
    for (int b = 0; b < bands_n; ++b) bands[static_cast<std::size_t>(b)].range.store(TaskBand::pack(cuts[b], cuts[b + 1]));
    std::vector<std::atomic<int>> claimed(items);
    std::atomic<std::uint32_t> calls{0};
    std::atomic<int> missed{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 8; ++t)
      threads.emplace_back([&, t] {
        const int worker = t % bands_n;
        while (calls.fetch_add(1) < items) {
          std::size_t item = 0;
          bool got = false;
          for (int k = 0; k < bands_n && !got; ++k) got = bands[static_cast<std::size_t>((worker + k) % bands_n)].claim(k == 0, item);
          if (!got) { ++missed; continue; }
          ++claimed[item];
        }
      });
    for (auto& th : threads) th.join();
    EXPECT_EQ(missed.load(), 0);
    for (std::uint32_t i = 0; i < items; ++i) ASSERT_EQ(claimed[i].load(), 1) << "item " << i;
  }
}

TEST(ParallelBinning, RepeatedRunsAtTwoThreadsAreIdentical) {
  // Scheduling races (which thread takes which chunk or tile) must never show.
  const Soup soup = make_soup();
  PipelineOptions o;
  o.threads = 2;
  const Frame ref = render(soup, o, false);
  for (int run = 0; run < 3; ++run) EXPECT_TRUE(same_frame(render(soup, o, false), ref));
}
