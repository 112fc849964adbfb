#pragma once
// SIGINT and SIGTERM during the load cycles: the step finishes, a checkpoint
// is written and sprat exits with 130 / 143 (128 + the signal), saying how to
// resume. Outside the cycles (preparation, packing) they keep their default
// effect, and a second signal while the checkpoint is written kills at once.
#include <csignal>

namespace sprat::app {

// Non-zero (the signal's number) once SIGINT or SIGTERM arrived.
const volatile std::sig_atomic_t* stop_flag();

// While one lives, SIGINT and SIGTERM set stop_flag() instead of killing.
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

 private:
  struct sigaction old_int_{}, old_term_{};
};

}  // namespace sprat::app
