// Shadow-only silhouette LOD (report 1.3; scene::Object::shadow_mesh): the simplified bunny
// (`bunny --resolution N`) casts the shadow in every shadow pass, while the camera's passes draw
// the full mesh, so the receiver keeps its surface: the depth buffer is the full bunny's, byte
// for byte, and only the shadow moves, a little.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "shaders/camera_depth.h"
#include "scene/builtin.h"
#include <glm/matrix.hpp>

#include "shadows/frame.h"
#include "shadows/technique.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

constexpr int kW = 200, kH = 150;

Framebuffer render(const PreparedScene& ps, const std::string& algo) {
  const TechniqueInfo* info = find_technique(algo);
  EXPECT_NE(info, nullptr) << algo;
  std::unique_ptr<Technique> t = info->make();
  KnobValues kv;
  if (algo != "sv-zfail" && algo != "wedges") kv.set("--shadow-res", 1024);
  t->configure(kv);
  t->prepare(ps);
  Pipeline p(PipelineOptions{.threads = 2});
  Framebuffer fb = make_frame_buffer(kW, kH);
  FrameOptions fo;
  fo.width = kW;
  fo.height = kH;
  PassTimes times;
  FrameStats stats;
  TechniqueFrame f{p, fb, ps, fo, times, stats};
  t->render(f);
  return fb;
}

// Pixels of the floor (world y = 0 within depth rounding): where the bunny's cast shadow falls.
// The others with depth < 1 are the bunny itself.
std::vector<std::uint8_t> floor_pixels(const PreparedScene& ps, const std::vector<float>& depth) {
  const CameraMatrices cam = camera_matrices(ps.camera, kW, kH);
  const glm::mat4 inv = glm::inverse(cam.view_projection);
  std::vector<std::uint8_t> m(depth.size(), 0);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const float d = depth[static_cast<std::size_t>(y * kW + x)];
      if (!shaders::camera_depth::is_surface(d)) continue;
      const glm::vec4 ndc((static_cast<float>(x) + 0.5f) / static_cast<float>(kW) * 2.0f - 1.0f,
                          (static_cast<float>(y) + 0.5f) / static_cast<float>(kH) * 2.0f - 1.0f, shaders::camera_depth::ndc_z(d), 1.0f);
      const glm::vec4 w = inv * ndc;
      m[static_cast<std::size_t>(y * kW + x)] = std::abs(w.y / w.w) < 0.02f;
    }
  return m;
}

}  // namespace

TEST(ShadowLod, PreparedBunnyCastsWithTheLodAndReceivesWithTheFullMesh) {
  const PreparedScene full = prepare(scene::make_builtin_scene("bunny"));
  const PreparedScene lod = prepare(scene::make_builtin_scene("bunny", 400));
  ASSERT_EQ(full.objects.size(), lod.objects.size());
  const DrawableObject &f = full.objects.back(), &l = lod.objects.back();
  EXPECT_FALSE(f.has_lod());
  ASSERT_TRUE(l.has_lod());
  EXPECT_EQ(l.indices, f.indices);                       // receiver: the full mesh
  EXPECT_EQ(l.vertices.size(), f.vertices.size());
  EXPECT_LE(l.caster_indices().size() / 3, 400u);        // caster: the LOD
  EXPECT_EQ(l.silhouette_candidates, l.caster_indices().size() / 3);   // adjacency of the LOD
  EXPECT_EQ(f.silhouette_candidates, f.indices.size() / 3);
  EXPECT_TRUE(l.closed);
}

// For each pass family (shadow map with PCF, stencil volumes, wedges): the camera's depth is
// the full bunny's byte for byte; the visibility differs (the LOD casts). On the floor, the cast
// shadow moves by little: few of its pixels change by more than 0.05 and the mean change is
// small. On the bunny itself the full surface receives the shadow of a mesh that is not its
// own: where the LOD lies outside the full surface it shadows it (a self-shadowing error, the
// price of shadow-only LOD; large for the exact volumes). That part is printed here and
// measured in the bench's lod block (bench/RESULTS.md), not bounded.
TEST(ShadowLod, CameraDepthIsTheFullMeshAndTheShadowDiffersSlightly) {
  const PreparedScene full = prepare(scene::make_builtin_scene("bunny"));
  const PreparedScene lod = prepare(scene::make_builtin_scene("bunny", 1000));
  // The floor's pixels from a z-buffer frame (the volume techniques' infinite far plane maps
  // depth differently; every technique covers the same pixels with the same camera).
  const std::vector<std::uint8_t> on_floor = floor_pixels(full, render(full, "pcf").depth_data());
  for (const std::string algo : {"pcf", "sv-zfail", "wedges"}) {
    SCOPED_TRACE(algo);
    const Framebuffer a = render(full, algo), b = render(lod, algo);
    const std::vector<float> &da = a.depth_data(), &db = b.depth_data();
    ASSERT_EQ(da.size(), db.size());
    EXPECT_EQ(std::memcmp(da.data(), db.data(), da.size() * sizeof(float)), 0) << "camera depth differs";
    const std::vector<float> &va = a.color(1).floats(), &vb = b.color(1).floats();
    ASSERT_EQ(va.size(), vb.size());
    int floor_px = 0, floor_shadow = 0, floor_differ = 0, bunny_px = 0, bunny_differ = 0;
    double floor_sum = 0.0, bunny_sum = 0.0;
    for (std::size_t i = 0; i < va.size(); ++i) {
      if (!shaders::camera_depth::is_surface(da[i])) continue;
      const double e = std::abs(static_cast<double>(va[i]) - vb[i]);
      if (on_floor[i]) {
        ++floor_px;
        floor_shadow += va[i] < 0.5f;
        floor_differ += e > 0.05;
        floor_sum += e;
      } else {
        ++bunny_px;
        bunny_differ += e > 1e-3;
        bunny_sum += e;
      }
    }
    const double floor_mae = floor_sum / floor_px, bunny_mae = bunny_sum / bunny_px;
    std::printf("%s: floor %d px (%d in shadow), %d differ by > 0.05, MAE %.5f; bunny %d px, %d differ, MAE %.5f\n", algo.c_str(), floor_px,
                floor_shadow, floor_differ, floor_mae, bunny_px, bunny_differ, bunny_mae);
    ASSERT_GT(floor_shadow, 300);
    ASSERT_GT(bunny_px, 1000);
    EXPECT_GT(bunny_differ, 0);                         // the LOD casts
    EXPECT_GT(floor_mae, 0.0);
    EXPECT_LT(floor_differ, floor_shadow / 5);          // the cast shadow moves at its edges only
    EXPECT_LT(floor_mae, 0.003);                        // measured 0.0006 .. 0.0008
  }
}
