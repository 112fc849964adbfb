#pragma once
// Cosines and sines of a run of angles, four at a time, through SLEEF's
// vectorised sincos (`Sleef_sincosd4_u10avx2`: both at once, within 1 ulp;
// ≤ 0.74 measured against long double, test_sincos). A scalar libm sin and
// cos cost about as much as the rest of a law-B particle's world-frame
// update; the 4-wide call costs a sixth of them per angle. Not glibc's
// libmvec (the same speed): its 3-ulp cosine made CVODE's energy error at
// rtol 1e-13 fifty times larger (test_cvode's law-B impact).
//
// Every angle goes through the same 4-wide call, a short last group padded,
// so an angle's cosine and sine do not depend on where a run starts or ends
// (the thread count's block boundaries): the same bits whatever the grouping.
#include <cstddef>

namespace sprat {

inline constexpr std::size_t sincos_width = 4;

// c[k] = cos(angle[k]), s[k] = sin(angle[k]) for k < n ≤ sincos_width.
void sincos_group(const double* angle, std::size_t n, double* c, double* s);

}  // namespace sprat
