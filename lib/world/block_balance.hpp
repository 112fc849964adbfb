#pragma once
// Which blocks of particles each thread takes in the pair loop (and, so that
// a particle stays on one core, in every loop over particles): consecutive
// runs of about equal measured pair-loop cost.
//
// A static schedule gives each thread the same number of blocks, but blocks
// cost what their pairs cost: on the Table-1 sample the main thread's half
// took 1.47 times the worker's (more touching pairs, more thin overlaps whose
// area is refined), and the worker waited at the barrier. The runs stay
// consecutive and move only a little from step to step, so each thread keeps
// its pairs' data in its cache as with the static schedule (a dynamic
// schedule lost that: see World::pair_forces). Results do not depend on the
// split: every block is summed on its own and the blocks in order.
//
// Sketch: every kTimedEvery-th threaded step the pair loop times each block;
// a block's cost is a running mean of those times. Before each threaded step
// the prefix sums of the costs are cut at equal shares, one run per thread.
// Until every block has been timed the runs are equal in blocks.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace sprat {

class BlockBalance {
 public:
  static constexpr std::uint64_t kTimedEvery = 8;  // threaded steps per timed one
  static constexpr double kSmoothing = 0.25;       // weight of a new time in a block's cost
  static constexpr double kLongestRatio = 4;       // a new time counts as at most this times the cost

  // Cuts `blocks` blocks into `threads` runs for the next step, and says
  // whether that step times its blocks.
  void split(std::size_t blocks, int threads);
  // Blocks [first, end) of `thread` in a team of `team` threads out of
  // `blocks`: its run, or an equal share when the team or the block count is
  // not the one given to split.
  std::pair<std::ptrdiff_t, std::ptrdiff_t> range(int thread, int team, std::size_t blocks) const;
  bool timing() const { return timing_; }
  // The time block b took this step (only when timing()); each block is
  // written by one thread.
  void record(std::ptrdiff_t b, double seconds) { sample_[static_cast<std::size_t>(b)] = seconds; }

 private:
  void absorb_samples();

  std::vector<double> cost_, sample_;  // per block: running mean; this step's time (< 0: none)
  std::vector<std::ptrdiff_t> bounds_;
  std::uint64_t steps_ = 0;
  bool timing_ = false, measured_ = false;
};

}  // namespace sprat
