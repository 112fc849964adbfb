#pragma once
// 2D vector vocabulary of sprat: Eigen's fixed-size vectors plus the few
// operations that 2D mechanics needs and Eigen does not name.
#include <Eigen/Core>
#include <cmath>

namespace sprat {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

// z-component of the 3D cross product of (a, 0) and (b, 0).
inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
// ω ẑ × r
inline Vec2 cross(double omega, const Vec2& r) { return {-omega * r.y(), omega * r.x()}; }
// a rotated by +90°.
inline Vec2 perp(const Vec2& a) { return {-a.y(), a.x()}; }
inline Vec2 rotate(const Vec2& a, double c, double s) { return {c * a.x() - s * a.y(), s * a.x() + c * a.y()}; }
// rotate() with the rounding GCC's SLP vectoriser gives it on FMA builds
// (one vfmaddsub: the products c·a_x and s·a_x fused), written out so that
// no choice of the compiler's changes it; plain rotate() without FMA.
inline Vec2 rotate_fused(const Vec2& a, double c, double s) {
#ifdef __FMA__
  return {std::fma(c, a.x(), -(s * a.y())), std::fma(s, a.x(), c * a.y())};
#else
  return rotate(a, c, s);
#endif
}

}  // namespace sprat
