// The splitter's floating-point side tests (float_scoring.hpp has what they promise).
#include "float_scoring.hpp"

#include <cmath>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define LUCENT_SCORING_X86 1
#endif

#if defined(__FAST_MATH__)
#error "float_scoring.cpp needs IEEE arithmetic: do not build it with -ffast-math"
#endif

namespace lucent::detail {

// The bound. Let u = 2^-53, N the exact (b - a) x (c - a), X the exact vertex, p its position
// (|p - X|_inf <= e), d the rounded p - a and n the rounded cross product of the rounded differences
// b - a and c - a. The exact value is V = N . (X - a); the computed one is v = fl((n0 d0 + n1 d1) + n2 d2).
//  - |n_k - N_k| <= (3 + 16u) u w_k with w_k = |u_i v_j| + |u_j v_i| as rounded (Shewchuk's
//    ccwerrboundA for the 2x2 determinant), and |n_k| <= (1 + 2u) w_k, so with w the rounded sum of
//    the w_k, |n|_1 <= (1 + 4u) w and |N|_1 <= (1 + 8u) w.
//  - |N . (X - p)| <= |N|_1 e.
//  - |d_k - (p_k - a_k)| <= u |d_k| / (1 - u): adds at most 1.01 u |N|_1 |d|_inf.
//  - |(N - n) . d| <= 3.01 u w |d|_inf.
//  - the rounded sum of three products: at most 3.01 u |n|_1 |d|_inf.
// So |v - V| <= (1 + 8u) w e + 7.1 u w |d|_inf. tol takes 1 + 2^-40 and 8u (2^-50) of w: its own
// rounding (two products and a sum) is below 3u relative, which the margins cover; kUnderflow covers
// products that underflow (coordinates in robust_orient3d.hpp's range keep them far above it).
ScoringPlane scoring_plane(const double a[3], const double b[3], const double c[3]) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  ScoringPlane p;
  double w = 0.0;
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    p.a[k] = a[k];
    p.n[k] = u[i] * v[j] - u[j] * v[i];
    w += std::fabs(u[i] * v[j]) + std::fabs(u[j] * v[i]);
  }
  p.at_error = w * (1.0 + 0x1p-40);
  p.at_reach = w * 0x1p-50;
  return p;
}

namespace {

void groups_scalar(const ScoringPlane& p, const double* x, const double* y, const double* z, const double* e,
                   std::size_t groups, uint8_t* codes) {
  for (std::size_t g = 0; g < groups; ++g) {
    unsigned code = 0;
    for (std::size_t l = 0; l < 4; ++l) {
      const std::size_t i = 4 * g + l;
      const uint8_t c = scoring_code(p, x[i], y[i], z[i], e[i]);
      code |= unsigned(c == kScoredFront) << l | unsigned(c == kScoredBehind) << (4 + l);
    }
    codes[g] = uint8_t(code);
  }
}

#if defined(LUCENT_SCORING_X86)
// groups_scalar a group at a time: the operations of scoring_code, in the same order.
__attribute__((target("avx2"))) void groups_avx2(const ScoringPlane& p, const double* x, const double* y,
                                                 const double* z, const double* e, std::size_t groups,
                                                 uint8_t* codes) {
  const __m256d ax = _mm256_set1_pd(p.a[0]), ay = _mm256_set1_pd(p.a[1]), az = _mm256_set1_pd(p.a[2]);
  const __m256d nx = _mm256_set1_pd(p.n[0]), ny = _mm256_set1_pd(p.n[1]), nz = _mm256_set1_pd(p.n[2]);
  const __m256d at_error = _mm256_set1_pd(p.at_error), at_reach = _mm256_set1_pd(p.at_reach);
  const __m256d sign = _mm256_set1_pd(-0.0), floor = _mm256_set1_pd(kUnderflow);
  for (std::size_t g = 0; g < groups; ++g) {
    const std::size_t i = 4 * g;
    const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(x + i), ax),
                  dy = _mm256_sub_pd(_mm256_loadu_pd(y + i), ay),
                  dz = _mm256_sub_pd(_mm256_loadu_pd(z + i), az);
    const __m256d value =
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(nx, dx), _mm256_mul_pd(ny, dy)), _mm256_mul_pd(nz, dz));
    const __m256d reach = _mm256_max_pd(_mm256_max_pd(_mm256_andnot_pd(sign, dx), _mm256_andnot_pd(sign, dy)),
                                        _mm256_andnot_pd(sign, dz));
    const __m256d tol = _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(at_error, _mm256_loadu_pd(e + i)), _mm256_mul_pd(at_reach, reach)),
        floor);
    const unsigned front = unsigned(_mm256_movemask_pd(_mm256_cmp_pd(value, tol, _CMP_GT_OQ)));
    const unsigned behind =
        unsigned(_mm256_movemask_pd(_mm256_cmp_pd(value, _mm256_xor_pd(tol, sign), _CMP_LT_OQ)));
    codes[g] = uint8_t(front | behind << 4);
  }
}
#endif

}  // namespace

void scoring_groups(const ScoringPlane& plane, const double* x, const double* y, const double* z,
                    const double* e, std::size_t groups, uint8_t* codes, OrderKernel kernel) {
#if defined(LUCENT_SCORING_X86)
  if (kernel == OrderKernel::Avx2) return groups_avx2(plane, x, y, z, e, groups, codes);
#endif
  (void)kernel;
  groups_scalar(plane, x, y, z, e, groups, codes);
}

}  // namespace lucent::detail
