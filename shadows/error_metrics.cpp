// Visibility error statistics over a mask, and the error heat map.
#include "shadows/error_metrics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "pipeline/image_io.h"

namespace penumbra::shadows {

namespace {

void check_inputs(const float* test, const float* truth, const std::vector<std::uint8_t>& mask, int width,
                  int height) {
  if (width < 0 || height < 0)
    throw std::invalid_argument("visibility images must have a non-negative size, got " + std::to_string(width) +
                                " x " + std::to_string(height));
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (mask.size() != n)
    throw std::invalid_argument("mask has " + std::to_string(mask.size()) + " entries for a " + std::to_string(width) +
                                " x " + std::to_string(height) + " image");
  if (n > 0 && (!test || !truth)) throw std::invalid_argument("visibility image pointer is null");
}

double pixel_error(float test, float truth) {
  if (!std::isfinite(test) || !std::isfinite(truth)) return 1.0;
  return std::fabs(static_cast<double>(test) - static_cast<double>(truth));
}

std::uint8_t channel(double c) { return static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0, 1.0) * 255.0)); }

}  // namespace

ErrorMetrics compare_visibility(const float* test, const float* truth, const std::vector<std::uint8_t>& mask, int width,
                                int height) {
  check_inputs(test, truth, mask, width, height);
  ErrorMetrics m;
  std::vector<double> errors;
  double sum = 0.0, sum_sq = 0.0;
  std::size_t over005 = 0, over001 = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    const double e = pixel_error(test[i], truth[i]);
    errors.push_back(e);
    sum += e;
    sum_sq += e * e;
    m.max_err = std::max(m.max_err, e);
    over005 += e > 0.05 ? 1 : 0;
    over001 += e > 0.01 ? 1 : 0;
  }
  m.pixels = errors.size();
  if (m.pixels == 0) return m;
  const double n = static_cast<double>(m.pixels);
  m.mae = sum / n;
  m.rmse = std::sqrt(sum_sq / n);
  m.frac_over_005 = static_cast<double>(over005) / n;
  m.frac_over_001 = static_cast<double>(over001) / n;
  // k = ceil(0.99 n) - 1 in integers: ceil(99 n / 100) = (99 n + 99) / 100.
  const std::size_t k = (99 * m.pixels + 99) / 100 - 1;
  std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(k), errors.end());
  m.p99 = errors[k];
  return m;
}

std::array<std::uint8_t, 4> error_color(double error, double max_error) {
  if (!(max_error > 0.0) || !std::isfinite(max_error))
    throw std::invalid_argument("heat map max error must be finite and > 0, got " + std::to_string(max_error));
  const double t = std::isfinite(error) ? std::clamp(error / max_error, 0.0, 1.0) : 1.0;
  const double s = 3.0 * t;
  return {channel(s), channel(s - 1.0), channel(s - 2.0), 255};
}

std::vector<std::uint8_t> error_heatmap(const float* test, const float* truth, const std::vector<std::uint8_t>& mask,
                                        int width, int height, double max_error) {
  check_inputs(test, truth, mask, width, height);
  error_color(0.0, max_error);  // validates max_error even for an empty image
  std::vector<std::uint8_t> rgba(mask.size() * 4);
  for (std::size_t i = 0; i < mask.size(); ++i) {
    const std::array<std::uint8_t, 4> c =
        mask[i] ? error_color(pixel_error(test[i], truth[i]), max_error) : std::array<std::uint8_t, 4>{0, 0, 96, 255};
    std::copy(c.begin(), c.end(), rgba.begin() + static_cast<std::ptrdiff_t>(4 * i));
  }
  return rgba;
}

void write_error_heatmap(const std::string& png, const float* test, const float* truth,
                         const std::vector<std::uint8_t>& mask, int width, int height, double max_error) {
  const std::vector<std::uint8_t> rgba = error_heatmap(test, truth, mask, width, height, max_error);
  write_png(png, rgba.data(), width, height);
}

}  // namespace penumbra::shadows
