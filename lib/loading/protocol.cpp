#include "loading/protocol.hpp"

#include <chrono>
#include <cmath>
#include <numbers>
#include <random>

#include <fmt/format.h>

namespace sprat {

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::uint64_t kCheckEvery = 200;      // steps between kinetic-energy checks
constexpr std::uint64_t kProgressEvery = 20000;  // steps between progress reports

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Runs until `done()` holds (checked every kCheckEvery steps) or `max_steps`.
template <class Before, class Done>
std::uint64_t run_until(World& world, std::uint64_t min_steps, std::uint64_t max_steps, const char* phase,
                        const ProgressFn& progress, Before before_step, Done done) {
  const auto start = Clock::now();
  std::uint64_t k = 0;
  for (; k < max_steps; ++k) {
    if (k >= min_steps && k % kCheckEvery == 0 && done()) break;
    before_step(k);
    world.step();
    if (progress && (k + 1) % kProgressEvery == 0)
      progress({phase, static_cast<double>(k + 1) / static_cast<double>(max_steps), 0, 0,
                static_cast<double>(k + 1) / seconds_since(start)});
  }
  return k;
}

std::uint64_t steps_for(double time, double dt) { return static_cast<std::uint64_t>(std::llround(time / dt)); }

}  // namespace

double length_scale(const Scene& scene, const Particles& particles) {
  if (scene.particles.empty() && scene.sample) return scene.sample->cell_size;
  return std::sqrt(particles.total_area() / static_cast<double>(std::max<std::size_t>(1, particles.size())));
}

PreparationReport prepare_sample(World& world, const Scene& scene, const ProgressFn& progress) {
  if (!world.has_walls()) throw std::invalid_argument("sample preparation needs walls ([walls] enabled = true)");
  const PreparationSettings& s = scene.preparation;
  const double p0 = scene.loading.p0;
  const double dt = world.dt();
  Particles& P = world.particles();
  Walls& W = world.walls();
  const double mean_area = P.total_area() / static_cast<double>(P.size());
  PreparationReport report;
  report.kinetic_threshold = s.kinetic_threshold * static_cast<double>(P.size()) * p0 * mean_area;
  const auto at_rest = [&] { return P.kinetic_energy() < report.kinetic_threshold; };
  const auto nothing = [](std::uint64_t) {};
  const Vec2 g = scene.gravity.enabled ? scene.gravity.g : Vec2::Zero();
  const std::uint64_t max_relax = steps_for(s.max_time, dt);

  // 1. Gravity deposition inside the held box.
  W.hold_all(true);
  W.set_stress(0, 0);
  world.set_gravity(g);
  std::uint64_t steps = run_until(world, 0, steps_for(s.deposition_time, dt), "deposition", progress, nothing,
                                  [] { return false; });
  // 2. Isotropic compression: the stress ramps to p0, then the sample relaxes.
  W.hold_all(false);
  const std::uint64_t ramp = std::max<std::uint64_t>(1, steps_for(s.ramp_time, dt));
  bool rested = false;
  steps += run_until(
      world, ramp, ramp + max_relax, "compression", progress,
      [&](std::uint64_t k) {
        const double sigma = p0 * std::min(1.0, static_cast<double>(k + 1) / static_cast<double>(ramp));
        W.set_stress(sigma, sigma);
      },
      [&] { return rested = at_rest(); });
  // 3. Gravity off, relax again.
  world.set_gravity(Vec2::Zero());
  W.set_stress(p0, p0);
  bool rested_again = false;
  steps += run_until(world, kCheckEvery, max_relax, "relaxation", progress, nothing,
                     [&] { return rested_again = at_rest(); });

  report.steps = steps;
  report.time = world.time();
  report.kinetic_energy = P.kinetic_energy();
  report.converged = rested && rested_again;
  report.final_state = measure(world, make_strain_reference(world, 0.0));
  return report;
}

double cyclic_sigma2(const LoadingSettings& l, double t) {
  const double sign = l.mode == "increase" ? 1.0 : -1.0;
  return l.p0 + sign * 0.5 * l.amplitude * l.p0 * (1.0 - std::cos(std::numbers::pi * t / l.period));
}

std::string loading_formula(const LoadingSettings& l) {
  return fmt::format("sigma1 = p0; sigma2(t) = p0 {} (amplitude*p0/2) * (1 - cos(pi*t/period)); one cycle = 2*period",
                     l.mode == "increase" ? "+" : "-");
}

namespace {
// Moves every particle by size · (u, v), u, v uniform in [−1, 1]: 53-bit
// uniforms taken straight from the generator's bits, so the same seed gives
// the same displacements with any standard library.
void perturb_positions(Particles& p, double size, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&] { return 2.0 * static_cast<double>(rng() >> 11) * 0x1p-53 - 1.0; };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double u = uniform(), v = uniform();
    p.position[i] += size * Vec2(u, v);
  }
}
}  // namespace

void run_cycles(World& world, const Scene& scene, CycleObserver& observer, const ProgressFn& progress) {
  const LoadingSettings& l = scene.loading;
  const double dt = world.dt();
  const std::uint64_t per_cycle = std::max<std::uint64_t>(1, steps_for(2 * l.period, dt));
  const auto every = static_cast<std::uint64_t>(scene.output.every);
  if (l.perturbation > 0) perturb_positions(world.particles(), l.perturbation * length_scale(scene, world.particles()),
                                            l.perturbation_seed);
  const StrainReference ref = make_strain_reference(world, 10.0 * length_scale(scene, world.particles()));
  Walls& W = world.walls();
  W.hold_all(false);
  world.set_gravity(Vec2::Zero());
  W.set_stress(l.p0, l.p0);
  const std::uint64_t step_start = world.steps();
  const EnergyLedger ledger_start = energy_ledger(world);
  // Rows carry the time and the energy flows since the first cycle began.
  const auto sample = [&] {
    Measurement m = measure(world, ref);
    m.time = static_cast<double>(world.steps() - step_start) * dt;
    m.energy = m.energy.since(ledger_start);
    return m;
  };
  const auto start = Clock::now();
  std::uint64_t k = 0;
  EnergyLedger cycle_ledger = energy_ledger(world).since(ledger_start);
  for (int c = 1; c <= l.cycles; ++c) {
    const auto cycle_start = Clock::now();
    for (std::uint64_t s = 0; s < per_cycle; ++s, ++k) {
      // Forces are evaluated at the end of the step: load at t + Δt.
      W.set_stress(l.p0, cyclic_sigma2(l, static_cast<double>(k + 1) * dt));
      world.step();
      if ((k + 1) % every == 0) observer.sample(sample());
      if (progress && (k + 1) % kProgressEvery == 0) {
        const double total = static_cast<double>(per_cycle) * l.cycles;
        progress({"cycle", static_cast<double>(k + 1) / total, c, l.cycles,
                  static_cast<double>(k + 1) / seconds_since(start)});
      }
    }
    const Measurement end = sample();
    observer.cycle_done({c, end, cycle_ledger}, seconds_since(cycle_start), per_cycle);
    cycle_ledger = end.energy;
  }
}

}  // namespace sprat
