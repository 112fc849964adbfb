#include "geometry/separation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sprat {

namespace {

Vec2 mean_of(std::span<const Vec2> V) {
  Vec2 c = Vec2::Zero();
  for (const Vec2& v : V) c += v;
  return c / static_cast<double>(V.size());
}

// The largest gap beyond an edge of A facing `towards`, over B's vertices.
double gap_beyond_edges(std::span<const Vec2> A, std::span<const Vec2> B, const Vec2& towards) {
  double best = 0;
  const std::size_t n = A.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& a = A[k == 0 ? n - 1 : k - 1];
    const Vec2 d = A[k] - a;
    const Vec2 outward(d.y(), -d.x());  // counter-clockwise: the polygon is on the left
    if (!(outward.dot(towards) > 0)) continue;
    const double length = d.norm();
    double low = std::numeric_limits<double>::infinity();
    for (const Vec2& v : B) low = std::min(low, outward.dot(Vec2(v - a)));
    best = std::max(best, low / length);
  }
  return best;
}

}  // namespace

double separation_bound(std::span<const Vec2> P, std::span<const Vec2> Q) {
  if (P.size() < 3 || Q.size() < 3) return 0;
  const Vec2 towards = mean_of(Q) - mean_of(P);
  const double gap = std::max(gap_beyond_edges(P, Q, towards), gap_beyond_edges(Q, P, Vec2(-towards)));
  if (!(gap > 0)) return 0;
  Vec2 lo = P[0], hi = P[0];
  for (const auto V : {P, Q})
    for (const Vec2& v : V) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const double extent = (hi - lo).cwiseAbs().maxCoeff();
  return std::max(0.0, gap * (1 - 1e-12) - 1e-12 * extent);
}

}  // namespace sprat
