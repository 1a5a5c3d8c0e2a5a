// robust_orient3d: the filtered and the exact signs against a brute-force reference in exact integer
// arithmetic, on random inputs, points rounded onto planes far from the origin, last-bit perturbations,
// and grids of neighbouring doubles around a point on a plane (Shewchuk 1997, section 4.5's test).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "robust_orient3d.hpp"

namespace lucent::test {
namespace {

using detail::cross_dot_sign;
using detail::cross_dot_sign_exact;
using detail::orient3d_sign;
using detail::orient3d_sign_exact;

// Signed integers of any size, base 2^32 magnitude: just enough for a determinant of doubles.
struct BigInt {
  bool negative = false;
  std::vector<uint32_t> mag;  // little-endian, no leading zeros; empty = 0

  static BigInt from(uint64_t m, int shift, bool neg) {
    BigInt r;
    std::vector<uint32_t> v(static_cast<std::size_t>(shift / 32) + 3, 0);
    const int s = shift % 32;
    const unsigned __int128 x = static_cast<unsigned __int128>(m) << s;
    v[shift / 32] = static_cast<uint32_t>(x);
    v[shift / 32 + 1] = static_cast<uint32_t>(x >> 32);
    v[shift / 32 + 2] = static_cast<uint32_t>(x >> 64);
    r.mag = v;
    r.trim();
    r.negative = neg && !r.mag.empty();
    return r;
  }
  void trim() {
    while (!mag.empty() && mag.back() == 0) mag.pop_back();
    if (mag.empty()) negative = false;
  }
  int sign() const { return mag.empty() ? 0 : (negative ? -1 : 1); }

  static int cmp_mag(const BigInt& a, const BigInt& b) {
    if (a.mag.size() != b.mag.size()) return a.mag.size() < b.mag.size() ? -1 : 1;
    for (std::size_t i = a.mag.size(); i-- > 0;)
      if (a.mag[i] != b.mag[i]) return a.mag[i] < b.mag[i] ? -1 : 1;
    return 0;
  }
  static std::vector<uint32_t> add_mag(const BigInt& a, const BigInt& b) {
    std::vector<uint32_t> r(std::max(a.mag.size(), b.mag.size()) + 1, 0);
    uint64_t carry = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const uint64_t s = carry + (i < a.mag.size() ? a.mag[i] : 0) + (i < b.mag.size() ? b.mag[i] : 0);
      r[i] = static_cast<uint32_t>(s);
      carry = s >> 32;
    }
    return r;
  }
  static std::vector<uint32_t> sub_mag(const BigInt& a, const BigInt& b) {  // |a| >= |b|
    std::vector<uint32_t> r(a.mag.size(), 0);
    int64_t borrow = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      int64_t s = int64_t(a.mag[i]) - borrow - (i < b.mag.size() ? int64_t(b.mag[i]) : 0);
      borrow = s < 0;
      if (s < 0) s += int64_t(1) << 32;
      r[i] = static_cast<uint32_t>(s);
    }
    return r;
  }
  friend BigInt operator+(const BigInt& a, const BigInt& b) {
    BigInt r;
    if (a.negative == b.negative) {
      r.mag = add_mag(a, b);
      r.negative = a.negative;
    } else if (cmp_mag(a, b) >= 0) {
      r.mag = sub_mag(a, b);
      r.negative = a.negative;
    } else {
      r.mag = sub_mag(b, a);
      r.negative = b.negative;
    }
    r.trim();
    return r;
  }
  friend BigInt operator-(const BigInt& a, BigInt b) {
    b.negative = !b.negative && !b.mag.empty();
    return a + b;
  }
  friend BigInt operator*(const BigInt& a, const BigInt& b) {
    BigInt r;
    r.mag.assign(a.mag.size() + b.mag.size() + 1, 0);
    for (std::size_t i = 0; i < a.mag.size(); ++i) {
      uint64_t carry = 0;
      for (std::size_t j = 0; j < b.mag.size(); ++j) {
        const uint64_t t = uint64_t(a.mag[i]) * b.mag[j] + r.mag[i + j] + carry;
        r.mag[i + j] = static_cast<uint32_t>(t);
        carry = t >> 32;
      }
      for (std::size_t k = i + b.mag.size(); carry; ++k) {
        const uint64_t t = uint64_t(r.mag[k]) + carry;
        r.mag[k] = static_cast<uint32_t>(t);
        carry = t >> 32;
      }
    }
    r.negative = a.negative != b.negative;
    r.trim();
    return r;
  }
};

// Every double in [2^-300, 2^300] (or 0) is an integer multiple of 2^-352: x = X 2^-352 with X exact.
constexpr int kUnitExponent = -352;
BigInt to_big(double x) {
  if (x == 0) return {};
  int e;
  const double f = std::frexp(std::fabs(x), &e);  // |x| = f 2^e, f in [0.5, 1)
  const uint64_t m = static_cast<uint64_t>(std::ldexp(f, 53));
  const int shift = e - 53 - kUnitExponent;
  EXPECT_GE(shift, 0) << x;
  return BigInt::from(m, shift, x < 0);
}

// Signs of the reference determinants det[b - a; c - a; d - a] and ((b - a) x (c - a)).v.
int det_sign(const BigInt u[3], const BigInt v[3], const BigInt w[3]) {
  const BigInt nx = u[1] * v[2] - u[2] * v[1], ny = u[2] * v[0] - u[0] * v[2], nz = u[0] * v[1] - u[1] * v[0];
  return (nx * w[0] + ny * w[1] + nz * w[2]).sign();
}
int reference_orient3d(const double* a, const double* b, const double* c, const double* d) {
  BigInt u[3], v[3], w[3];
  for (int k = 0; k < 3; ++k) {
    const BigInt ak = to_big(a[k]);
    u[k] = to_big(b[k]) - ak;
    v[k] = to_big(c[k]) - ak;
    w[k] = to_big(d[k]) - ak;
  }
  return det_sign(u, v, w);
}
int reference_cross_dot(const double* a, const double* b, const double* c, const double* dir) {
  BigInt u[3], v[3], w[3];
  for (int k = 0; k < 3; ++k) {
    const BigInt ak = to_big(a[k]);
    u[k] = to_big(b[k]) - ak;
    v[k] = to_big(c[k]) - ak;
    w[k] = to_big(dir[k]);
  }
  return det_sign(u, v, w);
}

struct Quad {
  double a[3], b[3], c[3], d[3];
};

// Checks the filtered and the unfiltered predicate against the reference; returns the sign.
int expect_exact(const Quad& q) {
  const int ref = reference_orient3d(q.a, q.b, q.c, q.d);
  EXPECT_EQ(orient3d_sign(q.a, q.b, q.c, q.d), ref);
  EXPECT_EQ(orient3d_sign_exact(q.a, q.b, q.c, q.d), ref);
  EXPECT_EQ(cross_dot_sign(q.a, q.b, q.c, q.d), reference_cross_dot(q.a, q.b, q.c, q.d));
  EXPECT_EQ(cross_dot_sign_exact(q.a, q.b, q.c, q.d), reference_cross_dot(q.a, q.b, q.c, q.d));
  // The batched filter of one plane: a sign it proves is the exact sign, and it proves no 0.
  int8_t batched = 0;
  detail::filtered_orient3d_signs(detail::plane_filter(q.a, q.b, q.c), &q.d[0], &q.d[1], &q.d[2], 1,
                                  &batched);
  EXPECT_TRUE(batched == 2 || batched == ref) << int(batched) << " against " << ref;
  // Invariances: an even permutation keeps the sign, an odd one flips it.
  EXPECT_EQ(orient3d_sign(q.b, q.c, q.a, q.d), ref);
  EXPECT_EQ(orient3d_sign(q.b, q.a, q.c, q.d), -ref);
  return ref;
}

TEST(Orient3d, SimpleCases) {
  const Quad up = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  EXPECT_EQ(expect_exact(up), 1);
  const Quad down = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.2, -1e-80}};
  EXPECT_EQ(expect_exact(down), -1);
  const Quad on = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, -7, 0}};
  EXPECT_EQ(expect_exact(on), 0);
  const Quad degenerate = {{1, 2, 3}, {1, 2, 3}, {4, 5, 6}, {7, 8, 10}};
  EXPECT_EQ(expect_exact(degenerate), 0);
}

TEST(Orient3d, RandomInputsMatchTheReference) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::uniform_int_distribution<int> exponent(-60, 60);
  for (int i = 0; i < 3000; ++i) {
    Quad q;
    const double scale = std::ldexp(1.0, exponent(rng));
    for (double* p : {q.a, q.b, q.c, q.d})
      for (int k = 0; k < 3; ++k) p[k] = unit(rng) * (i % 3 == 0 ? std::ldexp(1.0, exponent(rng)) : scale);
    expect_exact(q);
  }
}

// Small integers scaled by a power of two: the double cross product is exact, so d can be put exactly
// on the plane and then moved by one unit of its last place in each direction.
TEST(Orient3d, LastBitOffPlaneOfSmallIntegerPoints) {
  std::mt19937_64 rng(2);
  std::uniform_int_distribution<int> small(-1000, 1000);
  for (int i = 0; i < 500; ++i) {
    Quad q;
    const double s = std::ldexp(1.0, (i % 7) * 40 - 120);
    for (double* p : {q.a, q.b, q.c})
      for (int k = 0; k < 3; ++k) p[k] = small(rng) * s;
    // d = a + 3 (b - a) - 2 (c - a): on the plane, exactly representable.
    for (int k = 0; k < 3; ++k) q.d[k] = q.a[k] + 3 * (q.b[k] - q.a[k]) - 2 * (q.c[k] - q.a[k]);
    EXPECT_EQ(expect_exact(q), 0);
    for (int k = 0; k < 3; ++k) {
      for (double toward : {INFINITY, -INFINITY}) {
        Quad r = q;
        r.d[k] = std::nextafter(q.d[k], toward);
        if (!detail::in_exact_range(r.d[k])) continue;
        expect_exact(r);
      }
    }
  }
}

// Points far from the origin (1e7): d = a + s (b - a) + t (c - a) rounded, so it is within an ulp of
// the plane; the sign depends on the last bits of every coordinate.
TEST(Orient3d, PointsRoundedOntoPlanesFarFromTheOrigin) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0, 1);
  int positive = 0, negative = 0;
  for (int i = 0; i < 3000; ++i) {
    Quad q;
    for (double* p : {q.a, q.b, q.c})
      for (int k = 0; k < 3; ++k) p[k] = 1e7 + unit(rng);
    const double s = unit(rng), t = unit(rng);
    for (int k = 0; k < 3; ++k) q.d[k] = q.a[k] + s * (q.b[k] - q.a[k]) + t * (q.c[k] - q.a[k]);
    const int sign = expect_exact(q);
    positive += sign > 0;
    negative += sign < 0;
  }
  // The cases really are hard: both signs occur (a double evaluation gets many of them wrong).
  EXPECT_GT(positive, 100);
  EXPECT_GT(negative, 100);
}

// Shewchuk's grid test: the points d are the (2K+1)^2 nearest doubles around a point near a plane,
// stepping x and y by ulps. The determinant is affine in x, so along each row the sign changes at most
// once (zeros aside); it must match the reference everywhere.
TEST(Orient3d, GridOfNeighbouringDoublesAroundAPlanePoint) {
  const double a[3] = {0.1, 0.2, 0.3}, b[3] = {1.7, -0.4, 0.25}, c[3] = {-0.3, 0.9, 2.5};
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double x0 = 0.5, y0 = 0.5;
  const double z0 = a[2] - (n[0] * (x0 - a[0]) + n[1] * (y0 - a[1])) / n[2];  // within a few ulps
  constexpr int K = 32;
  int rows_crossing = 0;
  for (int j = -K; j <= K; ++j) {
    double y = y0;
    for (int s = 0; s < std::abs(j); ++s) y = std::nextafter(y, j > 0 ? INFINITY : -INFINITY);
    double x = x0;
    for (int s = 0; s < K; ++s) x = std::nextafter(x, -INFINITY);
    int previous = 0, changes = 0;
    for (int i = -K; i <= K; ++i, x = std::nextafter(x, INFINITY)) {
      const Quad q = {{a[0], a[1], a[2]}, {b[0], b[1], b[2]}, {c[0], c[1], c[2]}, {x, y, z0}};
      const int sign = expect_exact(q);
      if (sign != 0 && previous != 0 && sign != previous) ++changes;
      if (sign != 0) previous = sign;
    }
    EXPECT_LE(changes, 1) << "row " << j;
    rows_crossing += changes;
  }
  EXPECT_GT(rows_crossing, K / 2) << "the grid should straddle the plane";
}

TEST(Orient3d, ExtremesOfTheRange) {
  const double big = 0x1p300, tiny = 0x1p-300;
  const Quad huge = {{big, 0, 0}, {0, big, 0}, {0, 0, big}, {big, big, std::nextafter(-big, 0.0)}};
  expect_exact(huge);
  const Quad small = {
      {3 * tiny, 0, 0}, {0, 5 * tiny, 0}, {0, 0, 7 * tiny}, {tiny, tiny, std::nextafter(2 * tiny, 1.0)}};
  expect_exact(small);
  const Quad mixed = {{tiny, 1, big}, {-tiny, 1, -big}, {0, tiny, 0}, {tiny, std::nextafter(1.0, 2.0), big}};
  expect_exact(mixed);
}

TEST(Orient3d, CrossSignsFindCollinearPoints) {
  const double axes[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  // Nearly on one line far from the origin (0.1, 0.2, 0.3 are not exact), and exactly on one line.
  const double sets[2][3][3] = {{{1e7 + 0.1, 2, 3}, {1e7 + 0.2, 4, 6}, {1e7 + 0.3, 6, 9}},
                                {{1, 2, 3}, {2, 4, 6}, {4, 8, 12}}};
  for (const auto& p : sets) {
    int s[3];
    detail::cross_signs(p[0], p[1], p[2], s);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(s[k], reference_cross_dot(p[0], p[1], p[2], axes[k])) << k;
  }
  int s[3];
  detail::cross_signs(sets[1][0], sets[1][1], sets[1][2], s);
  EXPECT_TRUE(s[0] == 0 && s[1] == 0 && s[2] == 0);
}

TEST(Orient3d, NormalFitsPoints) {
  const double a[3] = {0.1, 0.2, 0.3}, b[3] = {1.7, -0.4, 0.25}, c[3] = {-0.3, 0.9, 2.5};
  // The exact normal, rounded: (b - a) x (c - a) in double is within a few ulps per component here.
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (double& x : n) x /= len;
  EXPECT_TRUE(detail::normal_fits_points(n, a, b, c));
  const double flipped[3] = {-n[0], -n[1], -n[2]};
  EXPECT_FALSE(detail::normal_fits_points(flipped, a, b, c));
  double close = n[1] * (1 + 0x1p-50), far = n[1] * (1 + 0x1p-40);
  const double n_close[3] = {n[0], close, n[2]}, n_far[3] = {n[0], far, n[2]};
  EXPECT_TRUE(detail::normal_fits_points(n_close, a, b, c));
  EXPECT_FALSE(detail::normal_fits_points(n_far, a, b, c));
  // Axis-aligned: zero components must be exactly zero.
  const double p0[3] = {0, 0, 5}, p1[3] = {1, 0, 5}, p2[3] = {0, 1, 5};
  const double z[3] = {0, 0, 1}, almost_z[3] = {1e-30, 0, 1};
  EXPECT_TRUE(detail::normal_fits_points(z, p0, p1, p2));
  EXPECT_FALSE(detail::normal_fits_points(almost_z, p0, p1, p2));
  EXPECT_FALSE(detail::normal_fits_points(z, p0, p0, p2));  // collinear
}

// One plane, batches of every length from 0 to 40 (vector bodies and tails), points random, rounded
// onto the plane far from the origin, and exactly on it: each proven sign is the reference, no 0 is
// ever proven, and the easy points are proven.
TEST(Orient3d, BatchedFilterProvesOnlyTheExactSign) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> unit(0, 1);
  int proven = 0, undecided = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const double base = trial % 2 ? 1e7 : 0.0;
    Quad q;
    for (double* p : {q.a, q.b, q.c})
      for (int k = 0; k < 3; ++k) p[k] = base + unit(rng);
    const detail::PlaneFilter f = detail::plane_filter(q.a, q.b, q.c);
    const std::size_t count = static_cast<std::size_t>(trial % 41);
    std::vector<double> x(count), y(count), z(count);
    std::vector<int8_t> out(count + 1, 7);
    for (std::size_t i = 0; i < count; ++i) {
      const double s = unit(rng), t = unit(rng);
      double d[3];
      for (int k = 0; k < 3; ++k) {
        d[k] = q.a[k] + s * (q.b[k] - q.a[k]) + t * (q.c[k] - q.a[k]);  // near the plane
        if (i % 3 == 1) d[k] += (unit(rng) - 0.5) * 0.1;                // clearly off it
      }
      if (i % 5 == 4) std::copy(q.b, q.b + 3, d);  // on it exactly
      x[i] = d[0], y[i] = d[1], z[i] = d[2];
    }
    detail::filtered_orient3d_signs(f, x.data(), y.data(), z.data(), count, out.data());
    EXPECT_EQ(out[count], 7) << "wrote past the batch";
    for (std::size_t i = 0; i < count; ++i) {
      const double d[3] = {x[i], y[i], z[i]};
      const int ref = reference_orient3d(q.a, q.b, q.c, d);
      if (out[i] == 2) {
        ++undecided;
        continue;
      }
      ASSERT_EQ(int(out[i]), ref) << "trial " << trial << " point " << i;
      ++proven;
    }
  }
  EXPECT_GT(proven, 300);     // the points clearly off the plane, at least
  EXPECT_GT(undecided, 100);  // the points on it, and many of those rounded onto it far out
}

// The filtered cross_signs and normal_fits_points decide as the exact ones, on random triangles at
// many scales, triangles nearly on a line far from the origin, and normals scaled per component by
// factors on both sides of the 1 + 2^-45 the test allows (where the filter must hand over).
TEST(Orient3d, FilteredCrossSignsAndNormalFitAgreeWithExact) {
  const double axes[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::uniform_int_distribution<int> exponent(-60, 60);
  const double factors[] = {1.0,         1 + 0x1p-52, 1 - 0x1p-52,   1 + 0x1p-47, 1 - 0x1p-47, 1 + 0x1p-46,
                            1 + 0x1p-45, 1 - 0x1p-45, 1 + 0x1.8p-45, 1 + 0x1p-44, 1 - 0x1p-44, 1 + 0x1p-30};
  int fits = 0, misfits = 0;
  for (int i = 0; i < 2000; ++i) {
    double p[3][3];
    const double scale = std::ldexp(1.0, exponent(rng));
    for (auto& q : p)
      for (double& x : q) x = unit(rng) * scale;
    if (i % 4 == 1)  // nearly collinear, far from the origin
      for (int k = 0; k < 3; ++k) {
        p[0][k] = 1e7 + unit(rng), p[1][k] = 1e7 + 2 * (p[0][k] - 1e7);
        p[2][k] = 1e7 + 3 * (p[0][k] - 1e7) + (k == 2 ? unit(rng) * 1e-9 : 0.0);
      }
    if (i % 4 == 2) p[2][i % 3] = p[0][i % 3];  // one component of N from two terms only
    int s[3], e[3];
    detail::cross_signs(p[0], p[1], p[2], s);
    detail::cross_signs_exact(p[0], p[1], p[2], e);
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(s[k], e[k]) << i << " " << k;
      ASSERT_EQ(s[k], reference_cross_dot(p[0], p[1], p[2], axes[k])) << i << " " << k;
    }
    const double u[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    const double v[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    long double n[3] = {(long double)u[1] * v[2] - (long double)u[2] * v[1],
                        (long double)u[2] * v[0] - (long double)u[0] * v[2],
                        (long double)u[0] * v[1] - (long double)u[1] * v[0]};
    const long double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0)) continue;
    for (double f : factors)
      for (int k = 0; k < 3; ++k) {
        double m[3] = {double(n[0] / len), double(n[1] / len), double(n[2] / len)};
        m[k] *= f;
        if (!detail::in_exact_range(m[0]) || !detail::in_exact_range(m[1]) || !detail::in_exact_range(m[2]))
          continue;
        const bool filtered = detail::normal_fits_points(m, p[0], p[1], p[2]);
        ASSERT_EQ(filtered, detail::normal_fits_points_exact(m, p[0], p[1], p[2]))
            << i << " " << f << " " << k;
        (filtered ? fits : misfits) += 1;
      }
  }
  EXPECT_GT(fits, 1000);  // both answers occur
  EXPECT_GT(misfits, 1000);
}

}  // namespace
}  // namespace lucent::test
