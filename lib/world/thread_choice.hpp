#pragma once
// Whether a step's loops run on threads, chosen by measuring both ways.
//
// On a shared machine a thread that waits for a core holds up every step, and
// one thread wins; on a quiet one two do. The world's results do not depend
// on the choice (its sums run in a fixed order), so it can follow the clock.
//
// Sketch: keep a running mean of the loop's wall time per mode, run the
// faster, and now and then run the other for a short burst. A mode's first
// calls after a switch are not counted: they pay for the switch itself (a
// sleeping worker woken, the particles' data moved into the other core's
// cache), which a burst of that mode pays only once. (Counting them made a
// probe of threads after hundreds of one-thread steps always lose, so the
// choice never went back to two threads.) A probe that loses waits twice as
// long for the next one (up to kLongestWait calls): on a loaded machine a
// threaded call can cost ten one-thread calls.
//
// The running mean forgets slowly (kSmoothing: about the last 64 calls), so
// that one call held up by a descheduled worker (ten, forty times a normal
// one on a shared VM) cannot outweigh the other mode's mean by itself; a
// probe's mean is its own calls' (the probed mode's older mean is stale).
// (With a quarter weight per call, Table 1 ran on one thread 45 % of the time
// though two took 250 µs a step against 450 µs: single slow calls flipped it.)
//
// Calls are steps: a settled call may cover several (steps_for); its mean
// time per step enters the running mean with the weight of one call, and
// the waits between probes count its steps.
#include <array>
#include <cstdint>

namespace sprat {

class ThreadChoice {
 public:
  static constexpr int kColdCalls = 2;     // not counted after a switch
  static constexpr int kBurst = 8;         // calls of a probe, the cold ones included
  static constexpr int kWarmSamples = 3;   // counted calls per mode before choosing
  static constexpr std::uint64_t kFirstWait = 256, kLongestWait = 4096;
  static constexpr double kSmoothing = 1.0 / 64;  // weight of a call in the running mean

  // The mode of the next call (true: threads).
  bool pick();
  // How many steps (up to `most`) the call just picked may cover: one while
  // the choice is still measuring (warming up, just switched, probing),
  // else up to the next probe. A call of several steps keeps the threads in
  // one parallel region (World::advance) and counts as that many calls.
  std::uint64_t steps_for(std::uint64_t most) const;
  // The wall time of the call just picked, which covered `steps` steps.
  void record(double seconds_taken, std::uint64_t steps = 1);
  // Mean time per mode so far (index: threaded), for reports and tests.
  const std::array<double, 2>& mean_seconds() const { return seconds_; }

 private:
  std::array<double, 2> seconds_{};
  std::array<int, 2> samples_{};
  bool mode_ = false;    // of the last call (the first call, threaded, counts as a switch)
  int run_ = 0;          // calls of mode_ in a row, the last included
  int burst_left_ = 0;   // probe calls still to run (mode_ is the probe's)
  bool probing_ = false;
  double probe_sum_ = 0;  // counted calls of the probe so far
  int probe_calls_ = 0;
  std::uint64_t wait_ = kFirstWait, since_probe_ = 0;  // calls between probes; since the last
};

}  // namespace sprat
