#include "world/block_balance.hpp"

#include <algorithm>

namespace sprat {

void BlockBalance::absorb_samples() {
  bool all = true;
  for (std::size_t b = 0; b < cost_.size(); ++b) {
    const double s = sample_[b];
    // A time far above the block's cost is a thread held up, not the block:
    // it counts as kLongestRatio times the cost.
    if (s >= 0) cost_[b] = cost_[b] < 0 ? s : cost_[b] + kSmoothing * (std::min(s, kLongestRatio * cost_[b]) - cost_[b]);
    all = all && cost_[b] >= 0;
    sample_[b] = -1;
  }
  measured_ = all;
}

void BlockBalance::split(std::size_t blocks, int threads) {
  if (cost_.size() != blocks) {  // a new particle count: start over
    cost_.assign(blocks, -1.0);
    sample_.assign(blocks, -1.0);
    measured_ = false;
    steps_ = 0;
  } else if (timing_) {
    absorb_samples();
  }
  timing_ = steps_++ % kTimedEvery == 0;

  const auto n = static_cast<std::ptrdiff_t>(blocks);
  bounds_.assign(static_cast<std::size_t>(threads) + 1, n);
  bounds_[0] = 0;
  if (!measured_) {
    for (int t = 1; t < threads; ++t) bounds_[static_cast<std::size_t>(t)] = n * t / threads;
    return;
  }
  double total = 0;
  for (const double c : cost_) total += c;
  // Run t − 1 ends at the block boundary nearest to t/threads of the total
  // (a block goes to the run that holds most of it).
  double so_far = 0;
  std::ptrdiff_t b = 0;
  for (int t = 1; t < threads; ++t) {
    const double share = total * t / threads;
    while (b < n && so_far + 0.5 * cost_[static_cast<std::size_t>(b)] < share) so_far += cost_[static_cast<std::size_t>(b++)];
    bounds_[static_cast<std::size_t>(t)] = b;
  }
}

std::pair<std::ptrdiff_t, std::ptrdiff_t> BlockBalance::range(int thread, int team, std::size_t blocks) const {
  const auto t = static_cast<std::size_t>(thread);
  const auto n = static_cast<std::ptrdiff_t>(blocks);
  if (static_cast<std::size_t>(team) + 1 == bounds_.size() && bounds_.back() == n) return {bounds_[t], bounds_[t + 1]};
  return {n * thread / team, n * (thread + 1) / team};
}

}  // namespace sprat
