// The broad phase (neighbours/verlet_list.hpp, neighbours/aabb_tree.hpp):
// every backend — cell list, FCL's AABB tree, every pair — and the automatic
// choice give the pairs of the definition, |x_i − x_j| < R_i + R_j + skin,
// found here by the test's own loop over all pairs, in (i, j) order: so the
// backend never changes a result.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "geometry/polygon.hpp"
#include "neighbours/verlet_list.hpp"
#include "packing/sample.hpp"
#include "shapes.hpp"
#include "system/particles.hpp"
#include "world/world.hpp"

namespace {

using sprat::BroadPhase;
using sprat::ParticlePair;
using sprat::Vec2;

// A triangle of circumradius r about `centre`: its bounding radius is r.
void add_triangle(sprat::Particles& p, const Vec2& centre, double r) {
  std::vector<Vec2> v;
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * std::numbers::pi * k / 3;
    v.emplace_back(centre + r * Vec2(std::cos(a), std::sin(a)));
  }
  (void)p.add(sprat::ConvexPolygon::from_world(v), 1000.0);
}

// n grains of two sizes a factor q apart (a fraction `large` of them large),
// at uniform random positions in a square whose area their bounding circles
// would cover to `fraction` (overlaps allowed: the broad phase does not care).
sprat::Particles scatter(int n, double q, double large, double fraction, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> radius;
  double area = 0;
  for (int k = 0; k < n; ++k) {
    radius.push_back(u(rng) < large ? 0.5 : 0.5 / q);
    area += std::numbers::pi * radius.back() * radius.back();
  }
  const double side = std::sqrt(area / fraction);
  sprat::Particles p;
  for (const double r : radius) add_triangle(p, Vec2(side * u(rng), side * u(rng)), r);
  return p;
}

std::vector<ParticlePair> by_definition(const sprat::Particles& p, double skin) {
  std::vector<ParticlePair> pairs;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      const double reach = p.bounding_radius(i) + p.bounding_radius(j) + skin;
      if ((p.position[i] - p.position[j]).squaredNorm() < reach * reach) pairs.push_back({i, j});
    }
  return pairs;
}

struct Built {
  std::vector<ParticlePair> pairs;
  BroadPhase used;
  double skin;
};

Built build(const sprat::Particles& p, BroadPhase backend, double skin_factor = 0.25) {
  sprat::VerletSettings s;
  s.skin_factor = skin_factor;
  s.broad_phase = backend;
  sprat::VerletList list(s);
  Built b;
  list.build(p, b.pairs);
  b.used = list.last_backend();
  b.skin = list.skin();
  return b;
}

constexpr BroadPhase kAll[] = {BroadPhase::automatic, BroadPhase::cell_list, BroadPhase::aabb_tree,
                               BroadPhase::all_pairs};

void expect_every_backend_exact(const sprat::Particles& p, double skin_factor, const std::string& what) {
  for (BroadPhase backend : kAll) {
    const Built b = build(p, backend, skin_factor);
    const std::vector<ParticlePair> want = by_definition(p, b.skin);
    EXPECT_EQ(b.pairs, want) << what << ", backend " << static_cast<int>(backend) << " (used "
                             << static_cast<int>(b.used) << "): " << b.pairs.size() << " pairs, " << want.size()
                             << " by the definition";
  }
}

}  // namespace

TEST(BroadPhase, EveryBackendFindsThePairsOfTheDefinition) {
  int samples = 0;
  for (unsigned seed = 1; seed <= 4; ++seed)
    for (const double q : {1.0, 3.0, 10.0, 30.0})
      for (const int n : {2, 7, 40, 41, 300, 1200}) {
        // Half the area large grains, half small (q = 1: one size), at a
        // dense packing's crowding.
        const sprat::Particles p = scatter(n, q, 1 / (1 + q * q), 0.8, seed);
        for (const double skin : {0.015, 0.25}) {
          expect_every_backend_exact(p, skin, "seed " + std::to_string(seed) + ", q " + std::to_string(q) + ", n " +
                                                   std::to_string(n) + ", skin " + std::to_string(skin));
          ++samples;
        }
      }
  EXPECT_EQ(samples, 4 * 4 * 6 * 2);
}

// Pairs at exactly the reach and one ulp inside it: the tree's rounded boxes
// must not lose the one inside.
TEST(BroadPhase, PairsAtTheReachAreDecidedByTheExactTest) {
  sprat::Particles p;
  add_triangle(p, Vec2(0, 0), 0.5);
  add_triangle(p, Vec2(3, 0), 0.5);
  add_triangle(p, Vec2(0, 7), 0.5);
  const double skin = build(p, BroadPhase::cell_list).skin;
  const double reach = p.bounding_radius(0) + p.bounding_radius(1) + skin;
  p.position[1] = Vec2(reach, 0);                                         // at the reach: not a pair
  p.position[2] = Vec2(0, std::nextafter(reach, 0.0));                    // an ulp inside: a pair
  const std::vector<ParticlePair> want{{0, 2}};
  ASSERT_EQ(by_definition(p, skin), want);
  for (BroadPhase backend : kAll) EXPECT_EQ(build(p, backend).pairs, want) << static_cast<int>(backend);
}

TEST(BroadPhase, AutomaticTakesEveryPairForTinyScenesTheCellListForPackingsTheTreeForMixtures) {
  EXPECT_EQ(build(scatter(40, 1, 0.5, 0.8, 1), BroadPhase::automatic).used, BroadPhase::all_pairs);
  // A packing of like grains: a few tests a particle.
  sprat::Particles packing;
  for (int k = 0; k < 1600; ++k) add_triangle(packing, Vec2(k % 40, k / 40), 0.5);
  EXPECT_EQ(build(packing, BroadPhase::automatic, 0.015).used, BroadPhase::cell_list);
  // Large grains a factor 30 above the small ones, half the area each: a
  // cell sized for a large grain holds hundreds of small ones.
  EXPECT_EQ(build(scatter(1600, 30, 1 / 901.0, 0.8, 3), BroadPhase::automatic, 0.015).used,
            BroadPhase::aabb_tree);
  // A forced backend is used as it is.
  for (BroadPhase backend : {BroadPhase::cell_list, BroadPhase::aabb_tree, BroadPhase::all_pairs})
    EXPECT_EQ(build(packing, backend).used, backend);
}

// Rebuilt as the particles move (the tree refitted, not made anew), with a
// grain grown between builds: still the definition's pairs.
TEST(BroadPhase, TheTreeFollowsMovingParticles) {
  sprat::Particles p = scatter(500, 10, 0.05, 0.8, 5);
  sprat::VerletSettings s;
  s.broad_phase = BroadPhase::aabb_tree;
  sprat::VerletList list(s);
  std::mt19937_64 rng(6);
  std::normal_distribution<double> step(0, 0.3);
  std::vector<ParticlePair> pairs;
  for (int round = 0; round < 6; ++round) {
    list.build(p, pairs);
    EXPECT_EQ(pairs, by_definition(p, list.skin())) << "round " << round;
    for (Vec2& x : p.position) x += Vec2(step(rng), step(rng));
  }
  // A copy of the list starts without a tree and builds its own.
  sprat::VerletList copy = list;
  std::vector<ParticlePair> again;
  copy.build(p, again);
  list.build(p, pairs);
  EXPECT_EQ(again, pairs);
  EXPECT_EQ(again, by_definition(p, list.skin()));
}

// A blown-up run: NaN and infinite positions keep the cell list (FCL's tree
// is not made for NaN boxes), and no pair holds the non-finite particle.
TEST(BroadPhase, NonFinitePositionsKeepTheCellList) {
  sprat::Particles p = scatter(2000, 30, 1 / 901.0, 0.8, 7);  // a mixture: the tree when finite
  ASSERT_EQ(build(p, BroadPhase::automatic, 0.015).used, BroadPhase::aabb_tree);
  p.position[5] = Vec2(std::numeric_limits<double>::quiet_NaN(), 0);
  Built b = build(p, BroadPhase::automatic, 0.015);
  EXPECT_EQ(b.used, BroadPhase::cell_list);
  EXPECT_EQ(b.pairs, by_definition(p, b.skin));
  p.position[5] = Vec2(std::numeric_limits<double>::infinity(), 0);
  b = build(p, BroadPhase::automatic, 0.015);
  EXPECT_EQ(b.used, BroadPhase::cell_list);
  EXPECT_EQ(b.pairs, by_definition(p, b.skin));
}

namespace {

// A law-A world of a mixture: five hexagons of radius 0.5 m among ≈ 900 of
// radius 0.05 m on a lattice around them, all moving at 2 m/s in random
// directions inside held walls, so pairs open and close and the lists are
// rebuilt.
std::vector<double> stirred_mixture(BroadPhase backend, BroadPhase& used, std::uint64_t& builds) {
  sprat::Scene s;
  s.contact.law = "overlap_area";
  s.integrator.scheme = "verlet";
  s.integrator.dt_factor = 0.05;
  s.gravity.enabled = false;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> turn(0, 2 * std::numbers::pi);
  auto hexagon = [&](const Vec2& c, double r) {
    sprat::ParticleSpec spec;
    const double phase = turn(rng), heading = turn(rng);
    for (int k = 0; k < 6; ++k)
      spec.vertices.push_back(c + r * Vec2(std::cos(phase + k * std::numbers::pi / 3),
                                           std::sin(phase + k * std::numbers::pi / 3)));
    spec.velocity = 2.0 * Vec2(std::cos(heading), std::sin(heading));
    s.particles.push_back(spec);
  };
  const std::vector<Vec2> large{{1, 1}, {3, 1}, {2, 2}, {1, 3}, {3, 3}};
  for (const Vec2& c : large) hexagon(c, 0.5);
  for (double x = 0.06; x < 4; x += 0.11)
    for (double y = 0.06; y < 4; y += 0.11) {
      bool free = true;
      for (const Vec2& c : large) free = free && (Vec2(x, y) - c).norm() > 0.56;
      if (free) hexagon(Vec2(x, y), 0.05);
    }
  s.walls.position = sprat::enclosing_walls(sprat::scene_particles(s), 0.0);
  sprat::World w = sprat::World::from_scene(s);
  w.walls().hold_all(true);
  w.set_broad_phase(backend);
  w.initialise();
  for (int k = 0; k < 1000; ++k) w.step();
  used = w.broad_phase_used();
  builds = w.neighbour_builds();
  std::vector<double> bits = sprat::test::state_bits(w);
  for (const sprat::PairContact& c : w.contacts().pairs()) bits.insert(bits.end(), {c.state.fn, c.state.ft});
  return bits;
}

}  // namespace

// The world through each backend: the same bits (the pair lists are the
// same, so nothing downstream can tell), and automatic takes the tree here.
TEST(BroadPhase, AWorldStepsTheSameWhateverTheBackend) {
  BroadPhase used{};
  std::uint64_t builds = 0;
  const std::vector<double> automatic = stirred_mixture(BroadPhase::automatic, used, builds);
  EXPECT_EQ(used, BroadPhase::aabb_tree);
  EXPECT_GT(builds, 3u) << "the lists should have been rebuilt along the run";
  for (BroadPhase backend : {BroadPhase::cell_list, BroadPhase::aabb_tree, BroadPhase::all_pairs}) {
    const std::vector<double> other = stirred_mixture(backend, used, builds);
    EXPECT_EQ(used, backend);
    ASSERT_EQ(other.size(), automatic.size()) << static_cast<int>(backend);
    EXPECT_EQ(sprat::test::differing(other, automatic), 0u) << static_cast<int>(backend);
  }
}
