// Homogeneous clipping: outcodes, triangle (Sutherland-Hodgman) and line (Liang-Barsky).
#include "pipeline/clip.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "pipeline/error.h"

namespace penumbra {

namespace {

constexpr int kPlanes = 7;

// Signed distance to plane i; >= 0 is inside.
inline float plane_distance(const glm::vec4& p, int i, const ClipConfig& c) {
  switch (i) {
    case 0: return p.w - kMinW;
    case 1: return c.guard_x * p.w - p.x;
    case 2: return c.guard_x * p.w + p.x;
    case 3: return c.guard_y * p.w - p.y;
    case 4: return c.guard_y * p.w + p.y;
    case 5: return p.w - p.z;  // far
    case 6: return p.w + p.z;  // near
  }
  return 0.0f;
}

inline bool plane_active(int i, const ClipConfig& c) { return c.clip_z || i < 5; }

}  // namespace

ClipConfig make_clip_config(const Viewport& vp, bool depth_clamp) {
  if (vp.width <= 0 || vp.height <= 0 || vp.width > kMaxViewportSize || vp.height > kMaxViewportSize ||
      std::abs(vp.x) > kMaxViewportSize || std::abs(vp.y) > kMaxViewportSize)
    throw PipelineError("viewport " + std::to_string(vp.width) + "x" + std::to_string(vp.height) + " at (" +
                        std::to_string(vp.x) + "," + std::to_string(vp.y) + ") is outside the supported range");
  ClipConfig c;
  c.clip_z = !depth_clamp;
  c.guard_x = 1.0f + 2.0f * kGuardBandPixels / static_cast<float>(vp.width);
  c.guard_y = 1.0f + 2.0f * kGuardBandPixels / static_cast<float>(vp.height);
  return c;
}

std::uint32_t outcode(const glm::vec4& p, const ClipConfig& c) {
  std::uint32_t code = 0;
  for (int i = 0; i < kPlanes; ++i)
    if (plane_active(i, c) && !(plane_distance(p, i, c) >= 0.0f)) code |= 1u << i;  // NaN is outside
  return code;
}

void clip_triangle(const std::array<glm::vec4, 3>& p, const ClipConfig& c, ClippedPolygon& out) {
  const std::uint32_t c0 = outcode(p[0], c), c1 = outcode(p[1], c), c2 = outcode(p[2], c);
  out.clipped = false;
  if ((c0 | c1 | c2) == 0) {
    out.count = 3;
    out.v[0] = {p[0], {1, 0, 0}};
    out.v[1] = {p[1], {0, 1, 0}};
    out.v[2] = {p[2], {0, 0, 1}};
    return;
  }
  out.count = 0;
  if (c0 & c1 & c2) return;  // all outside one plane
  // A vertex with NaN or Inf coordinates cannot be clipped meaningfully: drop the triangle.
  for (const auto& q : p)
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w)) return;

  out.clipped = true;
  std::array<ClipVertex, ClippedPolygon::kMaxVertices> buf[2];
  int n = 3;
  buf[0][0] = {p[0], {1, 0, 0}};
  buf[0][1] = {p[1], {0, 1, 0}};
  buf[0][2] = {p[2], {0, 0, 1}};
  int cur = 0;
  const std::uint32_t any = c0 | c1 | c2;
  for (int plane = 0; plane < kPlanes; ++plane) {
    if (!(any & (1u << plane))) continue;
    const auto& in = buf[cur];
    auto& o = buf[cur ^ 1];
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const ClipVertex& a = in[i];
      const ClipVertex& b = in[(i + 1) % n];
      const float da = plane_distance(a.position, plane, c);
      const float db = plane_distance(b.position, plane, c);
      const bool ina = da >= 0.0f, inb = db >= 0.0f;
      if (ina) o[m++] = a;
      if (ina != inb) {
        // From the inside vertex toward the outside one: symmetric in the edge's direction.
        const ClipVertex& s = ina ? a : b;
        const ClipVertex& e = ina ? b : a;
        const float ds = ina ? da : db, de = ina ? db : da;
        const float t = ds / (ds - de);  // ds >= 0 > de: denominator > 0
        o[m].position = s.position + t * (e.position - s.position);
        o[m].weights = s.weights + t * (e.weights - s.weights);
        ++m;
      }
    }
    n = m;
    cur ^= 1;
    if (n < 3) return;
  }
  out.count = n;
  for (int i = 0; i < n; ++i) out.v[i] = buf[cur][i];
}

bool clip_line(const glm::vec4& a, const glm::vec4& b, const ClipConfig& c, float& t0, float& t1) {
  t0 = 0.0f;
  t1 = 1.0f;
  for (const auto& q : {a, b})
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w)) return false;
  for (int i = 0; i < kPlanes; ++i) {
    if (!plane_active(i, c)) continue;
    const float da = plane_distance(a, i, c), db = plane_distance(b, i, c);
    if (da < 0.0f && db < 0.0f) return false;
    if (da >= 0.0f && db >= 0.0f) continue;
    const float t = da / (da - db);
    if (da < 0.0f) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace penumbra
