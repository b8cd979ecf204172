// The fragment shader's per-quad scratch (fs_shares_quad, pipeline/draw.h; issue 8): a shader
// with `using QuadShared = T` gets one value-initialized T per 2x2 quad, the same object for
// each shaded lane of that quad and a fresh one for the next quad (per fragment for lines and
// points); and a shader that fills it lazily writes the same bytes as the same shader
// computing everything per lane.
#include <gtest/gtest.h>

#include <map>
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

// What a quad shares: a value of lanes 0, 1, 2 only (like the receiver-plane gradient), which
// a lane would otherwise compute for itself.
glm::vec3 quad_value(const Quad<ColV>& q) {
  return (q.lane[1].color - q.lane[0].color) * 3.0f + (q.lane[2].color - q.lane[0].color) * 5.0f + q.lane[0].color;
}

struct Share {
  int fills = 0;                // how often quad_value ran into this object
  int lanes = 0;                // lanes that used it
  glm::ivec2 quad{-1, -1};      // the pixel / 2 of the first lane that used it
  glm::vec3 value{0.0f};
};

struct Use {
  const Share* share;
  glm::ivec2 quad;
  int fills;
  int lanes;                    // Share::lanes after this use
  glm::vec3 value, expected;
};
std::vector<Use>* g_uses = nullptr;

glm::vec4 shade(const ColV& in, const glm::vec3& value) { return glm::vec4(in.color * 0.25f + value * 0.5f, 1.0f); }

struct SharingFS {
  using QuadShared = Share;
  glm::vec4 operator()(const ColV& in, const FragCoord& f, const Quad<ColV>& q, Share& s) const {
    if (s.fills == 0) {   // lazily, by the first lane that needs it
      s.value = quad_value(q);
      ++s.fills;
      s.quad = f.pixel / 2;
    }
    ++s.lanes;
    if (g_uses) g_uses->push_back({&s, f.pixel / 2, s.fills, s.lanes, s.value, quad_value(q)});
    return shade(in, s.value);
  }
};
// The same shader without the hook: every lane computes the quad's value itself.
struct PlainFS {
  glm::vec4 operator()(const ColV& in, const FragCoord&, const Quad<ColV>& q) const { return shade(in, quad_value(q)); }
};

static_assert(detail::fs_shares_quad<SharingFS, ColV> && !detail::fs_shares_quad<PlainFS, ColV>);
static_assert(detail::FragmentStage<ColV, SharingFS>::kWantsQuad && detail::FragmentStage<ColV, SharingFS>::kSharesQuad);
static_assert(std::is_same_v<detail::FragmentStage<ColV, PlainFS>::QuadShared, detail::NoQuadShared>);


// render(verts, topology, threads, depth test): the shared hook-test scene's draw.
template <class FS>
Framebuffer render(const std::vector<Vtx>& verts, Topology topo, int threads, bool depth_test, DrawStats* stats = nullptr) {
  return testing_support::render_clip_triangles<FS>(verts, threads, stats, topo, depth_test);
}
using testing_support::same_vec3;

}  // namespace

// Triangles, depth test off (every covered lane is shaded): the uses come in groups, one per
// quad, of 1 .. 4 lanes that all see the same object, filled once, from the first lane, with
// the value of their own quad; the next quad gets a fresh object (fills restarts at 0).
TEST(QuadShared, OneFreshObjectPerQuadFilledOnceAndSeenByEveryLane) {
  const std::vector<Vtx> tris = testing_support::random_clip_triangles(60, 21u);
  std::vector<Use> uses;
  g_uses = &uses;
  DrawStats stats;
  render<SharingFS>(tris, Topology::Triangles, 1, false, &stats);
  g_uses = nullptr;
  ASSERT_GT(stats.fragments_shaded, 1000u);
  ASSERT_EQ(uses.size(), stats.fragments_shaded);
  std::size_t i = 0, groups = 0;
  while (i < uses.size()) {
    std::size_t k = 1;
    while (i + k < uses.size() && uses[i + k].share == uses[i].share && uses[i + k].quad == uses[i].quad) ++k;
    ASSERT_LE(k, 4u) << "more lanes than a quad has at use " << i;
    for (std::size_t l = 0; l < k; ++l) {
      const Use& u = uses[i + l];
      ASSERT_EQ(u.fills, 1) << "use " << i + l;
      ASSERT_EQ(u.lanes, static_cast<int>(l) + 1) << "use " << i + l << ": not the object the quad's earlier lanes used";
      ASSERT_TRUE(same_vec3(u.value, u.expected)) << "use " << i + l << ": a value of another quad";
      ASSERT_TRUE(same_vec3(u.value, uses[i].value));
    }
    i += k;
    ++groups;
  }
  EXPECT_EQ(groups, stats.quads);
}

// Lines and points have no neighbours: one fresh object per fragment.
TEST(QuadShared, LinesAndPointsGetOneObjectPerFragment) {
  for (Topology topo : {Topology::Lines, Topology::Points}) {
    const std::vector<Vtx> verts = testing_support::random_clip_triangles(40, 5u);
    std::vector<Use> uses;
    g_uses = &uses;
    DrawStats stats;
    render<SharingFS>(verts, topo, 1, false, &stats);
    g_uses = nullptr;
    ASSERT_GT(stats.fragments_shaded, 50u);
    ASSERT_EQ(uses.size(), stats.fragments_shaded);
    for (const Use& u : uses) {
      ASSERT_EQ(u.fills, 1);
      ASSERT_EQ(u.lanes, 1);
      ASSERT_TRUE(same_vec3(u.value, u.expected));
    }
  }
}

// The lazy share changes no byte: with the depth test on (lanes of a quad that fail it never
// run, so the first shaded lane can be any of the four) and off, 1 and 2 threads, triangles,
// lines and points.
TEST(QuadShared, SharingChangesNoByte) {
  const std::vector<Vtx> tris = testing_support::random_clip_triangles(300, 13u);
  auto bytes = [](const Framebuffer& fb) { return std::make_pair(fb.color(0).rgba8(), fb.color(0).floats()); };
  for (Topology topo : {Topology::Triangles, Topology::Lines, Topology::Points})
    for (bool depth : {false, true})
      for (int threads : {1, 2}) {
        DrawStats a, b;
        const auto shared = bytes(render<SharingFS>(tris, topo, threads, depth, &a));
        const auto plain = bytes(render<PlainFS>(tris, topo, threads, depth, &b));
        ASSERT_GT(a.fragments_shaded, 0u);
        EXPECT_EQ(a.fragments_shaded, b.fragments_shaded);
        EXPECT_FALSE(shared.first.empty() && shared.second.empty());
        EXPECT_EQ(shared, plain) << "topology " << static_cast<int>(topo) << " depth " << depth << " threads " << threads;
      }
}
