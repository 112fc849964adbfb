// SpinBarrier: every thread passes each barrier only once all have arrived,
// sees what the others wrote before it, and comes through waits long
// enough to reach the yielding and napping stages (a wake-up lost there
// once stopped a two-thread run for minutes).
#include "world/spin_barrier.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>

namespace sprat {
namespace {

// Each round both threads write their slot, meet, read the other's, meet
// again (before anyone overwrites it); thread `slow` (or neither, -1) first
// sleeps `delay` in the rounds where `round % every == 0`.
int wrong_reads(int rounds, int slow, std::chrono::microseconds delay, int every) {
  SpinBarrier barrier;
  std::array<std::atomic<int>, 2> value{};
  std::array<int, 2> wrong{};
  const auto run = [&](int me) {
    for (int round = 1; round <= rounds; ++round) {
      if (me == slow && round % every == 0) std::this_thread::sleep_for(delay);
      value[static_cast<std::size_t>(me)].store(round, std::memory_order_relaxed);
      barrier.wait(2);
      if (value[static_cast<std::size_t>(1 - me)].load(std::memory_order_relaxed) != round)
        ++wrong[static_cast<std::size_t>(me)];
      barrier.wait(2);
    }
  };
  std::thread other(run, 1);
  run(0);
  other.join();
  return wrong[0] + wrong[1];
}

TEST(SpinBarrier, EachRoundSeesTheOtherThreadsWrite) { EXPECT_EQ(wrong_reads(20000, -1, {}, 1), 0); }

// Ends the test binary with a failure when not dismissed within `limit`: a
// hang fails in a minute instead of at ctest's timeout.
class Watchdog {
 public:
  explicit Watchdog(std::chrono::seconds limit)
      : thread_([this, limit] {
          std::unique_lock lock(mutex_);
          if (!done_cv_.wait_for(lock, limit, [this] { return done_; })) {
            std::fprintf(stderr, "SpinBarrier: no progress for %lld s (a lost wake-up?)\n",
                         static_cast<long long>(limit.count()));
            std::_Exit(1);
          }
        }) {}
  ~Watchdog() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_all();
    thread_.join();
  }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;
};

// Waits of 3 ms: past the spins (≈ 40 µs) and the yields into the naps, on
// either side; a lost wake-up would hang here (the watchdog fails it).
TEST(SpinBarrier, LongWaitsPass) {
  const Watchdog watchdog(std::chrono::seconds(60));
  EXPECT_EQ(wrong_reads(400, 0, std::chrono::microseconds(3000), 2), 0);
  EXPECT_EQ(wrong_reads(400, 1, std::chrono::microseconds(3000), 2), 0);
  // Waits around the spins' end, where a waiter starts to yield.
  EXPECT_EQ(wrong_reads(4000, 1, std::chrono::microseconds(40), 1), 0);
}

}  // namespace
}  // namespace sprat
