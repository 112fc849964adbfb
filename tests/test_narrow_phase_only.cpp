// World::narrow_phase_only (the benchmarks' "kernels alone", issue 7) finds
// the points the step found: after a step, on the same bodies, its count is
// the sum of the points the contact states recorded, pairs and walls, for
// either law, with and without law A's certificates and law B's lists.
#include <gtest/gtest.h>

#include <cstddef>
#include <string>

#include "packing/sample.hpp"
#include "world/world.hpp"

namespace {

struct Case {
  std::string law;
  bool shortcuts;  // law A's certificates, law B's feature lists
};

std::size_t recorded_points(const sprat::World& w) {
  std::size_t n = 0;
  for (const sprat::PairContact& c : w.contacts().pairs()) n += static_cast<std::size_t>(c.state.points);
  for (std::size_t k = 0; k < w.particles().size(); ++k)
    for (int wall = 0; wall < sprat::kWallCount; ++wall)
      n += static_cast<std::size_t>(w.contacts().wall(k, wall).points);
  return n;
}

class NarrowPhaseOnly : public ::testing::TestWithParam<Case> {};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Laws, NarrowPhaseOnly,
                         ::testing::Values(Case{"overlap_area", true}, Case{"overlap_area", false},
                                           Case{"spheropolygon", true}, Case{"spheropolygon", false}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return std::string(i.param.law == "overlap_area" ? "LawA" : "LawB") +
                                  (i.param.shortcuts ? "" : "_full_scan");
                         });

// A 20 × 20 sample packed closer than touching inside walls set inside it:
// it pushes itself apart and on the walls.
TEST_P(NarrowPhaseOnly, CountsThePointsTheStepFound) {
  sprat::Scene s;
  sprat::SampleSettings sample;
  sample.cells_x = sample.cells_y = 20;
  sample.spacing = 0.99;
  if (GetParam().law == "spheropolygon") sample.radius = 0.05 * sample.cell_size;
  s.sample = sample;
  s.contact.law = GetParam().law;
  s.integrator.dt = 1e-6;
  s.walls.position = sprat::enclosing_walls(sprat::scene_particles(s), -0.1);
  sprat::World w = sprat::World::from_scene(s);
  w.set_separations(GetParam().shortcuts);
  w.set_feature_lists(GetParam().shortcuts);
  std::size_t wall_points = 0;
  for (int k = 0; k < 300; ++k) {
    w.step();
    if (k % 50 != 49) continue;
    const std::size_t recorded = recorded_points(w);
    EXPECT_EQ(w.narrow_phase_only(), recorded) << "after step " << k + 1;
    EXPECT_GT(recorded, 300u);
    for (std::size_t i = 0; i < w.particles().size(); ++i)
      for (int wall = 0; wall < sprat::kWallCount; ++wall)
        wall_points += static_cast<std::size_t>(w.contacts().wall(i, wall).points);
  }
  EXPECT_GT(wall_points, 0u) << "no wall contact: half of the count untested";
}
