// Golden-image comparison, update mode and actual/diff output for failing tests.
#include "tests/support/golden.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "pipeline/image_io.h"

#ifndef PENUMBRA_GOLDEN_DIR
#error "PENUMBRA_GOLDEN_DIR must be defined by the build (tests/CMakeLists.txt)"
#endif
#ifndef PENUMBRA_TEST_OUT_DIR
#error "PENUMBRA_TEST_OUT_DIR must be defined by the build (tests/CMakeLists.txt)"
#endif

namespace penumbra {

namespace fs = std::filesystem;

namespace {

bool update_requested() {
  const char* v = std::getenv("PENUMBRA_UPDATE_GOLDEN");
  return v != nullptr && std::string(v) == "1";
}

struct Rgba8Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // bottom-up, 4 bytes per pixel
};

std::uint8_t to_byte(float v) {
  const float c = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;
  return static_cast<std::uint8_t>(std::lround(c * 255.0f));
}

// The golden as RGBA8. write_png always writes RGBA; grey and RGB files (an edited golden)
// are expanded the way PNG viewers show them.
Rgba8Image load_golden(const std::string& path) {
  const Image img = read_image(path);
  Rgba8Image out{img.width, img.height, {}};
  const std::size_t n = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height);
  out.rgba.resize(n * 4);
  const auto c = static_cast<std::size_t>(img.channels);
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = &img.pixels[i * c];
    std::uint8_t* q = &out.rgba[i * 4];
    if (c >= 3) {
      q[0] = to_byte(p[0]); q[1] = to_byte(p[1]); q[2] = to_byte(p[2]);
      q[3] = c >= 4 ? to_byte(p[3]) : 255;
    } else {
      q[0] = q[1] = q[2] = to_byte(p[0]);
      q[3] = c == 2 ? to_byte(p[1]) : 255;
    }
  }
  return out;
}

// Byte offset of pixel (x, y) in a bottom-up RGBA8 buffer of the given width.
std::size_t offset(int x, int y, int width) {
  return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 4;
}

std::string rgba_string(const std::uint8_t* p) {
  std::ostringstream s;
  s << "(" << int(p[0]) << ", " << int(p[1]) << ", " << int(p[2]) << ", " << int(p[3]) << ")";
  return s.str();
}

}  // namespace

std::string golden_path(const std::string& name) {
  return std::string(PENUMBRA_GOLDEN_DIR) + "/" + name + ".png";
}

std::string test_output_path(const std::string& file) {
  const fs::path p = fs::path(PENUMBRA_TEST_OUT_DIR) / file;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);  // a later write reports the real error
  return p.string();
}

::testing::AssertionResult matches_golden(const std::string& name, const ColorTarget& target) {
  return matches_golden(name, target, PENUMBRA_GOLDEN_DIR);
}

::testing::AssertionResult matches_golden(const std::string& name, const ColorTarget& target,
                                          const std::string& golden_dir) {
  if (name.empty()) return ::testing::AssertionFailure() << "matches_golden: empty golden name";
  if (target.width() < 1 || target.height() < 1)
    return ::testing::AssertionFailure() << "matches_golden('" << name << "'): the colour target is empty";

  const std::string golden = golden_dir + "/" + name + ".png";
  const std::vector<std::uint8_t> actual = to_rgba8(target);
  const int w = target.width(), h = target.height();
  std::error_code ec;
  const bool golden_exists = fs::exists(golden, ec);

  if (update_requested()) {
    // Leave an identical golden alone so an update run does not churn unchanged files.
    if (golden_exists) {
      try {
        const Rgba8Image g = load_golden(golden);
        if (g.width == w && g.height == h && g.rgba == actual)
          return ::testing::AssertionSuccess() << "golden " << golden << " is unchanged";
      } catch (const ImageError&) {
        // unreadable: overwrite it below
      }
    }
    try {
      write_png(golden, actual.data(), w, h);
    } catch (const ImageError& e) {
      return ::testing::AssertionFailure() << "PENUMBRA_UPDATE_GOLDEN=1: " << e.what();
    }
    std::cout << "[  GOLDEN  ] " << (golden_exists ? "updated " : "created ") << golden << "\n";
    return ::testing::AssertionSuccess() << "golden " << golden << (golden_exists ? " updated" : " created");
  }

  const std::string actual_path = test_output_path(name + ".actual.png");
  const std::string diff_path = test_output_path(name + ".diff.png");
  // Written on every failure so the render can be looked at; errors go into the message.
  auto write_actual = [&]() -> std::string {
    try {
      write_png(actual_path, actual.data(), w, h);
      return "  actual: " + actual_path + "\n";
    } catch (const ImageError& e) {
      return std::string("  (could not write the actual image: ") + e.what() + ")\n";
    }
  };

  if (!golden_exists) {
    const std::string wrote = write_actual();
    return ::testing::AssertionFailure()
           << "golden image " << golden << " does not exist.\n"
           << wrote << "  Review the actual image, then run the test with PENUMBRA_UPDATE_GOLDEN=1 to create it.";
  }

  Rgba8Image g;
  try {
    g = load_golden(golden);
  } catch (const ImageError& e) {
    const std::string wrote = write_actual();
    return ::testing::AssertionFailure() << e.what() << "\n"
                                         << wrote << "  Fix or regenerate it with PENUMBRA_UPDATE_GOLDEN=1.";
  }

  // Compare over the actual image's extent; pixels the golden does not have differ.
  long long differing = 0;
  int first_x = -1, first_y = -1;
  std::vector<std::uint8_t> diff(actual.size());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t ai = offset(x, y, w);
      std::uint8_t* d = &diff[ai];
      const bool inside = x < g.width && y < g.height;
      const std::uint8_t* gp = inside ? &g.rgba[offset(x, y, g.width)] : nullptr;
      const bool same = inside && gp[0] == actual[ai] && gp[1] == actual[ai + 1] && gp[2] == actual[ai + 2] &&
                        gp[3] == actual[ai + 3];
      if (same) {
        // Rec. 601 luma in integers, halved: the golden stays recognisable, magenta stands out.
        const int luma = (77 * gp[0] + 150 * gp[1] + 29 * gp[2]) >> 8;
        d[0] = d[1] = d[2] = static_cast<std::uint8_t>(luma / 2);
        d[3] = 255;
      } else {
        d[0] = 255; d[1] = 0; d[2] = 255; d[3] = 255;
        if (differing == 0) { first_x = x; first_y = y; }
        ++differing;
      }
    }
  }
  if (differing == 0 && g.width == w && g.height == h) return ::testing::AssertionSuccess();

  const std::string wrote_actual = write_actual();
  std::string wrote_diff;
  try {
    write_png(diff_path, diff.data(), w, h);
    wrote_diff = "  diff:   " + diff_path + " (magenta = differs)\n";
  } catch (const ImageError& e) {
    wrote_diff = std::string("  (could not write the diff image: ") + e.what() + ")\n";
  }

  ::testing::AssertionResult r = ::testing::AssertionFailure();
  r << "image differs from golden " << golden << "\n";
  if (g.width != w || g.height != h)
    r << "  size: actual " << w << "x" << h << ", golden " << g.width << "x" << g.height << "\n";
  r << "  " << differing << " of " << static_cast<long long>(w) * h << " pixels differ";
  if (differing > 0) {
    const std::size_t ai = offset(first_x, first_y, w);
    r << "; first differing pixel at (" << first_x << ", " << first_y << ") (GL window coordinates, y up; row "
      << (h - 1 - first_y) << " from the top of the PNG): actual " << rgba_string(&actual[ai]);
    if (first_x < g.width && first_y < g.height)
      r << ", golden " << rgba_string(&g.rgba[offset(first_x, first_y, g.width)]);
    else
      r << ", outside the golden";
  }
  r << "\n" << wrote_actual << wrote_diff
    << "  If the change is intended, rerun with PENUMBRA_UPDATE_GOLDEN=1 and review the new golden.";
  return r;
}

}  // namespace penumbra
