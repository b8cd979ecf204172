// N x N PCF (report 2.2.2) and the cube map's PCF taps against oracles computed in the test from
// the texel values alone: the documented tap placement, the sampler's pinned texel rule
// (pipeline/sampler.h: nearest floor(u W), bilinear floor(u W - 1/2) with 8-bit weights), the
// border (outside the map: depth 1, lit), the clamps of reference and depth to [0, 1], and the
// comparison rule ref <= depth (a receiver exactly at the stored depth is lit). Nothing here
// calls the code under test to compute an expected value.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/procedural.h"
#include "scene/scene.h"
#include "shaders/shadow_cube_shaders.h"
#include "shaders/shadow_map_shaders.h"
#include "shadows/shadow_map.h"
#include "tests/support/cube_face_oracle.h"

using namespace penumbra;

namespace {

// ---- 2D oracle ----------------------------------------------------------------------------

struct Map {
  int w, h;
  std::vector<float> d;   // row-major, y * w + x
  float at(int x, int y) const { return d[static_cast<std::size_t>(y * w + x)]; }
};

// Texel (x, y) compared with ref: outside the map the border depth 1 (lit, refs are <= 1
// after their clamp); inside ref <= clamp(depth, 0, 1).
bool lit_texel(const Map& m, int x, int y, double ref) {
  if (x < 0 || y < 0 || x >= m.w || y >= m.h) return true;
  const double dd = std::clamp(static_cast<double>(m.at(x, y)), 0.0, 1.0);
  return ref <= dd;
}

// The smallest distance of a tap's reference from any depth its texels hold, and of its
// scaled coordinates from a texel boundary: a case must stay clear of both to be unambiguous
// under float rounding (the oracle runs in double).
struct Margin {
  double ref = 1e9, coord = 1e9;
};

double clamp_ref(double r) { return std::clamp(r, 0.0, 1.0); }

// One bilinear compare at (u, v) in [0,1] coordinates, weights quantized to 1/256 (sampler.h).
double bilinear(const Map& m, double u, double v, double ref, Margin& mg) {
  const double su = u * m.w - 0.5, sv = v * m.h - 0.5;
  const double fu = std::floor(su), fv = std::floor(sv);
  // The 8-bit weight: truncation of the fraction; keep away from its steps.
  mg.coord = std::min({mg.coord, std::abs((su - fu) * 256.0 - std::round((su - fu) * 256.0)),
                       std::abs((sv - fv) * 256.0 - std::round((sv - fv) * 256.0))});
  const double a = std::min(std::floor((su - fu) * 256.0) / 256.0, 255.0 / 256.0);
  const double b = std::min(std::floor((sv - fv) * 256.0) / 256.0, 255.0 / 256.0);
  const int x0 = static_cast<int>(fu), y0 = static_cast<int>(fv);
  double sum = 0.0;
  const int xs[4] = {x0, x0 + 1, x0, x0 + 1}, ys[4] = {y0, y0, y0 + 1, y0 + 1};
  const double ws[4] = {(1 - a) * (1 - b), a * (1 - b), (1 - a) * b, a * b};
  for (int k = 0; k < 4; ++k) {
    if (xs[k] >= 0 && ys[k] >= 0 && xs[k] < m.w && ys[k] < m.h && ws[k] > 0.0)
      mg.ref = std::min(mg.ref, std::abs(ref - std::clamp(static_cast<double>(m.at(xs[k], ys[k])), 0.0, 1.0)));
    if (lit_texel(m, xs[k], ys[k], ref)) sum += ws[k];
  }
  return sum;
}

// N x N PCF: tap (i, j) at uv + ((i, j) - (N-1)/2) texels, its reference on the receiver plane
// ref + dref/du * du + dref/dv * dv, clamped to [0, 1]; the mean of the taps' compares.
double pcf_oracle(const Map& m, glm::dvec2 uv, double ref, glm::dvec2 g, int n, bool bil, Margin& mg) {
  const double half = 0.5 * (n - 1);
  double sum = 0.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double ox = (i - half) / m.w, oy = (j - half) / m.h;
      const double r = clamp_ref(ref + g.x * ox + g.y * oy);
      const double u = uv.x + ox, v = uv.y + oy;
      if (!bil) {
        const double su = u * m.w, sv = v * m.h;
        mg.coord = std::min({mg.coord, std::abs(su - std::round(su)), std::abs(sv - std::round(sv))});
        const int x = static_cast<int>(std::floor(su)), y = static_cast<int>(std::floor(sv));
        if (x >= 0 && y >= 0 && x < m.w && y < m.h && r != std::clamp(static_cast<double>(m.at(x, y)), 0.0, 1.0))
          mg.ref = std::min(mg.ref, std::abs(r - std::clamp(static_cast<double>(m.at(x, y)), 0.0, 1.0)));
        sum += lit_texel(m, x, y, r) ? 1.0 : 0.0;
      } else {
        sum += bilinear(m, u, v, r, mg);
      }
    }
  return sum / (n * n);
}

// A 9 x 7 map (not square, so swapped axes show) of depths in eighths, a few outside [0, 1]
// (the clamp), with a plateau of equal depths around texel (4, 3) for the comparison rule.
Map known_map() {
  Map m{9, 7, {}};
  for (int y = 0; y < m.h; ++y)
    for (int x = 0; x < m.w; ++x) m.d.push_back(static_cast<float>((x * 3 + y * 5) % 9) / 8.0f);
  for (int y = 2; y <= 4; ++y)
    for (int x = 3; x <= 5; ++x) m.d[static_cast<std::size_t>(y * m.w + x)] = 0.5f;
  m.d[0] = 1.5f;                          // clamps to 1
  m.d[static_cast<std::size_t>(m.w - 1)] = -0.25f;   // clamps to 0
  return m;
}

Texture2D texture_of(const Map& m) {
  Texture2D t(TextureFormat::Depth32F, m.w, m.h);
  for (int y = 0; y < m.h; ++y)
    for (int x = 0; x < m.w; ++x) t.set(x, y, glm::vec4(m.at(x, y), 0.0f, 0.0f, 1.0f));
  return t;
}

}  // namespace

// Every N of 1..6, nearest and bilinear taps, at coordinates in the middle, at every edge and
// corner (taps off the map: the border, lit), with a flat and a sloped receiver plane (the
// per-tap bias), and references below, between and above the stored depths (above 1: clamped).
TEST(PcfOracle, NxNMatchesTheTexelValues) {
  const Map m = known_map();
  const Texture2D tex = texture_of(m);
  const glm::dvec2 coords[] = {{0.53, 0.47}, {0.03, 0.52}, {0.97, 0.41}, {0.47, 0.02}, {0.58, 0.99},
                               {0.0, 0.0},   {1.0, 1.0},   {0.01, 0.97}, {0.29, 0.66}};
  const double refs[] = {0.1, 0.33, 0.6, 0.81, 0.97, 1.3};
  const glm::dvec2 grads[] = {{0.0, 0.0}, {0.37, -0.21}, {-1.1, 0.45}};
  int cases = 0, fractional = 0, edge_lit = 0;
  std::set<double> values;
  for (int n = 1; n <= 6; ++n)
    for (bool bil : {false, true})
      for (const glm::dvec2 uv : coords)
        for (double ref : refs)
          for (const glm::dvec2 g : grads) {
            Margin mg;
            const double want = pcf_oracle(m, uv, ref, g, n, bil, mg);
            if (mg.ref < 1e-4 || mg.coord < 1e-3) continue;   // too close to call under float rounding
            shaders::PcfShadow pcf{&tex, n, bil};
            shaders::ShadowCoord sc;
            sc.uv = glm::vec2(uv);
            sc.ref = static_cast<float>(ref);
            sc.dref_duv = glm::vec2(g);
            sc.inside = true;
            const float got = pcf(sc);
            ASSERT_NEAR(got, want, 1e-6) << "n " << n << (bil ? " bilinear" : " nearest") << " uv (" << uv.x << ", " << uv.y
                                         << ") ref " << ref << " grad (" << g.x << ", " << g.y << ")";
            ++cases;
            fractional += want > 0.0 && want < 1.0;
            edge_lit += (uv.x <= 0.03 || uv.x >= 0.97 || uv.y <= 0.03 || uv.y >= 0.97) && want > 0.0 && ref >= 0.6 && ref <= 1.0;
            values.insert(want);
          }
  // The cases decide something: most are kept, many are fractions, and edge taps count lit.
  EXPECT_GT(cases, 1200);
  EXPECT_GT(fractional, 500);
  EXPECT_GT(edge_lit, 50);
  EXPECT_GT(values.size(), 100u);
}

// The comparison rule: ref <= depth is lit. A receiver exactly at the plateau's depth 0.5 is
// lit for every tap that reads the plateau; one ulp deeper it is shadowed there.
TEST(PcfOracle, ReceiverExactlyAtTheStoredDepthIsLit) {
  const Map m = known_map();
  const Texture2D tex = texture_of(m);
  // The plateau is texels x 3..5, y 2..4; its centre texel (4, 3) is at uv (4.5/9, 3.5/7).
  const glm::vec2 uv(4.5f / 9.0f, 3.5f / 7.0f);
  for (int n : {1, 3}) {
    for (bool bil : {false, true}) {
      shaders::PcfShadow pcf{&tex, n, bil};
      shaders::ShadowCoord sc;
      sc.uv = uv;
      sc.ref = 0.5f;
      sc.inside = true;
      EXPECT_EQ(pcf(sc), 1.0f) << n << " " << bil;
      sc.ref = std::nextafter(0.5f, 1.0f);
      // Nearest: every tap reads a plateau texel. Bilinear at a texel centre: weight 1 on the
      // centre texels of the plateau (the 8-bit weights of 0.5 - 0.5 are 0).
      EXPECT_EQ(pcf(sc), 0.0f) << n << " " << bil;
    }
  }
  // Between the plateau and a deeper texel: 3 x 3 nearest at texel (5, 3) reads the plateau's
  // column 5 and the two columns 4 (plateau) and 6 (not): the oracle's fraction.
  Margin mg;
  const glm::dvec2 at(5.5 / 9.0, 3.5 / 7.0);
  const double want = pcf_oracle(m, at, 0.5, glm::dvec2(0.0), 3, false, mg);
  shaders::PcfShadow pcf{&tex, 3, false};
  shaders::ShadowCoord sc;
  sc.uv = glm::vec2(at);
  sc.ref = 0.5f;
  sc.inside = true;
  EXPECT_GT(want, 0.0);
  EXPECT_LT(want, 1.0);
  EXPECT_NEAR(pcf(sc), want, 1e-6);
}

// ---- Cube-map taps ------------------------------------------------------------------------

namespace {

using testing_support::FaceST;
using testing_support::face_of;

constexpr int kCube = 8;
// Depth of texel (x, y) of face f: distinct per face, in eighths.
float cube_depth(int f, int x, int y) { return static_cast<float>((x + 2 * y + 3 * f) % 8) / 8.0f + 1.0f / 16.0f; }

TextureCube known_cube() {
  TextureCube c(TextureFormat::Depth32F, kCube);
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < kCube; ++y)
      for (int x = 0; x < kCube; ++x) c.face(f).set(x, y, glm::vec4(cube_depth(f, x, y), 0.0f, 0.0f, 1.0f));
  return c;
}

// One tap of the cube PCF: nearest or bilinear within the face the direction selects, the
// face clamped to its edge texels.
double cube_tap(glm::dvec3 dir, double ref, bool bil) {
  const FaceST c = face_of(dir);
  auto lit = [&](int x, int y) {
    x = std::clamp(x, 0, kCube - 1);
    y = std::clamp(y, 0, kCube - 1);
    return ref <= static_cast<double>(cube_depth(c.face, x, y));
  };
  if (!bil) return lit(static_cast<int>(std::floor(c.s * kCube)), static_cast<int>(std::floor(c.t * kCube))) ? 1.0 : 0.0;
  const double su = c.s * kCube - 0.5, sv = c.t * kCube - 0.5;
  const double fu = std::floor(su), fv = std::floor(sv);
  const double a = std::min(std::floor((su - fu) * 256.0) / 256.0, 255.0 / 256.0);
  const double b = std::min(std::floor((sv - fv) * 256.0) / 256.0, 255.0 / 256.0);
  const int x0 = static_cast<int>(fu), y0 = static_cast<int>(fv);
  return (lit(x0, y0) ? (1 - a) * (1 - b) : 0) + (lit(x0 + 1, y0) ? a * (1 - b) : 0) + (lit(x0, y0 + 1) ? (1 - a) * b : 0) +
         (lit(x0 + 1, y0 + 1) ? a * b : 0);
}

// The cube PCF: N x N taps one texel (2 ma / size) apart in the plane perpendicular to the
// major axis (tangents: Y for the X faces, else X; then Z, but Y for the Z faces), every tap
// compared with the receiver's reference.
double cube_pcf_oracle(glm::dvec3 d, double ref, int n, bool bil) {
  const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
  const int axis = ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
  const glm::dvec3 u = axis == 0 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
  const glm::dvec3 v = axis == 2 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
  const double ma = std::max({ax, ay, az}), step = 2.0 * ma / kCube, half = 0.5 * (n - 1);
  double sum = 0.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) sum += cube_tap(d + (i - half) * step * u + (j - half) * step * v, ref, bil);
  return sum / (n * n);
}

// The reference of a receiver at distance ma along its axis (GL perspective depth, near n, far f).
double cube_ref(double ma, double n, double f) { return std::clamp(((f + n) / (f - n) - 2 * f * n / ((f - n) * ma)) * 0.5 + 0.5, 0.0, 1.0); }

}  // namespace

// `bilinear` switches the cube PCF's taps between nearest and bilinear compares, each within the
// face its direction selects: at face centres, at a seam (taps on both faces), at a corner.
TEST(PcfOracle, CubePcfTapsFollowTheBilinearSwitch) {
  const TextureCube cube = known_cube();
  const float near = 0.5f, far = 4.0f;
  // Receivers at distance ~2 from the light at the origin.
  const glm::dvec3 dirs[] = {{1.0, 0.13, -0.21}, {-0.3, 1.0, 0.27}, {0.97, 0.05, 0.99},  // X / Z seam
                             {0.99, -0.98, 0.07},                                         // X / -Y seam
                             {-0.98, 0.97, -0.99},                                        // corner
                             {0.11, -0.23, -1.0}};
  int differ = 0, cases = 0;
  for (const glm::dvec3 dir : dirs)
    for (double dist : {1.7, 2.3}) {
      const glm::dvec3 d = glm::normalize(dir) * dist;
      const double ma = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
      const double ref = cube_ref(ma, near, far);
      for (int n : {1, 2, 3, 4})
        for (bool bil : {false, true}) {
          shaders::CubeShadow cs{&cube, glm::vec3(0.0f), near, far, bil, n};
          const double want = cube_pcf_oracle(d, ref, n, bil);
          EXPECT_NEAR(cs(glm::vec3(d)), want, 1e-5) << "dir (" << d.x << ", " << d.y << ", " << d.z << ") n " << n << " bilinear " << bil;
          ++cases;
        }
      for (int n : {1, 3}) differ += std::abs(cube_pcf_oracle(d, ref, n, true) - cube_pcf_oracle(d, ref, n, false)) > 0.01;
    }
  EXPECT_EQ(cases, 96);
  // The switch matters at many of these points (by more than 0.01; measured: 10 of 24).
  EXPECT_GE(differ, 8);
}

// Through the technique: `--pcf-bilinear` reaches the cube map. Without it every tap is one
// nearest compare, so 3 x 3 PCF visibilities are multiples of 1/9 (within rounding of the
// mean); with it the 8-bit bilinear weights give other fractions, and the frames differ.
TEST(PcfOracle, CubeMapHonoursPcfBilinear) {
  scene::Scene s;
  s.objects.push_back({scene::make_plane(20.0f, 4), glm::mat4(1.0f), glm::vec3(0.8f), false});
  for (int k = 0; k < 6; ++k) {
    const float a = 6.2831853f * static_cast<float>(k) / 6.0f;
    s.objects.push_back({scene::make_sphere(0.4f, 24, 12), glm::translate(glm::mat4(1.0f), glm::vec3(2.0f * std::cos(a), 1.0f, 2.0f * std::sin(a))),
                         glm::vec3(0.5f), true});
  }
  s.light.type = scene::LightType::Point;
  s.light.position = glm::vec3(0.0f, 1.5f, 0.0f);
  s.camera.eye = glm::vec3(0.0f, 9.0f, 6.0f);
  s.camera.target = glm::vec3(0.0f);
  const shadows::PreparedScene ps = shadows::prepare(s);
  auto render = [&](bool bil) {
    shadows::ShadowMapSettings cfg;
    cfg.filter = shadows::ShadowFilter::Pcf;
    cfg.projection = shadows::ShadowProjection::Cube;
    cfg.resolution = 128;
    cfg.pcf = 3;
    cfg.pcf_bilinear = bil;
    Pipeline p(PipelineOptions{.threads = 2});
    Framebuffer fb = shadows::make_frame_buffer(160, 120);
    shadows::FrameOptions fo;
    fo.width = 160;
    fo.height = 120;
    shadows::PassTimes t;
    shadows::ShadowMapTechnique tech;
    tech.render(p, fb, ps, cfg, fo, t);
    EXPECT_TRUE(tech.used_cube());
    return fb.color(1).floats();
  };
  const std::vector<float> nearest = render(false), bil = render(true);
  ASSERT_EQ(nearest.size(), bil.size());
  int partial_nearest = 0, off_ninths_nearest = 0, off_ninths_bil = 0, differ = 0;
  for (std::size_t i = 0; i < nearest.size(); ++i) {   // R32F: one float a pixel
    const auto off_ninths = [](float v) { return std::abs(v * 9.0f - std::round(v * 9.0f)) > 1e-4f; };
    partial_nearest += nearest[i] > 0.0f && nearest[i] < 1.0f;
    off_ninths_nearest += off_ninths(nearest[i]);
    off_ninths_bil += off_ninths(bil[i]);
    differ += nearest[i] != bil[i];
  }
  EXPECT_GT(partial_nearest, 50);      // the frame has PCF edges
  EXPECT_EQ(off_ninths_nearest, 0);    // nearest taps: k / 9
  EXPECT_GT(off_ninths_bil, 20);       // bilinear taps: weighted fractions
  EXPECT_GT(differ, 50);
}
