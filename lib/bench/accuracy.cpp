#include "bench/accuracy.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "io/sample_file.hpp"
#include "loading/protocol.hpp"
#include "measure/energy.hpp"
#include "world/world.hpp"

namespace sprat {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct Run {
  std::vector<Vec2> positions;
  double energy_change = 0, gamma = 0, seconds = 0;
  std::uint64_t steps = 0;
};

double trajectory_error(const Run& a, const Run& ref, double length) {
  double e = 0;
  for (std::size_t i = 0; i < a.positions.size(); ++i) e = std::max(e, (a.positions[i] - ref.positions[i]).norm());
  return e / length;
}

// --- hexagons -------------------------------------------------------------

constexpr double kHexagonTime = 2e-3;  // s; contact (from ≈ 0.6 ms) and separation within

Scene hexagon_scene(const std::string& scheme, double dt, double rtol) {
  Scene s;
  s.walls.enabled = false;
  s.gravity.enabled = false;
  s.contact.law = "spheropolygon";
  s.contact.tangential = "none";
  s.contact.gamma_n = s.contact.gamma_t = 0;
  s.integrator.scheme = scheme;
  s.integrator.dt = dt;
  s.integrator.dt_factor.reset();
  if (rtol > 0) s.integrator.rtol = rtol, s.integrator.atol = 1e-2 * rtol;
  auto hexagon = [](Vec2 centre, double phase) {
    std::vector<Vec2> v;
    for (int k = 0; k < 6; ++k) {
      const double a = phase + 2 * std::acos(-1.0) * k / 6;
      v.emplace_back(centre.x() + 0.005 * std::cos(a), centre.y() + 0.005 * std::sin(a));
    }
    return v;
  };
  ParticleSpec a, b;
  a.vertices = hexagon({0, 0}, 0.1), a.radius = 0.0005, a.velocity = {1.0, 0.2}, a.angular_velocity = 30;
  b.vertices = hexagon({0.0112, 0.004}, 0.4), b.radius = 0.0005, b.velocity = {-0.5, 0.0}, b.angular_velocity = -20;
  s.particles = {a, b};
  return s;
}

// A run takes well under a millisecond: repeated until 0.05 s have passed,
// the fastest repetition counts (the machine is shared).
Run run_hexagons(const std::string& scheme, double dt, double rtol) {
  Run r;
  r.seconds = INFINITY;
  double total = 0;
  std::optional<World> last;
  const auto steps = static_cast<std::uint64_t>(std::llround(kHexagonTime / dt));
  double e0 = 0;
  do {
    World w = World::from_scene(hexagon_scene(scheme, dt, rtol));
    e0 = energy_ledger(w).stored();
    const auto start = std::chrono::steady_clock::now();
    for (std::uint64_t k = 0; k < steps; ++k) w.step();
    const double s = seconds_since(start);
    r.seconds = std::min(r.seconds, s);
    total += s;
    last.emplace(std::move(w));
  } while (total < 0.05);
  const World& w = *last;
  r.steps = steps;
  r.energy_change = std::abs(energy_ledger(w).stored() - e0) / e0;
  r.positions = w.particles().position;
  return r;
}

// --- cycle49 ----------------------------------------------------------------

Run run_cycle(const Scene& prepared, const std::string& scheme, double dt, double rtol, double perturbation = 0) {
  Scene s = prepared;
  s.loading.perturbation = perturbation;
  s.integrator.scheme = scheme;
  s.integrator.dt = dt;
  if (rtol > 0) s.integrator.rtol = rtol, s.integrator.atol = 1e-2 * rtol;
  s.loading.cycles = 1;
  World w = World::from_scene(s);
  struct Last : CycleObserver {
    double gamma = 0;
    void cycle_done(const CycleRow& r, double, std::uint64_t) override { gamma = r.state.gamma; }
  } observer;
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t steps0 = w.steps();
  run_cycles(w, s, observer);
  Run r;
  r.seconds = seconds_since(start);
  r.steps = w.steps() - steps0;
  r.gamma = observer.gamma;
  r.positions = w.particles().position;
  return r;
}

struct Sweep {
  std::string scheme;
  std::vector<double> dt, rtol;  // one of them varies
};

}  // namespace

std::vector<WorkPrecisionPoint> run_accuracy(const AccuracySettings& settings, const AccuracyProgress& progress) {
  std::vector<WorkPrecisionPoint> out;
  auto add = [&](WorkPrecisionPoint p) {
    if (progress) progress(p);
    out.push_back(std::move(p));
  };
  const std::vector<std::string> fixed = {"gear5", "gear4", "verlet"};
  const std::vector<std::string> adaptive = {"cvode_adams", "cvode_bdf"};
  auto wanted = [&](const char* problem) {
    return std::count(settings.problems.begin(), settings.problems.end(), problem) > 0;
  };

  if (wanted("hexagons")) {
    const double length = 0.01;  // ℓ: the hexagons' size
    const Run ref = run_hexagons("cvode_adams", kHexagonTime / 256, 1e-13);
    for (const std::string& scheme : fixed)
      for (int k = 10; k <= 15; ++k) {
        const double dt = kHexagonTime / std::ldexp(1.0, k);
        const Run r = run_hexagons(scheme, dt, 0);
        add({"hexagons", scheme, dt, 0, r.seconds, r.steps / r.seconds, trajectory_error(r, ref, length),
             r.energy_change, 0});
      }
    for (const std::string& scheme : adaptive)
      for (int e = 4; e <= 12; ++e) {
        const double rtol = std::pow(10.0, -e);
        const double dt = kHexagonTime / 256;
        const Run r = run_hexagons(scheme, dt, rtol);
        add({"hexagons", scheme, dt, rtol, r.seconds, r.steps / r.seconds, trajectory_error(r, ref, length),
             r.energy_change, 0});
      }
  }
  // One load cycle of a prepared sample, every scheme against gear5 at Δt/16.
  auto cycle_problem = [&](const std::string& name, const Scene& scene) {
    World world = World::from_scene(scene);
    prepare_sample(world, scene);
    const Scene prepared = snapshot_scene(scene, world);
    const double length = scene.sample ? scene.sample->cell_size : 0.01;
    const double dt0 = world.dt();
    const Run ref = run_cycle(prepared, "gear5", dt0 / 16, 0);
    // The sensitivity floor: the reference run again from positions moved by
    // 1e-15 ℓ. A packing amplifies any difference (round-off included), so
    // trajectory errors at or below this one measure that, not the scheme.
    const Run floor = run_cycle(prepared, "gear5", dt0 / 16, 0, 1e-15);
    add({name, "floor", dt0 / 16, 0, floor.seconds, floor.steps / floor.seconds, trajectory_error(floor, ref, length),
         0, std::abs(floor.gamma - ref.gamma)});
    for (const std::string& scheme : fixed)
      for (double f : {1.0, 0.5, 0.25}) {
        const Run r = run_cycle(prepared, scheme, dt0 * f, 0);
        add({name, scheme, dt0 * f, 0, r.seconds, r.steps / r.seconds, trajectory_error(r, ref, length), 0,
             std::abs(r.gamma - ref.gamma)});
      }
    for (const std::string& scheme : adaptive)
      for (double rtol : {1e-4, 1e-5, 1e-6}) {
        const Run r = run_cycle(prepared, scheme, dt0, rtol);
        add({name, scheme, dt0, rtol, r.seconds, r.steps / r.seconds, trajectory_error(r, ref, length), 0,
             std::abs(r.gamma - ref.gamma)});
      }
  };
  if (wanted("cycle49")) cycle_problem("cycle49", settings.cycle_scene);
  if (wanted("cycle49b")) {
    Scene b = settings.cycle_scene;
    b.contact.law = "spheropolygon";
    if (b.sample) b.sample->radius = 0.05 * b.sample->cell_size;
    b.integrator.dt = 1e-6;
    b.integrator.dt_factor.reset();
    cycle_problem("cycle49b", b);
  }
  if (wanted("table1")) cycle_problem("table1", settings.table1_scene);
  return out;
}

std::vector<std::size_t> pareto_front(const std::vector<WorkPrecisionPoint>& points, const std::string& problem) {
  std::vector<std::size_t> idx;
  for (std::size_t k = 0; k < points.size(); ++k)
    if (points[k].problem == problem && points[k].scheme != "floor") idx.push_back(k);
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return points[a].seconds < points[b].seconds; });
  std::vector<std::size_t> front;
  double best = INFINITY;
  for (std::size_t k : idx)
    if (points[k].trajectory_error < best) {
      best = points[k].trajectory_error;
      front.push_back(k);
    }
  return front;
}

}  // namespace sprat
