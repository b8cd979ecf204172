// The fragment shader's memory hint (fs_prefetches, pipeline/draw.h; issue 8): a shader with
// `void prefetch(const V&) const` is told the varyings of every covered lane of a quad before
// the first of them is shaded, exactly once per lane, with the same values the shader then
// receives; and the hint changes no byte of the output.
#include <gtest/gtest.h>

#include <random>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/draw.h"

using namespace penumbra;

namespace {

struct Vtx {
  glm::vec4 clip;
};
struct ColV {
  glm::vec4 position;
  glm::vec3 color;
};
struct ColorVS {
  ColV operator()(const Vtx& v) const {
    return {v.clip, glm::vec3(v.clip.x * 0.5f + 0.5f, v.clip.y * 0.5f + 0.5f, v.clip.z * 0.5f + 0.5f)};
  }
};

// What the hint and the shader saw, in call order (one thread, so one order).
struct Event {
  bool prefetch;
  glm::vec3 color;
};
std::vector<Event>* g_log = nullptr;

template <bool kQuad>
struct LoggingFS;
template <>
struct LoggingFS<false> {
  glm::vec4 operator()(const ColV& in, const FragCoord&) const {
    if (g_log) g_log->push_back({false, in.color});
    return glm::vec4(in.color, 1.0f);
  }
  void prefetch(const ColV& in) const {
    if (g_log) g_log->push_back({true, in.color});
  }
};
template <>
struct LoggingFS<true> {
  glm::vec4 operator()(const ColV& in, const FragCoord&, const Quad<ColV>& q) const {
    if (g_log) g_log->push_back({false, in.color});
    return glm::vec4(in.color, 0.5f + 8.0f * q.dfdx().color.x);
  }
  void prefetch(const ColV& in) const {
    if (g_log) g_log->push_back({true, in.color});
  }
};
// The same shaders without the hint.
struct PlainFS {
  glm::vec4 operator()(const ColV& in, const FragCoord&) const { return glm::vec4(in.color, 1.0f); }
};
struct PlainQuadFS {
  glm::vec4 operator()(const ColV& in, const FragCoord&, const Quad<ColV>& q) const {
    return glm::vec4(in.color, 0.5f + 8.0f * q.dfdx().color.x);
  }
};

static_assert(detail::fs_prefetches<LoggingFS<false>, ColV> && detail::fs_prefetches<LoggingFS<true>, ColV>);
static_assert(!detail::fs_prefetches<PlainFS, ColV> && !detail::fs_prefetches<PlainQuadFS, ColV>);

std::vector<Vtx> random_triangles(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-1.2f, 1.2f), size(0.02f, 0.6f), depth(-0.9f, 0.9f), w(0.5f, 2.0f);
  std::vector<Vtx> v;
  for (int i = 0; i < n; ++i) {
    const float cx = pos(rng), cy = pos(rng), r = size(rng);
    for (int k = 0; k < 3; ++k) {
      const float ww = w(rng);
      v.push_back({glm::vec4((cx + r * pos(rng)) * ww, (cy + r * pos(rng)) * ww, depth(rng) * ww, ww)});
    }
  }
  return v;
}

template <class FS>
Framebuffer render(const std::vector<Vtx>& tris, int threads, DrawStats* stats = nullptr) {
  Framebuffer fb(97, 83);
  fb.clear_color(0, glm::vec4(0.0f));
  fb.clear_depth(1.0f);
  Pipeline p(PipelineOptions{.threads = threads});
  MeshView<Vtx> mesh;
  mesh.vertices = tris;
  DrawState st;   // depth test off: every covered lane is shaded
  const DrawStats s = p.draw(fb, st, mesh, ColorVS{}, FS{});
  if (stats) *stats = s;
  return fb;
}

bool same(const glm::vec3& a, const glm::vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

// The log is a sequence of groups, one per quad: k >= 1 hints, then k shader calls with the
// same varyings in the same order.
template <bool kQuad>
void expect_hint_before_each_quad() {
  const std::vector<Vtx> tris = random_triangles(60, 7u + (kQuad ? 1u : 0u));
  std::vector<Event> log;
  g_log = &log;
  DrawStats stats;
  render<LoggingFS<kQuad>>(tris, 1, &stats);
  g_log = nullptr;
  ASSERT_GT(stats.fragments_shaded, 1000u);
  std::size_t i = 0, groups = 0, shaded = 0;
  while (i < log.size()) {
    std::size_t k = 0;
    while (i + k < log.size() && log[i + k].prefetch) ++k;
    ASSERT_GE(k, 1u) << "a shader call at event " << i << " had no hint before it";
    ASSERT_LE(k, 4u) << "more hints than lanes in a quad at event " << i;
    ASSERT_LE(i + 2 * k, log.size());
    for (std::size_t l = 0; l < k; ++l) {
      ASSERT_FALSE(log[i + k + l].prefetch) << "event " << i + k + l;
      ASSERT_TRUE(same(log[i + l].color, log[i + k + l].color)) << "lane " << l << " of the quad at event " << i;
    }
    i += 2 * k;
    shaded += k;
    ++groups;
  }
  EXPECT_EQ(shaded, stats.fragments_shaded);
  EXPECT_EQ(groups, stats.quads);
}

}  // namespace

TEST(PrefetchHook, EveryCoveredLaneIsHintedBeforeItsQuadIsShaded) {
  expect_hint_before_each_quad<false>();
}

TEST(PrefetchHook, EveryCoveredLaneIsHintedBeforeItsQuadIsShadedWithDerivatives) {
  expect_hint_before_each_quad<true>();
}

TEST(PrefetchHook, TheHintChangesNoByte) {
  const std::vector<Vtx> tris = random_triangles(300, 11u);
  auto bytes = [](const Framebuffer& fb) { return std::make_pair(fb.color(0).rgba8(), fb.color(0).floats()); };
  for (int threads : {1, 2}) {
    const auto hinted = bytes(render<LoggingFS<false>>(tris, threads)), plain = bytes(render<PlainFS>(tris, threads));
    EXPECT_FALSE(hinted.first.empty() && hinted.second.empty());
    EXPECT_EQ(hinted, plain);
    EXPECT_EQ(bytes(render<LoggingFS<true>>(tris, threads)), bytes(render<PlainQuadFS>(tris, threads)));
  }
}
