// Probes: per-pixel checks over a rectangle, the first and worst failure, and the history of
// the first failing pixel.
#include "testing/probe.h"

#include <cmath>
#include <optional>
#include <sstream>
#include <vector>

namespace penumbra::testkit {

namespace {

enum class Kind { Color, Depth, Stencil };

const char* kChannel[4] = {"r", "g", "b", "a"};

std::string vec_string(const glm::vec4& v, int n) {
  std::ostringstream s;
  s << "(";
  for (int c = 0; c < n; ++c) s << (c ? ", " : "") << v[c];
  s << ")";
  return s.str();
}

// One pixel against the expectation: empty when it passes, else why not; `excess` is how far
// outside the tolerance it is (for the worst pixel).
std::string check_pixel(const Framebuffer& fb, Kind kind, int target, glm::ivec2 p, glm::vec4 expected, glm::vec4 tol,
                        double& excess) {
  std::ostringstream s;
  excess = 0;
  if (kind == Kind::Color) {
    const ColorTarget& t = fb.color(target);
    const glm::vec4 a = t.load(p.x, p.y);
    const int n = t.format() == ColorFormat::R32F ? 1 : 4;
    const bool unorm = t.format() == ColorFormat::RGBA8;
    std::string bad;
    for (int c = 0; c < n; ++c) {
      // RGBA8 in levels: the expected value as a store converts it, the tolerance in levels.
      const double ev = unorm ? to_unorm8(expected[c]) : expected[c];
      const double av = unorm ? static_cast<double>(std::lround(a[c] * 255.0f)) : a[c];
      const double tv = unorm ? static_cast<double>(tol[c]) * 255.0 + 1e-6 : tol[c];
      const double d = std::abs(av - ev);
      if (!(d <= tv)) {
        excess = std::max(excess, d - tv);
        std::ostringstream b;
        b << (bad.empty() ? "" : ", ") << kChannel[c] << " off by " << (unorm ? d / 255.0 : d)
          << (unorm ? " (" + std::to_string(static_cast<int>(d)) + " levels)" : std::string());
        bad += b.str();
      }
    }
    if (bad.empty()) return {};
    s << "colour target " << target << " (" << to_string(t.format()) << ") at pixel (" << p.x << ", " << p.y
      << "): expected " << vec_string(expected, n) << " +- " << vec_string(tol, n) << ", actual " << vec_string(a, n)
      << ": " << bad;
  } else if (kind == Kind::Depth) {
    const float a = fb.depth(p.x, p.y);
    const double d = std::abs(static_cast<double>(a) - expected.x);
    if (d <= tol.x) return {};
    excess = d - tol.x;
    s << "depth at pixel (" << p.x << ", " << p.y << "): expected " << expected.x << " +- " << tol.x << ", actual " << a;
  } else {
    const int a = fb.stencil(p.x, p.y);
    const double d = std::abs(a - static_cast<double>(expected.x));
    if (d <= tol.x) return {};
    excess = d - tol.x;
    s << "stencil at pixel (" << p.x << ", " << p.y << "): expected " << expected.x << " +- " << tol.x << ", actual " << a;
  }
  return s.str();
}

::testing::AssertionResult probe(const ProbeSource& src, Kind kind, int target, Rect r, glm::vec4 expected,
                                 glm::vec4 tol, bool single) {
  const char* what = kind == Kind::Color ? "probe_color" : kind == Kind::Depth ? "probe_depth" : "probe_stencil";
  if (!src.fb) return ::testing::AssertionFailure() << what << ": no framebuffer";
  const Framebuffer& fb = *src.fb;
  if (kind == Kind::Color && !fb.has_color(target))
    return ::testing::AssertionFailure() << what << ": the framebuffer has no colour target " << target;
  if (kind == Kind::Depth && !fb.has_depth()) return ::testing::AssertionFailure() << what << ": the framebuffer has no depth buffer";
  if (kind == Kind::Stencil && !fb.has_stencil())
    return ::testing::AssertionFailure() << what << ": the framebuffer has no stencil buffer";
  for (int c = 0; c < 4; ++c)
    if (!(tol[c] >= 0.0f) || !std::isfinite(expected[c]))
      return ::testing::AssertionFailure() << what << ": the expected value " << vec_string(expected, 4)
                                           << " must be finite and the tolerance " << vec_string(tol, 4)
                                           << " non-negative";
  if (r.empty() || r.x < 0 || r.y < 0 || r.x + r.width > fb.width() || r.y + r.height > fb.height()) {
    std::ostringstream m;
    m << what << ": " << (single ? "pixel (" + std::to_string(r.x) + ", " + std::to_string(r.y) + ")" :
                                   "rectangle (" + std::to_string(r.x) + ", " + std::to_string(r.y) + ") + " +
                                       std::to_string(r.width) + "x" + std::to_string(r.height))
      << " is not inside the " << fb.width() << "x" << fb.height() << " framebuffer";
    return ::testing::AssertionFailure() << m.str();
  }
  std::int64_t failing = 0;
  std::string first, worst;
  glm::ivec2 first_pixel{-1};
  double worst_excess = -1;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) {
      double excess = 0;
      std::string why = check_pixel(fb, kind, target, {x, y}, expected, tol, excess);
      if (why.empty()) continue;
      if (failing == 0) { first = why; first_pixel = {x, y}; }
      if (excess > worst_excess) { worst_excess = excess; worst = why; }
      ++failing;
    }
  if (failing == 0) return ::testing::AssertionSuccess();
  std::ostringstream m;
  if (single) {
    m << first << "\n";
  } else {
    m << failing << " of " << static_cast<std::int64_t>(r.width) * r.height << " pixels of the rectangle (" << r.x
      << ", " << r.y << ") + " << r.width << "x" << r.height << " fail\n  first: " << first << "\n  worst: " << worst
      << "\n";
  }
  if (src.history) m << src.history(first_pixel);
  else m << "(no fragment history: probe a testkit::Frame, or pass the DrawRecord that watched the pixel)\n";
  return ::testing::AssertionFailure() << m.str();
}

}  // namespace

ProbeSource::ProbeSource(const Framebuffer& f, const DrawRecord& record, const DrawState& state) : fb(&f) {
  history = [&f, &record, state](glm::ivec2 p) {
    if (!record.pixel || *record.pixel != p)
      return std::string("(no fragment history: the record watched ") +
             (record.pixel ? "pixel (" + std::to_string(record.pixel->x) + ", " + std::to_string(record.pixel->y) + ")"
                           : std::string("no pixel")) +
             ", not this one)\n";
    return "fragments of the recorded draw at pixel (" + std::to_string(p.x) + ", " + std::to_string(p.y) + "):\n" +
           describe_draw(record, state, f.width(), f.height(), p) + "    now: " + to_string(pixel_value(f, p)) + "\n";
  };
}

::testing::AssertionResult probe_color(const ProbeSource& src, glm::ivec2 p, glm::vec4 expected, glm::vec4 tol,
                                       int target) {
  return probe(src, Kind::Color, target, Rect{p.x, p.y, 1, 1}, expected, tol, true);
}
::testing::AssertionResult probe_color_rect(const ProbeSource& src, const Rect& r, glm::vec4 expected, glm::vec4 tol,
                                            int target) {
  return probe(src, Kind::Color, target, r, expected, tol, false);
}
::testing::AssertionResult probe_depth(const ProbeSource& src, glm::ivec2 p, float expected, float tol) {
  return probe(src, Kind::Depth, 0, Rect{p.x, p.y, 1, 1}, glm::vec4(expected, 0, 0, 0), glm::vec4(tol, 0, 0, 0), true);
}
::testing::AssertionResult probe_depth_rect(const ProbeSource& src, const Rect& r, float expected, float tol) {
  return probe(src, Kind::Depth, 0, r, glm::vec4(expected, 0, 0, 0), glm::vec4(tol, 0, 0, 0), false);
}
::testing::AssertionResult probe_stencil(const ProbeSource& src, glm::ivec2 p, int expected, int tol) {
  return probe(src, Kind::Stencil, 0, Rect{p.x, p.y, 1, 1}, glm::vec4(static_cast<float>(expected), 0, 0, 0),
               glm::vec4(static_cast<float>(tol), 0, 0, 0), true);
}
::testing::AssertionResult probe_stencil_rect(const ProbeSource& src, const Rect& r, int expected, int tol) {
  return probe(src, Kind::Stencil, 0, r, glm::vec4(static_cast<float>(expected), 0, 0, 0),
               glm::vec4(static_cast<float>(tol), 0, 0, 0), false);
}

}  // namespace penumbra::testkit
