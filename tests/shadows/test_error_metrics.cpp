// Visibility error metrics (shadows/error_metrics.h): constructed image pairs with known MAE,
// RMSE, max, p99 and threshold fractions; mask handling; the heat map's ramp and PNG.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "pipeline/image_io.h"
#include "shadows/error_metrics.h"
#include "shadows/ground_truth.h"
#include "testing/golden.h"

using namespace penumbra;
using namespace penumbra::shadows;

// Eight pixels, truth 0.5, errors chosen exactly representable: 0, 1/128 (under 0.01),
// 1/32 (between 0.01 and 0.05), 1/16 (over 0.05), 1/8, 1/4, 3/8, 1/2 (test below truth).
TEST(ErrorMetrics, KnownFigures) {
  const std::vector<double> e = {0.0, 1.0 / 128, 1.0 / 32, 1.0 / 16, 1.0 / 8, 1.0 / 4, 3.0 / 8, 1.0 / 2};
  std::vector<float> truth(8, 0.5f), test(8);
  for (std::size_t i = 0; i < 8; ++i) test[i] = static_cast<float>(i % 2 ? 0.5 + e[i] : 0.5 - e[i]);
  const std::vector<std::uint8_t> mask(8, 1);
  const ErrorMetrics m = compare_visibility(test.data(), truth.data(), mask, 4, 2);
  double sum = 0, sq = 0;
  for (double x : e) { sum += x; sq += x * x; }
  EXPECT_EQ(m.pixels, 8u);
  EXPECT_DOUBLE_EQ(m.mae, sum / 8);          // 1.3515625 / 8
  EXPECT_DOUBLE_EQ(m.mae, 0.1689453125);
  EXPECT_DOUBLE_EQ(m.rmse, std::sqrt(sq / 8));
  EXPECT_DOUBLE_EQ(m.max_err, 0.5);
  EXPECT_DOUBLE_EQ(m.p99, 0.5);              // n = 8: index ceil(7.92) - 1 = 7, the largest
  EXPECT_DOUBLE_EQ(m.frac_over_005, 5.0 / 8);
  EXPECT_DOUBLE_EQ(m.frac_over_001, 6.0 / 8);
}

// p99 is the order statistic at index ceil(0.99 n) - 1 of the ascending errors, for sizes where
// that index is and is not the maximum, with the errors in scrambled order.
TEST(ErrorMetrics, P99OrderStatistic) {
  for (int n : {1, 2, 99, 100, 101, 150, 200, 1000, 1234}) {
    std::vector<float> truth(static_cast<std::size_t>(n), 0.0f), test(static_cast<std::size_t>(n));
    // Errors k/2048 for k = 0..n-1 (exact in float for n <= 2048), placed by a permutation.
    for (int k = 0; k < n; ++k) test[static_cast<std::size_t>((k * 37 + 11) % n)] = static_cast<float>(k) / 2048.0f;
    // (37 is coprime to every n above, so each slot gets exactly one error.)
    const std::vector<std::uint8_t> mask(static_cast<std::size_t>(n), 1);
    const ErrorMetrics m = compare_visibility(test.data(), truth.data(), mask, n, 1);
    const int index = static_cast<int>(std::ceil(0.99 * n - 1e-9)) - 1;
    EXPECT_DOUBLE_EQ(m.p99, index / 2048.0) << "n = " << n;
    EXPECT_DOUBLE_EQ(m.max_err, (n - 1) / 2048.0);
  }
  // n = 200: index 197; n = 101: index 99 (ceil(99.99) = 100), not the maximum 100.
  std::vector<float> t(101, 0.0f), z(101, 0.0f);
  for (int k = 0; k < 101; ++k) t[static_cast<std::size_t>(k)] = static_cast<float>(k) / 1024.0f;
  EXPECT_DOUBLE_EQ(compare_visibility(t.data(), z.data(), std::vector<std::uint8_t>(101, 1), 101, 1).p99, 99.0 / 1024);
}

// Only mask != 0 counts: huge errors outside the mask change nothing.
TEST(ErrorMetrics, MaskSelectsPixels) {
  const std::vector<float> truth = {1.0f, 1.0f, 0.0f, 0.0f, 0.5f, 0.5f};
  const std::vector<float> test = {0.75f, 0.0f, 0.25f, 1.0f, 0.5f, -3.0f};
  const std::vector<std::uint8_t> mask = {1, 0, 1, 0, 1, 0};
  const ErrorMetrics m = compare_visibility(test.data(), truth.data(), mask, 3, 2);
  EXPECT_EQ(m.pixels, 3u);
  EXPECT_DOUBLE_EQ(m.mae, 0.5 / 3);
  EXPECT_DOUBLE_EQ(m.rmse, std::sqrt(0.125 / 3));
  EXPECT_DOUBLE_EQ(m.max_err, 0.25);
  EXPECT_DOUBLE_EQ(m.frac_over_005, 2.0 / 3);
  // Values outside [0, 1] are errors like any other.
  const std::vector<std::uint8_t> all(6, 1);
  EXPECT_DOUBLE_EQ(compare_visibility(test.data(), truth.data(), all, 3, 2).max_err, 3.5);
}

// An empty mask (or image) gives pixels = 0 and zeros, never NaN.
TEST(ErrorMetrics, EmptyMask) {
  const std::vector<float> a = {0.0f, 1.0f}, b = {1.0f, 0.0f};
  for (const ErrorMetrics& m : {compare_visibility(a.data(), b.data(), {0, 0}, 2, 1),
                                compare_visibility(nullptr, nullptr, {}, 0, 0)}) {
    EXPECT_EQ(m.pixels, 0u);
    for (double v : {m.mae, m.rmse, m.max_err, m.p99, m.frac_over_005, m.frac_over_001}) {
      EXPECT_FALSE(std::isnan(v));
      EXPECT_EQ(v, 0.0);
    }
  }
}

// A non-finite value counts as error 1; bad arguments throw.
TEST(ErrorMetrics, NonFiniteAndBadArguments) {
  const std::vector<float> test = {std::nanf(""), INFINITY, 0.5f}, truth = {0.5f, 0.5f, 0.5f};
  const ErrorMetrics m = compare_visibility(test.data(), truth.data(), {1, 1, 1}, 3, 1);
  EXPECT_DOUBLE_EQ(m.mae, 2.0 / 3);
  EXPECT_DOUBLE_EQ(m.max_err, 1.0);
  EXPECT_THROW(compare_visibility(test.data(), truth.data(), {1, 1}, 3, 1), std::invalid_argument);
  EXPECT_THROW(compare_visibility(nullptr, truth.data(), {1, 1, 1}, 3, 1), std::invalid_argument);
  EXPECT_THROW(compare_visibility(test.data(), truth.data(), {}, -1, 0), std::invalid_argument);
  EXPECT_THROW(error_color(0.1, 0.0), std::invalid_argument);
}

// The ramp: black at 0, red at max/3, yellow at 2 max/3, white at and beyond max, linear in
// between; masked-out pixels dark blue.
TEST(ErrorMetrics, HeatmapRamp) {
  using C = std::array<std::uint8_t, 4>;
  EXPECT_EQ(error_color(0.0), (C{0, 0, 0, 255}));
  EXPECT_EQ(error_color(0.5 / 3), (C{255, 0, 0, 255}));
  EXPECT_EQ(error_color(1.0 / 3), (C{255, 255, 0, 255}));
  EXPECT_EQ(error_color(0.5), (C{255, 255, 255, 255}));
  EXPECT_EQ(error_color(7.0), (C{255, 255, 255, 255}));
  EXPECT_EQ(error_color(0.25), (C{255, 128, 0, 255}));       // t = 1/2: green 0.5 -> round(127.5)
  EXPECT_EQ(error_color(0.375, 1.5), (C{191, 0, 0, 255}));    // t = 1/4: red 0.75 -> 191.25
  EXPECT_EQ(error_color(1.375, 1.5), (C{255, 255, 191, 255}));  // t = 11/12: blue 0.75
  EXPECT_EQ(error_color(0.1, 0.2), error_color(0.25, 0.5));  // scales with max_error
}

// The PNG holds the ramp's colours, rows bottom-up in memory as read back by read_image.
TEST(ErrorMetrics, HeatmapPng) {
  const int w = 3, h = 2;
  const std::vector<float> truth = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  const std::vector<float> test = {0.0f, 0.5f / 3.0f, 0.5f, 1.0f, 0.25f, 0.9f};
  const std::vector<std::uint8_t> mask = {1, 1, 1, 1, 1, 0};
  const std::string path = testkit::output_path("error_metrics/heatmap.png");
  write_error_heatmap(path, test.data(), truth.data(), mask, w, h);
  const Image img = read_image(path);
  ASSERT_EQ(img.width, w);
  ASSERT_EQ(img.height, h);
  ASSERT_EQ(img.channels, 4);
  const std::vector<std::uint8_t> expected = error_heatmap(test.data(), truth.data(), mask, w, h);
  const std::uint8_t blue[4] = {0, 0, 96, 255};
  for (int i = 0; i < w * h; ++i)
    for (int c = 0; c < 4; ++c) {
      const float got = img.pixels[static_cast<std::size_t>(4 * i + c)] * 255.0f;
      EXPECT_NEAR(got, expected[static_cast<std::size_t>(4 * i + c)], 1e-3f) << i << " " << c;
      if (i == 5) {
        EXPECT_NEAR(got, blue[c], 1e-3f);
      }
    }
  // Pixel 1 (bottom row) is red, pixel 0 black: the bottom-up order survived the file.
  EXPECT_NEAR(img.pixels[4], 1.0f, 1e-6f);
  EXPECT_NEAR(img.pixels[5], 0.0f, 1e-6f);
  EXPECT_NEAR(img.pixels[0], 0.0f, 1e-6f);
  for (int i : {2, 3})  // errors 0.5 and 1: white
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.pixels[static_cast<std::size_t>(4 * i + c)], 1.0f, 1e-6f);
}

// The penumbra region (shadows::penumbra_mask): partial truth only, receivers only, and a band
// of one pixel left out around depth discontinuities, the image border and the background.
TEST(PenumbraMask, PartialTruthOnSmoothSurfacesOnly) {
  const int w = 12, h = 8;
  shadows::VisibilityImage img;
  img.width = w;
  img.height = h;
  img.visibility.assign(w * h, 0.5f);
  img.surface.assign(w * h, 1);
  img.receives_light.assign(w * h, 1);
  std::vector<float> depth(w * h);
  const auto at = [&](int x, int y) { return static_cast<std::size_t>(y * w + x); };
  // A tilted plane (window depth affine in x and y, as a plane's is) for x < 8; a wall much
  // nearer for x >= 8: a depth step between columns 7 and 8.
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) depth[at(x, y)] = x < 8 ? 0.9f + 0.001f * static_cast<float>(x) + 0.0003f * static_cast<float>(y) : 0.5f;
  img.visibility[at(2, 3)] = 0.0f;        // umbra: out
  img.visibility[at(3, 3)] = 1.0f;        // lit: out
  img.receives_light[at(4, 3)] = 0;       // turned away from the light: out
  img.surface[at(3, 6)] = 0;              // background: out, and its neighbours too
  const std::vector<std::uint8_t> m = shadows::penumbra_mask(img, depth.data());
  ASSERT_EQ(m.size(), depth.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool want = x >= 1 && x <= w - 2 && y >= 1 && y <= h - 2;   // the border has no 3x3 neighbourhood
      want = want && x != 7 && x != 8;                           // the step's two sides
      want = want && !(x == 2 && y == 3) && !(x == 3 && y == 3) && !(x == 4 && y == 3);
      want = want && !(std::abs(x - 3) <= 1 && std::abs(y - 6) <= 1);   // background and its ring
      EXPECT_EQ(m[at(x, y)], want ? 1 : 0) << x << "," << y;
    }
  EXPECT_THROW(shadows::penumbra_mask(img, nullptr), std::invalid_argument);
}
