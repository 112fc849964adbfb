#pragma once
// Largest stable time step (`sprat bench stability`): for a scheme and a
// contact law, the largest factor f such that Δt = f · √(m_min/k_n) keeps a
// dense packing stable, found by bisection.
//
// What "stable" means here (one probe at one f):
//   the scene is run for `steps` steps with gravity off, the walls held where
//   they are and (by default) no damping and no friction, starting from the
//   packing's state plus random velocities whose kinetic energy equals the
//   packing's elastic energy (`kick`, so that every mode is excited from the
//   first step, not from round-off). The run is UNSTABLE as soon as any
//   particle or wall coordinate, velocity, force or torque is not finite, or
//   the energy E = kinetic + elastic exceeds `growth` × E(0), or the world's
//   own detector (World::step: a particle moving 0.1 of its size in a step)
//   throws; otherwise it is stable. The elastic energy is law B's potential Σ ½ k_n δ² (exact); law A
//   has no potential, so there it is the estimate Σ ½ f_n A/|C| over the
//   touching contacts (force times the overlap's mean depth A/|C|, A its area
//   and |C| the contact line's length, over two: exact for a face pressed
//   flat, 3/4 of the work for a corner in a face — a scale for the criterion,
//   not a ledger entry; measured: E/E(0) stays within 1e-3 over 2000 steps at
//   small Δt on the packing of `sprat bench stability`). Both are taken at
//   the last force evaluation, i.e. at the predicted positions, with the
//   kinetic energy at the corrected velocities.
//
// Gear schemes have no sharp limit on undamped contacts: on x'' = −ω² x their
// one-step map has a spectral radius slightly above 1 from ωΔt ≈ 0.31
// (gear5) and for every ωΔt (gear4, ≈ 1 + 6e-8 at ωΔt = 0.1, 1 + 7e-4 at
// 0.5; tests/test_stability.cpp), so the limit found is the Δt at which the
// slow growth reaches `growth` within `steps` steps, and falls with longer
// runs. Damping (the scene's γ_n) removes that growth in practice
// (`--as-scene`).
//
// Bisection: f = `start`, doubled while stable (up to `max_factor`) or halved
// while unstable (down to `min_factor`) until a stable f and an unstable f
// bracket the limit, then bisected until unstable/stable − 1 < `tolerance`.
// It assumes one limit (stable below, unstable above); a scheme with islands
// of stability is reported at one of its edges. The fixed step count makes
// the limit slightly run-length dependent: just above the limit the energy
// grows by a factor ≈ |λ|^(2·steps), λ the largest eigenvalue of the step.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "io/scene.hpp"
#include "world/world.hpp"

namespace sprat {

struct StabilitySettings {
  int steps = 2000;          // steps per probe
  double growth = 10.0;      // unstable once E > growth × E(0)
  double tolerance = 0.01;   // bisection ends when f_unstable / f_stable − 1 < tolerance
  double start = 0.1;        // first factor probed
  double min_factor = 1e-4;  // give up below / above these
  double max_factor = 100.0;
  bool undamped = true;      // γ_n = γ_t = 0 and tangential "none"; false keeps the scene's
  double kick = 1.0;         // random velocities with kinetic energy = kick × elastic energy (0: none)
  std::uint64_t seed = 1;    // of the random velocities
};

struct StabilityProbe {
  double factor = 0;
  bool stable = true;
  std::uint64_t steps = 0;     // steps run (fewer than settings.steps when it went unstable)
  double energy_ratio = 0;     // max E(t)/E(0) seen (∞ when a value was not finite)
  std::string reason;          // why unstable ("energy grew 10x at step 312", "non-finite ... at step ...")
};

struct StabilityBracket {
  double stable = 0;    // largest stable factor probed (0 if none)
  double unstable = 0;  // smallest unstable factor probed (0 if none)
  int probes = 0;
};

struct StabilityResult {
  std::string scheme, law;
  double factor = 0;           // largest stable f found
  double unstable_factor = 0;  // smallest unstable f found
  double time_unit = 0;        // √(m_min/k_n), s
  std::size_t particles = 0;
  std::vector<StabilityProbe> probes;
};

// The energy of the criterion: kinetic (particles and walls) + elastic (see above).
double stability_energy(const World& world, const ContactSettings& contact);

// The scene one probe runs: scheme and dt_factor set, gravity off, and
// without damping and friction when settings.undamped.
Scene stability_scene(const Scene& scene, const std::string& scheme, double factor, const StabilitySettings& s);

// One probe of `scene` (explicit particles; its [integrator] scheme) at Δt = factor · √(m_min/k_n).
StabilityProbe probe_stability(const Scene& scene, double factor, const StabilitySettings& s);

// The first non-finite value of a world's state ("non-finite velocity of
// particle 3", "non-finite state of wall 1"), or "" when all are finite.
std::string non_finite(const World& w);

// The bracketing and bisection above, on any predicate stable(f).
StabilityBracket bisect_stability_limit(const std::function<bool(double)>& stable, const StabilitySettings& s);

// Largest stable factor of `scene` (explicit particles) for its scheme and law.
StabilityResult largest_stable_dt(const Scene& scene, const StabilitySettings& s);

// A dense packing for `law` from a scene with a [sample]: the Voronoi sample
// (law B grains eroded and swept by compare.radius · ℓ, as in `sprat
// compare`) prepared by the scene's protocol (deposition, compression to p0,
// relaxation), at Δt = min(the scene's Δt, 0.05 √(m_min/k_n)) so that the
// preparation itself is stable for either law. Returned as explicit
// particles, walls and springs (a prepared-sample scene). A scene with
// explicit particles is returned unchanged.
Scene dense_packing(const Scene& scene, const std::string& law);

// The table: every scheme × every law (the packing prepared once per law).
// A scene with explicit particles gives only its own law.
std::vector<StabilityResult> stability_table(const Scene& scene, const std::vector<std::string>& schemes,
                                             const StabilitySettings& s);

}  // namespace sprat
