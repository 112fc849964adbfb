#pragma once
// Work–precision (`sprat bench accuracy`): run time against error for every
// scheme on reference problems, each against a converged reference run.
//
//   hexagons   law B, two hexagons in an oblique impact with spin,
//              frictionless and undamped, run to T = 2e-3 s (through contact
//              and separation); errors: max |x − x_ref| / ℓ over both bodies
//              at T, and |E(T) − E(0)| / E(0).
//   cycle49    law A (Table 1: friction, damping), a 49-grain sample (the
//              caller's scene, e.g. tests/data/small.toml's) prepared once with gear5, then one load
//              cycle; errors: max |x − x_ref| / ℓ over the grains and
//              |γ − γ_ref| after the cycle. Reference: gear5 at Δt/16 of the
//              default (first order here: its own error ≈ 1/8 of gear5's at
//              Δt/2).
//   cycle49b   the same for law B: the sample's cells eroded and swept by
//              r = 0.05 ℓ (as `sprat compare` does), default Δt = 1 µs (law B
//              needs about half of law A's step: README, stability table).
//   table1     the same for the 400-grain Table-1 scene (law A; the caller's
//              table1_scene): the full profile, hours — only when asked for.
// Fixed-step schemes sweep Δt; CVODE sweeps rtol (atol = 1e-2 rtol) at a
// fixed event interval.
#include <functional>
#include <string>
#include <vector>

#include "io/scene.hpp"

namespace sprat {

struct WorkPrecisionPoint {
  std::string problem, scheme;
  double dt = 0, rtol = 0;  // rtol = 0 for fixed-step schemes
  double seconds = 0;       // wall time of the run
  double steps_per_second = 0;
  double trajectory_error = 0;  // in units of ℓ
  double energy_error = 0;      // hexagons: relative energy change
  double gamma_error = 0;       // cycle49: |γ − γ_ref|
};

struct AccuracySettings {
  Scene cycle_scene;   // the sample of "cycle49" and "cycle49b" and its preparation
  Scene table1_scene;  // "table1"
  std::vector<std::string> problems = {"hexagons", "cycle49", "cycle49b"};
};

using AccuracyProgress = std::function<void(const WorkPrecisionPoint&)>;

std::vector<WorkPrecisionPoint> run_accuracy(const AccuracySettings& settings, const AccuracyProgress& progress = {});

// Indices of the points on the Pareto front of one problem (no other point of
// that problem is both faster and more accurate), ordered by time; the error
// is the trajectory error.
std::vector<std::size_t> pareto_front(const std::vector<WorkPrecisionPoint>& points, const std::string& problem);

}  // namespace sprat
