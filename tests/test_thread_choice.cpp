// ThreadChoice: follows the faster mode, ignores the calls that pay for a
// switch, and comes back to threads after a spell of one-thread calls.
#include "world/thread_choice.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace sprat
