#include "world/thread_choice.hpp"

#include <algorithm>

namespace sprat {

bool ThreadChoice::pick() {
  bool next;
  if (samples_[1] < kWarmSamples) {
    next = true;
  } else if (samples_[0] < kWarmSamples) {
    next = false;
  } else if (burst_left_ > 0) {
    --burst_left_;
    next = mode_;
  } else {
    if (probing_) {  // the probe is over: the wait for the next follows its result
      probing_ = false;
      const bool won = seconds_[mode_ ? 1 : 0] < seconds_[mode_ ? 0 : 1];
      wait_ = won ? kFirstWait : std::min(2 * wait_, kLongestWait);
    }
    const bool faster = seconds_[1] < seconds_[0];
    next = faster;
    if (++since_probe_ >= wait_) {
      since_probe_ = 0;
      burst_left_ = kBurst - 1;
      probing_ = true;
      next = !faster;
    }
  }
  run_ = next == mode_ ? run_ + 1 : 1;
  mode_ = next;
  return next;
}

void ThreadChoice::record(double seconds_taken) {
  if (run_ <= kColdCalls) return;
  const std::size_t k = mode_ ? 1 : 0;
  seconds_[k] = samples_[k]++ < kWarmSamples ? seconds_taken : 0.75 * seconds_[k] + 0.25 * seconds_taken;
}

}  // namespace sprat
