// The coverage lookup table and its measured error.
#include "shadows/wedge_coverage.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "shaders/random.h"

namespace penumbra::shadows {

CoverageTable::CoverageTable(CoverageShape shape, int texels) : shape_(shape), texels_(texels) {
  if (texels < 1 || texels > 4096)
    throw std::invalid_argument("coverage table texels must be in 1..4096, got " + std::to_string(texels));
  table_.resize(static_cast<std::size_t>(texels) + 1);
  for (int i = 0; i <= texels; ++i) {
    // Built in double: the table is the reference function sampled, not its float rounding.
    const double s = -1.0 + 2.0 * static_cast<double>(i) / static_cast<double>(texels);
    const double quarter_pi = 0.785398163397448309616;
    const double f = shape == CoverageShape::Disk ? (std::atan(s) + quarter_pi) / (2.0 * quarter_pi) : 0.5 * (s + 1.0);
    table_[static_cast<std::size_t>(i)] = static_cast<float>(f);
  }
}

EdgeRegion random_region(CoverageShape shape, std::uint32_t seed, std::uint32_t index) {
  for (std::uint32_t attempt = 0;; ++attempt) {
    auto u = [&](std::uint32_t k) { return shaders::random01(seed, index, attempt, k); };
    const glm::vec2 a(4.0f * u(0) - 2.0f, 4.0f * u(1) - 2.0f), b(4.0f * u(2) - 2.0f, 4.0f * u(3) - 2.0f);
    const glm::vec2 d = b - a;
    EdgeRegion r;
    r.edge = glm::vec2(-d.y, d.x);
    r.offset = glm::dot(r.edge, a);
    if (r.offset < 0.0f) { r.edge = -r.edge; r.offset = -r.offset; }
    const bool behind = u(4) < 0.25f;
    r.end0 = glm::vec3(a, 1.0f);
    // An end behind p: (x, y, w) with w < 0 is the point (x, y) / w, on the line through the
    // front end's other side (a - d reaches infinity along the line's other direction).
    r.end1 = behind ? glm::vec3(-(a + d), -1.0f) : glm::vec3(b, 1.0f);
    Chord c;
    if (clip_chord(shape, r, c) || attempt > 1000) return r;
  }
}

CoverageError measure_table_error(const CoverageTable& table, int samples, std::uint32_t seed) {
  CoverageError e;
  double sum = 0.0;
  for (int i = 0; i < samples; ++i) {
    const EdgeRegion r = random_region(table.shape(), seed, static_cast<std::uint32_t>(i));
    const double err = std::abs(static_cast<double>(table.coverage(r)) - static_cast<double>(coverage_exact(table.shape(), r)));
    e.max_abs = std::max(e.max_abs, err);
    sum += err;
    ++e.samples;
  }
  e.mean_abs = e.samples > 0 ? sum / e.samples : 0.0;
  return e;
}

}  // namespace penumbra::shadows
