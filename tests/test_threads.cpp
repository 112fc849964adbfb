// Same inputs, same bits, whatever the thread count: pair and wall forces
// are evaluated in parallel into per-contact slots, and each particle adds its
// slots in table order (World::sum_forces), for both laws.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>

#include "packing/sample.hpp"
#include "world/world.hpp"

using namespace sprat;

namespace {

// 60 × 60 Voronoi grains packed a little closer than touching (spacing
// 0.999): ~3,600 grains, well over World's threshold for threads (1,024
// candidate pairs), and thousands of overlapping contacts from the first step.
// World then measures both ways and keeps the faster: its first force
// evaluations run on threads whatever the machine's load, later ones when
// threads win (and as probes), so the two-thread run mixes both paths.
// The walls are set a little inside the sample: the outer grains press on them.
// stir: every grain starts at 1 % of a cell per step in its own direction,
// so that the neighbour list is rebuilt inside the step (twice or more) (a
// fixed step rebuilds on one thread inside its parallel region).
// advance: the steps as one World::advance (threads kept in one region for
// many steps) with the walls' stress loaded step by step, against step()
// calls with the same loading between them.
std::vector<Vec2> run(const std::string& law, int threads, int steps, bool stir = false, bool advance = false) {
  omp_set_num_threads(threads);
  Scene s;
  SampleSettings sample;
  sample.cells_x = sample.cells_y = 60;
  sample.spacing = 0.999;
  if (law == "spheropolygon") sample.radius = 0.05 * sample.cell_size;
  s.sample = sample;
  s.contact.law = law;
  s.integrator.dt = 1e-6;
  s.walls.position = enclosing_walls(scene_particles(s), -0.1);  // a tenth of a grain inside the outermost vertices
  World w = World::from_scene(s);
  EXPECT_GT(w.contacts().pairs().size(), 4096u) << "below the threshold: the test would run one thread";
  if (stir)
    for (std::size_t i = 0; i < w.particles().size(); ++i) {
      const double phase = 2.399963 * static_cast<double>(i);  // the golden angle: no two alike
      w.particles().velocity[i] = 0.01 * sample.cell_size / s.integrator.dt * Vec2(std::cos(phase), std::sin(phase));
    }
  const std::uint64_t builds = w.neighbour_builds();
  const double start = omp_get_wtime();
  if (advance) {
    w.walls().hold_all(false);
    const auto load = [&w](std::uint64_t k) {
      const double p = 1e3 * (1.0 + 0.1 * static_cast<double>(k));
      w.walls().set_stress(p, 1.5 * p);
    };
    if (threads == 1) {
      for (int k = 0; k < steps; ++k) {
        load(static_cast<std::uint64_t>(k));
        w.step();
      }
    } else {
      w.advance(static_cast<std::uint64_t>(steps), load);
    }
  } else {
    for (int k = 0; k < steps; ++k) w.step();
  }
  std::printf("%d thread(s): %.1f steps/s (%zu particles; informational, the machine is shared)\n", threads,
              steps / (omp_get_wtime() - start), w.particles().size());
  int touching = 0, on_walls = 0;
  for (const PairContact& c : w.contacts().pairs()) touching += c.state.touching;
  for (const ContactState& c : w.contacts().walls()) on_walls += c.touching;
  EXPECT_GT(touching, 1000);
  EXPECT_GE(on_walls, 4) << "each wall should touch the sample";
  if (stir) {
    EXPECT_GE(w.neighbour_builds() - builds, 2u);
  }
  std::vector<Vec2> out = w.particles().position;
  for (std::size_t i = 0; i < w.particles().size(); ++i) out.emplace_back(w.particles().angle[i], w.particles().angular_velocity[i]);
  for (int k = 0; k < kWallCount; ++k) out.emplace_back(w.walls().position[k], w.walls().force[k]);
  const EnergyAccumulators& e = w.energy();
  out.emplace_back(e.normal_work, e.damping);
  return out;
}

class Threads : public ::testing::TestWithParam<std::string> {};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Laws, Threads, ::testing::Values("overlap_area", "spheropolygon"));

namespace {
// The state after 30 steps on one thread and on two: the same bits.
void expect_same_bits(const std::string& law, bool stir, bool advance = false, int steps = 30) {
  const std::vector<Vec2> one = run(law, 1, steps, stir, advance), two = run(law, 2, steps, stir, advance);
  ASSERT_EQ(one.size(), two.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < one.size(); ++k) differ += one[k] != two[k];
  EXPECT_EQ(differ, 0u);
}
}  // namespace

TEST_P(Threads, OneAndTwoThreadsGiveTheSameBits) { expect_same_bits(GetParam(), false); }

TEST_P(Threads, RebuildsInsideTheStepGiveTheSameBits) { expect_same_bits(GetParam(), true); }

// 60 steps: past the choice's warm-up (single steps), so that most run in
// calls of many steps, with rebuilds inside them.
TEST_P(Threads, AdvanceWithWallLoadingGivesTheBitsOfSingleSteps) { expect_same_bits(GetParam(), true, true, 60); }
