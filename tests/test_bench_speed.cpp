// `sprat bench speed` on a quick case set: the cases run and report what the
// table and speed.csv promise (no timing is checked: speed lives in the
// benchmark, not in tests). 64 = 16 · 2² particles exercises the tiling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "bench/speed.hpp"

using namespace sprat;

TEST(BenchSpeed, QuickCasesReportEveryField) {
  SpeedSettings s;
  s.sizes = {16, 64};
  s.tile = 16;
  s.threads = {1, 2};
  s.steps = 20;
  s.warmup = 20;
  int reported = 0;
  const std::vector<SpeedCase> cases = run_speed(s, [&](const SpeedCase&) { ++reported; });
  ASSERT_EQ(cases.size(), 8u);  // 2 laws × 2 sizes × 2 thread counts
  EXPECT_EQ(reported, 8);
  for (const SpeedCase& c : cases) {
    SCOPED_TRACE(c.law + " N=" + std::to_string(c.n) + " threads=" + std::to_string(c.threads));
    EXPECT_EQ(c.steps, 20);
    EXPECT_GT(c.particle_steps_per_second, 0);
    EXPECT_TRUE(std::isfinite(c.particle_steps_per_second));
    EXPECT_GT(c.contacts_per_particle, 1.0);  // dense packings
    EXPECT_GE(c.candidates_per_particle, 0.5 * c.contacts_per_particle);
    EXPECT_GT(c.table_bytes_per_particle, 0);
    EXPECT_GE(c.phases.forces, 0);
    EXPECT_LE(c.phases.total(), c.seconds * 1.01 + 1e-3);
    EXPECT_EQ(c.tiled, c.n == 64);
  }
  // Same packing, same steps: the state does not depend on the thread count,
  // so neither do the contacts.
  EXPECT_EQ(cases[0].contacts_per_particle, cases[1].contacts_per_particle);
  const std::string csv = speed_csv(cases);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9);
  EXPECT_EQ(csv.rfind("law,scheme,n,threads,", 0), 0u);
}
