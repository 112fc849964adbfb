#pragma once
// A certified lower bound on the distance between two convex polygons, and
// the bound on how far a polygon's cached vertices have moved that makes it
// last: together they let a force loop skip a pair that cannot touch yet
// (World::pair_forces, law A), with the same results as evaluating it.
//
// Why a hand-written bound: the skip must be exact (an overlap the bound
// misses would change the forces), so it has to be rigorous under rounding,
// and it must cost less than the intersection it saves. CGAL's exact
// distance is the test oracle but costs microseconds a pair; FCL's GJK
// distance is a floating-point estimate with no bound on its error.
#include <bit>
#include <cstdint>
#include <limits>
#include <span>

#include "geometry/vec.hpp"

namespace sprat {

// A lower bound on the Euclidean distance between the convex polygons P and
// Q (counter-clockwise, as given: no hull is taken), 0 when they may touch.
// Sketch: for each edge of either polygon that faces the other (its outward
// normal n, |n| ≈ 1, points from the polygon's vertex mean towards the
// other's), the least n·(v − a) over the other's vertices v, a the edge's
// tail; the largest of these, less its rounding, bounds the distance (a
// separating line's gap; the polygon itself lies behind its own edge, to
// within rounding, because it is convex). Every edge is a valid choice, so
// leaving the edges that face away out only saves time. Margin: the
// arithmetic's error is a few ulps of the pair's extent E (differences are
// taken before the products), bounded here by 1e-12 E.
double separation_bound(std::span<const Vec2> P, std::span<const Vec2> Q);

// a + b rounded upwards (a, b ≥ 0): an upper bound however the sum rounds,
// for accumulating distances that a bound must not lose; +∞ stays +∞.
// (Inline: it is in the world-vertex update of every particle and step.)
inline double add_rounded_up(double a, double b) {
  const double s = a + b;  // within half an ulp of the exact sum
  if (!(s < std::numeric_limits<double>::infinity())) return s;
  return std::bit_cast<double>(std::bit_cast<std::uint64_t>(s) + 1);
}

}  // namespace sprat
