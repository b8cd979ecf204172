// Clears spread over the pipeline's threads (Pipeline::clear_color / clear_depth / clear_stencil,
// Pipeline::parallel_for): the same bytes and the same touched-tile bookkeeping as the serial
// Framebuffer::clear_* for 1, 2, 3 and 8 threads, under scissors, masks and touched-only clears
// (design contract 1); and the depth-to-texture copy on the same threads (Pipeline::copy_depth).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "pipeline/draw.h"
#include "pipeline/texture.h"

using namespace penumbra;

namespace {

// 200 x 130: partial 64x64 tiles on the right and top, and rows that do not divide into pieces.
constexpr int kW = 200, kH = 130;

Framebuffer make_fb() {
  FramebufferDesc d;
  d.width = kW;
  d.height = kH;
  d.color = {ColorFormat::RGBA8, ColorFormat::R32F, ColorFormat::RGBA32F};
  Framebuffer fb(d);
  fb.set_clear_touched_only(true);
  return fb;
}

// Every byte different from every clear value used below, so a pixel a clear misses shows.
void poke_pattern(Framebuffer& fb, int salt) {
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const float v = static_cast<float>((x * 7 + y * 13 + salt) % 97) / 128.0f + 0.125f;
      fb.color(0).store(x, y, glm::vec4(v, 1.0f - v, 0.5f * v, 0.75f));
      fb.color(1).store(x, y, glm::vec4(v));
      fb.color(2).store(x, y, glm::vec4(v, 2.0f * v, 3.0f * v, v));
      fb.depth(x, y) = v;
      fb.stencil(x, y) = static_cast<std::uint8_t>(0x5A ^ ((x + y + salt) & 0xFF));
    }
}

void expect_same(const Framebuffer& a, const Framebuffer& b) {
  EXPECT_TRUE(a.color(0).rgba8() == b.color(0).rgba8()) << "target 0";
  for (int t : {1, 2}) {
    const auto& x = a.color(t).floats();
    const auto& y = b.color(t).floats();
    ASSERT_EQ(x.size(), y.size());
    EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(float)), 0) << "target " << t;
  }
  EXPECT_TRUE(a.depth_data() == b.depth_data()) << "depth";
  EXPECT_TRUE(a.stencil_data() == b.stencil_data()) << "stencil";
  EXPECT_EQ(a.tiles_cleared(), b.tiles_cleared()) << "touched-tile bookkeeping";
}

// One sequence of clears, run through `clear` (serial or the pipeline's): whole clears (the
// first ones whole buffers, later ones only the tiles marked since), a scissored clear, masked
// clears, then marks and whole clears again.
template <class Clear>
void run_sequence(Framebuffer& fb, Clear&& clear) {
  poke_pattern(fb, 0);
  clear.color(fb, 0, glm::vec4(0.25f, 0.5f, 0.75f, 1.0f), nullptr);
  clear.color(fb, 1, glm::vec4(1.0f), nullptr);
  clear.color(fb, 2, glm::vec4(0.0f), nullptr);
  clear.depth(fb, 1.0f, nullptr);
  clear.stencil(fb, 0, nullptr);
  // Pokes inside a few tiles, marked, then whole clears to the same values: touched only.
  poke_pattern(fb, 1);
  for (const auto& [tx, ty] : {std::pair{0, 0}, std::pair{3, 0}, std::pair{1, 1}, std::pair{2, 2}, std::pair{3, 2}})
    fb.mark_touched(0xFFFFFFFFu, tx, ty);
  clear.color(fb, 0, glm::vec4(0.25f, 0.5f, 0.75f, 1.0f), nullptr);
  clear.color(fb, 2, glm::vec4(0.0f), nullptr);
  clear.depth(fb, 1.0f, nullptr);
  clear.stencil(fb, 0, nullptr);
  // Scissored and masked clears (partial: they mark their rectangle).
  poke_pattern(fb, 2);
  DrawState st;
  st.raster.scissor_test = true;
  st.raster.scissor = Rect{13, 7, 171, 101};
  st.color_mask[0] = ColorMask{0x5};
  st.stencil.front.write_mask = 0x0F;
  clear.color(fb, 0, glm::vec4(0.9f, 0.1f, 0.3f, 0.2f), &st);
  clear.color(fb, 1, glm::vec4(0.5f), &st);
  clear.depth(fb, 0.25f, &st);
  clear.stencil(fb, 0xC3, &st);
  DrawState wide;   // all channels, a scissor wider than the buffer on one side
  wide.raster.scissor_test = true;
  wide.raster.scissor = Rect{150, -20, 400, 90};
  clear.color(fb, 2, glm::vec4(0.125f, 0.25f, 0.5f, 1.0f), &wide);
  clear.stencil(fb, 0x11, &wide);
  // Whole clears after partial ones: the values differ from the last full clear's for some.
  clear.color(fb, 1, glm::vec4(1.0f), nullptr);
  clear.depth(fb, 1.0f, nullptr);
}

struct SerialClears {
  void color(Framebuffer& fb, int t, glm::vec4 c, const DrawState* st) { fb.clear_color(t, c, st); }
  void depth(Framebuffer& fb, float d, const DrawState* st) { fb.clear_depth(d, st); }
  void stencil(Framebuffer& fb, std::uint8_t s, const DrawState* st) { fb.clear_stencil(s, st); }
};

struct PipelineClears {
  Pipeline* p;
  void color(Framebuffer& fb, int t, glm::vec4 c, const DrawState* st) { p->clear_color(fb, t, c, st); }
  void depth(Framebuffer& fb, float d, const DrawState* st) { p->clear_depth(fb, d, st); }
  void stencil(Framebuffer& fb, std::uint8_t s, const DrawState* st) { p->clear_stencil(fb, s, st); }
};

}  // namespace

TEST(ParallelClears, SameBytesAsSerialClearsForAnyThreadCount) {
  Framebuffer ref = make_fb();
  run_sequence(ref, SerialClears{});
  for (int threads : {1, 2, 3, 8}) {
    SCOPED_TRACE(threads);
    Pipeline p(PipelineOptions{.threads = threads});
    Framebuffer fb = make_fb();
    run_sequence(fb, PipelineClears{&p});
    expect_same(ref, fb);
  }
}

// A 1920x1080 whole clear becomes many pieces (the case the parallel split is for); its bytes
// match the serial clear over a buffer whose old contents differ everywhere.
TEST(ParallelClears, FullHdWholeClearsMatchSerial) {
  FramebufferDesc d;
  d.width = 1920;
  d.height = 1080;
  d.color = {ColorFormat::RGBA32F};
  Framebuffer a(d), b(d);
  for (Framebuffer* fb : {&a, &b}) {
    for (int y = 0; y < d.height; y += 3)
      for (int x = 0; x < d.width; x += 5) {
        fb->color(0).store(x, y, glm::vec4(0.5f));
        fb->depth(x, y) = 0.5f;
        fb->stencil(x, y) = 7;
      }
  }
  a.clear_color(0, glm::vec4(0.1f, 0.2f, 0.3f, 0.4f));
  a.clear_depth(0.75f);
  a.clear_stencil(3);
  Pipeline p(PipelineOptions{.threads = 3});
  p.clear_color(b, 0, glm::vec4(0.1f, 0.2f, 0.3f, 0.4f));
  p.clear_depth(b, 0.75f);
  p.clear_stencil(b, 3);
  EXPECT_TRUE(a.color(0).floats() == b.color(0).floats());
  EXPECT_TRUE(a.depth_data() == b.depth_data());
  EXPECT_TRUE(a.stencil_data() == b.stencil_data());
}

TEST(ParallelClears, ParallelForRunsEveryIndexOnceAndReturnsWhenDone) {
  for (int threads : {1, 2, 3, 8}) {
    SCOPED_TRACE(threads);
    Pipeline p(PipelineOptions{.threads = threads});
    for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{7}, std::size_t{1000}}) {
      std::vector<std::atomic<int>> hits(n);
      p.parallel_for(n, [&](std::size_t i) { hits[i].fetch_add(1); }, draw_profile::kClear);
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(hits[i].load(), 1) << i;
    }
  }
}

// Pipeline::copy_depth copies bands of rows on the pipeline's threads: every texel equals the
// depth buffer's, for heights that are and are not multiples of the band, at any thread count
// (a band dropped or shifted fails here).
TEST(ParallelClears, DepthToTextureCopyOnThreadsEqualsTheBuffer) {
  for (const auto& [w, h] : {std::pair{2048, 64 * 5 + 17}, std::pair{333, 211}, std::pair{64, 64}, std::pair{7, 1}}) {
    FramebufferDesc d;
    d.width = w;
    d.height = h;
    d.color = {};
    Framebuffer fb(d);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) fb.depth(x, y) = static_cast<float>((x * 7 + y * 13) % 1021) / 1021.0f;
    for (int threads : {1, 2, 3, 8}) {
      Pipeline p(PipelineOptions{.threads = threads});
      Texture2D t(TextureFormat::Depth32F, 1, 1);
      p.copy_depth(t, fb);
      ASSERT_EQ(t.width(), w);
      ASSERT_EQ(t.height(), h);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          ASSERT_EQ(t.fetch(x, y).x, fb.depth(x, y)) << w << "x" << h << " texel " << x << "," << y << ", " << threads << " threads";
      EXPECT_EQ(std::memcmp(t.data(), Texture2D::from_depth(fb).data(), static_cast<std::size_t>(w) * h * sizeof(float)), 0);
    }
  }
}

TEST(ParallelClears, ColorToTextureCopyOnThreadsEqualsTheTarget) {
  // Pipeline::copy_color converts bands of rows on the pipeline's threads: every texel equals
  // the target's value (RGBA8 widened by 1/255, floats as stored), the bytes equal from_color's,
  // and a second copy of the same shape keeps the texture's storage.
  for (const ColorFormat f : {ColorFormat::RGBA8, ColorFormat::RGBA32F, ColorFormat::R32F})
    for (const auto& [w, h] : {std::pair{333, 211}, std::pair{40, 64 * 3 + 5}, std::pair{64, 64}, std::pair{7, 1}}) {
      ColorTarget c(f, w, h);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const float v = static_cast<float>((x * 7 + y * 13) % 1021) / 1021.0f;
          c.store(x, y, glm::vec4(v, 1.0f - v, 0.25f * v, 0.5f + 0.5f * v));
        }
      const std::size_t n = static_cast<std::size_t>(w) * h * static_cast<std::size_t>(c.channels());
      const Texture2D ref = Texture2D::from_color(c);
      for (int threads : {1, 2, 3, 8}) {
        SCOPED_TRACE(testing::Message() << to_string(f) << " " << w << "x" << h << ", " << threads << " threads");
        Pipeline p(PipelineOptions{.threads = threads});
        Texture2D t(TextureFormat::Depth32F, 1, 1);
        p.copy_color(t, c);
        ASSERT_EQ(t.width(), w);
        ASSERT_EQ(t.height(), h);
        ASSERT_EQ(t.channels(), c.channels());
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x) {
            const glm::vec4 want = c.load(x, y), got = t.fetch(x, y);
            for (int k = 0; k < c.channels(); ++k) ASSERT_EQ(got[k], want[k]) << "texel " << x << "," << y << " channel " << k;
          }
        EXPECT_EQ(std::memcmp(t.data(), ref.data(), n * sizeof(float)), 0);
        const float* storage = t.data();
        p.copy_color(t, c);
        EXPECT_EQ(t.data(), storage) << "a second copy of the same shape reallocated";
      }
    }
}
