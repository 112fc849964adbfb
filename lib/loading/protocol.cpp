#include "loading/protocol.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <fmt/format.h>

#include "io/csv.hpp"

namespace sprat {

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::uint64_t kCheckEvery = 200;      // steps between kinetic-energy checks
constexpr std::uint64_t kProgressEvery = 20000;  // steps between progress reports
constexpr std::uint64_t kBatch = 1000;           // most steps between two looks at a signal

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

int stop_rattlers(World& world) {
  Particles& P = world.particles();
  const std::vector<bool> free = touches_nothing(world);
  int stopped = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (!free[i]) continue;
    P.velocity[i] = Vec2::Zero();
    P.angular_velocity[i] = 0;
    ++stopped;
  }
  return stopped;
}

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
  // At rest: the kinetic energy of the grains and the walls stays below the
  // threshold at every step since the last check. One reading per check is
  // not enough: packing and walls breathe with a period of a few hundred
  // steps, and checks 200 steps apart can meet the same still phase each
  // time (small.toml: "at rest" below 7.8e-8 J, then 6e-7 J 200 steps into
  // the cycling).
  double peak = 0;  // since the last check
  const auto motion = [&] { return P.kinetic_energy() + W.kinetic_energy(); };
  const auto track = [&] { peak = std::max(peak, motion()); };
  const auto at_rest = [&] {
    const bool below = std::max(peak, motion()) < report.kinetic_threshold;
    peak = 0;
    return below;
  };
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
        track();
      },
      [&] { return rested = at_rest(); });
  // 3. Gravity off, relax again. A grain caged by its neighbours but held by
  // none (a rattler) bounces from wall to wall of its cage, damped only in
  // the moments it touches: left alone it is still at 0.1–0.3 mm/s when the
  // packing has come to rest, and the RVE's strain fit reads its flight as
  // a steady drift of the unloaded sample (Table-1 law A, at rest to 1e-11:
  // γ +1.1e-5 per cycle from two such grains, the median grain moving
  // 2.5e-12 m per cycle). At every check the grains touching nothing are
  // stopped, so a rattler comes to rest in its cage.
  world.set_gravity(Vec2::Zero());
  W.set_stress(p0, p0);
  bool rested_again = false;
  peak = 0;
  steps += run_until(world, kCheckEvery, max_relax, "relaxation", progress, [&](std::uint64_t) { track(); }, [&] {
    stop_rattlers(world);
    return rested_again = at_rest();
  });

  // 4. And once more at the end: within the kinetic-energy threshold free
  // grains can fly at mm/s (400 grains, law A: four at 0.7–2.6 mm/s, the
  // median grain 4e-7 m/s; the unloaded sample's γ then drifted 7e-5 in 10
  // cycles). Touching nothing, they exert no force on anything, and the paper
  // starts cycling when "the velocity of the polygons vanishes".
  report.rattlers_stopped = stop_rattlers(world);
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

RunInterrupted::RunInterrupted(int signal, std::filesystem::path checkpoint, std::uint64_t step, int cycle)
    : std::runtime_error(fmt::format("stopped by signal {} at step {} (cycle {})", signal, step, cycle)),
      signal_(signal),
      checkpoint_(std::move(checkpoint)) {}

namespace {

// The cycling phase as a resumable loop. Its state between two steps is the
// world, the strain reference, the ledger at the start of cycling and of the
// current cycle, and the step count k since cycling began: exactly what a
// checkpoint holds, next to the world and the output cursors.
class CyclicRun {
 public:
  CyclicRun(World& world, const Scene& scene, CycleObserver& observer, const ProgressFn& progress,
            const CheckpointSettings& checkpoints)
      : world_(world), scene_(scene), observer_(observer), progress_(progress), checkpoints_(checkpoints),
        dt_(world.dt()),
        per_cycle_(std::max<std::uint64_t>(1, steps_for(2 * scene.loading.period, dt_))),
        every_(static_cast<std::uint64_t>(scene.output.every)),
        cycles_(scene.loading.cycles) {}

  // A fresh run: perturbation, strain reference, walls released, gravity off.
  void begin() {
    const LoadingSettings& l = scene_.loading;
    if (l.perturbation > 0)
      perturb_positions(world_.particles(), l.perturbation * length_scale(scene_, world_.particles()),
                        l.perturbation_seed);
    ref_ = make_strain_reference(world_, 10.0 * length_scale(scene_, world_.particles()));
    Walls& W = world_.walls();
    W.hold_all(false);
    world_.set_gravity(Vec2::Zero());
    W.set_stress(l.p0, l.p0);
    // The integrator's history restarts from the forces of this state. A
    // world built from a prepared-sample file started its history with the
    // scene's gravity and unstressed walls (World::from_scene); a Gear
    // predictor carrying that acceleration for one step leaves a velocity of
    // order a·Δt behind it (the wall at p0 = 160 kPa: E_walls 1.2e-5 J and the
    // grains' E_kin 1.2e-4 J after 800 steps, 190 times the rest threshold,
    // against 7e-10 J and 6e-8 J cycling on from the preparation in memory).
    world_.initialise();
    step_start_ = world_.steps();
    ledger_start_ = energy_ledger(world_);
    cycle_ledger_ = energy_ledger(world_).since(ledger_start_);
    if (enabled()) write_checkpoint();
  }

  // cycles: the run's new length, else the one it had when the checkpoint was written.
  void restore(CheckpointReader& in, std::optional<int> cycles) {
    world_.restore(in);
    in.section("RUNS");
    in.get(ref_.position), in.get(ref_.rve);
    in.get(step_start_), in.get(k_), in.get(ledger_start_), in.get(cycle_ledger_), in.get(cycle_seconds_);
    if (in.get<std::uint64_t>() != per_cycle_) in.fail("its cycle length (steps per cycle) differs from the scene's");
    cycles_ = cycles.value_or(in.get<int>());
    observer_.restore(in);
    if (!in.at_end())
      in.fail("holds output state this scene does not write (the run started with [output] micro or vtk on?); the "
              "scene's [output] micro / vtk must be as when the run started");
  }

  // A file the run cannot write (disk full, folder gone) stops it: one more
  // checkpoint is attempted (it succeeds only if the output can still be
  // made durable), and the message says where to resume from.
  int cycles() const { return cycles_; }
  void run() {
    try {
      loop();
    } catch (const IoError& e) {
      if (!enabled()) throw;
      std::string outcome;
      try {
        outcome = "checkpoint written: " + write_checkpoint().string();
      } catch (const std::exception& again) {
        const auto newest = list_checkpoints(checkpoints_.run_dir);
        outcome = fmt::format("no new checkpoint ({}); {}", again.what(),
                              newest.empty() ? std::string("no checkpoint to resume from")
                                             : "the newest checkpoint is " + newest.front().string());
      }
      throw IoError(fmt::format("{}\nthe run stopped at step {}; {}; after fixing the cause: sprat ratchet --resume {}",
                                e.what(), world_.steps(), outcome, checkpoints_.run_dir.string()));
    }
  }

 private:
  void loop() {
    const std::uint64_t total = per_cycle_ * static_cast<std::uint64_t>(std::max(0, cycles_));
    Walls& W = world_.walls();
    const auto start = Clock::now();
    const std::uint64_t k_start = k_;
    auto cycle_start = Clock::now();
    while (k_ < total) {
      const int c = static_cast<int>(k_ / per_cycle_) + 1;
      // The steps up to the next sample, progress report or cycle end in one
      // advance (the threads stay in one region), at most kBatch of them so
      // that a signal is answered promptly.
      const std::uint64_t batch =
          std::min({total - k_, every_ - k_ % every_, kProgressEvery - k_ % kProgressEvery,
                    per_cycle_ - k_ % per_cycle_, kBatch});
      // Forces are evaluated at the end of the step: load at t + Δt.
      world_.advance(batch, [&](std::uint64_t j) {
        W.set_stress(scene_.loading.p0, cyclic_sigma2(scene_.loading, static_cast<double>(k_ + j + 1) * dt_));
      });
      k_ += batch;
      if (k_ % every_ == 0) observer_.sample(sample());
      if (progress_ && k_ % kProgressEvery == 0)
        progress_({"cycle", static_cast<double>(k_) / static_cast<double>(total), c, cycles_,
                   static_cast<double>(k_ - k_start) / seconds_since(start)});
      if (k_ % per_cycle_ == 0) {
        const Measurement end = sample();
        observer_.cycle_done({c, end, cycle_ledger_}, cycle_seconds_ + seconds_since(cycle_start), per_cycle_);
        cycle_ledger_ = end.energy;
        cycle_seconds_ = 0;
        cycle_start = Clock::now();
        if (enabled() && checkpoints_.every > 0 && c % checkpoints_.every == 0) write_checkpoint();
      }
      if (enabled() && checkpoints_.stop && *checkpoints_.stop != 0) {
        cycle_seconds_ += seconds_since(cycle_start);
        throw RunInterrupted(*checkpoints_.stop, write_checkpoint(), world_.steps(), c);
      }
    }
  }

  bool enabled() const { return !checkpoints_.run_dir.empty(); }

  // Rows carry the time and the energy flows since the first cycle began.
  Measurement sample() const {
    Measurement m = measure(world_, ref_);
    m.time = static_cast<double>(world_.steps() - step_start_) * dt_;
    m.energy = m.energy.since(ledger_start_);
    return m;
  }

  std::filesystem::path write_checkpoint() {
    world_.prepare_checkpoint();
    CheckpointWriter out;
    world_.save(out);
    out.section("RUNS");
    out.put(ref_.position), out.put(ref_.rve);
    out.put(step_start_), out.put(k_), out.put(ledger_start_), out.put(cycle_ledger_), out.put(cycle_seconds_);
    out.put(per_cycle_);
    out.put(cycles_);
    observer_.save(out);  // after the state: the files are durable before the checkpoint names their sizes
    create_folder(checkpoint_folder(checkpoints_.run_dir).string());
    std::filesystem::path path = checkpoint_path(checkpoints_.run_dir, world_.steps());
    out.commit(path);
    prune_checkpoints(checkpoints_.run_dir, checkpoints_.keep);
    return path;
  }

  World& world_;
  const Scene& scene_;
  CycleObserver& observer_;
  const ProgressFn& progress_;
  const CheckpointSettings& checkpoints_;
  const double dt_;
  const std::uint64_t per_cycle_, every_;
  StrainReference ref_;
  std::uint64_t step_start_ = 0;
  std::uint64_t k_ = 0;  // steps since cycling began
  EnergyLedger ledger_start_, cycle_ledger_;
  double cycle_seconds_ = 0;  // wall time of the current cycle before a resume (timing.csv)
  int cycles_;                // the run's length
};

}  // namespace

void run_cycles(World& world, const Scene& scene, CycleObserver& observer, const ProgressFn& progress,
                const CheckpointSettings& checkpoints) {
  CyclicRun run(world, scene, observer, progress, checkpoints);
  run.begin();
  run.run();
}

void resume_cycles(World& world, const Scene& scene, CycleObserver& observer, CheckpointReader& checkpoint,
                   std::optional<int> cycles, const ProgressFn& progress, const CheckpointSettings& checkpoints) {
  CyclicRun run(world, scene, observer, progress, checkpoints);
  run.restore(checkpoint, cycles);
  run.run();
}

}  // namespace sprat
