// ThreadChoice: follows the faster mode, ignores the calls that pay for a
// switch, is not thrown by a rare slow call, and comes back to threads after
// a spell of one-thread calls.
#include "world/thread_choice.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <functional>

namespace sprat {
namespace {

// Runs `calls` picks against a clock: cost(threaded, cold) is the call's time,
// cold for the first two calls after a switch. Returns the fraction of
// threaded calls among the last half.
double threaded_share(ThreadChoice& c, int calls, const std::function<double(bool, bool)>& cost) {
  bool last = false;
  int run = 0, threaded_late = 0;
  for (int k = 0; k < calls; ++k) {
    const bool t = c.pick();
    run = (k > 0 && t == last) ? run + 1 : 1;
    last = t;
    c.record(cost(t, run <= 2));
    if (k >= calls / 2 && t) ++threaded_late;
  }
  return threaded_late / (calls / 2.0);
}

TEST(ThreadChoice, RunsTheFasterMode) {
  ThreadChoice two_win, one_wins;
  EXPECT_GT(threaded_share(two_win, 20000, [](bool t, bool) { return t ? 1.0 : 1.8; }), 0.95);
  EXPECT_LT(threaded_share(one_wins, 20000, [](bool t, bool) { return t ? 1.8 : 1.0; }), 0.05);
}

// A switch to threads costs ten calls (the worker woken, the data moved);
// warm, threads take half the time. Counting the cold calls would make every
// probe of threads lose after a spell on one thread.
TEST(ThreadChoice, IgnoresTheCostOfASwitch) {
  ThreadChoice c;
  const double share = threaded_share(c, 20000, [](bool t, bool cold) { return t ? (cold ? 10.0 : 0.5) : 1.0; });
  EXPECT_GT(share, 0.95);
}

// Now and then a threaded call is held up (the worker descheduled: 20 calls'
// worth), but on average threads still win (0.63 against 1.0): the choice
// stays with them. When such calls are frequent enough that threads lose on
// average (2.5 against 1.0), it leaves them: a probe of 8 calls often sees no
// stall and wins, so they cost up to ~15 % over one thread.
TEST(ThreadChoice, WeighsRareSlowCallsByTheirShare) {
  double total = 0;
  const auto with_stalls = [&total](int every) {
    return [&total, every, count = 0](bool t, bool) mutable {
      const double s = t ? (++count % every == 0 ? 20.0 : 0.55) : 1.0;
      total += s;
      return s;
    };
  };
  ThreadChoice rare, frequent;
  EXPECT_GT(threaded_share(rare, 40000, with_stalls(256)), 0.95);
  total = 0;
  threaded_share(frequent, 40000, with_stalls(10));
  EXPECT_LT(total / 40000, 1.15);
}

// The machine gets busy (threads lose), then quiet again (threads win): the
// choice follows both ways.
TEST(ThreadChoice, FollowsTheMachine) {
  ThreadChoice c;
  EXPECT_GT(threaded_share(c, 5000, [](bool t, bool) { return t ? 0.6 : 1.0; }), 0.95);
  EXPECT_LT(threaded_share(c, 40000, [](bool t, bool) { return t ? 5.0 : 1.0; }), 0.05);
  EXPECT_GT(threaded_share(c, 40000, [](bool t, bool) { return t ? 0.6 : 1.0; }), 0.95);
}

// On a loaded machine, where threads lose by 10×, the probes cost little:
// the wait between them grows.
TEST(ThreadChoice, LosingProbesBackOff) {
  ThreadChoice c;
  double total = 0;
  const int calls = 100000;
  threaded_share(c, calls, [&](bool t, bool) {
    const double s = t ? 10.0 : 1.0;
    total += s;
    return s;
  });
  EXPECT_LT(total / calls, 1.03) << "probes of the slow mode cost more than 3 %";
}

// A caller that lets a settled call cover up to 16 steps (World::advance)
// sees the same choices, counted in steps: it follows the faster mode, and
// where threads lose by 10× the probes still cost under 3 %; most steps run
// in long calls.
TEST(ThreadChoice, CallsOfSeveralStepsCountAsThatManyCalls) {
  const auto run = [](ThreadChoice& c, std::uint64_t steps, const std::function<double(bool)>& per_step,
                      double& total, std::uint64_t& calls) {
    std::uint64_t threaded_late = 0;
    for (std::uint64_t k = 0; k < steps;) {
      const bool t = c.pick();
      const std::uint64_t n = std::min(c.steps_for(16), steps - k);
      c.record(per_step(t) * static_cast<double>(n), n);
      total += per_step(t) * static_cast<double>(n);
      if (k >= steps / 2 && t) threaded_late += n;
      k += n, ++calls;
    }
    return static_cast<double>(threaded_late) / (static_cast<double>(steps) / 2);
  };
  ThreadChoice two_win, one_wins;
  double total = 0;
  std::uint64_t calls = 0;
  EXPECT_GT(run(two_win, 100000, [](bool t) { return t ? 0.55 : 1.0; }, total, calls), 0.95);
  EXPECT_LT(static_cast<double>(calls), 100000 / 8.0) << "calls do not cover several steps";
  total = 0, calls = 0;
  EXPECT_LT(run(one_wins, 100000, [](bool t) { return t ? 10.0 : 1.0; }, total, calls), 0.05);
  EXPECT_LT(total / 100000, 1.03) << "probes of the slow mode cost more than 3 %";
}

}  // namespace
}  // namespace sprat
