// Tests for tests/support/golden.h: matching, mismatch reports with actual and diff images,
// update mode, and that a missing golden fails instead of being created.
#include "tests/support/golden.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pipeline/image_io.h"

namespace penumbra {
namespace {

namespace fs = std::filesystem;

// Sets or clears PENUMBRA_UPDATE_GOLDEN for one test and restores it afterwards, so this
// suite behaves the same whether or not the user runs it in update mode.
class UpdateGoldenEnv {
 public:
  explicit UpdateGoldenEnv(const char* value) {
    if (const char* old = std::getenv("PENUMBRA_UPDATE_GOLDEN")) old_ = old;
    if (value) ::setenv("PENUMBRA_UPDATE_GOLDEN", value, 1);
    else ::unsetenv("PENUMBRA_UPDATE_GOLDEN");
  }
  ~UpdateGoldenEnv() {
    if (old_) ::setenv("PENUMBRA_UPDATE_GOLDEN", old_->c_str(), 1);
    else ::unsetenv("PENUMBRA_UPDATE_GOLDEN");
  }
  UpdateGoldenEnv(const UpdateGoldenEnv&) = delete;
  UpdateGoldenEnv& operator=(const UpdateGoldenEnv&) = delete;

 private:
  std::optional<std::string> old_;
};

// Per-test names: a golden folder in the build tree and a name prefix for actual/diff output.
struct Scratch {
  std::string golden_dir;
  std::string name;  // relative golden name, also used under the test output folder
};

Scratch scratch() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string test = std::string(info->test_suite_name()) + "." + info->name();
  Scratch s;
  s.name = "golden_support/" + test + "/image";
  s.golden_dir = test_output_path("golden_support/" + test + "/golden");
  fs::remove_all(test_output_path("golden_support/" + test));
  fs::create_directories(s.golden_dir);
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

std::string golden_file(const Scratch& s) { return s.golden_dir + "/" + s.name + ".png"; }

std::string file_bytes(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(GoldenSupport, PathsUseTheBuildsFolders) {
  EXPECT_EQ(golden_path("shadow_map/basic"), std::string(PENUMBRA_GOLDEN_DIR) + "/shadow_map/basic.png");
  const std::string out = test_output_path("golden_support/paths/x.txt");
  EXPECT_EQ(out, (fs::path(PENUMBRA_TEST_OUT_DIR) / "golden_support/paths/x.txt").string());
  EXPECT_TRUE(fs::is_directory(fs::path(out).parent_path()));
}

TEST(GoldenSupport, UpdateModeWritesTheGoldenThenItMatches) {
  const Scratch s = scratch();
  const ColorTarget t = picture();
  {
    UpdateGoldenEnv env("1");
    const ::testing::AssertionResult r = matches_golden(s.name, t, s.golden_dir);
    EXPECT_TRUE(r) << r.message();
    EXPECT_TRUE(contains(r.message(), golden_file(s))) << r.message();
  }
  ASSERT_TRUE(fs::exists(golden_file(s)));
  UpdateGoldenEnv env(nullptr);
  EXPECT_TRUE(matches_golden(s.name, t, s.golden_dir));
  // No output images for a match.
  EXPECT_FALSE(fs::exists(test_output_path(s.name + ".actual.png")));
  EXPECT_FALSE(fs::exists(test_output_path(s.name + ".diff.png")));
}

TEST(GoldenSupport, UpdateModeLeavesAnIdenticalGoldenAlone) {
  const Scratch s = scratch();
  const ColorTarget t = picture();
  UpdateGoldenEnv env("1");
  ASSERT_TRUE(matches_golden(s.name, t, s.golden_dir));
  const auto stamp = fs::last_write_time(golden_file(s));
  const std::string bytes = file_bytes(golden_file(s));
  const ::testing::AssertionResult r = matches_golden(s.name, t, s.golden_dir);
  EXPECT_TRUE(r);
  EXPECT_TRUE(contains(r.message(), "unchanged")) << r.message();
  EXPECT_EQ(fs::last_write_time(golden_file(s)), stamp);
  EXPECT_EQ(file_bytes(golden_file(s)), bytes);
  // A different image in update mode replaces the golden.
  ColorTarget changed = picture();
  changed.store(0, 0, glm::vec4(1.0f));
  EXPECT_TRUE(matches_golden(s.name, changed, s.golden_dir));
  UpdateGoldenEnv off(nullptr);
  EXPECT_TRUE(matches_golden(s.name, changed, s.golden_dir));
  EXPECT_FALSE(matches_golden(s.name, t, s.golden_dir));
}

TEST(GoldenSupport, MismatchFailsAndWritesActualAndDiff) {
  const Scratch s = scratch();
  const ColorTarget golden = picture();
  write_png(golden_file(s), golden);
  const std::string golden_before = file_bytes(golden_file(s));
  UpdateGoldenEnv env(nullptr);

  ColorTarget actual = picture();
  actual.store(2, 1, glm::vec4(1.0f, 0.0f, 0.0f, 1.0f));
  actual.store(3, 3, glm::vec4(0.0f, 0.0f, 0.0f, 0.0f));
  const ::testing::AssertionResult r = matches_golden(s.name, actual, s.golden_dir);
  ASSERT_FALSE(r);
  const std::string msg = r.message();
  const std::string actual_path = test_output_path(s.name + ".actual.png");
  const std::string diff_path = test_output_path(s.name + ".diff.png");
  EXPECT_TRUE(contains(msg, actual_path)) << msg;
  EXPECT_TRUE(contains(msg, diff_path)) << msg;
  EXPECT_TRUE(contains(msg, golden_file(s))) << msg;
  EXPECT_TRUE(contains(msg, "2 of 16 pixels differ")) << msg;
  EXPECT_TRUE(contains(msg, "(2, 1)")) << msg;  // first in scan order from the bottom row
  EXPECT_TRUE(contains(msg, "actual (255, 0, 0, 255)")) << msg;
  EXPECT_EQ(file_bytes(golden_file(s)), golden_before);  // a failure never touches the golden

  // The actual image is the render.
  const Image a = read_image(actual_path);
  ASSERT_EQ(a.width, 4);
  ASSERT_EQ(a.channels, 4);
  const std::vector<std::uint8_t> expected_actual = to_rgba8(actual);
  for (std::size_t i = 0; i < expected_actual.size(); ++i)
    ASSERT_EQ(static_cast<int>(std::lround(a.pixels[i] * 255.0f)), expected_actual[i]) << i;

  // The diff: magenta at the two pixels, a dimmed grey copy of the golden elsewhere.
  const Image d = read_image(diff_path);
  ASSERT_EQ(d.width, 4);
  ASSERT_EQ(d.height, 4);
  const std::vector<std::uint8_t> g = to_rgba8(golden);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      const std::size_t i = static_cast<std::size_t>((y * 4 + x) * 4);
      const int r8 = static_cast<int>(std::lround(d.pixels[i] * 255.0f));
      const int g8 = static_cast<int>(std::lround(d.pixels[i + 1] * 255.0f));
      const int b8 = static_cast<int>(std::lround(d.pixels[i + 2] * 255.0f));
      const int a8 = static_cast<int>(std::lround(d.pixels[i + 3] * 255.0f));
      EXPECT_EQ(a8, 255);
      if ((x == 2 && y == 1) || (x == 3 && y == 3)) {
        EXPECT_EQ(r8, 255);
        EXPECT_EQ(g8, 0);
        EXPECT_EQ(b8, 255);
      } else {
        const int luma = (77 * g[i] + 150 * g[i + 1] + 29 * g[i + 2]) >> 8;
        EXPECT_EQ(r8, luma / 2) << x << "," << y;
        EXPECT_EQ(g8, luma / 2);
        EXPECT_EQ(b8, luma / 2);
        EXPECT_LT(r8, 128);  // dimmed
      }
    }
}

TEST(GoldenSupport, MissingGoldenFailsAndIsNotCreated) {
  const Scratch s = scratch();
  UpdateGoldenEnv env(nullptr);
  const ::testing::AssertionResult r = matches_golden(s.name, picture(), s.golden_dir);
  ASSERT_FALSE(r);
  EXPECT_TRUE(contains(r.message(), "PENUMBRA_UPDATE_GOLDEN=1")) << r.message();
  EXPECT_TRUE(contains(r.message(), golden_file(s))) << r.message();
  EXPECT_FALSE(fs::exists(golden_file(s)));
  // The render is still saved for review.
  EXPECT_TRUE(fs::exists(test_output_path(s.name + ".actual.png")));
}

TEST(GoldenSupport, MissingGoldenInTheSourceTreeFailsAndIsNotCreated) {
  // The default overload, against PENUMBRA_GOLDEN_DIR; the name is one no test uses.
  UpdateGoldenEnv env("0");  // anything but "1" is not update mode
  const std::string name = "golden_support_selftest/never_created";
  const ::testing::AssertionResult r = matches_golden(name, picture());
  ASSERT_FALSE(r);
  EXPECT_TRUE(contains(r.message(), golden_path(name))) << r.message();
  EXPECT_TRUE(contains(r.message(), "PENUMBRA_UPDATE_GOLDEN=1")) << r.message();
  EXPECT_FALSE(fs::exists(golden_path(name)));
  EXPECT_FALSE(fs::exists(fs::path(golden_path(name)).parent_path()));
}

TEST(GoldenSupport, FloatTargetsCompareAsWritePngConvertsThem) {
  const Scratch s = scratch();
  ColorTarget f(ColorFormat::RGBA32F, 3, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) f.store(x, y, glm::vec4(0.3f * static_cast<float>(x), 1.7f, -0.2f, 0.5f));
  // The equivalent RGBA8 golden, written from bytes.
  const std::vector<std::uint8_t> bytes = to_rgba8(f);
  write_png(golden_file(s), bytes.data(), 3, 2);
  UpdateGoldenEnv env(nullptr);
  EXPECT_TRUE(matches_golden(s.name, f, s.golden_dir));
  // One float step that changes one byte is a mismatch.
  f.store(1, 1, glm::vec4(0.3f + 1.0f / 255.0f, 1.7f, -0.2f, 0.5f));
  const ::testing::AssertionResult r = matches_golden(s.name, f, s.golden_dir);
  EXPECT_FALSE(r);
  EXPECT_TRUE(contains(r.message(), "1 of 6 pixels differ")) << r.message();
  EXPECT_TRUE(contains(r.message(), "(1, 1)")) << r.message();
}

TEST(GoldenSupport, SizeMismatchFails) {
  const Scratch s = scratch();
  write_png(golden_file(s), picture(4, 4));
  UpdateGoldenEnv env(nullptr);
  const ::testing::AssertionResult smaller = matches_golden(s.name, picture(4, 3), s.golden_dir);
  EXPECT_FALSE(smaller);
  EXPECT_TRUE(contains(smaller.message(), "actual 4x3, golden 4x4")) << smaller.message();
  const ::testing::AssertionResult larger = matches_golden(s.name, picture(5, 4), s.golden_dir);
  EXPECT_FALSE(larger);
  EXPECT_TRUE(contains(larger.message(), "actual 5x4, golden 4x4")) << larger.message();
  EXPECT_TRUE(fs::exists(test_output_path(s.name + ".diff.png")));
}

TEST(GoldenSupport, CorruptGoldenFailsNamingIt) {
  const Scratch s = scratch();
  fs::create_directories(fs::path(golden_file(s)).parent_path());
  {
    std::ofstream f(golden_file(s), std::ios::binary);
    f << "not a png";
  }
  UpdateGoldenEnv env(nullptr);
  const ::testing::AssertionResult r = matches_golden(s.name, picture(), s.golden_dir);
  EXPECT_FALSE(r);
  EXPECT_TRUE(contains(r.message(), golden_file(s))) << r.message();
  // Update mode repairs it.
  UpdateGoldenEnv on("1");
  EXPECT_TRUE(matches_golden(s.name, picture(), s.golden_dir));
  UpdateGoldenEnv off(nullptr);
  EXPECT_TRUE(matches_golden(s.name, picture(), s.golden_dir));
}

TEST(GoldenSupport, EmptyNameOrTargetFails) {
  UpdateGoldenEnv env(nullptr);
  EXPECT_FALSE(matches_golden("", picture()));
  EXPECT_FALSE(matches_golden("golden_support_selftest/empty", ColorTarget{}));
}

}  // namespace
}  // namespace penumbra
