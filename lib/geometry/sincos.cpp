#include "geometry/sincos.hpp"

#include <cmath>

// The 4-wide call needs AVX2 (SPRAT_MARCH x86-64-v3, the default where the
// building machine runs it); a baseline build takes libm's scalar functions,
// equally independent of the grouping.
#ifdef __AVX2__
#include <immintrin.h>
#include <sleef.h>
#endif

namespace sprat {

void sincos_group(const double* angle, std::size_t n, double* c, double* s) {
#ifndef __AVX2__
  for (std::size_t k = 0; k < n; ++k) c[k] = std::cos(angle[k]), s[k] = std::sin(angle[k]);
#else
  alignas(32) double a[sincos_width] = {0, 0, 0, 0}, cv[sincos_width], sv[sincos_width];
  for (std::size_t k = 0; k < n; ++k) a[k] = angle[k];
  const Sleef___m256d_2 sc = Sleef_sincosd4_u10avx2(_mm256_load_pd(a));
  _mm256_store_pd(sv, sc.x);
  _mm256_store_pd(cv, sc.y);
  for (std::size_t k = 0; k < n; ++k) c[k] = cv[k], s[k] = sv[k];
#endif
}

}  // namespace sprat
