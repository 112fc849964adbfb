// Separation certificates (geometry/separation.hpp, World::pair_forces):
// the bound against CGAL's exact distance, the rounded-up sum against exact
// rationals, and a law-A world that skips certified pairs against one that
// evaluates every pair, bit for bit.
#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
#include <CGAL/Polygon_2.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "geometry/polygon.hpp"
#include "geometry/separation.hpp"
#include "packing/sample.hpp"
#include "shapes.hpp"
#include "system/particles.hpp"
#include "world/world.hpp"

namespace {

using sprat::Vec2;
using Poly = std::vector<Vec2>;
using Exact = CGAL::Exact_predicates_exact_constructions_kernel;
using ExactPolygon = CGAL::Polygon_2<Exact>;

ExactPolygon exact(const Poly& p) {
  ExactPolygon e;
  for (const Vec2& v : p) e.push_back(Exact::Point_2(v.x(), v.y()));
  return e;
}

// The squared distance of two convex polygons, exactly: 0 if they meet,
// else the least vertex–edge squared distance.
Exact::FT exact_squared_distance(const Poly& P, const Poly& Q) {
  const ExactPolygon a = exact(P), b = exact(Q);
  if (CGAL::do_intersect(a, b)) return 0;
  Exact::FT best = -1;
  for (const auto& [from, to] : {std::pair(&a, &b), std::pair(&b, &a)})
    for (const auto& v : from->vertices())
      for (auto e = to->edges_begin(); e != to->edges_end(); ++e) {
        const Exact::FT d = CGAL::squared_distance(v, *e);
        if (best < 0 || d < best) best = d;
      }
  return best;
}

// A convex polygon: n ≥ 4 vertices at jittered angles on a circle of radius
// about r (interior angles ≥ 90°), CCW, about `centre`.
Poly random_convex(std::mt19937_64& rng, const Vec2& centre, double r) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int n = 4 + static_cast<int>(5 * unit(rng));
  const double phase = 2 * std::numbers::pi * unit(rng);
  Poly p;
  for (int k = 0; k < n; ++k) {
    const double t = phase + 2 * std::numbers::pi * (k + 0.3 * (unit(rng) - 0.5)) / n;
    p.push_back(centre + r * (1 + 0.1 * unit(rng)) * Vec2(std::cos(t), std::sin(t)));
  }
  return p;
}

}  // namespace

// Pairs from overlapping to a radius apart, near the origin and 10⁴ sizes
// from it: the bound never exceeds the exact distance, is positive for
// every pair apart by more than 10⁻⁹ of a size, and for polygons whose
// angles are ≥ 90° at least d sin 45° − rounding (the closest direction lies
// within 45° of an edge normal).
TEST(SeparationBound, BelowTheExactDistanceAndNotFarBelow) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int apart = 0, meeting = 0;
  for (const double far : {0.0, 1e4}) {
    for (int k = 0; k < 3000; ++k) {
      const Vec2 origin(far * (unit(rng) - 0.5), far);
      const Poly P = random_convex(rng, origin, 1.0);
      const double angle = 2 * std::numbers::pi * unit(rng);
      const double centres = 1.2 + 1.5 * unit(rng);  // from overlapping to ≈ 0.7 apart
      const Poly Q = random_convex(rng, origin + centres * Vec2(std::cos(angle), std::sin(angle)), 0.8);
      const double bound = sprat::separation_bound(P, Q);
      const Exact::FT d2 = exact_squared_distance(P, Q);
      ASSERT_GE(bound, 0.0);
      ASSERT_LE(Exact::FT(bound) * Exact::FT(bound), d2) << "pair " << k << ": bound " << bound;
      const double d = std::sqrt(CGAL::to_double(d2));
      if (d > 1e-9) {
        ++apart;
        EXPECT_GT(bound, 0.0) << "pair " << k << " is " << d << " apart";
        EXPECT_GE(bound, d * std::numbers::sqrt2 / 2 - 1e-9) << "pair " << k;
      } else {
        ++meeting;
      }
    }
  }
  EXPECT_GT(apart, 1500);
  EXPECT_GT(meeting, 1500);
}

// A vertex facing an edge: the bound is the gap, to the margin's 10⁻¹²; a
// touching pair and overlapping ones give 0.
TEST(SeparationBound, VertexFacingAnEdgeGivesTheGap) {
  const Poly square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (const double gap : {1e-6, 1e-3, 0.25}) {
    const Poly wedge = {{1 + gap, 0.5}, {2, 0}, {2, 1}};
    EXPECT_NEAR(sprat::separation_bound(square, wedge), gap, 3e-12) << gap;
    EXPECT_LE(sprat::separation_bound(square, wedge), gap);
    EXPECT_NEAR(sprat::separation_bound(wedge, square), gap, 3e-12) << gap;
  }
  const Poly touching = {{1, 0.5}, {2, 0}, {2, 1}}, overlapping = {{0.9, 0.5}, {2, 0}, {2, 1}};
  EXPECT_EQ(sprat::separation_bound(square, touching), 0.0);
  EXPECT_EQ(sprat::separation_bound(square, overlapping), 0.0);
}

// Degenerate neighbours, where rounding decides: unit squares side by side,
// corner to corner and one above the other, at gaps from 0 (shared edge or
// corner) through a few ulps to 10⁻⁶, near the origin and 10⁴ from it,
// turned by small angles about the pair's middle (so the gaps are not
// representable). The bound is never above the exact distance, and 0 for
// every pair that touches.
TEST(SeparationBound, TouchingAndNearlyTouchingSquares) {
  int checked = 0;
  for (const double far : {0.0, 1e4})
    for (const double gap : {0.0, 1e-15, 1e-12, 1e-9, 1e-6})
      for (const Vec2& step : {Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)})
        for (const double turn : {0.0, 1e-9, 0.3}) {
          const Vec2 o(far, far);
          const Poly a = {o, o + Vec2(1, 0), o + Vec2(1, 1), o + Vec2(0, 1)};
          Poly b = a;
          for (Vec2& v : b) v += step + gap * step.normalized();
          const Vec2 middle = o + 0.5 * (step + Vec2(1, 1));
          const double c = std::cos(turn), s = std::sin(turn);
          Poly P = a, Q = b;
          for (Vec2& v : P) v = middle + sprat::rotate(v - middle, c, s);
          for (Vec2& v : Q) v = middle + sprat::rotate(v - middle, c, s);
          const double bound = sprat::separation_bound(P, Q);
          const Exact::FT d2 = exact_squared_distance(P, Q);
          ASSERT_LE(Exact::FT(bound) * Exact::FT(bound), d2) << "far " << far << " gap " << gap << " turn " << turn;
          if (d2 == 0) {
            EXPECT_EQ(bound, 0.0);
          }
          ++checked;
        }
  EXPECT_EQ(checked, 90);
}

TEST(SeparationBound, AddRoundedUpIsNeverBelowTheExactSum) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 20000; ++k) {
    const double a = std::ldexp(unit(rng), static_cast<int>(40 * unit(rng)) - 20);
    const double b = std::ldexp(unit(rng), static_cast<int>(80 * unit(rng)) - 60);
    const double s = sprat::add_rounded_up(a, b);
    ASSERT_GE(CGAL::Exact_rational(s), CGAL::Exact_rational(a) + CGAL::Exact_rational(b)) << a << " + " << b;
    ASSERT_LE(s, std::nextafter(std::nextafter(a + b, 1e300), 1e300)) << "more than an ulp above";
  }
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(sprat::add_rounded_up(inf, 1.0), inf);
  EXPECT_EQ(sprat::add_rounded_up(1.0, inf), inf);
  EXPECT_EQ(sprat::add_rounded_up(std::numeric_limits<double>::max(), std::numeric_limits<double>::max()), inf);
}

// Particles::travel: finite from the first update on (the cache starts at
// zero, not at whatever memory held), and each update adds at least the
// largest distance a vertex moved and at most twice it (the largest |Δx|
// plus the largest |Δy|).
TEST(SeparationBound, TravelBoundsEveryVertexDisplacement) {
  sprat::Particles p;
  const std::vector<Vec2> a = {{0, 0}, {1, 0}, {1.2, 0.8}, {0.1, 1}}, b = {{2, 0}, {3, 0}, {2.5, 1}};
  p.add(sprat::ConvexPolygon::from_world(a), 1.0);
  p.add(sprat::ConvexPolygon::from_world(b), 1.0);
  p.update_world_vertices();
  for (std::size_t i = 0; i < p.size(); ++i) ASSERT_TRUE(std::isfinite(p.travel()[i])) << i;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const std::vector<Vec2> before(p.world_vertices(0).begin(), p.world_vertices(0).end());
    const double travel = p.travel()[0];
    p.position[0] += std::ldexp(1.0, -static_cast<int>(30 * (unit(rng) + 1))) * Vec2(unit(rng), unit(rng));
    p.angle[0] += 1e-3 * unit(rng);
    p.update_world_vertices();
    double moved = 0;
    for (std::size_t v = 0; v < before.size(); ++v) moved = std::max(moved, (p.world_vertices(0)[v] - before[v]).norm());
    const double added = p.travel()[0] - travel;
    EXPECT_GE(added, moved * (1 - 1e-15)) << k;  // the subtraction above rounds too
    EXPECT_LE(added, 2 * moved * (1 + 1e-9) + 4 * std::numeric_limits<double>::epsilon() * travel) << k;
  }
}

namespace {

// A 20 × 20 law-A sample packed closer than touching (spacing 0.99) inside
// walls set inside it: it pushes itself apart, pairs open and close, the
// lists are rebuilt many times.
struct RunResult {
  std::vector<double> bits;
  std::uint64_t builds = 0;
  std::size_t certificates = 0;  // pairs holding one at the end
};
RunResult run(const std::string& tangential, bool separations, int steps, const std::string& scheme = "gear5") {
  sprat::Scene s;
  s.integrator.scheme = scheme;
  sprat::SampleSettings sample;
  sample.cells_x = sample.cells_y = 20;
  sample.spacing = 0.99;
  s.sample = sample;
  s.contact.law = "overlap_area";
  s.contact.tangential = tangential;
  s.integrator.dt = 1e-6;
  s.walls.position = sprat::enclosing_walls(sprat::scene_particles(s), -0.1);
  sprat::World w = sprat::World::from_scene(s);
  w.set_separations(separations);
  for (int k = 0; k < steps; ++k) w.step();
  RunResult r;
  r.bits = sprat::test::state_bits(w);
  for (const sprat::PairContact& c : w.contacts().pairs()) r.bits.insert(r.bits.end(), {c.state.fn, c.state.ft});
  r.builds = w.neighbour_builds();
  const auto clearance = w.contacts().clearance();
  r.certificates = static_cast<std::size_t>(std::count_if(clearance.begin(), clearance.end(), [](double c) { return c > 0; }));
  return r;
}

class WorldSeparations : public ::testing::TestWithParam<std::string> {};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Tangential, WorldSeparations, ::testing::Values("cundall_strack", "anchored", "none"));

TEST_P(WorldSeparations, SameBitsAsEvaluatingEveryPair) {
  const RunResult certified = run(GetParam(), true, 3000), evaluated = run(GetParam(), false, 3000);
  EXPECT_GT(certified.builds, 5u) << "the lists should have been rebuilt along the run";
  EXPECT_GT(certified.certificates, 50u) << "a test of nothing: no pair was certified apart";
  EXPECT_EQ(evaluated.certificates, 0u);
  ASSERT_EQ(certified.bits.size(), evaluated.bits.size());
  EXPECT_EQ(sprat::test::differing(certified.bits, evaluated.bits), 0u);
}

// CVODE's right-hand side skips the certified pairs too (World::pair_rates),
// and certifies the pairs its trial states find apart.
TEST(WorldSeparations, SameBitsWithCvode) {
  const RunResult certified = run("cundall_strack", true, 40, "cvode_bdf");
  const RunResult evaluated = run("cundall_strack", false, 40, "cvode_bdf");
  EXPECT_GT(certified.certificates, 50u) << "a test of nothing: no pair was certified apart";
  ASSERT_EQ(certified.bits.size(), evaluated.bits.size());
  EXPECT_EQ(sprat::test::differing(certified.bits, evaluated.bits), 0u);
}
