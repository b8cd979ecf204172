// `penumbra bench --quick` on one tiny configuration (64x48, 1 frame, 16 truth rays): the sweep
// writes a CSV with the expected columns and numeric rows, the Markdown files and both plots.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/bench_lod.h"
#include "app/bench_skips.h"
#include "app/bench_sweep.h"
#include "pipeline/image_io.h"
#include "shadows/technique.h"
#include "testing/golden.h"
#include "tests/support/text_lines.h"

using namespace penumbra;

namespace {

using testing_support::lines_of;
using testing_support::split;

double number(const std::string& s, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) throw std::runtime_error(what + " is not a number: '" + s + "'");
  return v;
}

// Techniques registered after the built-in ones, as a user's would be: one without a sweep grid
// (the knob block runs its default point) and one with a grid of its own. Copies of built-in
// entries under new names: the plan only reads their registry entries.
const bool kProbesRegistered = [] {
  shadows::TechniqueInfo plain = *shadows::find_technique("none");
  plain.name = "sweep-probe";
  shadows::register_technique(plain);
  shadows::TechniqueInfo grid = *shadows::find_technique("pcf");
  grid.name = "sweep-probe-grid";
  grid.sweep.quality = {"--pcf"};
  grid.sweep.full = {{{"--pcf", 2}}, {{"--pcf", 4}, {"--shadow-res", 1024}}};
  grid.sweep.quick = {{{"--pcf", 5}}};
  return shadows::register_technique(grid);
}();

const std::vector<std::string> kBuiltIn = {"none", "shadowmap", "pcf", "pcss", "sv-zpass", "sv-zfail", "accum", "wedges"};

// "algo|knobs" of the plan's points, those of the knob block alone or every distinct one.
std::vector<std::string> knob_texts(const std::vector<app::SweepPoint>& plan, bool knob_block_only) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const auto& p : plan) {
    const bool in_block = std::find(p.groups.begin(), p.groups.end(), "knobs") != p.groups.end();
    const std::string t = p.algo + "|" + p.knob_text();
    if (knob_block_only ? in_block : seen.insert(t).second) out.push_back(t);
  }
  if (!knob_block_only) std::sort(out.begin(), out.end());
  return out;
}

// Share of pixels that are neither white nor grey (the series' colours).
double coloured_share(const Image& img) {
  std::size_t n = 0;
  for (std::size_t i = 0; i + 3 < img.pixels.size(); i += static_cast<std::size_t>(img.channels)) {
    const float r = img.pixels[i], g = img.pixels[i + 1], b = img.pixels[i + 2];
    if (std::max({r, g, b}) - std::min({r, g, b}) > 0.2f) ++n;
  }
  return double(n) / double(img.width * img.height);
}

}  // namespace

TEST(BenchQuick, TinySweepWritesCsvMarkdownAndPlots) {
  app::SweepOptions o;
  o.quick = true;
  o.width = 64;
  o.height = 48;
  o.frames = 1;
  o.truth_samples = 16;
  o.algorithms = {"none", "sv-zpass"};
  o.out_dir = testkit::output_path("bench_quick");
  o.log = nullptr;
  std::filesystem::remove_all(o.out_dir);
  const app::SweepResult r = app::run_sweep(o);
  app::write_sweep_outputs(o, r);
  for (const auto& row : r.rows) EXPECT_TRUE(row.failure.empty()) << row.point.key() << ": " << row.failure;
  // The depth-keyed cache: both techniques of one camera (and both thread counts) share a truth.
  EXPECT_GT(r.truths_reused, 0);

  const std::string csv = o.out_dir + "/sweep.csv";
  ASSERT_TRUE(std::filesystem::exists(csv));
  const std::vector<std::string> lines = lines_of(csv);
  ASSERT_GE(lines.size(), 2u);
  const std::vector<std::string> header = split(lines[0], ',');
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* name : {"groups", "algo", "scene", "res", "threads", "median_ms", "min_ms", "max_ms", "mae", "rmse", "max_err",
                           "p99", "frac_over_005", "frac_over_001", "light", "light_radius", "triangles", "knobs"})
    EXPECT_TRUE(col.count(name)) << "column " << name << " missing from " << lines[0];
  ASSERT_TRUE(col.count("median_ms") && col.count("mae") && col.count("algo") && col.count("groups"));

  std::set<std::string> algos;
  std::size_t with_error = 0;
  for (std::size_t l = 1; l < lines.size(); ++l) {
    const std::vector<std::string> f = split(lines[l], ',');
    ASSERT_EQ(f.size(), header.size()) << "row " << l << ": " << lines[l];
    algos.insert(f[col["algo"]]);
    const double med = number(f[col["median_ms"]], "median_ms"), mn = number(f[col["min_ms"]], "min_ms"),
                 mx = number(f[col["max_ms"]], "max_ms");
    // Measured times: present, finite (number()) and non-negative; their order is the only
    // relation asserted (min <= median <= max holds for any timings).
    EXPECT_GE(mn, 0.0);
    EXPECT_LE(mn, med);
    EXPECT_LE(med, mx);
    EXPECT_EQ(f[col["res"]].find('x') != std::string::npos, true);
    if (!f[col["mae"]].empty()) {
      ++with_error;
      const double mae = number(f[col["mae"]], "mae"), rmse = number(f[col["rmse"]], "rmse"),
                   mxe = number(f[col["max_err"]], "max_err"), p99 = number(f[col["p99"]], "p99");
      EXPECT_GE(mae, 0.0);
      EXPECT_LE(mae, rmse + 1e-12);  // mean <= root mean square
      EXPECT_LE(rmse, mxe + 1e-12);
      EXPECT_LE(p99, mxe + 1e-12);
      EXPECT_LE(mxe, 1.0);
    }
  }
  EXPECT_EQ(algos, (std::set<std::string>{"none", "sv-zpass"}));
  EXPECT_GT(with_error, 0u);
  // Without shadows the error is the shadowed pixels' full visibility gap: larger than volumes'.
  double mae_none = -1, mae_sv = -1;
  for (const auto& row : r.rows)
    if (row.bench.error && row.point.scene == "bunny" && row.point.light == "medium" && row.point.threads == 2 &&
        row.point.width == 64) {
      if (row.point.algo == "none") mae_none = row.bench.error->mae;
      if (row.point.algo == "sv-zpass" && row.bench.config.algo.extrude == "gs") mae_sv = row.bench.error->mae;
    }
  EXPECT_GT(mae_none, mae_sv);
  EXPECT_GE(mae_sv, 0.0);

  const std::vector<std::string> growth = lines_of(o.out_dir + "/growth.csv");
  ASSERT_GE(growth.size(), 2u);
  EXPECT_EQ(split(growth[0], ',')[0], "axis");

  for (const char* png : {"pareto.png", "growth.png"}) {
    const std::string path = o.out_dir + "/" + png;
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    const Image img = read_image(path);
    EXPECT_GE(img.width, 800) << png;
    EXPECT_GE(img.height, 600) << png;
    const double share = coloured_share(img);
    EXPECT_GT(share, 0.0002) << png << ": no series drawn";
    EXPECT_LT(share, 0.2) << png;
  }
  for (const char* md : {"sweep.md", "tables.md"}) EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/" + md)) << md;
  // Nothing left behind under a temporary name.
  for (const auto& e : std::filesystem::directory_iterator(o.out_dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(BenchQuick, UnknownAlgorithmIsRefusedByName) {
  app::SweepOptions o;
  o.quick = true;
  o.algorithms = {"raytrace"};
  try {
    app::sweep_plan(o);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'raytrace'"), std::string::npos) << e.what();
  }
}

TEST(BenchQuick, SharedConfigurationsRunOnce) {
  app::SweepOptions o;
  o.quick = true;
  o.algorithms = {"pcf"};
  const auto plan = app::sweep_plan(o);
  std::set<std::string> keys;
  for (const auto& p : plan) EXPECT_TRUE(keys.insert(p.key()).second) << "duplicate " << p.key();
  // The default pcf row on the base configuration belongs to several blocks.
  bool shared = false;
  for (const auto& p : plan) shared = shared || p.groups.size() >= 3;
  EXPECT_TRUE(shared);
}

// The skips block (issue 8 target 5): one row per switch of app::skip_switches(), every one
// with the same frame bytes on and off, written to skips.csv and skips.md.
TEST(BenchQuick, SkipsBlockRowsPresentAndImagesIdentical) {
  app::SweepOptions o;
  o.quick = true;
  o.width = 64;
  o.height = 48;
  o.frames = 1;
  o.blocks = {"skips"};
  o.out_dir = testkit::output_path("bench_quick_skips");
  o.log = nullptr;
  std::filesystem::remove_all(o.out_dir);
  const app::SkipsResult r = app::run_skips(o);
  app::write_skips_outputs(o, r);
  ASSERT_EQ(r.rows.size(), app::skip_switches().size());
  std::set<std::string> names;
  for (const auto& row : r.rows) {
    EXPECT_TRUE(row.failure.empty()) << row.name << " on " << row.algo << ": " << row.failure;
    EXPECT_TRUE(row.image_identical) << row.name << " on " << row.algo << " changes the image";
    // Measured times: finite and non-negative, never bounded (design: timed tests are not benchmarks).
    EXPECT_TRUE(std::isfinite(row.ms_on) && row.ms_on >= 0.0) << row.ms_on;
    EXPECT_TRUE(std::isfinite(row.ms_off) && row.ms_off >= 0.0) << row.ms_off;
    names.insert(row.name);
  }
  for (const char* n : {"skip_empty_tiles", "hierarchical_reject", "trivial_accept", "early_tests", "skip_null_draws",
                        "fast_no_shader", "hierarchical_depth", "pcss_early_outs", "wedge_plane_rejection", "caster_culling"})
    EXPECT_TRUE(names.count(n)) << "no row for " << n;

  const std::vector<std::string> lines = lines_of(o.out_dir + "/skips.csv");
  ASSERT_EQ(lines.size(), r.rows.size() + 1);
  const std::vector<std::string> header = split(lines[0], ',');
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* c : {"skip", "algo", "ms_on", "ms_off", "ratio_off_on", "image_identical"}) ASSERT_TRUE(col.count(c)) << c;
  for (std::size_t l = 1; l < lines.size(); ++l) {
    const std::vector<std::string> f = split(lines[l], ',');
    ASSERT_EQ(f.size(), header.size()) << lines[l];
    EXPECT_EQ(f[col["image_identical"]], "true") << lines[l];
    EXPECT_GE(number(f[col["ms_on"]], "ms_on"), 0.0);
    EXPECT_GE(number(f[col["ms_off"]], "ms_off"), 0.0);
    EXPECT_GE(number(f[col["ratio_off_on"]], "ratio_off_on"), 0.0);
  }
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/skips.md"));
  // The block is one of the sweep's, so --blocks skips is accepted.
  EXPECT_NO_THROW(app::sweep_plan(o));
}

// The lod block (shadow-only silhouette LOD): one row per algorithm and LOD target, the camera's
// depth the full mesh's in each, the cast shadow (floor) changed by little, written to lod.csv
// and lod.md.
TEST(BenchQuick, LodBlockRowsKeepTheCameraDepthAndMeasureTheError) {
  app::SweepOptions o;
  o.quick = true;
  o.width = 96;
  o.height = 72;
  o.blocks = {"lod"};
  o.algorithms = {"pcf", "sv-zfail"};
  o.out_dir = testkit::output_path("bench_quick_lod");
  o.log = nullptr;
  std::filesystem::remove_all(o.out_dir);
  const app::LodResult r = app::run_lod(o);
  app::write_lod_outputs(o, r);
  ASSERT_EQ(r.rows.size(), 2 * app::lod_targets(true).size());
  for (const auto& row : r.rows) {
    SCOPED_TRACE(row.algo + " " + std::to_string(row.target));
    EXPECT_TRUE(row.failure.empty()) << row.failure;
    EXPECT_TRUE(row.depth_identical);
    EXPECT_LE(row.caster_triangles, static_cast<std::size_t>(row.target));
    EXPECT_EQ(row.full_triangles, 3674u);
    EXPECT_GT(row.floor.pixels, 1000u);
    EXPECT_GT(row.self.pixels, 100u);
    EXPECT_EQ(row.floor.pixels + row.self.pixels, row.error.pixels);
    EXPECT_GT(row.error.mae, 0.0);     // the LOD casts
    EXPECT_LT(row.floor.mae, 0.01);
  }
  const std::vector<std::string> lines = lines_of(o.out_dir + "/lod.csv");
  ASSERT_EQ(lines.size(), r.rows.size() + 1);
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/lod.md"));
  EXPECT_NO_THROW(app::sweep_plan(o));   // --blocks lod is accepted
}

// The knob grid comes from the registry (shadows::SweepGrid), typed; the plan is the one the
// hard-coded string grid made: the same knob texts in the same order, the same number of points.
TEST(BenchQuick, PlanKnobTextsFromTheRegistryGrids) {
  ASSERT_TRUE(kProbesRegistered);
  app::SweepOptions o;
  o.algorithms = kBuiltIn;
  o.quick = true;
  const auto quick = app::sweep_plan(o);
  EXPECT_EQ(quick.size(), 92u);
  EXPECT_EQ(knob_texts(quick, true),
            (std::vector<std::string>{"none|", "shadowmap|--shadow-res 1024", "shadowmap|--shadow-res 2048", "pcf|--shadow-res 2048 --pcf 3",
                                      "pcf|--shadow-res 2048 --pcf 7", "pcss|--shadow-res 2048 --blocker-grid 6 --filter-grid 8",
                                      "pcss|--shadow-res 2048 --blocker-grid 3 --filter-grid 4", "sv-zpass|--extrude gs",
                                      "sv-zpass|--extrude cpu", "sv-zfail|--extrude gs", "sv-zfail|--extrude cpu", "accum|--samples 4",
                                      "accum|--samples 16", "wedges|--coverage exact --extrude gs --visibility-scale 1",
                                      "wedges|--coverage lut --extrude gs --visibility-scale 1"}));
  // Beyond the knob block: accumulation's 4 samples of the quick sweep and table 5.2's CPU wedges.
  std::vector<std::string> all = knob_texts(quick, false);
  EXPECT_EQ(all.size(), 16u);
  EXPECT_TRUE(std::binary_search(all.begin(), all.end(), "wedges|--coverage exact --extrude cpu --visibility-scale 1"));

  o.quick = false;
  const auto full = app::sweep_plan(o);
  EXPECT_EQ(full.size(), 198u);
  EXPECT_EQ(knob_texts(full, true),
            (std::vector<std::string>{
                "none|", "shadowmap|--shadow-res 512", "shadowmap|--shadow-res 1024", "shadowmap|--shadow-res 2048",
                "shadowmap|--shadow-res 4096", "pcf|--shadow-res 2048 --pcf 3", "pcf|--shadow-res 2048 --pcf 5",
                "pcf|--shadow-res 2048 --pcf 7", "pcf|--shadow-res 2048 --pcf 9", "pcf|--shadow-res 1024 --pcf 3",
                "pcf|--shadow-res 4096 --pcf 3", "pcss|--shadow-res 2048 --blocker-grid 3 --filter-grid 4",
                "pcss|--shadow-res 2048 --blocker-grid 3 --filter-grid 8", "pcss|--shadow-res 2048 --blocker-grid 6 --filter-grid 4",
                "pcss|--shadow-res 2048 --blocker-grid 6 --filter-grid 8", "pcss|--shadow-res 2048 --blocker-grid 6 --filter-grid 16",
                "pcss|--shadow-res 2048 --blocker-grid 9 --filter-grid 8", "pcss|--shadow-res 2048 --blocker-grid 9 --filter-grid 16",
                "sv-zpass|--extrude gs", "sv-zpass|--extrude cpu", "sv-zfail|--extrude gs", "sv-zfail|--extrude cpu",
                "accum|--samples 4", "accum|--samples 16", "accum|--samples 64", "accum|--samples 256", "accum|--samples 1024",
                "wedges|--coverage exact --extrude gs --visibility-scale 1", "wedges|--coverage exact --extrude gs --visibility-scale 0.5",
                "wedges|--coverage exact --extrude gs --visibility-scale 0.25", "wedges|--coverage lut --extrude gs --visibility-scale 1",
                "wedges|--coverage lut --extrude gs --visibility-scale 0.5", "wedges|--coverage lut --extrude gs --visibility-scale 0.25"}));
  all = knob_texts(full, false);
  EXPECT_EQ(all.size(), 34u);
  EXPECT_TRUE(std::binary_search(all.begin(), all.end(), "wedges|--coverage exact --extrude cpu --visibility-scale 1"));
  // The key and the command spell the knobs alike.
  EXPECT_EQ(full[1].key(), "bunny|0|0.3|640x480|2|shadowmap|--shadow-res 512");
}

// wedges-split's grid (shadows/wedges_split.cpp): K = 4 in the quick sweep, 1, 4, 16, 64 in the full one.
TEST(BenchQuick, PlanOfTheSplitWedges) {
  app::SweepOptions o;
  o.algorithms = {"wedges-split"};
  o.quick = true;
  EXPECT_EQ(knob_texts(app::sweep_plan(o), true), (std::vector<std::string>{"wedges-split|--split 4"}));
  o.quick = false;
  EXPECT_EQ(knob_texts(app::sweep_plan(o), true),
            (std::vector<std::string>{"wedges-split|--split 1", "wedges-split|--split 4", "wedges-split|--split 16",
                                      "wedges-split|--split 64"}));
}

TEST(BenchQuick, RegisteredTechniquesJoinThePlan) {
  ASSERT_TRUE(kProbesRegistered);
  app::SweepOptions o;
  o.quick = true;
  o.algorithms = {"sweep-probe", "sweep-probe-grid"};
  o.blocks = {"knobs"};
  EXPECT_EQ(knob_texts(app::sweep_plan(o), true), (std::vector<std::string>{"sweep-probe|", "sweep-probe-grid|--pcf 5"}));
  o.quick = false;
  EXPECT_EQ(knob_texts(app::sweep_plan(o), true),
            (std::vector<std::string>{"sweep-probe|", "sweep-probe-grid|--pcf 2", "sweep-probe-grid|--pcf 4 --shadow-res 1024"}));
  // Every algorithm by default, the registered ones too, in the other blocks at their defaults.
  o.algorithms.clear();
  o.blocks = {"scene-light"};
  const std::vector<std::string> all = knob_texts(app::sweep_plan(o), false);
  EXPECT_TRUE(std::binary_search(all.begin(), all.end(), "sweep-probe|"));
  EXPECT_TRUE(std::binary_search(all.begin(), all.end(), "sweep-probe-grid|--pcf 3"));
}

// A grid value outside its knob's range is refused when the plan is made, naming the knob.
TEST(BenchQuick, BadGridValueRefusedAtPlanTime) {
  shadows::TechniqueInfo bad = *shadows::find_technique("pcf");
  bad.name = "sweep-probe-bad";
  bad.sweep.quick = {{{"--pcf", 0}}};
  ASSERT_TRUE(shadows::register_technique(bad));
  app::SweepOptions o;
  o.quick = true;
  o.algorithms = {"sweep-probe-bad"};
  try {
    app::sweep_plan(o);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--pcf"), std::string::npos) << e.what();
  }
  o.quick = false;   // its full grid is pcf's own
  EXPECT_NO_THROW(app::sweep_plan(o));
}
