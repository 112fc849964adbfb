// BlockBalance: equal runs of blocks until timed, then runs of equal cost,
// consecutive and covering every block once; one held-up block moves the cut
// only a little.
#include "world/block_balance.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace sprat {
namespace {

// Splits `cost.size()` blocks in two after steps that time each block at
// cost[b] (the first step times, then every kTimedEvery-th).
BlockBalance timed(const std::vector<double>& cost, int steps = 1) {
  BlockBalance balance;
  for (int s = 0; s < steps; ++s) {
    balance.split(cost.size(), 2);
    if (balance.timing())
      for (std::size_t b = 0; b < cost.size(); ++b) balance.record(static_cast<std::ptrdiff_t>(b), cost[b]);
  }
  balance.split(cost.size(), 2);
  return balance;
}

double run_cost(const BlockBalance& balance, int thread, const std::vector<double>& cost) {
  const auto [first, end] = balance.range(thread, 2, cost.size());
  double sum = 0;
  for (auto b = first; b < end; ++b) sum += cost[static_cast<std::size_t>(b)];
  return sum;
}

TEST(BlockBalance, EqualRunsUntilTimed) {
  BlockBalance balance;
  balance.split(25, 2);
  EXPECT_TRUE(balance.timing());
  EXPECT_EQ(balance.range(0, 2, 25), std::make_pair(std::ptrdiff_t{0}, std::ptrdiff_t{12}));
  EXPECT_EQ(balance.range(1, 2, 25), std::make_pair(std::ptrdiff_t{12}, std::ptrdiff_t{25}));
  // A team of another size than split was told, or another block count
  // (the per-particle loops ask before the step's split): equal shares.
  EXPECT_EQ(balance.range(2, 3, 25), std::make_pair(std::ptrdiff_t{16}, std::ptrdiff_t{25}));
  EXPECT_EQ(balance.range(1, 2, 30), std::make_pair(std::ptrdiff_t{15}, std::ptrdiff_t{30}));
}

// The first half of the blocks costs three times the second: the cut moves
// from block 12 to where the costs are equal, and each run stays consecutive.
TEST(BlockBalance, RunsOfEqualCost) {
  std::vector<double> cost(24, 1.0);
  for (int b = 0; b < 12; ++b) cost[static_cast<std::size_t>(b)] = 3.0;
  const BlockBalance balance = timed(cost);
  const auto [first0, end0] = balance.range(0, 2, cost.size());
  const auto [first1, end1] = balance.range(1, 2, cost.size());
  EXPECT_EQ(first0, 0);
  EXPECT_EQ(end0, first1);
  EXPECT_EQ(end1, 24);
  EXPECT_EQ(end0, 8);  // 8 × 3 = 24 = 4 × 3 + 12 × 1
  EXPECT_NEAR(run_cost(balance, 0, cost), run_cost(balance, 1, cost), 3.0);  // within a block
}

// One block held up 100× on one timed step, after its cost was known: it
// counts as kLongestRatio times its cost, once, so the cut moves by a few
// blocks, not to that block.
TEST(BlockBalance, AHeldUpBlockMovesTheCutALittle) {
  const std::vector<double> cost(32, 1.0);
  BlockBalance balance = timed(cost, 1 + static_cast<int>(BlockBalance::kTimedEvery));  // timed twice
  EXPECT_EQ(balance.range(0, 2, cost.size()).second, 16);
  while (!balance.timing()) balance.split(cost.size(), 2);
  for (std::size_t b = 0; b < cost.size(); ++b) balance.record(static_cast<std::ptrdiff_t>(b), b == 3 ? 100.0 : 1.0);
  balance.split(cost.size(), 2);
  // Block 3's cost: 1 + 0.25 (4 − 1) = 1.75, so the cut moves back by under one block.
  const auto cut = balance.range(0, 2, cost.size()).second;
  EXPECT_GE(cut, 15);
  EXPECT_LE(cut, 16);
}

}  // namespace
}  // namespace sprat
