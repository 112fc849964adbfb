#pragma once
// Adds the wall-clock time of a scope to a phase's running total (when `on`:
// inside a parallel region only one thread times, and the others read no
// clock).
#include <chrono>

namespace sprat {

class PhaseTimer {
 public:
  explicit PhaseTimer(double& sink, bool on = true)
      : sink_(on ? &sink : nullptr), start_(on ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{}) {}
  ~PhaseTimer() {
    if (sink_) *sink_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

 private:
  double* sink_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace sprat
