// Error of a technique's visibility term against the ground truth (ground_truth.h), over the
// pixels a mask selects, and a heat map of the per-pixel error.
//
// Which pixels count: those with mask[i] != 0. Build the mask with receiver_mask(truth):
// every surface pixel (the truth's camera ray hit a triangle; background never counts), and with
// exclude_unlit = true only those whose direct light from the emitter is not identically zero
// (a surface turned away from the whole light, or behind a rect's emitting side, is dark
// whatever its visibility, so a technique's value there does not show). Both images are
// width*height floats, rows bottom-up like the framebuffer; test and truth must come from the
// same camera and depth buffer.
//
// Per-pixel error e_i = |test_i - truth_i| in double precision; a non-finite test or truth
// value counts as error 1 (the largest a visibility can be off by). Over the n counted pixels:
//   mae           = sum e_i / n
//   rmse          = sqrt(sum e_i^2 / n)
//   max_err       = max e_i
//   p99           = the order statistic e_(k) with k = ceil(0.99 n) - 1 (0-based, ascending):
//                   at least 99 % of the counted pixels have e_i <= p99
//   frac_over_005 = #{e_i > 0.05} / n,  frac_over_001 = #{e_i > 0.01} / n (strictly greater)
// n = 0 (empty mask) gives pixels = 0 and every figure 0, never NaN.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>


namespace penumbra::shadows {

struct ErrorMetrics {
  double mae = 0.0, rmse = 0.0, max_err = 0.0, p99 = 0.0, frac_over_005 = 0.0, frac_over_001 = 0.0;
  std::size_t pixels = 0;
};

// Throws std::invalid_argument when width or height is negative, a pointer is null for a
// non-empty image, or mask.size() != width * height.
ErrorMetrics compare_visibility(const float* test, const float* truth, const std::vector<std::uint8_t>& mask, int width,
                                int height);

// The heat map's colour ramp for t = clamp(error / max_error, 0, 1): black (t = 0) -> red
// (t = 1/3) -> yellow (t = 2/3) -> white (t = 1), linear in each third, each channel
// round(255 c). Pixels outside the mask are dark blue (0, 0, 96), so they never pass for
// zero error. Alpha 255.
inline constexpr float kDefaultHeatmapMaxError = 0.5f;
std::array<std::uint8_t, 4> error_color(double error, double max_error = kDefaultHeatmapMaxError);
// width*height*4 bytes, rows bottom-up, from the same inputs as compare_visibility.
std::vector<std::uint8_t> error_heatmap(const float* test, const float* truth, const std::vector<std::uint8_t>& mask,
                                        int width, int height, double max_error = kDefaultHeatmapMaxError);
// The heat map as an 8-bit RGBA PNG (pipeline/image_io.h write_png; written upright).
// Throws ImageError when the file cannot be written, std::invalid_argument as above or for
// max_error <= 0.
void write_error_heatmap(const std::string& png, const float* test, const float* truth,
                         const std::vector<std::uint8_t>& mask, int width, int height,
                         double max_error = kDefaultHeatmapMaxError);

}  // namespace penumbra::shadows
