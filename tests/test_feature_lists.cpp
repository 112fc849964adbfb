// Feature-level neighbour lists (neighbours/feature_lists.hpp) give law B
// the points of its full vertex–edge scan, in the same order, to the bit:
// (1) for one pair, lists built with a margin m stay exact after any motion
//     of each body by at most m/2 (translation + core reach × rotation), and
//     lose points when the bodies move further (the check can fail);
// (2) a world run with lists and the skin that follows the motion gives the
//     bits of the run that scans every pair with the fixed skin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "contact_models/spheropolygon/spheropolygon.hpp"
#include "neighbours/feature_lists.hpp"
#include "packing/sample.hpp"
#include "shapes.hpp"
#include "system/particles.hpp"
#include "world/world.hpp"

using namespace sprat;

namespace {

Body body_of(const Particles& p, std::size_t i) {
  return {p.world_vertices(i), p.position[i], p.orientation(i), p.velocity[i], p.angular_velocity[i], p.mass(i),
          p.equal_area_radius(i), p.sweep_radius(i), p.world_edges(i), p.core_reach(i)};
}

// A random convex core: 3–8 vertices on a circle of radius ~1, sweep 0.05–0.3.
Spheropolygon random_shape(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> count(3, 8);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int n = count(rng);
  std::vector<double> angle;
  while (static_cast<int>(angle.size()) < n) {
    const double a = 2 * std::numbers::pi * unit(rng);
    if (std::none_of(angle.begin(), angle.end(), [&](double b) { return std::abs(std::remainder(a - b, 2 * std::numbers::pi)) < 0.3; }))
      angle.push_back(a);
  }
  std::sort(angle.begin(), angle.end());
  const double r = 0.8 + 0.4 * unit(rng);
  std::vector<Vec2> v;
  v.reserve(angle.size());
  for (double a : angle) v.emplace_back(r * std::cos(a), r * std::sin(a));
  return Spheropolygon::from_world(v, 0.05 + 0.25 * unit(rng));
}

// Moves particle i by at most `budget` (|Δx| + core reach × |Δθ|), split at
// random between translation and rotation.
void move(Particles& p, std::size_t i, double budget, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double share = unit(rng), used = budget * (0.999 * unit(rng) + 0.001);
  const double phi = 2 * std::numbers::pi * unit(rng);
  p.position[i] += share * used * Vec2(std::cos(phi), std::sin(phi));
  p.angle[i] += (unit(rng) < 0.5 ? -1 : 1) * (1 - share) * used / p.core_reach(i);
}

struct Outcome {
  int compared = 0, lost = 0;  // configurations compared; those where the listed points differ
  std::size_t items = 0, all = 0;  // listed vertex–edge pairs; all vertex–edge pairs of those bodies
};

// `trials` random pairs near contact: lists built with margin m, the bodies
// then moved by up to `moved` each, points compared with the full scan.
Outcome compare(double m, double moved, int trials) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const SpheropolygonNormal law(SpheropolygonSettings{});
  Outcome out;
  for (int t = 0; t < trials; ++t) {
    Particles p;
    p.add(random_shape(rng), 1.0);
    p.add(random_shape(rng), 1.0);
    // j placed on a random bearing, its bounding circle overlapping i's by up to 0.6.
    const double phi = 2 * std::numbers::pi * unit(rng);
    const double gap = p.bounding_radius(0) + p.bounding_radius(1) - 0.6 * unit(rng);
    p.position[1] = gap * Vec2(std::cos(phi), std::sin(phi));
    p.angle[0] = 2 * std::numbers::pi * unit(rng);
    p.angle[1] = 2 * std::numbers::pi * unit(rng);
    p.update_world_vertices();
    std::vector<FeatureLists::Item> near;
    law.near_features(body_of(p, 0), body_of(p, 1), m, [&](FeatureLists::Item f) { near.push_back(f); });
    const std::size_t ni = p.world_vertices(0).size(), nj = p.world_vertices(1).size();
    out.items += near.size();
    out.all += 2 * ni * nj;
    for (int k = 0; k < 8; ++k) {
      Particles q = p;
      move(q, 0, moved, rng);
      move(q, 1, moved, rng);
      q.update_world_vertices();
      std::vector<ContactPoint> full, listed;
      law.points(body_of(q, 0), body_of(q, 1), [&](const ContactPoint& g) { full.push_back(g); });
      law.points(body_of(q, 0), body_of(q, 1), std::span<const FeatureLists::Item>(near),
                 [&](const ContactPoint& g) { listed.push_back(g); });
      bool same = full.size() == listed.size();
      for (std::size_t s = 0; same && s < full.size(); ++s)
        same = full[s].feature == listed[s].feature && full[s].point == listed[s].point &&
               full[s].normal == listed[s].normal && full[s].fn == listed[s].fn && full[s].energy == listed[s].energy;
      ++out.compared;
      out.lost += !same;
    }
  }
  return out;
}

}  // namespace

TEST(FeatureLists, ExactForMotionsWithinHalfTheMargin) {
  const double m = 0.1;
  const Outcome o = compare(m, 0.5 * m, 3000);
  EXPECT_EQ(o.lost, 0) << "of " << o.compared << " configurations";
  // The point of the lists: far fewer pairs than the scan's n_i n_j + n_j n_i.
  EXPECT_LT(static_cast<double>(o.items), 0.2 * static_cast<double>(o.all)) << o.items << " of " << o.all;
}

TEST(FeatureLists, MissPointsWhenBodiesMoveFurther) {
  const double m = 0.1;
  const Outcome o = compare(m, 4 * m, 3000);
  EXPECT_GT(o.lost, o.compared / 20) << "moving 4 × the allowed distance should lose points";
}

namespace {

// A 20 × 20 law-B sample packed closer than touching (spacing 0.99) inside
// walls set inside it: it pushes itself apart, grains slide and turn, so the
// lists are rebuilt many times and law B's springs continue across edges.
struct RunResult {
  std::vector<double> bits;
  std::uint64_t builds = 0;
};
RunResult run(const std::string& tangential, bool lists, int steps) {
  Scene s;
  SampleSettings sample;
  sample.cells_x = sample.cells_y = 20;
  sample.spacing = 0.99;
  sample.radius = 0.05 * sample.cell_size;
  s.sample = sample;
  s.contact.law = "spheropolygon";
  s.contact.tangential = tangential;
  s.integrator.dt = 1e-6;
  s.walls.position = enclosing_walls(scene_particles(s), -0.1);
  World w = World::from_scene(s);
  w.set_feature_lists(lists);
  EXPECT_EQ(w.feature_lists(), lists);
  for (int k = 0; k < steps; ++k) w.step();
  RunResult r;
  r.bits = test::state_bits(w);
  r.builds = w.neighbour_builds();
  return r;
}

class WorldFeatureLists : public ::testing::TestWithParam<std::string> {};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Tangential, WorldFeatureLists, ::testing::Values("cundall_strack", "anchored", "none"));

TEST_P(WorldFeatureLists, SameBitsAsTheFullScan) {
  const RunResult listed = run(GetParam(), true, 3000), scanned = run(GetParam(), false, 3000);
  EXPECT_GT(listed.builds, 5u) << "the lists should have been rebuilt along the run";
  ASSERT_EQ(listed.bits.size(), scanned.bits.size());
  EXPECT_EQ(test::differing(listed.bits, scanned.bits), 0u);
}

// Built in parts (as the threads of a step build them: FeatureLists::begin,
// build_part per range, join), the lists are those built in one go, whatever
// the order the parts are given in and with empty parts among them.
TEST(FeatureLists, BuiltInPartsAsInOneGo) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const SpheropolygonNormal law(SpheropolygonSettings{});
  Particles p;
  for (int k = 0; k < 30; ++k) {
    p.add(random_shape(rng), 1.0);
    const int column = k % 6, row = k / 6;  // a 6 × 5 grid, 1.9 apart: neighbours near contact
    p.position.back() = Vec2(1.9 * column + 0.2 * unit(rng), 1.9 * row + 0.2 * unit(rng));
    p.angle.back() = 2 * std::numbers::pi * unit(rng);
  }
  p.update_world_vertices();
  std::vector<PairContact> pairs;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j)
      if ((p.position[i] - p.position[j]).norm() < p.bounding_radius(i) + p.bounding_radius(j) + 0.2)
        pairs.push_back({i, j, {}});
  ASSERT_GT(pairs.size(), 40u);
  const auto body = [&](std::uint32_t i) { return body_of(p, i); };
  FeatureLists whole, parts;
  whole.build(law, pairs, body, 0.2);
  ASSERT_GT(whole.items(), pairs.size()) << "a test of nothing: too few listed features";
  const std::size_t a = pairs.size() / 3, b = 2 * pairs.size() / 3;
  for (int round = 0; round < 2; ++round) {  // the second reuses the first's storage
    parts.begin(pairs.size(), 4);
    parts.build_part(2, law, pairs, b, pairs.size(), body, 0.2);
    parts.build_part(0, law, pairs, a, a, body, 0.2);
    parts.build_part(3, law, pairs, 0, a, body, 0.2);
    parts.build_part(1, law, pairs, a, b, body, 0.2);
    parts.join();
    ASSERT_EQ(parts.pairs(), whole.pairs());
    ASSERT_EQ(parts.items(), whole.items());
    for (std::size_t q = 0; q < pairs.size(); ++q) {
      const auto x = whole.of(q), y = parts.of(q);
      ASSERT_TRUE(std::equal(x.begin(), x.end(), y.begin(), y.end())) << "pair " << q << ", round " << round;
    }
  }
  // Parts that leave a gap are refused.
  parts.begin(pairs.size(), 2);
  parts.build_part(0, law, pairs, 0, a, body, 0.2);
  parts.build_part(1, law, pairs, b, pairs.size(), body, 0.2);
  EXPECT_THROW(parts.join(), std::logic_error);
}
