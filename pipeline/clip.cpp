// Homogeneous clipping: outcodes, triangle (Sutherland-Hodgman) and line (Liang-Barsky).
#include "pipeline/clip.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "pipeline/error.h"

namespace penumbra {

namespace {

constexpr int kPlanes = 7;

// Signed distance to plane i; >= 0 is inside. In double: with coordinates of 1e9 a float
// distance such as g w - x loses ~32 units, which moves the crossing by pixels.
inline double plane_distance(const glm::vec4& p, int i, const ClipConfig& c) {
  const double x = p.x, y = p.y, z = p.z, w = p.w;
  switch (i) {
    case 0: return w - static_cast<double>(kMinW);
    case 1: return c.guard_x * w - x;
    case 2: return c.guard_x * w + x;
    case 3: return c.guard_y * w - y;
    case 4: return c.guard_y * w + y;
    case 5: return w - z;  // z <= w
    case 6: return c.z_from_zero ? z : w + z;  // z >= 0 (ZeroToOne) or z >= -w
  }
  return 0.0;
}

inline bool finite4(const glm::vec4& q) {
  return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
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
  c.z_from_zero = vp.clip_depth == ClipDepth::ZeroToOne;
  c.guard_x = 1.0f + 2.0f * kGuardBandPixels / static_cast<float>(vp.width);
  c.guard_y = 1.0f + 2.0f * kGuardBandPixels / static_cast<float>(vp.height);
  return c;
}

std::uint32_t outcode(const glm::vec4& p, const ClipConfig& c) {
  // A non-finite coordinate is outside (bit 0) even where no active plane reads it (z under
  // depth clamp, w = +inf with x = y = z = 0): no trivial accept may let it reach the divide
  // (contract 3); the clipper then drops the primitive.
  std::uint32_t code = finite4(p) ? 0u : 1u;
  for (int i = 0; i < kPlanes; ++i)
    if (plane_active(i, c) && !(plane_distance(p, i, c) >= 0.0)) code |= 1u << i;  // NaN is outside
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
    if (!finite4(q)) return;

  out.clipped = true;
  std::array<ClipVertex, ClippedPolygon::kMaxVertices> buf[2];
  int n = 3;
  buf[0][0] = {p[0], {1, 0, 0}};
  buf[0][1] = {p[1], {0, 1, 0}};
  buf[0][2] = {p[2], {0, 0, 1}};
  int cur = 0;
  for (int plane = 0; plane < kPlanes; ++plane) {
    if (!plane_active(plane, c)) continue;
    const auto& in = buf[cur];
    // Which planes to clip against is decided on the current polygon, not on the input's
    // outcodes: a vertex made by an earlier plane is rounded to float and may sit an ulp
    // outside a plane that no input vertex crossed.
    bool all_in = true;
    for (int i = 0; i < n && all_in; ++i) all_in = plane_distance(in[i].position, plane, c) >= 0.0;
    if (all_in) continue;
    auto& o = buf[cur ^ 1];
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const ClipVertex& a = in[i];
      const ClipVertex& b = in[(i + 1) % n];
      const double da = plane_distance(a.position, plane, c);
      const double db = plane_distance(b.position, plane, c);
      const bool ina = da >= 0.0, inb = db >= 0.0;
      if (ina) o[m++] = a;
      if (ina != inb) {
        // From the inside vertex toward the outside one: symmetric in the edge's direction.
        const ClipVertex& s = ina ? a : b;
        const ClipVertex& e = ina ? b : a;
        const double ds = ina ? da : db, de = ina ? db : da;
        // (1 - t) s + t e with both weights computed directly, in double: s + t (e - s) in
        // float misplaces the crossing by pixels at 1e9 NDC, and returns e itself (w = 0)
        // when t rounds to 1 toward a vertex at infinity (GL 4.6 §13.7.1, eq. 13.4).
        const double t = ds / (ds - de), u = -de / (ds - de);  // ds >= 0 > de: denominator > 0
        o[m].position = glm::vec4(u * glm::dvec4(s.position) + t * glm::dvec4(e.position));
        o[m].weights = glm::vec3(u * glm::dvec3(s.weights) + t * glm::dvec3(e.weights));
        // Rounding may leave w an ulp below kMinW; raising w keeps every other plane satisfied.
        o[m].position.w = std::max(o[m].position.w, kMinW);
        ++m;
      }
    }
    n = m;
    cur ^= 1;
    if (n < 3) return;
  }
  // Start the polygon at its lexicographically smallest vertex (x, y, z, w): the fan the draw
  // builds from v[0] is then the same for a triangle and for the same triangle given in another
  // order or reversed (Sutherland-Hodgman's output starts wherever the input order led it), so
  // both rasterize to the same fragments (see setup_triangle).
  const auto& r = buf[cur];
  auto less = [](const glm::vec4& a, const glm::vec4& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    if (a.z != b.z) return a.z < b.z;
    return a.w < b.w;
  };
  int first = 0;
  for (int i = 1; i < n; ++i)
    if (less(r[i].position, r[first].position)) first = i;
  out.count = n;
  for (int i = 0; i < n; ++i) out.v[i] = r[(first + i) % n];
}

bool clip_line(const glm::vec4& a, const glm::vec4& b, const ClipConfig& c, float& t0, float& t1) {
  t0 = 0.0f;
  t1 = 1.0f;
  for (const auto& q : {a, b})
    if (!finite4(q)) return false;
  for (int i = 0; i < kPlanes; ++i) {
    if (!plane_active(i, c)) continue;
    const double da = plane_distance(a, i, c), db = plane_distance(b, i, c);
    if (da < 0.0 && db < 0.0) return false;
    if (da >= 0.0 && db >= 0.0) continue;
    const float t = static_cast<float>(da / (da - db));
    if (da < 0.0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  // The draw evaluates the kept ends as a + t (b - a) in float (lerp_varyings), which rounds
  // to w = 0 when t rounds to 1 toward a vertex at infinity: step t inward by ulps until both
  // ends have w >= kMinW, so the divide stays finite (contract 3). Each end's w is computed
  // exactly as the draw forms that end (emit_line): the near end is a itself only at t0 = 0
  // and interpolated otherwise, even at t0 = 1, where a + 1 (b - a) need not be b (b.w - a.w
  // rounds away b.w when |a.w| is huge: w = 0; found by tests/fuzz/fuzz_draw); the far end
  // likewise is b only at t1 = 1.
  auto lerp_w = [&](float t) { return a.w + t * (b.w - a.w); };
  auto w0 = [&](float t) { return t == 0.0f ? a.w : lerp_w(t); };
  auto w1 = [&](float t) { return t == 1.0f ? b.w : lerp_w(t); };
  for (int k = 0; k < 16 && w1(t1) < kMinW && t1 > t0; ++k) t1 = std::nextafter(t1, t0);
  for (int k = 0; k < 16 && w0(t0) < kMinW && t0 < t1; ++k) t0 = std::nextafter(t0, t1);
  return w0(t0) >= kMinW && w1(t1) >= kMinW;
}

}  // namespace penumbra
