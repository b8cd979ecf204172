// `penumbra stress` (issue 9): the reduced matrix, every algorithm, every invariant; one test per
// axis so ctest can run them side by side. Plus the geometric helper against closed forms and the
// report formats.
#include <gtest/gtest.h>

#include <limits>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "app/stress_command.h"
#include "tests/scene/gltf_builder.h"
#include "scene/procedural.h"

using namespace penumbra;
using namespace penumbra::app;

namespace {

// Runs the quick matrix's points of one axis through every algorithm and the coverage checks,
// without a time limit: the tests assert the invariants' outcomes, the time limit is the command's
// (`penumbra stress --time-limit`).
void run_axis(const std::string& axis) {
  const auto pts = stress_matrix(true);
  int n = 0;
  for (const auto& pt : pts) {
    if (pt.axis != axis) continue;
    ++n;
    const StressResult c = run_coverage_point(pt, 2);
    for (const auto& f : c.failures) ADD_FAILURE() << axis << ":" << pt.label << " [coverage] " << f;
    for (const auto& a : algorithm_names()) {
      const StressResult r = run_stress_point(pt, a, 2);
      for (const auto& f : r.failures) ADD_FAILURE() << axis << ":" << pt.label << " [" << a << "] " << f;
    }
  }
  EXPECT_GT(n, 0) << "no points on axis " << axis;
}

}  // namespace

TEST(StressMatrix, Scale) { run_axis("scale"); }
TEST(StressMatrix, Light) { run_axis("light"); }
TEST(StressMatrix, Camera) { run_axis("camera"); }
TEST(StressMatrix, Projection) { run_axis("projection"); }
TEST(StressMatrix, Geometry) { run_axis("geometry"); }
TEST(StressMatrix, Resolution) { run_axis("resolution"); }

// Regression (issue 9): the full matrix's 1001x733 base scene had one pixel, (692, 362), where
// z-fail counted -1 and z-pass 0: on the caster's camera silhouette, the front cap of a
// light-facing triangle seen from behind interpolated one ulp in front of the visible triangle.
// Volume faces now carry kVolumeOffsetUnits of polygon offset, so ties resolve behind the surface.
TEST(StressMatrix, ZPassEqualsZFailAtTheCameraSilhouetteTie) {
  const auto pts = stress_matrix(false);
  const auto it = std::find_if(pts.begin(), pts.end(), [](const StressPoint& p) { return p.label == "1001x733"; });
  ASSERT_NE(it, pts.end());
  const StressResult r = run_stress_point(*it, "sv-zpass", 2);
  EXPECT_TRUE(r.zpass_valid);
  for (const auto& f : r.failures) ADD_FAILURE() << f;
}

TEST(StressMatrix, CoversEveryAxisOfTheIssue) {
  std::set<std::string> axes, labels;
  for (const auto& p : stress_matrix(true)) {
    axes.insert(p.axis);
    labels.insert(p.label);
  }
  EXPECT_EQ(axes, (std::set<std::string>{"scale", "light", "camera", "projection", "geometry", "resolution"}));
  for (const char* l : {"0.001", "10000", "inside-volume", "inside-caster", "near-cuts-volume", "near-cuts-caster",
                        "sv-far=clamp", "near=0.0001", "near=10", "zero-area", "t-junction-open", "needles",
                        "edge-at-light", "long-edges", "open-quad", "three-triangle-edge", "coords-1e6", "16x16", "17x13"})
    EXPECT_TRUE(labels.count(l) > 0) << l;
}

// A unit square caster at y = 1 (facing up) under a point light at (0, 5, 0): the volume below it
// is the square's projection from the light, |x|, |z| < 0.5 (5 - y) / 4 for y < 1.
TEST(StressGeometry, InShadowVolumeMatchesTheProjectedSquare) {
  scene::Scene s;
  scene::Object q;
  q.mesh = scene::make_plane(1.0f, 1);
  q.transform = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 1.0f, 0.0f));
  s.objects.push_back(q);
  s.light.position = glm::vec3(0.0f, 5.0f, 0.0f);
  // At y = 0 the shadow's half width is 0.625.
  EXPECT_TRUE(in_shadow_volume(s, glm::dvec3(0.0, 0.0, 0.0)));
  EXPECT_TRUE(in_shadow_volume(s, glm::dvec3(0.6, 0.0, -0.6)));
  EXPECT_FALSE(in_shadow_volume(s, glm::dvec3(0.65, 0.0, 0.0)));
  EXPECT_FALSE(in_shadow_volume(s, glm::dvec3(0.0, 0.0, -0.65)));
  // Above the caster, between it and the light: outside.
  EXPECT_FALSE(in_shadow_volume(s, glm::dvec3(0.0, 2.0, 0.0)));
  // Turned away from the light (facing down): open casters are two-sided (DrawableObject::
  // two_sided), so the volume is the same.
  s.objects[0].transform = glm::rotate(s.objects[0].transform, glm::radians(180.0f), glm::vec3(1, 0, 0));
  EXPECT_TRUE(in_shadow_volume(s, glm::dvec3(0.0, 0.0, 0.0)));
  EXPECT_TRUE(in_shadow_volume(s, glm::dvec3(0.6, 0.0, -0.6)));
  EXPECT_FALSE(in_shadow_volume(s, glm::dvec3(0.65, 0.0, 0.0)));
  // Directional light straight down: the shadow is the square itself at every depth.
  s.objects[0].transform = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 1.0f, 0.0f));
  s.light.type = scene::LightType::Directional;
  s.light.direction = glm::vec3(0.0f, -1.0f, 0.0f);
  EXPECT_TRUE(in_shadow_volume(s, glm::dvec3(0.45, -100.0, 0.45)));
  EXPECT_FALSE(in_shadow_volume(s, glm::dvec3(0.55, -100.0, 0.0)));
}

// The z-pass check runs only where it must hold: the points with the eye in a volume or the near
// plane through one are recognized, the ordinary ones are not.
TEST(StressGeometry, ZPassValidityOfCameraPoints) {
  for (const auto& pt : stress_matrix(true)) {
    if (pt.axis != "camera") continue;
    const StressResult r = run_stress_point(pt, "sv-zpass", 2);
    const bool expect_valid = pt.label == "far" || pt.label == "close";  // near-cuts-caster: the near rectangle is inside the caster
    EXPECT_EQ(r.zpass_valid, expect_valid) << pt.label;
  }
}

// The time limit belongs to the command: without one (0, the tests' form) no "time:" failure can
// arise whatever the machine's load; with one, a run past it fails naming the limit. A limit of
// a microsecond is past for any render, so the outcome does not depend on how fast this machine is.
// Soft techniques fail a point whose penumbra-region error passes the bound (issue 24: the
// matrix fails on the accuracy bounds, not only notes them).
TEST(StressPenumbra, RegionErrorAboveTheBoundFailsThePoint) {
  shadows::ErrorMetrics m;
  m.pixels = 200;
  m.mae = penumbra_region_bound("wedges", "base") + 0.01;
  const auto f = penumbra_region_failure("wedges", "base", m);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->rfind("truth: penumbra-region mae ", 0), 0u) << *f;
  m.mae = penumbra_region_bound("wedges", "base");
  EXPECT_FALSE(penumbra_region_failure("wedges", "base", m).has_value());
  m.mae = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(penumbra_region_failure("accum", "base", m).has_value());
  m.mae = 0.9;
  m.pixels = kMinPenumbraPixels - 1;   // too few pixels to judge
  EXPECT_FALSE(penumbra_region_failure("pcss", "base", m).has_value());
  m.pixels = 1000;
  EXPECT_FALSE(penumbra_region_failure("pcss", "near=0.0001", m).has_value());   // the truth is off there
  EXPECT_FALSE(penumbra_region_failure("sv-zfail", "base", m).has_value());      // hard: checked otherwise
  EXPECT_TRUE(penumbra_region_failure("pcss", "base", m).has_value());
  EXPECT_GT(penumbra_region_bound("pcss", "three-triangle-edge"), penumbra_region_bound("pcss", "base"));
  // And the matrix measures the region for every soft technique on a point that has one.
  const auto pts = stress_matrix(true);
  int measured = 0;
  for (const auto& pt : pts) {
    if (pt.label != "long-edges") continue;
    for (const char* a : {"wedges", "pcss", "accum"}) {
      const StressResult r = run_stress_point(pt, a, 2);
      ASSERT_TRUE(r.penumbra_error.has_value()) << a;
      EXPECT_GE(r.penumbra_error->pixels, kMinPenumbraPixels) << a;
      EXPECT_LE(r.penumbra_error->mae, penumbra_region_bound(a, pt.label)) << a;
      ++measured;
    }
  }
  EXPECT_EQ(measured, 3);
}

TEST(StressTimeLimit, OnlyAGivenLimitFailsARun) {
  const auto pts = stress_matrix(true);
  ASSERT_FALSE(pts.empty());
  const StressPoint& pt = pts.front();
  const StressResult free = run_stress_point(pt, "none", 1);
  EXPECT_TRUE(free.ok()) << free.failures.front();
  EXPECT_TRUE(std::isfinite(free.ms) && free.ms >= 0.0) << free.ms;
  const StressResult limited = run_stress_point(pt, "none", 1, 1e-6);
  ASSERT_EQ(limited.failures.size(), 1u);
  EXPECT_EQ(limited.failures[0].rfind("time: ", 0), 0u) << limited.failures[0];
  EXPECT_NE(limited.failures[0].find(" s over the limit of 1e-06 s"), std::string::npos) << limited.failures[0];
}

TEST(StressTimeLimit, RunStressRefusesANegativeLimit) {
  StressOptions o;
  o.quick = true;
  o.time_limit_s = -1.0;
  try {
    run_stress(o);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "stress: the time limit must be a finite number of seconds >= 0 (got -1)");
  }
}

TEST(StressReport, FormatsNameEveryRunAndFailure) {
  StressReport r;
  r.points = 1;
  StressResult ok;
  ok.axis = "scale";
  ok.label = "1";
  ok.algo = "pcf";
  StressResult bad = ok;
  bad.algo = "sv-zfail";
  bad.failures.push_back("finite: 3 non-finite depth pixels");
  r.results = {ok, bad};
  EXPECT_EQ(r.failures(), 1u);
  const std::string md = stress_markdown(r, "penumbra stress --quick");
  EXPECT_NE(md.find("`penumbra stress --quick`"), std::string::npos);
  EXPECT_NE(md.find("**FAIL** finite: 3 non-finite depth pixels"), std::string::npos);
  const std::string txt = stress_text(r);
  EXPECT_NE(txt.find("FAIL scale:1 [sv-zfail] finite: 3 non-finite depth pixels"), std::string::npos);
  std::istringstream js(stress_json(r));
  std::string line;
  int lines = 0;
  while (std::getline(js, line)) {
    const auto j = nlohmann::json::parse(line);
    ++lines;
    if (lines == 2) {
      EXPECT_FALSE(j["ok"].get<bool>());
    }
    if (lines == 3) {
      EXPECT_EQ(j["failures"].get<int>(), 1);
    }
  }
  EXPECT_EQ(lines, 3);
}

// `penumbra stress --assets DIR`: every glTF file under the folder that loads becomes a point
// (labelled by its path there, in path order, at 320x240 without truth), the others are listed
// with the loader's reason; the invariants hold on the loaded one; a missing folder is refused.
TEST(StressAssets, EveryFileThatLoadsIsAPointAndTheOthersAreListedWithTheirReason) {
  penumbra::testing::ScratchDir dir;
  std::filesystem::create_directories(dir / "sub");
  penumbra::testing::quad_file().write_glb(dir.path() / "sub", "quad");
  penumbra::testing::write_text(dir / "broken.gltf", "{ \"asset\": { \"version\": \"2.0\" }, \"meshes\": [ { \"primitives\": [ { \"attributes\": { \"POSITION\": 7 } } ] } ] }");
  std::vector<std::string> refused;
  const std::vector<app::StressPoint> pts = app::asset_points(dir.path().string(), &refused);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_EQ(pts[0].label, "sub/quad.glb");
  EXPECT_EQ(pts[0].axis, "asset");
  EXPECT_EQ(pts[0].width, 320);
  EXPECT_FALSE(pts[0].truth);
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_NE(refused[0].find("broken.gltf: "), std::string::npos) << refused[0];
  EXPECT_NE(refused[0].find("7"), std::string::npos) << "the reason names the accessor: " << refused[0];
  for (const char* algo : {"pcf", "sv-zfail", "wedges"}) {
    const app::StressResult r = app::run_stress_point(pts[0], algo, 2);
    std::string all;
    for (const auto& f : r.failures) all += f + "\n";
    EXPECT_TRUE(r.ok()) << algo << ":\n" << all;
  }
  EXPECT_THROW((void)app::asset_points((dir / "none").string(), nullptr), std::invalid_argument);
}
