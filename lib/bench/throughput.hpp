#pragma once
// Law-B throughput on the packing of the LAMMPS peer (`sprat bench
// throughput`): particle-steps per second of World::step() on a dense packing
// equivalent to the one ../shared/peers/lammps/bench.sh times with
// `pair_style body/rounded/polygon`, so that both can be run side by side
// (scripts/bench_vs_lammps) and compared within one run (issue 7).
//
// The packing (same distribution as the peer's gen_polygons.py, not the same
// draws): N convex cores of 4–8 vertices on an ellipse of equal area to a
// disk of radius R0 = 0.5, aspect ratio 1–1.5, angular jitter ±30 % of the
// regular spacing, random orientation; sweep radius r = 0.1 R0; areal density
// 1; a jittered square grid of spacing 1.5 inside four walls. Units are the
// peer's LJ units taken as they are (sprat is scale free): k_n = 1e4, no
// friction (tangential "none": the peer's `mu` is not a Coulomb friction),
// no gravity.
// Law A (`law = "overlap_area"`, for `sprat bench speed`): the same cores,
// bare (radius 0), scaled about their centroid to the swept shape's area, the
// same model and preparation otherwise.
//
// Damping: LAMMPS applies −c_n v_n and −c_t v_t per contact point (c in
// force/velocity, c_n = 20, c_t = 5); sprat's is −m_eff (γ_n v_n n + γ_t v_t t)
// with m_eff = m_i m_j / (m_i + m_j). They coincide for a pair of mean mass:
// γ = c / m_eff with m_eff = m̄/2 (damping ratio c_n / 2√(k_n m_eff) ≈ 0.16).
// Time step: dt = t_c / 39 with t_c = π √(m_eff / k_n) (the peer's 5e-4 is
// t_c/39 for its packing; here dt comes out the same within a few %).
//
// Preparation (untimed, mirroring the peer's in.prep; walls instead of
// periodic boundaries, velocity Verlet, a drag −drag·v on every particle and
// spin in place of `fix viscous`):
//   1. the walls are held and the box and every centre are scaled affinely
//      towards the box centre until Φ = phi1 (over t1);
//   2. the box and every centre are dilated each step towards `pressure`
//      (the peer's Berendsen barostat, over t2);
//   3. the packing relaxes (over t3).
// The prepared packing is cached (a scene file under cache_dir, keyed by
// every setting of the preparation) so that repeated runs time the same state.
//
// Timed run: the packing with the walls held, the chosen scheme (default
// velocity Verlet, as the peer's fix nve/body), `warmup` untimed steps, then
// `steps` steps of World::step(). Contacts per particle: 2 × touching
// particle pairs / N (walls not counted; touching = some vertex within
// r_i + r_j of the other core, the criterion of the peer's contacts.py).
#include <cstdint>
#include <string>

#include "io/scene.hpp"
#include "world/world.hpp"

namespace sprat {

struct ThroughputSettings {
  std::size_t particles = 400;
  std::string law = "spheropolygon";  // or "overlap_area" (law A)
  int steps = 2000;        // timed steps
  int warmup = 200;        // untimed steps before them (contact table warm)
  std::string scheme = "verlet";
  int threads = 1;         // OpenMP threads of the timed run (World may thread pairs from 1024 on: N ≳ 350 here)
  std::uint64_t seed = 1;
  // Shapes (gen_polygons.py).
  double core_radius = 0.5;   // R0: the core's equal-area radius
  double radius_ratio = 0.1;  // sweep radius / R0
  double aspect_max = 1.5;
  double spacing = 1.5;       // of the initial grid
  double density = 1.0;       // areal
  // Contact model (model.inc).
  double k_n = 1e4;
  double c_n = 20.0, c_t = 5.0;  // LAMMPS damping coefficients, force/velocity
  double dt_fraction = 1.0 / 39.0;  // Δt / t_c
  // Preparation (in.prep).
  double phi1 = 0.78;
  double pressure = 20.0;  // N/m in 2D (the peer's Ptarget)
  double t1 = 8.0, t2 = 12.0, t3 = 4.0;
  double barostat_period = 1.0, barostat_modulus = 400.0;  // step 2 (the peer's press/berendsen)
  double drag = 0.5;       // force/velocity (the peer's fix viscous 0.5); spin: drag/m × I
  double interior_margin = 4.0;  // phi_interior leaves out a band of interior_margin · R0 along the walls
  std::string cache_dir;   // "" = no cache
};

struct ThroughputResult {
  std::size_t particles = 0;
  int steps = 0;
  std::string scheme;
  double dt = 0, contact_time = 0, gamma_n = 0, gamma_t = 0;
  double seconds = 0;                   // wall time of the timed steps
  double cpu_seconds = 0;               // CPU time of the process meanwhile (< seconds: the core was shared)
  double particle_steps_per_second = 0;
  double contacts_per_particle = 0;     // after the timed steps
  double contacts_per_particle_start = 0;
  double fraction_with_contact = 0;     // particles with ≥ 1 particle contact
  double points_per_contact = 0;        // vertex–edge points per touching pair
  double wall_contacts_per_particle = 0;
  double candidates_per_particle = 0;   // broad-phase pairs / N
  double phi = 0, pressure = 0;         // Φ (swept areas / box) and (σ1 + σ2)/2 of the packing
  double phi_interior = 0;              // Φ away from the walls (the walls' layers are looser)
  double kinetic_energy = 0;            // at the start of the timed run
  std::uint64_t neighbour_builds = 0;   // during the timed steps
  PhaseTimes phases;                    // of the timed steps
  double prepare_seconds = 0;           // 0 when the packing came from the cache
  std::string packing;                  // cache file ("" without a cache)
};

// The dilute starting scene: explicit particles on the grid, walls, the
// model above (gravity off, verlet, Δt set).
Scene throughput_scene(const ThroughputSettings& s);

// The prepared packing as a scene (from the cache when there). `prepare_seconds`
// receives the wall time spent preparing (0 from the cache), `path` the cache file.
Scene throughput_packing(const ThroughputSettings& s, double& prepare_seconds, std::string& path);

// Prepares (or loads) the packing and times the steps.
ThroughputResult run_throughput(const ThroughputSettings& s);

// `steps` steps of w timed (shared by `bench throughput` and `bench speed`):
// wall and CPU seconds, the phases and the neighbour builds meanwhile.
struct TimedSteps {
  double seconds = 0, cpu_seconds = 0;
  PhaseTimes phases;
  std::uint64_t neighbour_builds = 0;
};
TimedSteps time_steps(World& w, int steps);

}  // namespace sprat
