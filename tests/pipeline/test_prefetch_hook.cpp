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
#include "tests/support/clip_triangles.h"

using namespace penumbra;

namespace {

using Vtx = testing_support::ClipVertex;
using ColV = testing_support::ColorVaryings;
using ColorVS = testing_support::ClipColorVS;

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


template <class FS>
Framebuffer render(const std::vector<Vtx>& tris, int threads, DrawStats* stats = nullptr) {
  return testing_support::render_clip_triangles<FS>(tris, threads, stats);   // depth test off: every covered lane is shaded
}
using testing_support::same_vec3;

// The log is a sequence of groups, one per quad: k >= 1 hints, then k shader calls with the
// same varyings in the same order.
template <bool kQuad>
void expect_hint_before_each_quad() {
  const std::vector<Vtx> tris = testing_support::random_clip_triangles(60, 7u + (kQuad ? 1u : 0u));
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
      ASSERT_TRUE(same_vec3(log[i + l].color, log[i + k + l].color)) << "lane " << l << " of the quad at event " << i;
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
  const std::vector<Vtx> tris = testing_support::random_clip_triangles(300, 11u);
  auto bytes = [](const Framebuffer& fb) { return std::make_pair(fb.color(0).rgba8(), fb.color(0).floats()); };
  for (int threads : {1, 2}) {
    const auto hinted = bytes(render<LoggingFS<false>>(tris, threads)), plain = bytes(render<PlainFS>(tris, threads));
    EXPECT_FALSE(hinted.first.empty() && hinted.second.empty());
    EXPECT_EQ(hinted, plain);
    EXPECT_EQ(bytes(render<LoggingFS<true>>(tris, threads)), bytes(render<PlainQuadFS>(tris, threads)));
  }
}
