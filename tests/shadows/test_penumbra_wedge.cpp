// Penumbra wedges (report 3.2, 4.5): wedge geometry and the coverage it encloses against sampled
// light, the closed-form penumbra of a straight edge (rect: linear ramp; disk: circular segment),
// CPU == GS and every skip bit for bit, convergence to the hard shadow, the bunny against 1024
// accumulated hard shadows and the ray-traced ground truth, and degenerate numerics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>

#include "shaders/camera_depth.h"
#include "pipeline/image_io.h"
#include "scene/builtin.h"
#include "scene/procedural.h"
#include "scene/scene.h"
#include "shaders/penumbra_wedge_shaders.h"
#include "shaders/random.h"
#include "shadows/accumulation.h"
#include "shadows/error_metrics.h"
#include "shadows/ground_truth.h"
#include "shadows/penumbra_wedge.h"
#include "testing/golden.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

struct Skips {
  bool force_zfail = false, unbounded = false;
};

struct WedgeFrame {
  Framebuffer fb;
  std::vector<float> raw, umbra;
  PenumbraWedgeStats stats;
};

WedgeFrame render_wedges(const PreparedScene& ps, const AreaLight& light, const PenumbraWedgeSettings& cfg, int w, int h,
                         int threads = 2, Skips skips = {}) {
  Pipeline p(PipelineOptions{.threads = threads});
  WedgeFrame f{make_frame_buffer(w, h), {}, {}, {}};
  PassTimes t;
  PenumbraWedgeTechnique tech;
  tech.set_force_zfail(skips.force_zfail);
  tech.set_unbounded_wedges(skips.unbounded);
  tech.render(p, f.fb, ps, light, cfg, FrameOptions{.width = w, .height = h}, t);
  f.raw = tech.raw_visibility();
  f.umbra = tech.umbra();
  f.stats = tech.stats();
  return f;
}

// A grey-scale PNG of a visibility image (1 = white), rows bottom-up like the framebuffer; red
// where the raw sum went below 0, blue above 1 (both removed by the final clamp).
void write_visibility_png(const std::string& file, const std::vector<float>& v, int w, int h) {
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w) * h * 4);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const float c = std::clamp(v[i], 0.0f, 1.0f);
    const auto b = static_cast<std::uint8_t>(c * 255.0f + 0.5f);
    rgba[4 * i] = v[i] < -1e-4f ? 255 : b;
    rgba[4 * i + 1] = b;
    rgba[4 * i + 2] = v[i] > 1.0f + 1e-4f ? 255 : b;
    rgba[4 * i + 3] = 255;
  }
  write_png(testkit::output_path(file), rgba.data(), w, h);
}

std::vector<float> target1(const Framebuffer& fb) { return fb.color(1).floats(); }

// World point of a pixel from the depth buffer, in double (independent of the technique's).
glm::dvec3 unproject(const Framebuffer& fb, const CameraMatrices& cam, int x, int y) {
  const double d = fb.depth(x, y);
  const glm::dvec4 ndc((x + 0.5) / fb.width() * 2.0 - 1.0, (y + 0.5) / fb.height() * 2.0 - 1.0, shaders::camera_depth::ndc_z(d), 1.0);
  const glm::dvec4 w = glm::inverse(glm::dmat4(cam.view_projection)) * ndc;
  return glm::dvec3(w) / w.w;
}

AreaLight sphere_light(glm::vec3 c, float r) {
  AreaLight l;
  l.shape = LightShape::Sphere;
  l.centre = c;
  l.radius = r;
  return l;
}

AreaLight rect_light(glm::vec3 c, glm::vec2 size, glm::vec3 tangent = glm::vec3(1.0f, 0.0f, 0.0f)) {
  AreaLight l;
  l.shape = LightShape::Rect;
  l.centre = c;
  l.size = size;
  l.normal = glm::vec3(0.0f, -1.0f, 0.0f);
  l.tangent = tangent;
  return l;
}

// ---- Sampled coverage, independent of the wedge code: the fraction of a 128 x 128 grid of
// points y on the emitter (area_light.h's uniform map, cell centres) whose segment [p, y]
// crosses the quad Q of edge (e0, e1): the edge and its extrusion away from c. A crossing point
// X of Q's plane lies on Q when X - c = a (e0 - c) + b (e1 - c) with a, b >= 0 and a + b >= 1.
// A straight occluder edge crosses at most ~2 x 128 grid cells, so the estimate is within
// ~128 / 16384 < 0.008 of the true fraction.
double sampled_coverage(const AreaLight& light, glm::dvec3 p, glm::dvec3 e0, glm::dvec3 e1, int n = 128) {
  const glm::dvec3 c(light.centre), a = e0 - c, b = e1 - c, nq = glm::cross(a, b);
  const double aa = glm::dot(a, a), ab = glm::dot(a, b), bb = glm::dot(b, b), det = aa * bb - ab * ab;
  const EmitterFrame ef = emitter_frame(light, glm::vec3(p));
  int hits = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const glm::dvec3 y(ef.point(glm::vec2((static_cast<float>(i) + 0.5f) / static_cast<float>(n), (static_cast<float>(j) + 0.5f) / static_cast<float>(n))));
      const double sp = glm::dot(nq, p - c), sy = glm::dot(nq, y - c);
      if (sp * sy >= 0.0) continue;
      const glm::dvec3 x = p + (y - p) * (sp / (sp - sy)) - c;
      const double xa = glm::dot(x, a), xb = glm::dot(x, b);
      const double al = (xa * bb - xb * ab) / det, be = (xb * aa - xa * ab) / det;
      if (al >= 0.0 && be >= 0.0 && al + be >= 1.0) ++hits;
    }
  return static_cast<double>(hits) / (static_cast<double>(n) * n);
}

// A random silhouette edge near a light at the origin, with the light in front of it.
struct EdgeCase {
  glm::vec3 e0, e1;
  AreaLight light;
};

EdgeCase random_edge(std::uint32_t seed, std::uint32_t i) {
  auto u = [&](std::uint32_t k) { return shaders::random01(seed, i, k); };
  EdgeCase e;
  const glm::vec3 mid(4.0f * u(0) - 2.0f, -3.0f - 4.0f * u(1), 4.0f * u(2) - 2.0f);
  const glm::vec3 dir = glm::normalize(glm::vec3(u(3) - 0.5f, 0.6f * (u(4) - 0.5f), u(5) - 0.5f));
  const float len = 0.05f + 3.0f * u(6);
  e.e0 = mid - 0.5f * len * dir;
  e.e1 = mid + 0.5f * len * dir;
  if (u(7) < 0.5f) {
    e.light = sphere_light(glm::vec3(0.0f), 0.1f + 0.6f * u(8));
  } else {
    const glm::vec3 t = glm::normalize(glm::vec3(1.0f, 0.0f, u(9) - 0.5f));
    e.light = rect_light(glm::vec3(0.0f), glm::vec2(0.2f + 1.0f * u(10), 0.2f + 1.0f * u(11)), t);
  }
  return e;
}

// ---- The straight edge: a thin slab over x < 0 at height h (its silhouette edge from a light at
// x > 0 is the slab's lower edge x = 0, y = h, along z), a floor at y = 0; the whole scene may be
// turned by `yaw` degrees about y so the edge need not lie along a pixel axis.
constexpr float kEdgeHeight = 1.5f;
const glm::vec3 kEdgeLight{0.3f, 8.0f, 0.0f};

glm::mat4 yaw_matrix(float yaw) { return glm::rotate(glm::mat4(1.0f), glm::radians(yaw), glm::vec3(0.0f, 1.0f, 0.0f)); }
glm::vec3 turn(float yaw, glm::vec3 v) { return glm::vec3(yaw_matrix(yaw) * glm::vec4(v, 1.0f)); }

// The slab's edge at x = 0, y = kEdgeHeight. With `bottom_card` the caster is only the slab's
// bottom face: an open card at y = kEdgeHeight facing down, away from the light, with the same
// edge (DrawableObject::two_sided).
PreparedScene edge_scene(glm::vec3 eye, glm::vec3 target, float yaw = 0.0f, bool bottom_card = false) {
  scene::Scene s;
  s.objects.push_back({scene::make_plane(60.0f, 4), glm::mat4(1.0f), glm::vec3(0.8f), false});
  scene::Mesh slab = scene::make_box_faceted(glm::vec3(15.0f, 0.05f, 25.0f));
  if (bottom_card) {
    std::vector<std::uint32_t> keep;
    for (std::size_t t = 0; t + 2 < slab.indices.size(); t += 3) {
      const glm::vec3 a = slab.positions[slab.indices[t]], b = slab.positions[slab.indices[t + 1]], c = slab.positions[slab.indices[t + 2]];
      if (glm::normalize(glm::cross(b - a, c - a)).y < -0.9f) keep.insert(keep.end(), {slab.indices[t], slab.indices[t + 1], slab.indices[t + 2]});
    }
    slab.indices = keep;
  }
  s.objects.push_back({std::move(slab),
                       yaw_matrix(yaw) * glm::translate(glm::mat4(1.0f), glm::vec3(-15.0f, kEdgeHeight + 0.05f, 0.0f)),
                       glm::vec3(0.5f), true});
  s.light.position = turn(yaw, kEdgeLight);
  s.camera.eye = turn(yaw, eye);
  s.camera.target = turn(yaw, target);
  s.camera.near = 0.05f;
  return prepare(s);
}

AreaLight edge_light(LightShape shape, float yaw) {
  if (shape == LightShape::Sphere) return sphere_light(turn(yaw, kEdgeLight), 0.6f);
  return rect_light(turn(yaw, kEdgeLight), glm::vec2(1.2f, 0.8f), glm::vec3(yaw_matrix(yaw) * glm::vec4(1.0f, 0.0f, 0.0f, 0.0f)));
}

// Fraction of the unit disk with coordinate > a along an axis: the circular segment.
double segment_fraction(double a) {
  a = std::clamp(a, -1.0, 1.0);
  return (std::acos(a) - a * std::sqrt(1.0 - a * a)) / 3.14159265358979323846;
}

// The closed-form visibility at floor point p behind the half-plane {y = h, x <= 0} (in the
// unturned frame). The blocked light points are those on one side of the plane through p and
// the edge line (x = 0, y = h): the side toward -x (moving a light point toward -x moves the
// crossing of its segment with y = h toward -x). Disk (perpendicular to p - c): the circular
// segment beyond the line where that plane meets the disk's plane, at distance
// dist(c, plane) / sin(angle between the planes); rect (horizontal, width along x): the part of
// the width beyond the line's x, linear in it.
double edge_visibility(const AreaLight& l, glm::dvec3 p, float yaw) {
  const glm::dmat3 back = glm::transpose(glm::dmat3(yaw_matrix(yaw)));
  p = back * p;
  const glm::dvec3 e(0.0, kEdgeHeight, 0.0), c = back * glm::dvec3(l.centre);
  const glm::dvec3 N = glm::cross(glm::dvec3(0.0, 0.0, 1.0), p - e);
  const double sb = glm::dot(N, glm::dvec3(-1.0, 0.0, 0.0)) > 0.0 ? 1.0 : -1.0;   // sign of f on the blocked side
  const double fc = glm::dot(N, c - e);
  if (l.shape == LightShape::Sphere) {
    const glm::dvec3 n = glm::normalize(p - c);
    const glm::dvec3 nt = N - glm::dot(N, n) * n;
    return segment_fraction(sb * fc / (l.radius * glm::length(nt)));
  }
  // Rect in the plane y = H: f(k) = N.x k.x + N.y (H - h) vanishes at x0; blocked where sign(f) = sb.
  const double x0 = -N.y * (c.y - kEdgeHeight) / N.x;
  const double lo = c.x - 0.5 * l.size.x, hi = c.x + 0.5 * l.size.x;
  const double below = std::clamp((x0 - lo) / (hi - lo), 0.0, 1.0);
  return sb * N.x < 0.0 ? 1.0 - below : below;
}

struct EdgeCheck {
  int pixels = 0, penumbra = 0, umbra = 0, lit = 0, outliers = 0;
  double max_err = 0.0;
};

EdgeCheck check_edge(const WedgeFrame& f, const PreparedScene& ps, const AreaLight& light, float yaw = 0.0f) {
  const int w = f.fb.width(), h = f.fb.height();
  const CameraMatrices cam = camera_matrices_infinite(ps.camera, w, h);
  const glm::dmat3 back = glm::transpose(glm::dmat3(yaw_matrix(yaw)));
  EdgeCheck r;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!shaders::camera_depth::is_surface(f.fb.depth(x, y))) continue;
      const glm::dvec3 p = unproject(f.fb, cam, x, y), q = back * p;
      if (std::abs(q.y) > 1e-3 || std::abs(q.x) > 4.0 || std::abs(q.z) > 6.0) continue;   // floor near the edge only
      const double truth = edge_visibility(light, p, yaw);
      const double err = std::abs(f.fb.color(1).load(x, y).r - truth);
      ++r.pixels;
      r.umbra += truth <= 0.0;
      r.lit += truth >= 1.0;
      r.penumbra += truth > 0.0 && truth < 1.0;
      r.outliers += err > 0.01;
      r.max_err = std::max(r.max_err, err);
    }
  return r;
}

double mean_abs_diff(const std::vector<float>& a, const std::vector<float>& b, const Framebuffer& fb) {
  double s = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!shaders::camera_depth::is_surface(fb.depth_data()[i])) continue;
    s += std::abs(static_cast<double>(std::clamp(a[i], 0.0f, 1.0f)) - std::clamp(b[i], 0.0f, 1.0f));
    ++n;
  }
  return n ? s / n : 0.0;
}

PreparedScene bunny_or_default() {
  if (scene::is_builtin_scene("bunny")) return prepare(scene::make_builtin_scene("bunny"));
  return prepare(scene::make_default_scene());
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Geometry.

TEST(PenumbraWedge, WedgeFacesAreOutwardAndTheVerticesOnTheirPlanes) {
  for (std::uint32_t i = 0; i < 300; ++i) {
    const EdgeCase e = random_edge(11u, i);
    shaders::WedgeGeometry g;
    ASSERT_TRUE(shaders::make_wedge(e.e0, e.e1, e.light.centre, light_bound(e.light) * 1.001f, g)) << i;
    if (g.clamped) continue;
    // Each vertex on the planes it is the meeting of (front, back, left, right = 0..3).
    const std::array<std::vector<int>, 10> on = {{{0, 1, 2}, {0, 1, 3}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2}, {}, {}, {3}}};
    for (int v = 0; v < 10; ++v)
      for (int pl : on[static_cast<std::size_t>(v)]) {
        const glm::vec4 P = g.planes[static_cast<std::size_t>(pl)], X = g.v[static_cast<std::size_t>(v)];
        EXPECT_NEAR(glm::dot(glm::vec3(P), glm::vec3(X)) + P.w * X.w, 0.0f, 1e-4f * (1.0f + glm::length(glm::vec3(X)))) << i << " v" << v << " p" << pl;
      }
    // Cut to a box around everything, every triangle faces out: its normal points away from
    // the centroid of the (now finite) vertices.
    ASSERT_TRUE(shaders::truncate_wedge(g, e.light.centre, glm::vec3(-30.0f), glm::vec3(30.0f), 0.01f));
    glm::vec3 centroid(0.0f);
    for (const glm::vec4& v : g.v) {
      ASSERT_EQ(v.w, 1.0f);
      centroid += glm::vec3(v) / 10.0f;
    }
    int triangles = 0;
    for (const auto& strip : shaders::kWedgeStrips) {
      std::vector<glm::vec3> s;
      for (int k : strip)
        if (k >= 0) s.push_back(glm::vec3(g.v[static_cast<std::size_t>(k)]));
      for (std::size_t k = 0; k + 2 < s.size(); ++k, ++triangles) {
        const glm::vec3 a = k % 2 ? s[k + 1] : s[k], b = k % 2 ? s[k] : s[k + 1], c = s[k + 2];
        EXPECT_GT(glm::dot(glm::cross(b - a, c - a), (a + b + c) / 3.0f - centroid), 0.0f) << i << " triangle " << triangles;
      }
    }
    EXPECT_EQ(triangles, shaders::kWedgeTriangles);
  }
}

TEST(PenumbraWedge, GeometryShaderEmitsTheCpuWedgesInOrder) {
  // One light-facing triangle with a back-facing neighbour across edge v0-v1 (report 4.5.2:
  // 8 strips, 32 vertices, 16 triangles).
  const glm::vec3 c(0.0f, 10.0f, 0.0f);
  // The neighbour across v0-v1 folds down under the triangle, so it faces away from the light.
  const glm::vec3 v0(-1.0f, 0.0f, 0.0f), v1(1.0f, 0.0f, 0.0f), v2(0.0f, 0.0f, -1.0f), away(0.0f, -1.0f, -0.5f);
  const std::array<glm::vec3, 6> w = {v0, away, v1, v1 + v2 - v0, v2, v0 + v2 - v1};
  ASSERT_TRUE(shaders::faces_light(v0, v1, v2, glm::vec4(c, 1.0f)));
  ASSERT_FALSE(shaders::faces_light(v0, away, v1, glm::vec4(c, 1.0f)));
  shaders::WedgeSetup setup;
  setup.light_centre = c;
  setup.plane_radius = 0.5f;
  setup.eye = glm::vec3(0.0f, 3.0f, 20.0f);
  setup.eye_margin = 0.1f;
  const glm::mat4 vp = glm::perspective(0.8f, 1.3f, 0.1f, 100.0f) * glm::lookAt(setup.eye, glm::vec3(0.0f), glm::vec3(0, 1, 0));
  std::array<shaders::VolumeVaryings, 6> in;
  for (std::size_t k = 0; k < 6; ++k) in[k] = {vp * glm::vec4(w[k], 1.0f), glm::vec4(w[k], 1.0f)};
  const shaders::PenumbraWedgeGS gs{vp, setup, shaders::WedgePass::Outside};
  const auto r = run_geometry_stage(gs, std::span<const shaders::VolumeVaryings>(in));
  std::vector<std::vector<glm::vec4>> cpu;
  const int edges = shaders::wedges_of_triangle(std::span<const glm::vec3, 6>(w), setup, shaders::WedgePass::Outside,
                                                [&](const shaders::WedgeGeometry& g, const shaders::WedgeData&) {
                                                  for (const auto& strip : shaders::kWedgeStrips) {
                                                    cpu.emplace_back();
                                                    for (int k : strip)
                                                      if (k >= 0) cpu.back().push_back(vp * g.v[static_cast<std::size_t>(k)]);
                                                  }
                                                });
  EXPECT_EQ(edges, 1);   // the other two neighbours face the light
  EXPECT_EQ(r.vertices.size(), 32u);
  EXPECT_EQ(r.strips.size(), 8u);
  EXPECT_EQ(r.primitives.size(), 16u);
  EXPECT_EQ(r.dropped, 0);
  ASSERT_EQ(cpu.size(), r.strips.size());
  for (std::size_t s = 0; s < cpu.size(); ++s) {
    ASSERT_EQ(cpu[s].size(), r.strips[s].size());
    for (std::size_t k = 0; k < cpu[s].size(); ++k) EXPECT_EQ(cpu[s][k], r.strips[s][k].position) << s << "," << k;
  }
  // The other pass emits nothing for this wedge (the eye is far outside).
  const shaders::PenumbraWedgeGS near{vp, setup, shaders::WedgePass::NearEye};
  EXPECT_TRUE(run_geometry_stage(near, std::span<const shaders::VolumeVaryings>(in)).vertices.empty());
}

TEST(PenumbraWedge, CoverageMatchesSampledLightAndTheWedgeEnclosesIt) {
  // Random edges, lights (disk and rect) and points around the edge's shadow: the coverage the
  // fragment stage computes equals the sampled fraction of light points whose segment crosses Q,
  // and every point that sees any crossing lies inside the wedge planes.
  int compared = 0, penumbra = 0;
  double worst = 0.0;
  for (std::uint32_t i = 0; i < 120; ++i) {
    const EdgeCase e = random_edge(21u, i);
    shaders::WedgeGeometry g;
    ASSERT_TRUE(shaders::make_wedge(e.e0, e.e1, e.light.centre, light_bound(e.light) * (1.0f + shaders::kWedgeMargin), g));
    if (g.clamped) continue;
    const shaders::WedgeLight wl = wedge_light(e.light);
    const shaders::WedgeData wd{g.planes, e.e0, e.e1, g.quad_normal};
    for (std::uint32_t k = 0; k < 12; ++k) {
      auto u = [&](std::uint32_t j) { return shaders::random01(22u, i * 64u + k, j); };
      // A point beyond the edge, spread across (and beyond) its penumbra.
      const glm::vec3 on = glm::mix(e.e0, e.e1, 1.4f * u(0) - 0.2f);
      const glm::vec3 p = on + (on - e.light.centre) * (0.1f + 1.5f * u(1)) + 1.2f * glm::vec3(u(2) - 0.5f, u(3) - 0.5f, u(4) - 0.5f);
      const double truth = sampled_coverage(e.light, glm::dvec3(p), glm::dvec3(e.e0), glm::dvec3(e.e1));
      if (truth > 0.0) {
        EXPECT_TRUE(shaders::inside_wedge(g.planes, p)) << i << "," << k << " coverage " << truth;
      }
      const double got = std::abs(shaders::wedge_contribution(p, wd, wl, nullptr));
      worst = std::max(worst, std::abs(got - truth));
      EXPECT_NEAR(got, truth, 0.01) << i << "," << k;
      ++compared;
      penumbra += truth > 0.02 && truth < 0.98;
    }
  }
  std::printf("coverage vs 128x128 sampled light: %d points (%d in a penumbra), max |diff| %.4f\n", compared, penumbra, worst);
  EXPECT_GT(penumbra, 200);
}

TEST(PenumbraWedge, OutsideTheWedgeTheCoverageIsExactlyZero) {
  // What makes the wedge-plane rejection a pure skip: every point the planes reject has a zero
  // term, including points on and next to a plane and in front of the edge.
  int rejected = 0;
  for (std::uint32_t i = 0; i < 200; ++i) {
    const EdgeCase e = random_edge(31u, i);
    shaders::WedgeGeometry g;
    ASSERT_TRUE(shaders::make_wedge(e.e0, e.e1, e.light.centre, light_bound(e.light) * (1.0f + shaders::kWedgeMargin), g));
    const shaders::WedgeLight wl = wedge_light(e.light);
    const shaders::WedgeData wd{g.planes, e.e0, e.e1, g.quad_normal};
    for (std::uint32_t k = 0; k < 200; ++k) {
      auto u = [&](std::uint32_t j) { return shaders::random01(32u, i * 256u + k, j); };
      const glm::vec3 on = glm::mix(e.e0, e.e1, 1.6f * u(0) - 0.3f);
      glm::vec3 p = on + (on - e.light.centre) * (1.5f * u(1) - 0.3f) + 2.0f * glm::vec3(u(2) - 0.5f, u(3) - 0.5f, u(4) - 0.5f);
      if (u(5) < 0.3f) {
        // Onto a wedge plane, plus or minus a few ulps.
        const glm::vec4 pl = g.planes[static_cast<std::size_t>(4.0f * u(6)) % 4];
        p -= (glm::dot(glm::vec3(pl), p) + pl.w) * glm::vec3(pl);
        p += (u(7) - 0.5f) * 1e-5f * glm::vec3(pl);
      }
      if (shaders::inside_wedge(g.planes, p)) continue;
      ++rejected;
      ASSERT_EQ(shaders::wedge_contribution(p, wd, wl, nullptr), 0.0f) << i << "," << k;
    }
  }
  EXPECT_GT(rejected, 10000);
}

// ---------------------------------------------------------------------------------------------
// The straight edge: closed forms.

TEST(PenumbraWedge, StraightEdgeMatchesTheClosedForm) {
  // Sphere: the circular segment; rect: the linear ramp. Exact and lookup-table coverage, CPU and
  // GS extrusion, within 1e-3 everywhere on the floor around the edge.
  const PreparedScene ps = edge_scene({2.0f, 2.2f, 0.3f}, {-0.1f, 0.0f, 0.0f});
  for (const LightShape shape : {LightShape::Sphere, LightShape::Rect}) {
    const AreaLight light = edge_light(shape, 0.0f);
    for (const WedgeCoverage cov : {WedgeCoverage::Exact, WedgeCoverage::Lut})
      for (const Extrusion ex : {Extrusion::Cpu, Extrusion::Gs}) {
        PenumbraWedgeSettings cfg;
        cfg.extrusion = ex;
        cfg.coverage = cov;
        const WedgeFrame f = render_wedges(ps, light, cfg, 200, 150);
        const std::string name = std::string("penumbra_wedge/edge_") + (shape == LightShape::Sphere ? "sphere" : "rect");
        if (ex == Extrusion::Gs && cov == WedgeCoverage::Exact) {
          write_png(testkit::output_path(name + "_lit.png"), f.fb.color(0));
          write_visibility_png(name + "_vis.png", f.raw, 200, 150);
        }
        const EdgeCheck r = check_edge(f, ps, light);
        std::printf("straight edge, %s light, %s coverage, %s: %d floor pixels (%d penumbra, %d umbra, %d lit), max |V - closed form| %.2g\n",
                    shape == LightShape::Sphere ? "sphere" : "rect", cov == WedgeCoverage::Exact ? "exact" : "lut",
                    ex == Extrusion::Cpu ? "cpu" : "gs", r.pixels, r.penumbra, r.umbra, r.lit, r.max_err);
        RecordProperty(name + (cov == WedgeCoverage::Exact ? "_exact" : "_lut") + "_max_err", std::to_string(r.max_err));
        EXPECT_GT(r.penumbra, 2000);
        EXPECT_GT(r.umbra, 2000);
        EXPECT_GT(r.lit, 2000);
        EXPECT_LT(r.max_err, 1e-3);
      }
  }
}

// An open card whose back faces the light (the slab's bottom face alone) casts the slab's soft
// shadow: its reversed sheet faces the light and its border is the silhouette. Before casters
// were two-sided it cast nothing at all.
// The second view looks down through the card (culled: its back faces the camera) at the floor
// beneath it, where only the card's reversed sheet bounds the umbra volume.
TEST(PenumbraWedge, OpenCardFacingAwayMatchesTheClosedForm) {
  for (const bool through : {false, true}) {
    const PreparedScene ps = through ? edge_scene({-0.6f, 4.0f, 0.3f}, {-0.5f, 0.0f, 0.0f}, 0.0f, true)
                                     : edge_scene({2.0f, 2.2f, 0.3f}, {-0.1f, 0.0f, 0.0f}, 0.0f, true);
    ASSERT_EQ(ps.objects.back().silhouette_candidates, 4u);   // two triangles, twice
    ASSERT_TRUE(ps.objects.back().two_sided);
    for (const LightShape shape : {LightShape::Sphere, LightShape::Rect})
      for (const Extrusion ex : {Extrusion::Cpu, Extrusion::Gs}) {
        PenumbraWedgeSettings cfg;
        cfg.extrusion = ex;
        const AreaLight light = edge_light(shape, 0.0f);
        const WedgeFrame f = render_wedges(ps, light, cfg, 200, 150);
        const EdgeCheck r = check_edge(f, ps, light);
        SCOPED_TRACE(testing::Message() << (through ? "through the card, " : "beside the card, ")
                                        << (shape == LightShape::Sphere ? "sphere" : "rect") << (ex == Extrusion::Cpu ? " cpu" : " gs"));
        std::printf("open card %s: %d penumbra %d umbra %d lit, max err %.2g, umbra z-pass %d\n", through ? "through" : "beside",
                    r.penumbra, r.umbra, r.lit, r.max_err, int(f.stats.umbra_zpass));
        EXPECT_GT(r.penumbra, through ? 500 : 2000);
        EXPECT_GT(r.umbra, 2000);
        EXPECT_GT(r.lit, through ? 500 : 2000);
        EXPECT_LT(r.max_err, 1e-3);
      }
  }
}

// The umbra is counted z-pass only when that is exact: the eye outside every volume, and no
// two-sided caster (z-pass draws no caps, and a two-sided caster's light-facing sheet may be
// the one the depth pre-pass culls). A small slab seen from high above: z-pass; its bottom face
// alone: z-fail.
TEST(PenumbraWedge, TwoSidedCastersCountTheUmbraZFail) {
  for (const bool card : {false, true}) {
    scene::Scene s;
    s.objects.push_back({scene::make_plane(20.0f, 4), glm::mat4(1.0f), glm::vec3(0.8f), false});
    scene::Mesh slab = scene::make_box_faceted(glm::vec3(0.5f, 0.05f, 0.5f));
    if (card) slab.indices.resize(6);
    s.objects.push_back({slab, glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 1.0f, 0.0f)), glm::vec3(0.5f), true});
    s.light.position = glm::vec3(0.3f, 4.0f, 0.2f);
    s.camera.eye = glm::vec3(6.0f, 12.0f, 6.0f);
    s.camera.target = glm::vec3(0.0f);
    const PreparedScene ps = prepare(s);
    ASSERT_EQ(ps.objects.back().two_sided, card);
    const WedgeFrame f = render_wedges(ps, sphere_light(s.light.position, 0.2f), PenumbraWedgeSettings{}, 64, 48);
    EXPECT_EQ(f.stats.umbra_zpass, !card);
  }
}

TEST(PenumbraWedge, HardEdgeHasNoPixelOffByOne) {
  // Where the hard term (the umbra count) jumps by one the wedge term must jump with it; a pixel
  // where they disagree is off by about 1/2. Many hard-edge pixels at odd angles (the scene
  // turned about y), both light shapes: every floor pixel within 0.01 of the closed form.
  int pixels = 0, outliers = 0;
  for (int k = 0; k < 6; ++k) {
    const float yaw = 7.3f + 58.0f * static_cast<float>(k);
    const LightShape shape = k % 2 ? LightShape::Rect : LightShape::Sphere;
    const PreparedScene ps = edge_scene({2.0f, 2.2f, 0.3f}, {-0.1f, 0.0f, 0.0f}, yaw);
    const AreaLight light = edge_light(shape, yaw);
    const WedgeFrame f = render_wedges(ps, light, PenumbraWedgeSettings{}, 800, 600);
    const EdgeCheck r = check_edge(f, ps, light, yaw);
    pixels += r.pixels;
    outliers += r.outliers;
    EXPECT_LT(r.max_err, 1e-3) << "yaw " << yaw;
  }
  EXPECT_GT(pixels, 2000000);
  EXPECT_EQ(outliers, 0);
}

TEST(PenumbraWedge, EyeInsideAWedgeStillMatchesTheClosedForm) {
  // The camera stands in the edge's penumbra under the slab: its wedge may hold the eye, so it
  // is drawn by its back faces behind the scene point (WedgePass::NearEye), and the umbra has to
  // be counted z-fail (the eye may be inside the hard volume).
  const PreparedScene ps = edge_scene({-0.04f, 0.5f, -3.0f}, {-0.04f, 0.0f, 2.0f});
  for (const LightShape shape : {LightShape::Sphere, LightShape::Rect})
    for (const Extrusion ex : {Extrusion::Cpu, Extrusion::Gs}) {
      const AreaLight light = edge_light(shape, 0.0f);
      PenumbraWedgeSettings cfg;
      cfg.extrusion = ex;
      const WedgeFrame f = render_wedges(ps, light, cfg, 200, 150);
      if (ex == Extrusion::Gs && shape == LightShape::Sphere) write_visibility_png("penumbra_wedge/edge_eye_inside_vis.png", f.raw, 200, 150);
      const EdgeCheck r = check_edge(f, ps, light);
      if (ex == Extrusion::Cpu) { EXPECT_GE(f.stats.wedges_near_eye, 1u); }
      EXPECT_FALSE(f.stats.umbra_zpass);
      EXPECT_GT(r.penumbra, 2000);
      EXPECT_LT(r.max_err, 1e-3) << (shape == LightShape::Sphere ? "sphere" : "rect");
    }
}

// ---------------------------------------------------------------------------------------------
// Bit-identical paths and skips.

TEST(PenumbraWedge, CpuEqualsGsAndEverySkipChangesNothing) {
  // The visibility buffer, bit for bit, for CPU / GS extrusion, wedge-plane rejection on / off,
  // wedges cut at the scene's box / reaching to infinity, umbra z-pass / z-fail.
  for (const bool bunny : {false, true}) {
    const PreparedScene ps = bunny ? bunny_or_default() : prepare(scene::make_default_scene());
    for (const LightShape shape : {LightShape::Sphere, LightShape::Rect}) {
      PenumbraWedgeSettings cfg;
      cfg.light_shape = shape;
      cfg.light_radius = 0.4f;
      cfg.light_size = glm::vec2(0.8f, 0.6f);
      const AreaLight light = wedge_area_light(ps, cfg);
      const WedgeFrame ref = render_wedges(ps, light, cfg, 240, 180);
      const std::string name = std::string("penumbra_wedge/") + (bunny ? "bunny" : "default") + (shape == LightShape::Sphere ? "_sphere" : "_rect");
      write_png(testkit::output_path(name + "_lit.png"), ref.fb.color(0));
      write_visibility_png(name + "_vis.png", ref.raw, 240, 180);
      EXPECT_GT(ref.stats.wedges, 100u);
      EXPECT_TRUE(ref.stats.umbra_zpass);
      for (int variant = 1; variant < 8; ++variant) {
        PenumbraWedgeSettings c2 = cfg;
        Skips sk;
        c2.extrusion = variant & 1 ? Extrusion::Cpu : Extrusion::Gs;
        c2.wedge_plane_rejection = !(variant & 2);
        sk.unbounded = variant & 4;
        sk.force_zfail = variant == 3 || variant == 6;
        const WedgeFrame f = render_wedges(ps, light, c2, 240, 180, 2, sk);
        SCOPED_TRACE(testing::Message() << name << " variant " << variant);
        EXPECT_EQ(f.raw, ref.raw);
        EXPECT_EQ(f.umbra, ref.umbra);
        EXPECT_EQ(target1(f.fb), target1(ref.fb));
        EXPECT_EQ(f.stats.umbra_zpass, !sk.force_zfail);
        EXPECT_EQ(f.stats.wedges, ref.stats.wedges);
      }
      for (float v : target1(ref.fb)) ASSERT_TRUE(v >= 0.0f && v <= 1.0f);
    }
  }
}

TEST(PenumbraWedge, DeterministicOverThreadsAndRuns) {
  const PreparedScene ps = bunny_or_default();
  PenumbraWedgeSettings cfg;
  const AreaLight light = wedge_area_light(ps, cfg);
  const WedgeFrame a = render_wedges(ps, light, cfg, 160, 120, 1);
  for (const int threads : {1, 2, 3}) {
    const WedgeFrame b = render_wedges(ps, light, cfg, 160, 120, threads);
    EXPECT_EQ(a.raw, b.raw) << threads;
    EXPECT_EQ(a.fb.color(0).rgba8(), b.fb.color(0).rgba8()) << threads;
  }
}

// ---------------------------------------------------------------------------------------------
// Limits and accuracy.

TEST(PenumbraWedge, ShrinkingLightConvergesToTheHardShadow) {
  // The mean difference from the hard shadow of the light centre falls with the radius (the
  // penumbra's area is proportional to it) and is exactly zero at radius 0.
  const PreparedScene ps = prepare(scene::make_default_scene());
  double prev = 1e9;
  std::printf("radius -> mean |V - V_hard| over surface pixels:");
  for (const float r : {0.32f, 0.16f, 0.08f, 0.04f, 0.02f, 0.0f}) {
    PenumbraWedgeSettings cfg;
    cfg.light_radius = r;
    const WedgeFrame f = render_wedges(ps, wedge_area_light(ps, cfg), cfg, 240, 180);
    const double d = mean_abs_diff(target1(f.fb), f.umbra, f.fb);
    std::printf(" %.3g -> %.5f", r, d);
    if (r == 0.0f) {
      EXPECT_EQ(d, 0.0);
    } else {
      EXPECT_LT(d, 0.75 * prev) << r;
      EXPECT_GT(d, 0.0) << r;
    }
    prev = d;
  }
  std::printf("\n");
}

TEST(PenumbraWedge, BunnyAgainstAccumulatedHardShadowsAndGroundTruth) {
  // Report fig. 3.10: close to 1024 accumulated hard shadows for a small light; for a large light
  // the silhouette of the centre alone (and overlapping penumbrae summed, not merged) gives the
  // known error, whose size is recorded here rather than hidden.
  const PreparedScene ps = bunny_or_default();
  const int w = 160, h = 120;
  Pipeline p(PipelineOptions{.threads = 2});
  const GroundTruth gt(ps);
  const CameraMatrices cam = camera_matrices_infinite(ps.camera, w, h);
  double small_mae = 0.0, large_mae = 0.0;
  for (const float radius : {0.3f, 1.5f}) {
    PenumbraWedgeSettings cfg;
    cfg.light_radius = radius;
    const AreaLight light = wedge_area_light(ps, cfg);
    const WedgeFrame f = render_wedges(ps, light, cfg, w, h);
    Framebuffer acc = make_frame_buffer(w, h);
    AccumSettings as;
    as.samples = 1024;
    PassTimes t;
    AccumulationTechnique tech;
    tech.render(p, acc, ps, light, as, FrameOptions{.width = w, .height = h}, t);
    const VisibilityImage truth = gt.visibility(f.fb, cam, light, 1024);
    const std::vector<std::uint8_t> mask = receiver_mask(truth, true);
    const std::vector<float> wv = target1(f.fb), av = target1(acc);
    const ErrorMetrics vs_acc = compare_visibility(wv.data(), av.data(), mask, w, h);
    const ErrorMetrics vs_gt = compare_visibility(wv.data(), truth.visibility.data(), mask, w, h);
    const ErrorMetrics acc_gt = compare_visibility(av.data(), truth.visibility.data(), mask, w, h);
    // The same over the penumbra only (either image strictly between 0.01 and 0.99), where the
    // figures are not diluted by the fully lit and fully shadowed pixels.
    std::vector<std::uint8_t> pen(mask.size(), 0);
    for (std::size_t i = 0; i < mask.size(); ++i) {
      auto soft = [](float v) { return v > 0.01f && v < 0.99f; };
      pen[i] = mask[i] && (soft(wv[i]) || soft(av[i]));
    }
    const ErrorMetrics pen_acc = compare_visibility(wv.data(), av.data(), pen, w, h);
    const std::string tag = radius < 1.0f ? "small" : "large";
    std::printf("bunny %s light: over the %zu penumbra pixels, wedges vs accumulated: MAE %.4f RMSE %.4f p99 %.3f\n", tag.c_str(),
                pen_acc.pixels, pen_acc.mae, pen_acc.rmse, pen_acc.p99);
    RecordProperty("bunny_" + tag + "_penumbra_mae_vs_accumulation", std::to_string(pen_acc.mae));
    std::printf("bunny %s light (r = %.2f): wedges vs 1024 accumulated: MAE %.4f RMSE %.4f max %.3f >0.05 %.2f%%; vs ground truth: MAE %.4f; "
                "accumulation vs ground truth: MAE %.4f (%zu pixels)\n",
                tag.c_str(), radius, vs_acc.mae, vs_acc.rmse, vs_acc.max_err, 100.0 * vs_acc.frac_over_005, vs_gt.mae, acc_gt.mae, vs_acc.pixels);
    RecordProperty("bunny_" + tag + "_mae_vs_accumulation", std::to_string(vs_acc.mae));
    RecordProperty("bunny_" + tag + "_mae_vs_ground_truth", std::to_string(vs_gt.mae));
    write_png(testkit::output_path("penumbra_wedge/bunny_" + tag + "_wedges.png"), f.fb.color(0));
    write_png(testkit::output_path("penumbra_wedge/bunny_" + tag + "_accumulation.png"), acc.color(0));
    write_error_heatmap(testkit::output_path("penumbra_wedge/bunny_" + tag + "_error.png"), wv.data(), av.data(), mask, w, h);
    EXPECT_GT(vs_acc.pixels, 5000u);
    (radius < 1.0f ? small_mae : large_mae) = vs_acc.mae;
  }
  EXPECT_LT(small_mae, 0.01);
  EXPECT_GT(large_mae, small_mae);   // the single-silhouette error grows with the light
}

TEST(PenumbraWedge, ReducedVisibilityBufferStaysCloseAndInRange) {
  const PreparedScene ps = bunny_or_default();
  PenumbraWedgeSettings cfg;
  const AreaLight light = wedge_area_light(ps, cfg);
  const WedgeFrame full = render_wedges(ps, light, cfg, 240, 180);
  cfg.visibility_scale = 0.5f;
  const WedgeFrame half = render_wedges(ps, light, cfg, 240, 180);
  EXPECT_EQ(half.raw.size(), 120u * 90u);
  const std::vector<float> v = target1(half.fb);
  for (float x : v) ASSERT_TRUE(x >= 0.0f && x <= 1.0f);
  const double d = mean_abs_diff(v, target1(full.fb), full.fb);
  std::printf("visibility scale 0.5: mean |V_half - V_full| = %.4f\n", d);
  EXPECT_LT(d, 0.03);
  EXPECT_GT(d, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Numerics (issue item 5).

TEST(PenumbraWedge, DegenerateEdgesGiveFiniteBoundedTerms) {
  // Edges almost pointing at the light, very short, with ends at very different distances, and a
  // light (nearly) touching the edge: the wedge is finite, every term is finite and in [-1, 1],
  // and where the wedge is not clamped the plane rejection stays exact.
  const glm::vec3 c(0.0f);
  struct Case {
    const char* name;
    glm::vec3 e0, e1;
    float rho;
  };
  const std::vector<Case> cases = {
      {"points at the light", {0.0f, -3.0f, 0.0f}, {1e-5f, -5.0f, 0.0f}, 0.3f},
      {"exactly at the light", {0.0f, -3.0f, 0.0f}, {0.0f, -5.0f, 0.0f}, 0.3f},
      {"very short", {0.2f, -3.0f, 0.1f}, {0.2f + 2e-6f, -3.0f, 0.1f}, 0.3f},
      {"ends far apart in distance", {0.5f, -1.5f, 0.0f}, {0.5f, -60.0f, 3.0f}, 0.3f},
      {"light nearly touching", {-2.0f, -0.31f, 0.0f}, {2.0f, -0.31f, 0.0f}, 0.3f},
      {"light through the edge", {-2.0f, -0.2f, 0.0f}, {2.0f, -0.2f, 0.0f}, 0.3f},
      {"light much larger than the edge", {-0.05f, -1.0f, 0.0f}, {0.05f, -1.0f, 0.0f}, 0.9f},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.name);
    shaders::WedgeGeometry g;
    const bool made = shaders::make_wedge(k.e0, k.e1, c, k.rho * (1.0f + shaders::kWedgeMargin), g);
    if (!made) continue;   // no wedge: the edge keeps a hard shadow, which is finite too
    for (const glm::vec4& v : g.v) ASSERT_TRUE(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::isfinite(v.w));
    for (const LightShape shape : {LightShape::Sphere, LightShape::Rect}) {
      const AreaLight light = shape == LightShape::Sphere ? sphere_light(c, k.rho) : rect_light(c, glm::vec2(1.4f * k.rho, k.rho));
      const shaders::WedgeLight wl = wedge_light(light);
      const shaders::WedgeData wd{g.planes, k.e0, k.e1, g.quad_normal};
      const CoverageTable table(wl.shape);
      for (std::uint32_t i = 0; i < 4000; ++i) {
        auto u = [&](std::uint32_t j) { return shaders::random01(41u, i, j); };
        const glm::vec3 on = glm::mix(k.e0, k.e1, 1.2f * u(0) - 0.1f);
        glm::vec3 p = on + on * (3.0f * u(1) - 0.5f) + 2.0f * glm::vec3(u(2) - 0.5f, u(3) - 0.5f, u(4) - 0.5f);
        if (u(5) < 0.2f) p = on + (u(6) - 0.5f) * 1e-4f * glm::vec3(u(7), 1.0f, u(8));   // on the edge
        for (const CoverageTable* t : {static_cast<const CoverageTable*>(nullptr), &table}) {
          const float v = shaders::wedge_contribution(p, wd, wl, t);
          ASSERT_TRUE(std::isfinite(v) && v >= -1.0f && v <= 1.0f) << i << " " << v;
          if (!g.clamped && t == nullptr && !shaders::inside_wedge(g.planes, p)) {
            ASSERT_EQ(v, 0.0f) << i;
          }
        }
      }
    }
  }
}

TEST(PenumbraWedge, LightTouchingTheCasterStaysInRangeAndDeterministic) {
  // A sphere light crossing a silhouette edge of a box caster (its centre 0.07 from the edge,
  // radius 0.3), and a needle pointing at the light: the frame is finite, in [0, 1], and the
  // same on every run, thread count and extrusion path.
  const glm::vec3 light_pos(0.95f, 2.56f, 0.1f);
  const glm::vec3 needle(3.0f, 1.0f, 1.0f);
  const glm::vec3 axis = glm::normalize(light_pos - needle);
  const glm::vec3 side = glm::normalize(glm::cross(axis, glm::vec3(0.0f, 0.0f, 1.0f))), third = glm::cross(side, axis);
  const glm::mat4 aim(glm::vec4(side, 0.0f), glm::vec4(axis, 0.0f), glm::vec4(third, 0.0f), glm::vec4(needle, 1.0f));
  scene::Scene s;
  s.objects.push_back({scene::make_plane(30.0f, 4), glm::mat4(1.0f), glm::vec3(0.8f), false});
  s.objects.push_back({scene::make_box_faceted(glm::vec3(1.0f, 0.5f, 1.0f)), glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 2.0f, 0.0f)),
                       glm::vec3(0.6f), true});
  s.objects.push_back({scene::make_box_faceted(glm::vec3(0.01f, 0.8f, 0.01f)), aim, glm::vec3(0.6f), true});
  s.light.position = light_pos;
  s.camera.eye = glm::vec3(0.0f, 6.0f, 8.0f);
  s.camera.target = glm::vec3(0.0f, 0.5f, 0.0f);
  const PreparedScene ps = prepare(s);
  PenumbraWedgeSettings cfg;
  cfg.light_radius = 0.3f;
  cfg.extrusion = Extrusion::Cpu;
  const AreaLight light = wedge_area_light(ps, cfg);
  const WedgeFrame a = render_wedges(ps, light, cfg, 160, 120, 1);
  const WedgeFrame b = render_wedges(ps, light, cfg, 160, 120, 2);
  cfg.extrusion = Extrusion::Gs;
  const WedgeFrame c = render_wedges(ps, light, cfg, 160, 120, 2);
  write_png(testkit::output_path("penumbra_wedge/light_touching.png"), a.fb.color(0));
  write_visibility_png("penumbra_wedge/light_touching_vis.png", a.raw, 160, 120);
  write_visibility_png("penumbra_wedge/light_touching_umbra.png", a.umbra, 160, 120);
  std::printf("light touching: zpass %d wedges %llu clamped %llu\n", a.stats.umbra_zpass, (unsigned long long)a.stats.wedges, (unsigned long long)a.stats.wedges_clamped);
  EXPECT_GT(a.stats.wedges_clamped, 0u);
  for (float v : a.raw) ASSERT_TRUE(std::isfinite(v));
  for (float v : target1(a.fb)) ASSERT_TRUE(v >= 0.0f && v <= 1.0f);
  EXPECT_EQ(a.raw, b.raw);
  EXPECT_EQ(a.raw, c.raw);
  // The geometry shader counts the same clamped wedges as the CPU path.
  EXPECT_EQ(c.stats.wedges_clamped, a.stats.wedges_clamped);
}

TEST(PenumbraWedge, SettingsAreValidated) {
  PenumbraWedgeSettings s;
  EXPECT_NO_THROW(validate(s));
  s.light_radius = -1.0f;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = {};
  s.light_size = glm::vec2(std::nanf(""), 1.0f);
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = {};
  s.visibility_scale = 0.0f;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s.visibility_scale = 1.5f;
  EXPECT_THROW(validate(s), std::invalid_argument);
  const PreparedScene ps = prepare(scene::make_default_scene());
  Pipeline p(PipelineOptions{.threads = 1});
  Framebuffer fb = make_frame_buffer(64, 48);
  PassTimes t;
  PenumbraWedgeTechnique tech;
  EXPECT_THROW(tech.render(p, fb, ps, PenumbraWedgeSettings{}, FrameOptions{.width = 80, .height = 60}, t), std::invalid_argument);
}
