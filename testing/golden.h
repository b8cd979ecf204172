// Golden-image assertions for GoogleTest (penumbra::testing): a render against a reviewed PNG,
// exact bytes first (design contract 1), else within a per-test tolerance; on failure the
// expected, actual, amplified diff and heat map go to one folder per test.
//
//   EXPECT_TRUE(testkit::matches_golden("my_shader/checker", fb.color(0)));
//   EXPECT_TRUE(testkit::matches_golden("my_shader/soft", fb.color(0),
//                                       {.max_channel = testkit::Bound{0, 2}, .rmse = testkit::Bound{0, 0.5}}));
//
// Where things are (first that applies):
//   goldens:  set_golden_dir(), env PENUMBRA_GOLDEN_DIR, the macro PENUMBRA_GOLDEN_DIR defined
//             when this header is compiled (target_compile_definitions in the test's CMakeLists)
//   output:   set_output_dir(), env PENUMBRA_TEST_OUTPUT_DIR, the macro PENUMBRA_TEST_OUT_DIR,
//             ./penumbra-test-output
// Environment:
//   PENUMBRA_UPDATE_GOLDENS=1  rewrite the goldens that fail or are missing (only those) and
//                              list them ("[  GOLDEN  ] updated ..." and <output>/updated_goldens.txt)
//   CI (set, not "0"/"false")  a missing golden fails; otherwise it is written and listed, as a
//                              new snapshot is in jest (review it before committing)
//
// The C++ namespace is penumbra::testkit, not penumbra::testing: inside namespace penumbra a
// nested `testing` would hide GoogleTest's ::testing for every unqualified `testing::` there.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pipeline/framebuffer.h"

namespace penumbra::testkit {

// An allowed range [lo, hi] of one difference metric. The upper bound is the tolerance; a
// lower bound above 0 says the images are expected to differ at least that much (a test of an
// approximation), so a change that makes them closer is noticed and the bound tightened.
struct Bound {
  double lo = 0.0, hi = 0.0;
};

// Per-test tolerance. Unset metrics are not checked; with none set (the default) any
// difference fails. Channel values are in 8-bit units (0..255) of the RGBA8 images.
struct Tolerance {
  std::optional<Bound> max_channel;   // largest |expected - actual| over all pixels and channels
  std::optional<Bound> pixels;        // pixels with any channel different
  std::optional<Bound> percent;       // the same as a percentage of all pixels
  std::optional<Bound> rmse;          // root mean square difference over all channels
  // A bound more than `loose_factor` times the observed value (and looser by more than one
  // unit: 1 level, 1 pixel, 0.01 %, 0.1 rmse) is reported as a note, so thresholds keep
  // meaning something.
  double loose_factor = 4.0;

  bool exact() const { return !max_channel && !pixels && !percent && !rmse; }
};

// One pixel of a comparison, in GL window coordinates (x right, y up, as probes and
// Framebuffer use them); `row` is the same pixel's row from the top of the PNG.
struct DiffPixel {
  int x = -1, y = -1, row = -1;
  std::array<double, 4> expected{}, actual{};   // channel values x 255
  bool valid() const { return x >= 0; }
};

// What a comparison measured.
struct DiffStats {
  int width = 0, height = 0;
  double max_channel = 0;            // 8-bit units
  std::int64_t pixels = 0;           // differing pixels
  std::int64_t total = 0;
  double percent = 0;
  double rmse = 0;                   // 8-bit units
  DiffPixel first;                   // first differing pixel in reading order of the PNG
  DiffPixel worst;                   // the pixel of max_channel
};

enum class GoldenStatus {
  Match,            // byte-identical
  WithinTolerance,  // differs, every set metric inside its bounds
  Differs,          // outside the tolerance, or a size mismatch
  Missing,          // no golden (and it was not written: CI is set)
  Created,          // no golden; written (update mode, or outside CI)
  Updated,          // differed or was unreadable; rewritten in update mode
  Error,            // bad input: unreadable golden, NaN, empty target, bad name; nothing written
};

const char* to_string(GoldenStatus s);

// The non-asserting result; matches_golden turns it into an AssertionResult.
struct GoldenReport {
  GoldenStatus status = GoldenStatus::Error;
  std::string golden;                // path of the golden file
  std::string failure_dir;           // folder of expected/actual/diff/heatmap, empty if none
  std::vector<std::string> files;    // what was written there
  std::optional<DiffStats> stats;
  std::vector<std::string> notes;    // loose tolerances, created goldens
  std::string message;               // the full explanation

  bool passed() const {
    return status == GoldenStatus::Match || status == GoldenStatus::WithinTolerance ||
           status == GoldenStatus::Created || status == GoldenStatus::Updated;
  }
};

struct GoldenOptions {
  std::string golden_dir;            // empty: golden_dir()
  std::string output_dir;            // failure folder <output_dir>/<name>; empty: failure_dir(name)
};

// Compares `target` (converted to RGBA8 as write_png converts it) with <golden_dir>/<name>.png.
GoldenReport compare_golden(const std::string& name, const ColorTarget& target, const Tolerance& tol = {},
                            const GoldenOptions& options = {});
// The same for RGBA8 bytes, rows bottom-up (GL order), width*height*4.
GoldenReport compare_golden(const std::string& name, const std::vector<std::uint8_t>& rgba8, int width, int height,
                            const Tolerance& tol = {}, const GoldenOptions& options = {});

// EXPECT_TRUE(matches_golden(...)): compare_golden as an assertion; notes are printed.
::testing::AssertionResult matches_golden(const std::string& name, const ColorTarget& target,
                                          const Tolerance& tol = {}, const GoldenOptions& options = {});

// Two image files of any format OpenImageIO reads (PNG, EXR, ...), compared as golden images
// are (channel values x 255; 1..4 channels, expanded to RGBA). NaN or Inf in either, a missing
// or unreadable file, or a size mismatch is reported naming the file. Failure images go to
// `failure_dir` when it is not empty.
GoldenReport compare_image_files(const std::string& expected_path, const std::string& actual_path,
                                 const Tolerance& tol = {}, const std::string& failure_dir = {});

// Where goldens are read and failure output is written (see the top of this file).
std::string golden_dir();
std::string output_dir();
void set_golden_dir(const std::string& dir);   // empty: back to the environment / macro
void set_output_dir(const std::string& dir);
// <golden_dir>/<name>.png
std::string golden_path(const std::string& name);
// <output_dir>/<file>, its parent folders created: anything a test wants to write.
std::string output_path(const std::string& file);
// <output_dir>/<Suite>.<Test>/<name>: the failure folder of `name` in the running test.
std::string failure_dir(const std::string& name);
// Goldens this process created or rewrote, in order.
const std::vector<std::string>& updated_goldens();

namespace detail {
// Called by the static initializer below: the defaults a test target compiled in.
bool register_default_dirs(const char* golden_dir, const char* output_dir);
}  // namespace detail

}  // namespace penumbra::testkit

#if defined(PENUMBRA_GOLDEN_DIR) || defined(PENUMBRA_TEST_OUT_DIR)
#ifndef PENUMBRA_GOLDEN_DIR
#define PENUMBRA_TESTKIT_GOLDEN_DIR_ nullptr
#else
#define PENUMBRA_TESTKIT_GOLDEN_DIR_ PENUMBRA_GOLDEN_DIR
#endif
#ifndef PENUMBRA_TEST_OUT_DIR
#define PENUMBRA_TESTKIT_OUT_DIR_ nullptr
#else
#define PENUMBRA_TESTKIT_OUT_DIR_ PENUMBRA_TEST_OUT_DIR
#endif
namespace penumbra::testkit::detail {
inline const bool default_dirs_registered =
    register_default_dirs(PENUMBRA_TESTKIT_GOLDEN_DIR_, PENUMBRA_TESTKIT_OUT_DIR_);
}  // namespace penumbra::testkit::detail
#endif
