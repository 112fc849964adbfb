#pragma once
// The paper's loading protocol (section 3): gravity deposition, isotropic
// compression to p0, relaxation until the kinetic energy has vanished,
// gravity off; then stress cycles on the horizontal walls.
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

#include "io/checkpoint.hpp"
#include "measure/measurements.hpp"
#include "world/world.hpp"

namespace sprat {

// Progress of a long phase: called every few thousand steps.
struct Progress {
  std::string phase;  // "deposition", "compression", "relaxation", "cycle"
  double done = 0;    // fraction of the phase (or of the run) done, 0..1
  int cycle = 0, cycles = 0;
  double steps_per_second = 0;
};
using ProgressFn = std::function<void(const Progress&)>;

struct PreparationReport {
  std::uint64_t steps = 0;
  double time = 0;
  double kinetic_energy = 0;
  double kinetic_threshold = 0;  // absolute, J
  bool converged = false;        // kinetic energy fell below the threshold in time
  int rattlers_stopped = 0;       // grains touching nothing, their velocities set to zero at the end
  Measurement final_state;
};

// Deposition with the walls held, then the stress ramp (σ1 = σ2 = p0 · t/ramp)
// with gravity on, relaxation, gravity off, relaxation again. Leaves the walls
// stress-controlled at p0.
PreparationReport prepare_sample(World& world, const Scene& scene, const ProgressFn& progress = {});

// Sets to zero the velocity and angular velocity of the grains touching
// nothing (touches_nothing, measure/measurements.hpp); returns how many.
int stop_rattlers(World& world);

// σ2 during cycling, t measured from the start of the first cycle:
//   σ2(t) = p0 ∓ (Δσ/2)(1 − cos(π t / t0)), "−" for mode = "decrease".
double cyclic_sigma2(const LoadingSettings& l, double t);
std::string loading_formula(const LoadingSettings& l);

struct CycleRow {
  int cycle = 0;
  Measurement state;  // at the end of the cycle
  EnergyLedger start;  // ledger at the start of the cycle (flows since the first cycle)
};

// Observer of a cyclic run (the output writer); default methods do nothing.
class CycleObserver {
 public:
  virtual ~CycleObserver() = default;
  virtual void sample(const Measurement&) {}
  virtual void cycle_done(const CycleRow&, double wall_seconds, std::uint64_t steps) { (void)wall_seconds, (void)steps; }
  // Checkpoints: save() makes what was written so far durable and records
  // where each file ends; restore() (on resume, instead of creating the
  // files) cuts them back to those sizes and appends from there, so the
  // resumed run's rows follow without gap or duplicate.
  virtual void save(CheckpointWriter&) {}
  virtual void restore(CheckpointReader&) {}
};

// Checkpoints of a cyclic run: one when cycling starts, one every `every`
// cycles, and one when *stop becomes non-zero (a signal handler sets it to
// the signal's number), after which run_cycles throws RunInterrupted.
struct CheckpointSettings {
  std::filesystem::path run_dir;  // empty: no checkpoints at all
  int every = 10;                 // cycles between checkpoints (0: only the first and on stop)
  int keep = 2;                   // newest checkpoints kept (the previous one survives until the next is complete)
  const volatile std::sig_atomic_t* stop = nullptr;
};

class RunInterrupted : public std::runtime_error {
 public:
  RunInterrupted(int signal, std::filesystem::path checkpoint, std::uint64_t step, int cycle);
  int signal() const { return signal_; }
  const std::filesystem::path& checkpoint() const { return checkpoint_; }

 private:
  int signal_;
  std::filesystem::path checkpoint_;
};

// Runs loading.cycles cycles; the RVE reference is the state at the start.
// Time-series rows every output.every steps.
void run_cycles(World& world, const Scene& scene, CycleObserver& observer, const ProgressFn& progress = {},
                const CheckpointSettings& checkpoints = {});
// Continues a run from a checkpoint that run_cycles wrote. world: built from
// the run's scene (CheckpointError if the checkpoint does not fit it).
// cycles: the run's new total length; by default the one it had when the
// checkpoint was written (scene.loading.cycles is not used).
void resume_cycles(World& world, const Scene& scene, CycleObserver& observer, CheckpointReader& checkpoint,
                   std::optional<int> cycles = {}, const ProgressFn& progress = {},
                   const CheckpointSettings& checkpoints = {});

// Typical length ℓ: the sample's cell size, or √(mean particle area).
double length_scale(const Scene& scene, const Particles& particles);

}  // namespace sprat
