// Golden-image checks for tests: compare a render with tests/golden/<name>.png byte for byte
// and, on a mismatch, write the actual image and a diff next to the build.
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "pipeline/framebuffer.h"

namespace penumbra {

// PENUMBRA_GOLDEN_DIR "/" name ".png" (the golden folder in the source tree).
std::string golden_path(const std::string& name);

// PENUMBRA_TEST_OUT_DIR "/" file, with its parent folders created, for anything a test
// wants to write (never into the source tree).
std::string test_output_path(const std::string& file);

// EXPECT_TRUE(matches_golden("shadow_map/basic", fb.color(0))).
//
// The target is converted to 8-bit RGBA exactly as write_png converts it (to_rgba8) and
// compared byte for byte with the golden PNG. On a mismatch it writes
// PENUMBRA_TEST_OUT_DIR/<name>.actual.png and <name>.diff.png (magenta where any byte
// differs, a dimmed grey copy of the golden elsewhere) and fails with both paths, the
// number of differing pixels and the first one (scanning from y = 0, the bottom row, in GL
// window coordinates).
//
// With the environment variable PENUMBRA_UPDATE_GOLDEN=1 it (re)writes the golden instead
// and succeeds, printing a notice. Without it a missing golden is a failure, never created
// silently: a golden must be reviewed before it is trusted.
::testing::AssertionResult matches_golden(const std::string& name, const ColorTarget& target);

// The same against <golden_dir>/<name>.png; used to test the mechanism itself without
// touching the source tree.
::testing::AssertionResult matches_golden(const std::string& name, const ColorTarget& target,
                                          const std::string& golden_dir);

}  // namespace penumbra
