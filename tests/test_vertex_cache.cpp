// Particles' per-step cache of law A (the world vertices as intersect_convex's
// coordinate arrays, and their box) holds the world vertices of the step
// (those of the predicted poses) after threaded fixed steps that rebuild the
// neighbour list inside the step, and
// the overlap from the cached arrays is the per-pair one, bit for bit, for
// every candidate pair.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "packing/sample.hpp"
#include "world/world.hpp"

using namespace sprat;

namespace {

bool same_bits(const Overlap& a, const Overlap& b) {  // field by field: Overlap has padding
  const auto same = [](const Vec2* x, const Vec2* y, int n) { return std::memcmp(x, y, sizeof(Vec2) * n) == 0; };
  return std::memcmp(&a.area, &b.area, sizeof a.area) == 0 && same(&a.centroid, &b.centroid, 1) &&
         a.vertex_count == b.vertex_count && same(a.vertices.data(), b.vertices.data(), a.vertex_count) &&
         a.crossing_count == b.crossing_count && same(a.crossings.data(), b.crossings.data(), a.crossing_count);
}

TEST(VertexCache, LawALanesFollowTheStepAndGiveTheSameOverlap) {
  omp_set_num_threads(2);
  Scene s;
  SampleSettings sample;
  sample.cells_x = sample.cells_y = 40;
  sample.spacing = 0.999;
  s.sample = sample;
  s.contact.law = "overlap_area";
  s.integrator.dt = 1e-6;
  s.walls.position = enclosing_walls(scene_particles(s), -0.1);
  World w = World::from_scene(s);
  Particles& P = w.particles();
  for (std::size_t i = 0; i < P.size(); ++i) {  // every grain moving and turning: rebuilds inside the steps
    const double phase = 2.399963 * static_cast<double>(i);
    P.velocity[i] = 0.01 * sample.cell_size / s.integrator.dt * Vec2(std::cos(phase), std::sin(phase));
    P.angular_velocity[i] = 0.01 / s.integrator.dt * std::sin(phase);
  }
  const std::uint64_t builds = w.neighbour_builds();
  for (int k = 0; k < 30; ++k) w.step();
  EXPECT_GE(w.neighbour_builds() - builds, 2u);

  for (std::size_t i = 0; i < P.size(); ++i) {
    const auto V = P.world_vertices(i);
    const VertexLanes lanes = P.world_lanes(i);
    ASSERT_NE(lanes.x, nullptr);
    Vec2 lo = V[0], hi = lo;
    for (std::size_t k = 0; k < lane_count(V.size()); ++k) {
      const Vec2& v = V[std::min(k, V.size() - 1)];
      ASSERT_EQ(lanes.x[k], v.x()) << "particle " << i << " lane " << k;
      ASSERT_EQ(lanes.y[k], v.y()) << "particle " << i << " lane " << k;
      lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    }
    ASSERT_EQ(lanes.lo, lo) << "particle " << i;
    ASSERT_EQ(lanes.hi, hi) << "particle " << i;
  }
  int touching = 0;
  for (const PairContact& pc : w.contacts().pairs()) {
    const auto Vi = P.world_vertices(pc.i), Vj = P.world_vertices(pc.j);
    const Overlap cached = intersect_convex(Vi, Vj, P.world_lanes(pc.i), P.world_lanes(pc.j));
    ASSERT_TRUE(same_bits(cached, intersect_convex(Vi, Vj))) << "pair " << pc.i << "–" << pc.j;
    touching += cached.area > 0;
  }
  EXPECT_GT(touching, 500);
}

TEST(VertexCache, SpheropolygonsKeepNoLanes) {
  Scene s;
  SampleSettings sample;
  sample.cells_x = sample.cells_y = 3;
  sample.radius = 0.05 * sample.cell_size;
  s.sample = sample;
  s.contact.law = "spheropolygon";
  World w = World::from_scene(s);
  for (std::size_t i = 0; i < w.particles().size(); ++i) EXPECT_EQ(w.particles().world_lanes(i).x, nullptr);
}

}  // namespace
