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
      if (probe_calls_ > 0) seconds_[mode_ ? 1 : 0] = probe_sum_ / probe_calls_;
      const bool won = seconds_[mode_ ? 1 : 0] < seconds_[mode_ ? 0 : 1];
      wait_ = won ? kFirstWait : std::min(2 * wait_, kLongestWait);
    }
    const bool faster = seconds_[1] < seconds_[0];
    next = faster;
    if (++since_probe_ >= wait_) {
      since_probe_ = 0;
      burst_left_ = kBurst - 1;
      probing_ = true;
      probe_sum_ = 0, probe_calls_ = 0;
      next = !faster;
    }
  }
  run_ = next == mode_ ? run_ + 1 : 1;
  mode_ = next;
  return next;
}

std::uint64_t ThreadChoice::steps_for(std::uint64_t most) const {
  const bool measuring = samples_[0] < kWarmSamples || samples_[1] < kWarmSamples || probing_ || run_ <= kColdCalls;
  if (measuring || since_probe_ >= wait_) return 1;
  return std::min(most, wait_ - since_probe_);  // ≥ 1
}

void ThreadChoice::record(double seconds_taken, std::uint64_t steps) {
  since_probe_ += steps - 1;  // pick() counted the call's first step
  seconds_taken /= static_cast<double>(steps);
  if (run_ <= kColdCalls) return;
  if (probing_) {  // the probe's mean replaces the probed mode's when it ends
    probe_sum_ += seconds_taken, ++probe_calls_;
    return;
  }
  const std::size_t k = mode_ ? 1 : 0;
  const int n = samples_[k]++;
  const double weight = n < kWarmSamples ? 1.0 / (n + 1) : kSmoothing;  // the plain mean while warming up
  seconds_[k] += weight * (seconds_taken - seconds_[k]);
}

}  // namespace sprat
