// Same inputs, same bits, whatever the thread count: the pair forces are
// evaluated in parallel into per-pair slots and added in pair order.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>

#include "world/world.hpp"

using namespace sprat;

namespace {

// 60 × 60 Voronoi grains packed a little closer than touching (spacing
// 0.999): ~3,600 grains, well over World's threshold for threads (1,024
// candidate pairs), and thousands of overlapping contacts from the first step.
// World then measures both ways and keeps the faster: its first force
// evaluations run on threads whatever the machine's load, later ones when
// threads win (and as probes), so the two-thread run mixes both paths.
std::vector<Vec2> run(int threads, int steps) {
  omp_set_num_threads(threads);
  Scene s;
  SampleSettings sample;
  sample.cells_x = sample.cells_y = 60;
  sample.spacing = 0.999;
  s.sample = sample;
  s.integrator.dt = 1e-6;
  World w = World::from_scene(s);
  EXPECT_GT(w.contacts().pairs().size(), 4096u) << "below the threshold: the test would run one thread";
  const double start = omp_get_wtime();
  for (int k = 0; k < steps; ++k) w.step();
  std::printf("%d thread(s): %.1f steps/s (%zu particles; informational, the machine is shared)\n", threads,
              steps / (omp_get_wtime() - start), w.particles().size());
  int touching = 0;
  for (const PairContact& c : w.contacts().pairs()) touching += c.state.touching;
  EXPECT_GT(touching, 1000);
  std::vector<Vec2> out = w.particles().position;
  for (std::size_t i = 0; i < w.particles().size(); ++i) out.emplace_back(w.particles().angle[i], w.particles().angular_velocity[i]);
  return out;
}

}  // namespace

TEST(Threads, OneAndTwoThreadsGiveTheSameBits) {
  const std::vector<Vec2> one = run(1, 30), two = run(2, 30);
  ASSERT_EQ(one.size(), two.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < one.size(); ++k) differ += one[k] != two[k];
  EXPECT_EQ(differ, 0u);
}
