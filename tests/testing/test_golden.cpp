// testing/golden.h: exact match first, tolerances with both bounds and loose-bound notes, the
// failure folder and message, update mode, missing goldens in and out of CI, and bad input.
#include <gtest/gtest.h>
#include <gtest/gtest-spi.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/image_io.h"
#include "testing/golden.h"

using namespace penumbra;

namespace {

namespace fs = std::filesystem;

// Sets or clears an environment variable for one scope and restores it afterwards, so the
// suite behaves the same whatever the user's environment (update mode, CI).
class EnvVar {
 public:
  EnvVar(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) ::setenv(name, value, 1);
    else ::unsetenv(name);
  }
  ~EnvVar() {
    if (old_) ::setenv(name_.c_str(), old_->c_str(), 1);
    else ::unsetenv(name_.c_str());
  }
  EnvVar(const EnvVar&) = delete;
  EnvVar& operator=(const EnvVar&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

// No update mode and no CI unless a test sets them.
struct CleanEnv {
  EnvVar update{"PENUMBRA_UPDATE_GOLDENS", nullptr};
  EnvVar legacy{"PENUMBRA_UPDATE_GOLDEN", nullptr};
  EnvVar ci{"CI", nullptr};
};

// A golden folder and a failure-output folder of the running test, both empty.
struct Scratch {
  testkit::GoldenOptions opt;
  std::string name = "group/image";
  std::string golden() const { return opt.golden_dir + "/" + name + ".png"; }
  std::string out() const { return opt.output_dir + "/" + name; }
};

Scratch scratch() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string root = testkit::output_path(std::string("testkit_golden/") + info->name());
  fs::remove_all(root);
  Scratch s;
  s.opt.golden_dir = root + "/golden";
  s.opt.output_dir = root + "/out";
  fs::create_directories(s.opt.golden_dir + "/group");
  return s;
}

ColorTarget picture(int w = 4, int h = 4) {
  ColorTarget t(ColorFormat::RGBA8, w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      t.store(x, y, glm::vec4(static_cast<float>(x) / static_cast<float>(w), static_cast<float>(y) / static_cast<float>(h),
                              0.5f, 1.0f));
  return t;
}

// picture() with channel `c` of pixel (x, y) moved by `levels`.
ColorTarget nudged(int x, int y, int c, int levels, ColorTarget t = picture()) {
  glm::vec4 v = t.load(x, y);
  v[c] += static_cast<float>(levels) / 255.0f;
  t.store(x, y, v);
  return t;
}

std::string file_bytes(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

bool contains(const std::string& haystack, const std::string& needle) { return haystack.find(needle) != std::string::npos; }

}  // namespace

TEST(TestkitGolden, ByteIdenticalMatchesAndLeavesNoFailureFolder) {
  CleanEnv env;
  const Scratch s = scratch();
  write_png(s.golden(), picture());
  fs::create_directories(s.out());  // a stale folder of an earlier failure
  const testkit::GoldenReport r = testkit::compare_golden(s.name, picture(), {}, s.opt);
  EXPECT_EQ(r.status, testkit::GoldenStatus::Match) << r.message;
  EXPECT_TRUE(r.passed());
  EXPECT_FALSE(fs::exists(s.out()));
  ASSERT_TRUE(r.stats);
  EXPECT_EQ(r.stats->pixels, 0);
}

TEST(TestkitGolden, MismatchWritesTheFolderAndNamesFirstAndWorstPixel) {
  CleanEnv env;
  const Scratch s = scratch();
  write_png(s.golden(), picture());
  const std::string before = file_bytes(s.golden());
  // Pixel (1, 0) off by 3 levels in green, pixel (2, 3) by 40 in red: first in reading order
  // of the PNG (top row first) is (2, 3), the worst too; then swap the sizes.
  const ColorTarget actual = nudged(1, 0, 1, 3, nudged(2, 3, 0, 40));
  const testkit::GoldenReport r = testkit::compare_golden(s.name, actual, {}, s.opt);
  ASSERT_EQ(r.status, testkit::GoldenStatus::Differs);
  const std::string& m = r.message;
  EXPECT_TRUE(contains(m, s.golden())) << m;
  EXPECT_TRUE(contains(m, "2 of 16 pixels differ (12.5 %)")) << m;
  EXPECT_TRUE(contains(m, "max channel difference 40")) << m;
  EXPECT_TRUE(contains(m, "first differing pixel (2, 3) (GL window coordinates, y up; row 0 from the top")) << m;
  EXPECT_TRUE(contains(m, "worst differing pixel (2, 3)")) << m;
  // All channels of both sides: golden red of x = 2 is round(0.5 * 255) = 128.
  EXPECT_TRUE(contains(m, "expected (128, 191, 128, 255), actual (168, 191, 128, 255)")) << m;
  EXPECT_EQ(file_bytes(s.golden()), before);  // a failure never touches the golden
  // The folder: expected, actual, amplified diff, heat map and the report, each path printed.
  EXPECT_EQ(r.failure_dir, s.out());
  for (const char* f : {"expected.png", "actual.png", "diff.png", "heatmap.png", "report.txt"}) {
    EXPECT_TRUE(fs::exists(s.out() + "/" + f)) << f;
    if (std::string(f) != "report.txt") {
      EXPECT_TRUE(contains(m, s.out() + "/" + f)) << f << "\n" << m;
    }
  }
  // The diff is amplified so the worst difference is full scale; equal pixels are black.
  const Image d = read_image(s.out() + "/diff.png");
  ASSERT_EQ(d.width, 4);
  ASSERT_EQ(d.channels, 4);
  auto at = [&](int x, int y, int c) { return std::lround(d.pixels[static_cast<std::size_t>((y * 4 + x) * 4 + c)] * 255.0f); };
  EXPECT_EQ(at(2, 3, 0), 255);
  EXPECT_EQ(at(1, 0, 1), std::lround(3.0 * 255.0 / 40.0));
  EXPECT_EQ(at(0, 0, 0) + at(0, 0, 1) + at(0, 0, 2), 0);
  EXPECT_EQ(at(0, 0, 3), 255);
  // The actual image is the render, byte for byte.
  const testkit::GoldenReport again = testkit::compare_image_files(s.out() + "/actual.png", s.out() + "/actual.png");
  EXPECT_EQ(again.status, testkit::GoldenStatus::Match);
  write_png(s.opt.golden_dir + "/render.png", actual);
  EXPECT_EQ(testkit::compare_image_files(s.opt.golden_dir + "/render.png", s.out() + "/actual.png").status,
            testkit::GoldenStatus::Match);
}

TEST(TestkitGolden, MetricsAreCountsPercentMaxAndRmse) {
  CleanEnv env;
  const Scratch s = scratch();
  write_png(s.golden(), picture());
  // One channel of one pixel of 16 off by 10 levels: rmse over 64 channel values = 10 / 8.
  const testkit::GoldenReport r = testkit::compare_golden(s.name, nudged(3, 1, 2, 10), {}, s.opt);
  ASSERT_TRUE(r.stats);
  EXPECT_EQ(r.stats->pixels, 1);
  EXPECT_EQ(r.stats->total, 16);
  EXPECT_DOUBLE_EQ(r.stats->percent, 6.25);
  EXPECT_NEAR(r.stats->max_channel, 10.0, 1e-3);
  EXPECT_NEAR(r.stats->rmse, 1.25, 1e-3);
  EXPECT_EQ(r.stats->first.x, 3);
  EXPECT_EQ(r.stats->first.y, 1);
  EXPECT_EQ(r.stats->first.row, 2);
  EXPECT_NEAR(r.stats->first.actual[2] - r.stats->first.expected[2], 10.0, 1e-3);
}

TEST(TestkitGolden, ToleranceHasUpperAndLowerBounds) {
  CleanEnv env;
  const Scratch s = scratch();
  write_png(s.golden(), picture());
  const ColorTarget off = nudged(0, 0, 0, 3);
  auto run = [&](const testkit::Tolerance& t) { return testkit::compare_golden(s.name, off, t, s.opt); };

  testkit::Tolerance inside;
  inside.max_channel = testkit::Bound{1, 4};
  inside.pixels = testkit::Bound{1, 2};
  const testkit::GoldenReport ok = run(inside);
  EXPECT_EQ(ok.status, testkit::GoldenStatus::WithinTolerance) << ok.message;
  EXPECT_TRUE(ok.notes.empty());
  EXPECT_FALSE(fs::exists(s.out()));

  testkit::Tolerance tight;
  tight.max_channel = testkit::Bound{0, 2};
  const testkit::GoldenReport above = run(tight);
  EXPECT_EQ(above.status, testkit::GoldenStatus::Differs);
  EXPECT_TRUE(contains(above.message, "max channel difference 3 is above the tolerance 2")) << above.message;
  EXPECT_TRUE(fs::exists(s.out() + "/heatmap.png"));

  testkit::Tolerance approx;   // an approximation expected to differ by at least 5 levels
  approx.max_channel = testkit::Bound{5, 9};
  const testkit::GoldenReport below = run(approx);
  EXPECT_EQ(below.status, testkit::GoldenStatus::Differs);
  EXPECT_TRUE(contains(below.message, "is below the lower bound 5")) << below.message;

  testkit::Tolerance loose;
  loose.rmse = testkit::Bound{0, 20};
  loose.percent = testkit::Bound{0, 50};
  const testkit::GoldenReport l = run(loose);
  EXPECT_EQ(l.status, testkit::GoldenStatus::WithinTolerance);
  ASSERT_EQ(l.notes.size(), 2u);
  EXPECT_TRUE(contains(l.notes[0], "much looser than the observed")) << l.notes[0];

  // A tolerance on byte-identical images is noted as unused.
  const testkit::GoldenReport same = testkit::compare_golden(s.name, picture(), loose, s.opt);
  EXPECT_EQ(same.status, testkit::GoldenStatus::Match);
  ASSERT_EQ(same.notes.size(), 1u);
  EXPECT_TRUE(contains(same.notes[0], "tolerance is unused"));
}

TEST(TestkitGolden, AssertionFailsThroughGoogleTestWithTheMessage) {
  CleanEnv env;
  const Scratch s = scratch();
  write_png(s.golden(), picture());
  EXPECT_TRUE(testkit::matches_golden(s.name, picture(), {}, s.opt));
  EXPECT_NONFATAL_FAILURE(EXPECT_TRUE(testkit::matches_golden(s.name, nudged(1, 1, 0, 1), {}, s.opt)),
                          "1 of 16 pixels differ");
}

TEST(TestkitGolden, DefaultFailureFolderIsOnePerTest) {
  CleanEnv env;
  Scratch s = scratch();
  write_png(s.golden(), picture());
  s.opt.output_dir.clear();
  const std::string dir = testkit::output_dir() + "/TestkitGolden.DefaultFailureFolderIsOnePerTest/" + s.name;
  EXPECT_EQ(testkit::failure_dir(s.name), dir);
  fs::remove_all(dir);
  const testkit::GoldenReport r = testkit::compare_golden(s.name, nudged(0, 0, 0, 9), {}, s.opt);
  EXPECT_EQ(r.failure_dir, dir);
  EXPECT_TRUE(fs::exists(dir + "/diff.png"));
}

TEST(TestkitGolden, UpdateModeRewritesOnlyFailingOrMissingGoldensAndListsThem) {
  CleanEnv env;
  const Scratch s = scratch();
  const std::string a = s.opt.golden_dir + "/group/a.png", b = s.opt.golden_dir + "/group/b.png",
                    c = s.opt.golden_dir + "/group/c.png";
  write_png(a, picture());                // will match
  write_png(b, picture());                // will differ by 1 level, within a tolerance
  write_png(c, picture());                // will differ
  const std::string a_bytes = file_bytes(a), b_bytes = file_bytes(b);
  const auto a_time = fs::last_write_time(a);
  const std::size_t listed_before = testkit::updated_goldens().size();
  EnvVar update("PENUMBRA_UPDATE_GOLDENS", "1");
  testkit::Tolerance one;
  one.max_channel = testkit::Bound{0, 1};
  EXPECT_EQ(testkit::compare_golden("group/a", picture(), {}, s.opt).status, testkit::GoldenStatus::Match);
  EXPECT_EQ(testkit::compare_golden("group/b", nudged(0, 0, 0, 1), one, s.opt).status,
            testkit::GoldenStatus::WithinTolerance);
  const ColorTarget changed = nudged(2, 2, 1, 50);
  const testkit::GoldenReport rc = testkit::compare_golden("group/c", changed, {}, s.opt);
  EXPECT_EQ(rc.status, testkit::GoldenStatus::Updated) << rc.message;
  EXPECT_TRUE(rc.passed());
  const testkit::GoldenReport rd = testkit::compare_golden("group/d", changed, {}, s.opt);
  EXPECT_EQ(rd.status, testkit::GoldenStatus::Created) << rd.message;

  EXPECT_EQ(file_bytes(a), a_bytes);
  EXPECT_EQ(fs::last_write_time(a), a_time);
  EXPECT_EQ(file_bytes(b), b_bytes);
  const std::vector<std::string>& listed = testkit::updated_goldens();
  ASSERT_EQ(listed.size(), listed_before + 2);
  EXPECT_EQ(listed[listed_before], c);
  EXPECT_EQ(listed[listed_before + 1], s.opt.golden_dir + "/group/d.png");
  const std::string list_file = file_bytes(testkit::output_dir() + "/updated_goldens.txt");
  EXPECT_TRUE(contains(list_file, "updated " + c)) << list_file;

  // The rewritten goldens are exactly the new render.
  EnvVar off("PENUMBRA_UPDATE_GOLDENS", nullptr);
  EXPECT_EQ(testkit::compare_golden("group/c", changed, {}, s.opt).status, testkit::GoldenStatus::Match);
  EXPECT_EQ(testkit::compare_golden("group/d", changed, {}, s.opt).status, testkit::GoldenStatus::Match);
}

TEST(TestkitGolden, MissingGoldenFailsInCiAndIsCreatedOutsideIt) {
  CleanEnv env;
  const Scratch s = scratch();
  {
    EnvVar ci("CI", "true");
    const testkit::GoldenReport r = testkit::compare_golden(s.name, picture(), {}, s.opt);
    EXPECT_EQ(r.status, testkit::GoldenStatus::Missing);
    EXPECT_FALSE(r.passed());
    EXPECT_TRUE(contains(r.message, s.golden() + " does not exist")) << r.message;
    EXPECT_TRUE(contains(r.message, "PENUMBRA_UPDATE_GOLDENS=1")) << r.message;
    EXPECT_FALSE(fs::exists(s.golden()));
    EXPECT_TRUE(fs::exists(s.out() + "/actual.png"));  // the render is kept for review
  }
  {
    EnvVar ci("CI", "0");   // "0" and "false" are not CI
    const testkit::GoldenReport r = testkit::compare_golden(s.name, picture(), {}, s.opt);
    EXPECT_EQ(r.status, testkit::GoldenStatus::Created) << r.message;
    EXPECT_TRUE(fs::exists(s.golden()));
    EXPECT_EQ(testkit::updated_goldens().back(), s.golden());
  }
  EXPECT_EQ(testkit::compare_golden(s.name, picture(), {}, s.opt).status, testkit::GoldenStatus::Match);
}

TEST(TestkitGolden, TheOldUpdateSwitchIsRefusedByName) {
  CleanEnv env;
  const Scratch s = scratch();
  write_png(s.golden(), picture());
  EnvVar legacy("PENUMBRA_UPDATE_GOLDEN", "1");
  const testkit::GoldenReport r = testkit::compare_golden(s.name, nudged(0, 0, 0, 5), {}, s.opt);
  EXPECT_EQ(r.status, testkit::GoldenStatus::Error);
  EXPECT_TRUE(contains(r.message, "PENUMBRA_UPDATE_GOLDENS=1")) << r.message;
}

TEST(TestkitGolden, BadInputIsAClearErrorNamingTheFile) {
  CleanEnv env;
  const Scratch s = scratch();
  // Unreadable golden.
  std::ofstream(s.golden(), std::ios::binary) << "not a png";
  const testkit::GoldenReport bad = testkit::compare_golden(s.name, picture(), {}, s.opt);
  EXPECT_EQ(bad.status, testkit::GoldenStatus::Error);
  EXPECT_TRUE(contains(bad.message, "cannot read image '" + s.golden() + "'")) << bad.message;
  EXPECT_TRUE(fs::exists(s.out() + "/actual.png"));
  {
    EnvVar update("PENUMBRA_UPDATE_GOLDENS", "1");   // update mode repairs it
    EXPECT_EQ(testkit::compare_golden(s.name, picture(), {}, s.opt).status, testkit::GoldenStatus::Updated);
  }
  EXPECT_EQ(testkit::compare_golden(s.name, picture(), {}, s.opt).status, testkit::GoldenStatus::Match);

  // Size mismatch: both sizes, expected and actual written.
  const testkit::GoldenReport size = testkit::compare_golden(s.name, picture(5, 3), {}, s.opt);
  EXPECT_EQ(size.status, testkit::GoldenStatus::Differs);
  EXPECT_TRUE(contains(size.message, "size: actual 5x3, golden 4x4")) << size.message;
  EXPECT_TRUE(fs::exists(s.out() + "/expected.png"));

  // Empty target, bad names, no golden folder.
  EXPECT_EQ(testkit::compare_golden(s.name, ColorTarget{}, {}, s.opt).status, testkit::GoldenStatus::Error);
  EXPECT_TRUE(contains(testkit::compare_golden(s.name, ColorTarget{}, {}, s.opt).message, "empty"));
  EXPECT_EQ(testkit::compare_golden("", picture(), {}, s.opt).status, testkit::GoldenStatus::Error);
  EXPECT_EQ(testkit::compare_golden("../escape", picture(), {}, s.opt).status, testkit::GoldenStatus::Error);
  EXPECT_FALSE(testkit::matches_golden("/abs", picture(), {}, s.opt));
  EXPECT_EQ(testkit::compare_golden(s.name, std::vector<std::uint8_t>(7), 2, 2, {}, s.opt).status,
            testkit::GoldenStatus::Error);

  // Files: missing, unreadable, NaN (an EXR), size mismatch.
  const std::string dir = s.opt.golden_dir;
  const testkit::GoldenReport missing = testkit::compare_image_files(dir + "/nope.png", s.golden());
  EXPECT_EQ(missing.status, testkit::GoldenStatus::Error);
  EXPECT_TRUE(contains(missing.message, "image '" + dir + "/nope.png' does not exist")) << missing.message;
  std::ofstream(dir + "/junk.exr", std::ios::binary) << "junk";
  const testkit::GoldenReport junk = testkit::compare_image_files(s.golden(), dir + "/junk.exr");
  EXPECT_EQ(junk.status, testkit::GoldenStatus::Error);
  EXPECT_TRUE(contains(junk.message, dir + "/junk.exr")) << junk.message;
  std::vector<float> px(4 * 4 * 4, 0.25f);
  px[5] = std::nanf("");
  write_exr(dir + "/nan.exr", px.data(), 4, 4, 4);
  px[5] = 0.25f;
  write_exr(dir + "/ok.exr", px.data(), 4, 4, 4);
  const testkit::GoldenReport nan = testkit::compare_image_files(dir + "/ok.exr", dir + "/nan.exr");
  EXPECT_EQ(nan.status, testkit::GoldenStatus::Error);
  EXPECT_TRUE(contains(nan.message, "image '" + dir + "/nan.exr' holds 1 NaN")) << nan.message;
  write_exr(dir + "/small.exr", px.data(), 2, 2, 4);
  const testkit::GoldenReport sz = testkit::compare_image_files(dir + "/ok.exr", dir + "/small.exr");
  EXPECT_EQ(sz.status, testkit::GoldenStatus::Differs);
  EXPECT_TRUE(contains(sz.message, "differ in size")) << sz.message;
  // Float files compare in the same 8-bit units.
  px[0] = 0.25f + 2.0f / 255.0f;
  write_exr(dir + "/near.exr", px.data(), 4, 4, 4);
  testkit::Tolerance two;
  two.max_channel = testkit::Bound{0, 2.01};
  EXPECT_EQ(testkit::compare_image_files(dir + "/ok.exr", dir + "/near.exr", two).status,
            testkit::GoldenStatus::WithinTolerance);
  EXPECT_EQ(testkit::compare_image_files(dir + "/ok.exr", dir + "/near.exr").status, testkit::GoldenStatus::Differs);
}

TEST(TestkitGolden, FloatTargetsCompareAsWritePngConvertsThem) {
  CleanEnv env;
  const Scratch s = scratch();
  ColorTarget f(ColorFormat::RGBA32F, 3, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) f.store(x, y, glm::vec4(0.3f * static_cast<float>(x), 1.7f, -0.2f, 0.5f));
  const std::vector<std::uint8_t> bytes = to_rgba8(f);
  write_png(s.golden(), bytes.data(), 3, 2);
  EXPECT_EQ(testkit::compare_golden(s.name, f, {}, s.opt).status, testkit::GoldenStatus::Match);
  f.store(1, 1, glm::vec4(0.3f + 1.0f / 255.0f, 1.7f, -0.2f, 0.5f));
  const testkit::GoldenReport r = testkit::compare_golden(s.name, f, {}, s.opt);
  EXPECT_EQ(r.status, testkit::GoldenStatus::Differs);
  EXPECT_TRUE(contains(r.message, "1 of 6 pixels differ")) << r.message;
  EXPECT_TRUE(contains(r.message, "first differing pixel (1, 1)")) << r.message;
}

TEST(TestkitGolden, FoldersComeFromTheSetterTheEnvironmentOrTheBuild) {
  EnvVar no_golden_env("PENUMBRA_GOLDEN_DIR", nullptr), no_out_env("PENUMBRA_TEST_OUTPUT_DIR", nullptr);
  EXPECT_EQ(testkit::golden_dir(), std::string(PENUMBRA_GOLDEN_DIR));   // this target's compile definition
  EXPECT_EQ(testkit::golden_path("shadow_map/basic"), std::string(PENUMBRA_GOLDEN_DIR) + "/shadow_map/basic.png");
  {
    EnvVar e("PENUMBRA_GOLDEN_DIR", "/tmp/elsewhere");
    EXPECT_EQ(testkit::golden_dir(), "/tmp/elsewhere");
    testkit::set_golden_dir("/tmp/set");
    EXPECT_EQ(testkit::golden_dir(), "/tmp/set");
    testkit::set_golden_dir("");
    EXPECT_EQ(testkit::golden_dir(), "/tmp/elsewhere");
  }
  EXPECT_EQ(testkit::output_dir(), std::string(PENUMBRA_TEST_OUT_DIR));
  const std::string out = testkit::output_path("testkit_golden/paths/x.txt");
  EXPECT_EQ(out, (fs::path(PENUMBRA_TEST_OUT_DIR) / "testkit_golden/paths/x.txt").string());
  EXPECT_TRUE(fs::is_directory(fs::path(out).parent_path()));
}

TEST(TestkitGolden, ProjectGoldensAreNotCreatedInCi) {
  // The default folder (our tests/golden) with a name no test uses: in CI it must fail and
  // leave the source tree alone.
  CleanEnv env;
  EnvVar ci("CI", "1");
  const std::string name = "testkit_selftest/never_created";
  const ::testing::AssertionResult r = testkit::matches_golden(name, picture());
  ASSERT_FALSE(r);
  EXPECT_TRUE(contains(r.message(), testkit::golden_path(name))) << r.message();
  EXPECT_FALSE(fs::exists(testkit::golden_path(name)));
  EXPECT_FALSE(fs::exists(fs::path(testkit::golden_path(name)).parent_path()));
}
