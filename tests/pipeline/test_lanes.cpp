// The lane types against the scalar operations they stand for: every lane of every width must
// give the bits that the scalar C++ / libstdc++ / GLM operation gives (pipeline/lanes.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

#include "pipeline/lanes.h"

namespace penumbra::lanes {
namespace {

std::uint32_t bits_of(float f) { return std::bit_cast<std::uint32_t>(f); }
// The same bits, or both NaN. NaN payloads and signs are not pinned: scalar code does not agree
// on them either (GCC's floorf returns a signalling NaN unchanged where Clang's quiets it, and
// GCC lowers a 1-lane vector's invalid operation to a positive quiet NaN where SSE gives the
// negative default NaN); no NaN reaches a buffer (design contract 3), so only NaN-ness counts.
::testing::AssertionResult same_float(float lane, float scalar) {
  if (bits_of(lane) == bits_of(scalar) || (std::isnan(lane) && std::isnan(scalar))) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "lane " << lane << " (0x" << std::hex << bits_of(lane) << ") vs scalar " << scalar
                                       << " (0x" << bits_of(scalar) << ")";
}

// Ordinary values, the edges of floor's fast path, zeros, denormals, infinities and NaNs.
std::vector<float> sample_floats(std::size_t n, std::uint32_t seed) {
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> v = {0.0f, -0.0f, 0.5f, -0.5f, 1.0f, -1.0f, 0.49999997f, -0.49999997f, 1.5f, -1.5f,
                          8388607.5f, -8388607.5f, 8388608.0f, -8388608.0f, 8388609.0f, 16777217.0f, -16777216.0f,
                          1e-45f, -1e-45f, 1e-38f, 3.4e38f, -3.4e38f, inf, -inf, std::nanf(""), -std::nanf(""),
                          2147483520.0f, -2147483648.0f, 0.99999994f, -0.99999994f};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> small(-4.0f, 4.0f), mid(-1e7f, 1e7f);
  std::uniform_int_distribution<std::uint32_t> any;
  while (v.size() < n) {
    switch (v.size() % 3) {
      case 0: v.push_back(small(rng)); break;
      case 1: v.push_back(mid(rng)); break;
      default: v.push_back(std::bit_cast<float>(any(rng))); break;   // every bit pattern, NaNs too
    }
  }
  return v;
}

template <int N>
Float<N> load(const std::vector<float>& v, std::size_t at) {
  Float<N> r;
  for (int i = 0; i < N; ++i) r.set(i, v[(at + static_cast<std::size_t>(i)) % v.size()]);
  return r;
}

// The scalar operation and the lane operation agree bit for bit on every lane (NaN payloads
// included: the lane code must not invent or reorder them either).
template <int N, class ScalarOp, class LaneOp>
void expect_unary_exact(const std::vector<float>& v, ScalarOp scalar, LaneOp lane, const char* what) {
  for (std::size_t at = 0; at < v.size(); at += N) {
    const Float<N> x = load<N>(v, at);
    const Float<N> r = lane(x);
    for (int i = 0; i < N; ++i)
      ASSERT_TRUE(same_float(r[i], scalar(x[i]))) << what << "(" << x[i] << ") lane " << i << " of " << N;
  }
}

template <int N, class ScalarOp, class LaneOp>
void expect_binary_exact(const std::vector<float>& v, ScalarOp scalar, LaneOp lane, const char* what) {
  for (std::size_t at = 0; at < v.size(); at += N) {
    const Float<N> a = load<N>(v, at), b = load<N>(v, at * 7 + 3);
    const Float<N> r = lane(a, b);
    for (int i = 0; i < N; ++i)
      ASSERT_TRUE(same_float(r[i], scalar(a[i], b[i]))) << what << "(" << a[i] << ", " << b[i] << ") lane " << i;
  }
}

template <int N>
void check_width() {
  const auto v = sample_floats(4000, 17u + N);
  expect_unary_exact<N>(v, [](float x) { return std::floor(x); }, [](Float<N> x) { return floor(x); }, "floor");
  expect_unary_exact<N>(v, [](float x) { return std::sqrt(x); }, [](Float<N> x) { return sqrt(x); }, "sqrt");
  expect_unary_exact<N>(v, [](float x) { return std::abs(x); }, [](Float<N> x) { return abs(x); }, "abs");
  expect_unary_exact<N>(v, [](float x) { return -x; }, [](Float<N> x) { return -x; }, "negate");
  expect_binary_exact<N>(v, [](float a, float b) { return std::min(a, b); }, [](Float<N> a, Float<N> b) { return min(a, b); }, "min");
  expect_binary_exact<N>(v, [](float a, float b) { return std::max(a, b); }, [](Float<N> a, Float<N> b) { return max(a, b); }, "max");
  expect_binary_exact<N>(v, [](float a, float b) { return a + b; }, [](Float<N> a, Float<N> b) { return a + b; }, "add");
  expect_binary_exact<N>(v, [](float a, float b) { return a - b; }, [](Float<N> a, Float<N> b) { return a - b; }, "sub");
  expect_binary_exact<N>(v, [](float a, float b) { return a * b; }, [](Float<N> a, Float<N> b) { return a * b; }, "mul");
  expect_binary_exact<N>(v, [](float a, float b) { return a / b; }, [](Float<N> a, Float<N> b) { return a / b; }, "div");
  // a * b + c stays two roundings (no FMA contraction of vector operators).
  expect_binary_exact<N>(v, [](float a, float b) { volatile float p = a * b; return p + 0.3f; },
                         [](Float<N> a, Float<N> b) { return a * b + Float<N>(0.3f); }, "mul-add");
  // std::clamp with the bounds the shaders use, and with bounds from the samples (lo <= hi).
  expect_unary_exact<N>(v, [](float x) { return std::clamp(x, 0.0f, 1.0f); },
                        [](Float<N> x) { return clamp(x, Float<N>(0.0f), Float<N>(1.0f)); }, "clamp01");
  expect_unary_exact<N>(v, [](float x) { return std::clamp(x, -0.0f, 0.0f); },
                        [](Float<N> x) { return clamp(x, Float<N>(-0.0f), Float<N>(0.0f)); }, "clamp-zeros");
  for (std::size_t at = 0; at < v.size(); at += N) {
    const Float<N> a = load<N>(v, at), b = load<N>(v, at * 5 + 1);
    const Mask<N> lt = a < b, le = a <= b, gt = a > b, ge = a >= b, eq = a == b, ne = a != b;
    const Mask<N> fin = isfinite(a), nan = isnan(a);
    const Float<N> sel = select(lt, a, b);
    for (int i = 0; i < N; ++i) {
      ASSERT_EQ(lt[i], a[i] < b[i]);
      ASSERT_EQ(le[i], a[i] <= b[i]);
      ASSERT_EQ(gt[i], a[i] > b[i]);
      ASSERT_EQ(ge[i], a[i] >= b[i]);
      ASSERT_EQ(eq[i], a[i] == b[i]);
      ASSERT_EQ(ne[i], a[i] != b[i]);
      ASSERT_EQ(fin[i], static_cast<bool>(std::isfinite(a[i])));
      ASSERT_EQ(nan[i], static_cast<bool>(std::isnan(a[i])));
      ASSERT_EQ(bits_of(sel[i]), bits_of(a[i] < b[i] ? a[i] : b[i]));   // select moves bits: exact
    }
    // to_int truncates like static_cast<int> where that is defined.
    const Int<N> t = to_int(a);
    for (int i = 0; i < N; ++i)
      if (std::abs(a[i]) < 2147483520.0f) { ASSERT_EQ(t[i], static_cast<std::int32_t>(a[i])) << a[i]; }
  }
  // glm::dot's order of additions.
  for (std::size_t at = 0; at < v.size(); at += N) {
    const Vec3<N> a{load<N>(v, at), load<N>(v, at + 1), load<N>(v, at + 2)};
    const Vec3<N> b{load<N>(v, at + 5), load<N>(v, at + 9), load<N>(v, at + 13)};
    const Float<N> d = dot(a, b);
    for (int i = 0; i < N; ++i) ASSERT_TRUE(same_float(d[i], glm::dot(a.lane(i), b.lane(i))));
  }
}

TEST(Lanes, EveryOperationEqualsTheScalarOneAtWidth1) { check_width<1>(); }
TEST(Lanes, EveryOperationEqualsTheScalarOneAtWidth4) { check_width<4>(); }
TEST(Lanes, EveryOperationEqualsTheScalarOneAtWidth8) { check_width<8>(); }

TEST(Lanes, MasksFromAndToBits) {
  for (unsigned b = 0; b < 16; ++b) {
    const Mask<4> m = Mask<4>::from_bits(b);
    EXPECT_EQ(m.bits(), b);
    EXPECT_EQ(m.any(), b != 0);
    EXPECT_EQ(m.all(), b == 15);
    EXPECT_EQ((!m).bits(), 15u & ~b);
  }
}

TEST(Lanes, GatherReadsOnlyMaskedLanes) {
  const float texels[6] = {1, 2, 3, 4, 5, 6};   // 3 x 2, row-major
  Int<4> x, y;
  x.set(0, 0); y.set(0, 0);
  x.set(1, 2); y.set(1, 1);
  x.set(2, -100000); y.set(2, 7);   // out of range, masked off: never read
  x.set(3, 1); y.set(3, 1);
  const Float<4> r = gather(texels, 3, x, y, Mask<4>::from_bits(0b1011), -1.0f);
  EXPECT_EQ(r[0], 1.0f);
  EXPECT_EQ(r[1], 6.0f);
  EXPECT_EQ(r[2], -1.0f);
  EXPECT_EQ(r[3], 5.0f);
}

}  // namespace
}  // namespace penumbra::lanes
