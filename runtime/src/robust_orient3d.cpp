// robust_orient3d.cpp — exact sign of orient3d for double coordinates, after J. R. Shewchuk 1997,
// "Adaptive precision floating-point arithmetic and fast robust geometric predicates" (Discrete and
// Computational Geometry 18:305-363). Written from the paper's definitions, not from its code.
//
// Two stages:
//  1. Filter. The determinant is evaluated in double as the triple product of the rounded differences,
//     together with its permanent (the same sum with every product in absolute value). Every one of the
//     six products of three differences picks up at most 8 roundings on its way into the result: 3
//     differences, 1 product, the cross-product subtraction, 1 product, at most 2 additions. So with
//     u = 2^-53 the computed value is sum_i P_i (1 + t_i), |t_i| <= gamma_8 = 8u / (1 - 8u), and the error
//     is at most gamma_8 sum |P_i|. The computed permanent underestimates sum |P_i| by at most
//     (1 - u)^8 (3 differences; 5 roundings of its own), and the bound itself is rounded twice, so
//     |det - computed| <= (8 + 1e-9) u * permanent + 2^-1040. The absolute term covers products that
//     are subnormal (each loses at most 2^-1075); in range (robust_orient3d.hpp) products of two
//     differences are normal. If |computed| exceeds the bound, its sign is the exact sign. For one
//     plane and many points (plane_filter, filtered_orient3d_signs) the cross product and the
//     permanent's factors are computed once: every point still gets the same operations.
//  2. Exact. The differences become two-term expansions (two_diff), the cross product and the dot
//     product are formed with scale_expansion and expansion sums, all error-free; the sign of a
//     nonoverlapping expansion is the sign of its largest component.
//
// The expansion routines keep Shewchuk's invariants: inputs and outputs are nonoverlapping (strongly,
// for the sums) with components in increasing magnitude and zeros removed; an empty expansion is 0.
// They need round-to-nearest-even and no fused multiply-add contraction (the project builds with
// -ffp-contract=off); a hardware fma, where the target has one, is used on purpose for the exact
// product error.

#include "robust_orient3d.hpp"

#include <cmath>

#if defined(__FAST_MATH__)
#error "robust_orient3d.cpp needs IEEE arithmetic: do not build it with -ffast-math"
#endif

namespace lucent::detail {
namespace {

// ---------------------------------------------------------------------------------------------------
// Error-free transformations: x + y equals the exact result, x the rounded one.

inline void two_sum(double a, double b, double& x, double& y) {
  x = a + b;
  const double bv = x - a;
  const double av = x - bv;
  y = (a - av) + (b - bv);
}

// Only for |a| >= |b| (or a == 0).
inline void fast_two_sum(double a, double b, double& x, double& y) {
  x = a + b;
  y = b - (x - a);
}

inline void two_diff(double a, double b, double& x, double& y) {
  x = a - b;
  const double bv = a - x;
  const double av = x + bv;
  y = (a - av) + (bv - b);
}

// The error of a rounded product is representable when nothing underflows; with a hardware fma it is one
// instruction. Otherwise (std::fma would be a library call) Dekker's product: split each factor into
// two 26-bit halves (Veltkamp), whose partial products are exact. Splitting needs |a| < 2^996.
#if defined(__FMA__) || defined(__aarch64__)
struct Split {
  double v;
};
inline Split split(double a) {
  return {a};
}
inline void two_product(double a, Split b, double& x, double& y) {
  x = a * b.v;
  y = std::fma(a, b.v, -x);
}
#else
struct Split {
  double v, hi, lo;
};
inline Split split(double a) {
  const double c = 134217729.0 * a;  // 2^27 + 1
  const double hi = c - (c - a);
  return {a, hi, a - hi};
}
inline void two_product(double a, Split b, double& x, double& y) {
  x = a * b.v;
  const Split sa = split(a);
  const double err = ((x - sa.hi * b.hi) - sa.lo * b.hi) - sa.hi * b.lo;
  y = sa.lo * b.lo - err;
}
#endif

// ---------------------------------------------------------------------------------------------------
// Expansions: arrays of doubles, increasing magnitude, nonoverlapping, no zeros. Return the length.

// h = e * b (Shewchuk's Scale-Expansion with zero elimination). h holds 2 * elen.
int scale_expansion(int elen, const double* e, double b, double* h) {
  if (elen == 0 || b == 0) return 0;
  const Split bs = split(b);
  int k = 0;
  double q, hh;
  two_product(e[0], bs, q, hh);
  if (hh != 0) h[k++] = hh;
  for (int i = 1; i < elen; ++i) {
    double p_hi, p_lo, sum;
    two_product(e[i], bs, p_hi, p_lo);
    two_sum(q, p_lo, sum, hh);
    if (hh != 0) h[k++] = hh;
    fast_two_sum(p_hi, sum, q, hh);
    if (hh != 0) h[k++] = hh;
  }
  if (q != 0) h[k++] = q;
  return k;
}

// h = e + f: merge by magnitude, then one pass of two_sum carrying the running sum upwards
// (Shewchuk's Fast-Expansion-Sum with zero elimination). h holds elen + flen.
int sum_expansions(int elen, const double* e, int flen, const double* f, double* h) {
  int i = 0, j = 0, k = 0;
  auto next = [&]() {
    if (j == flen || (i < elen && std::fabs(e[i]) < std::fabs(f[j]))) return e[i++];
    return f[j++];
  };
  if (elen + flen == 0) return 0;
  double q = next();
  while (i < elen || j < flen) {
    double hh;
    two_sum(q, next(), q, hh);
    if (hh != 0) h[k++] = hh;
  }
  if (q != 0) h[k++] = q;
  return k;
}

// The same value in as few components as possible (Shewchuk's Compress): a downward pass of
// fast_two_sum gathers each run of bits into one component, an upward pass removes the overlaps it
// leaves. In place; keeps the invariants. The cross product's 16 terms usually become 1 to 3.
int compress(int n, double* e) {
  if (n < 2) return n;
  int bottom = n - 1;
  double q = e[n - 1];
  for (int i = n - 2; i >= 0; --i) {
    double big, small;
    fast_two_sum(q, e[i], big, small);
    if (small != 0) {
      e[bottom--] = big;
      q = small;
    } else {
      q = big;
    }
  }
  e[bottom] = q;
  int top = 0;
  for (int i = bottom + 1; i < n; ++i) {
    double big, small;
    fast_two_sum(e[i], q, big, small);
    if (small != 0) e[top++] = small;
    q = big;
  }
  e[top++] = q;
  return top;
}

void negate(int n, double* e) {
  for (int i = 0; i < n; ++i) e[i] = -e[i];
}

// The largest component dominates the rest of a nonoverlapping expansion.
int sign_of(int n, const double* e) {
  if (n == 0) return 0;
  return e[n - 1] > 0 ? 1 : (e[n - 1] < 0 ? -1 : 0);
}

// A vector whose components are expansions of at most two terms (exact differences, or plain values).
struct Row {
  double c[3][2];
  int n[3];
};

Row difference_row(const double* b, const double* a) {
  Row r;
  for (int k = 0; k < 3; ++k) {
    double hi, lo;
    two_diff(b[k], a[k], hi, lo);
    r.n[k] = 0;
    if (lo != 0) r.c[k][r.n[k]++] = lo;
    if (hi != 0) r.c[k][r.n[k]++] = hi;
  }
  return r;
}

Row value_row(const double* v) {
  Row r;
  for (int k = 0; k < 3; ++k) {
    r.n[k] = v[k] != 0 ? 1 : 0;
    r.c[k][0] = v[k];
  }
  return r;
}

// out = x * y for expansions of at most two terms (at most 8 terms).
int product2(int xn, const double* x, int yn, const double* y, double* out) {
  double a[4], b[4];
  const int an = yn > 0 ? scale_expansion(xn, x, y[0], a) : 0;
  const int bn = yn > 1 ? scale_expansion(xn, x, y[1], b) : 0;
  return sum_expansions(an, a, bn, b, out);
}

// Component k of r1 x r2, exactly (at most 16 terms).
int cross_component(const Row& r1, const Row& r2, int k, double* out) {
  const int i = (k + 1) % 3, j = (k + 2) % 3;  // out = r1_i r2_j - r1_j r2_i
  double p[8], q[8];
  const int pn = product2(r1.n[i], r1.c[i], r2.n[j], r2.c[j], p);
  const int qn = product2(r1.n[j], r1.c[j], r2.n[i], r2.c[i], q);
  negate(qn, q);
  return compress(sum_expansions(pn, p, qn, q, out), out);
}

// Sign of (r1 x r2) . r3, exactly.
int exact_triple_sign(const Row& r1, const Row& r2, const Row& r3) {
  double acc[192], tmp[192];
  int accn = 0;
  for (int k = 0; k < 3; ++k) {
    double cross[16];
    const int cn = cross_component(r1, r2, k, cross);
    for (int t = 0; t < r3.n[k]; ++t) {
      double term[32];
      const int termn = scale_expansion(cn, cross, r3.c[k][t], term);
      const int tn = sum_expansions(accn, acc, termn, term, tmp);
      for (int i = 0; i < tn; ++i) acc[i] = tmp[i];
      accn = tn;
    }
  }
  return sign_of(accn, acc);
}

// Stage 1 for (u x v) . w with u, v, w the rounded rows (see the top of the file). 2 when undecided.
constexpr double kTripleBound = (8.0 + 1e-9) * 0x1p-53;
constexpr double kTinyBound = 0x1p-1040;

// The share of the filter that depends on u and v only: the cross product as the filter rounds it,
// n_k = u_i v_j - u_j v_i, and the permanent's factors |u_i v_j| + |u_j v_i|.
struct TripleFilter {
  double n[3], weight[3];
};

inline TripleFilter triple_filter(const double u[3], const double v[3]) {
  const double m1 = u[1] * v[2], m2 = u[2] * v[1];
  const double m3 = u[2] * v[0], m4 = u[0] * v[2];
  const double m5 = u[0] * v[1], m6 = u[1] * v[0];
  return {{m1 - m2, m3 - m4, m5 - m6},
          {std::fabs(m1) + std::fabs(m2), std::fabs(m3) + std::fabs(m4), std::fabs(m5) + std::fabs(m6)}};
}

// Stage 1 for (u x v) . w, the cross product's share (n, weight) taken from triple_filter: the computed
// value and the bound on its error. These are the operations the bound counts, in its order.
inline FilteredValue filtered_value(const double n[3], const double weight[3], double w0, double w1,
                                    double w2) {
  const double det = n[0] * w0 + n[1] * w1 + n[2] * w2;
  const double permanent = weight[0] * std::fabs(w0) + weight[1] * std::fabs(w1) + weight[2] * std::fabs(w2);
  return {det, kTripleBound * permanent + kTinyBound};
}

// Its sign where the bound proves it: 1, -1, or 2 when undecided.
inline int filtered_sign(const double n[3], const double weight[3], double w0, double w1, double w2) {
  const FilteredValue v = filtered_value(n, weight, w0, w1, w2);
  return v.value > v.bound ? 1 : (-v.value > v.bound ? -1 : 2);
}

inline int filtered_triple_sign(const double u[3], const double v[3], const double w[3]) {
  const TripleFilter t = triple_filter(u, v);
  return filtered_sign(t.n, t.weight, w[0], w[1], w[2]);
}

}  // namespace

int orient3d_sign_exact(const double a[3], const double b[3], const double c[3], const double d[3]) {
  return exact_triple_sign(difference_row(b, a), difference_row(c, a), difference_row(d, a));
}

int cross_dot_sign_exact(const double a[3], const double b[3], const double c[3], const double v[3]) {
  return exact_triple_sign(difference_row(b, a), difference_row(c, a), value_row(v));
}

int orient3d_sign(const double a[3], const double b[3], const double c[3], const double d[3]) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
  const int s = filtered_triple_sign(u, v, w);
  return s != 2 ? s : orient3d_sign_exact(a, b, c, d);
}

PlaneFilter plane_filter(const double a[3], const double b[3], const double c[3]) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const TripleFilter t = triple_filter(u, v);
  PlaneFilter f;
  for (int k = 0; k < 3; ++k) f.a[k] = a[k], f.n[k] = t.n[k], f.weight[k] = t.weight[k];
  return f;
}

void filtered_orient3d_signs(const PlaneFilter& f, const double* x, const double* y, const double* z,
                             std::size_t count, int8_t* out) {
  for (std::size_t i = 0; i < count; ++i)
    out[i] = static_cast<int8_t>(filtered_sign(f.n, f.weight, x[i] - f.a[0], y[i] - f.a[1], z[i] - f.a[2]));
}

FilteredValue filtered_orient3d_value(const PlaneFilter& f, const double d[3]) {
  return filtered_value(f.n, f.weight, d[0] - f.a[0], d[1] - f.a[1], d[2] - f.a[2]);
}

int cross_dot_sign(const double a[3], const double b[3], const double c[3], const double v[3]) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const int s = filtered_triple_sign(u, w, v);  // v is exact: 7 roundings, inside the same bound
  return s != 2 ? s : cross_dot_sign_exact(a, b, c, v);
}

void cross_signs_exact(const double a[3], const double b[3], const double c[3], int out[3]) {
  const Row r1 = difference_row(b, a), r2 = difference_row(c, a);
  for (int k = 0; k < 3; ++k) {
    double cross[16];
    out[k] = sign_of(cross_component(r1, r2, k, cross), cross);
  }
}

namespace {

// Stage 1 for the components of N = (b - a) x (c - a): N_k = u_i v_j - u_j v_i with u = b - a and
// v = c - a is an orient2d of the points projected on axes i, j, whose rounded value is within
// (3 + 16 eps) eps (|u_i v_j| + |u_j v_i|) of the exact one (Shewchuk's ccwerrboundA, products as
// rounded); err[k] is 4 eps times that sum. In range, both products rounding to 0 means both are 0
// exactly (a difference rounds to 0 only when it is 0, and non-zero differences are at least 2^-352),
// so err[k] == 0 means N_k == 0 exactly.
struct FilteredCross {
  double n[3], err[3];
};
constexpr double kCrossBound = 4.0 * 0x1p-53;

FilteredCross filtered_cross(const double a[3], const double b[3], const double c[3]) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  FilteredCross f;
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double p = u[i] * v[j], q = u[j] * v[i];
    f.n[k] = p - q;
    f.err[k] = kCrossBound * (std::fabs(p) + std::fabs(q));
  }
  return f;
}

int sign(double x) {
  return x > 0 ? 1 : (x < 0 ? -1 : 0);
}

}  // namespace

void cross_signs(const double a[3], const double b[3], const double c[3], int out[3]) {
  const FilteredCross f = filtered_cross(a, b, c);
  bool certain = true;
  for (int k = 0; k < 3; ++k) {
    certain = certain && (f.err[k] == 0 || std::fabs(f.n[k]) > f.err[k]);
    out[k] = sign(f.n[k]);
  }
  if (!certain) cross_signs_exact(a, b, c, out);
}

// The filter: with e = 2 err (twice the bound, which covers the roundings below), |N_k| is in
// [|n~_k| - e, |n~_k| + e] as computed, and (2^45 + 1) |n_j| |N_i| >= 2^45 |n_i| |N_j| follows from
// |n_j| lo_i (1 + 2^-45) >= |n_i| hi_j (1 + 2^-48) in double (four roundings, under 2^-50 together).
// A stored normal is within about 2^-50 of the exact one (Kernel::plane_equation), so this decides
// all but the adversarial cases, which go to the exact test.
bool normal_fits_points(const double n[3], const double a[3], const double b[3], const double c[3]) {
  const FilteredCross f = filtered_cross(a, b, c);
  double lo[3], hi[3];
  int s[3];
  bool any = false;
  for (int k = 0; k < 3; ++k) {
    const double e = 2.0 * f.err[k], m = std::fabs(f.n[k]);
    if (f.err[k] != 0 && m <= e) return normal_fits_points_exact(n, a, b, c);
    s[k] = sign(f.n[k]);
    lo[k] = m - e, hi[k] = m + e;
    if (sign(n[k]) != s[k]) return false;
    any = any || s[k] != 0;
  }
  if (!any) return false;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (i == j || s[i] == 0 || s[j] == 0) continue;
      if (std::fabs(n[j]) * lo[i] * (1.0 + 0x1p-45) < std::fabs(n[i]) * hi[j] * (1.0 + 0x1p-48))
        return normal_fits_points_exact(n, a, b, c);
    }
  return true;
}

bool normal_fits_points_exact(const double n[3], const double a[3], const double b[3], const double c[3]) {
  const Row r1 = difference_row(b, a), r2 = difference_row(c, a);
  double N[3][16];
  int len[3], sign[3];
  bool any = false;
  for (int k = 0; k < 3; ++k) {
    len[k] = cross_component(r1, r2, k, N[k]);
    sign[k] = sign_of(len[k], N[k]);
    const int nsign = n[k] > 0 ? 1 : (n[k] < 0 ? -1 : 0);
    if (nsign != sign[k]) return false;
    any = any || sign[k] != 0;
  }
  if (!any) return false;
  // For each ordered pair: (2^45 + 1) |n_j| |N_i| - 2^45 |n_i| |N_j| >= 0, i.e. r_i <= (1 + 2^-45) r_j
  // with r_k = |n_k| / |N_k|. Scaling by a power of two is exact.
  constexpr double kScale = 0x1p45;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i == j || sign[i] == 0 || sign[j] == 0) continue;
      double A[32], A2[32], B2[32], sum[64], diff[96];
      const int an = scale_expansion(len[i], N[i], sign[i] * std::fabs(n[j]), A);    // |n_j| |N_i|
      const int bn = scale_expansion(len[j], N[j], -sign[j] * std::fabs(n[i]), B2);  // -|n_i| |N_j|
      for (int t = 0; t < an; ++t) A2[t] = A[t] * kScale;
      for (int t = 0; t < bn; ++t) B2[t] *= kScale;
      const int sn = sum_expansions(an, A2, an, A, sum);
      const int dn = sum_expansions(sn, sum, bn, B2, diff);
      if (sign_of(dn, diff) < 0) return false;
    }
  }
  return true;
}

}  // namespace lucent::detail
