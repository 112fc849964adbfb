#include "bench.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "bench/accuracy.hpp"
#include "bench/speed.hpp"
#include "bench/stability.hpp"
#include "bench/throughput.hpp"
#include "io/csv.hpp"
#include "io/sample_file.hpp"
#include "io/scene.hpp"

namespace sprat::app {

namespace {

// The default scene: tests/data/small.toml's 7 × 7 Voronoi sample (seed 3)
// with its short preparation, Table 1 otherwise.
Scene small_sample() {
  Scene s;
  s.source = "<built-in 7x7 sample>";
  SampleSettings sample;
  sample.cells_x = 7;
  sample.cells_y = 7;
  sample.seed = 3;
  s.sample = sample;
  s.preparation.deposition_time = 0.01;
  s.preparation.ramp_time = 0.005;
  s.preparation.max_time = 0.05;
  s.preparation.kinetic_threshold = 1e-8;
  return s;
}

const std::vector<std::string> kSchemes{"gear5", "gear4", "verlet"};  // the fixed-step schemes

// The folder of prepared packings: --cache, else $TMPDIR/sprat-throughput
// (or /tmp/...); "none": no cache ("").
std::string packing_cache(const std::string& option) {
  std::string cache = option;
  if (cache.empty()) {
    const char* tmp = std::getenv("TMPDIR");
    cache = std::string(tmp && *tmp ? tmp : "/tmp") + "/sprat-throughput";
  }
  if (cache == "none") cache.clear();
  return cache;
}

}  // namespace

CLI::App* add_bench_stability(CLI::App& bench, BenchOptions& o) {
  auto* c = bench.add_subcommand(
      "stability", "largest stable time step per scheme and contact law, in units of sqrt(m_min/k_n), by bisection "
                   "on a dense packing");
  c->add_option("scene", o.scene,
                "scene file: a [sample] (prepared once per law) or a prepared sample with explicit particles (its "
                "own law only); default: a built-in 7x7 sample");
  c->add_option("--steps", o.steps, "steps per probe (default 2000)")->check(CLI::PositiveNumber);
  c->add_option("--tolerance", o.tolerance, "relative width of the final bracket (default 0.01)")
      ->check(CLI::PositiveNumber);
  c->add_flag("--as-scene", o.as_scene, "keep the scene's damping and friction (default: undamped, frictionless)");
  c->add_flag("--json", o.json, "print the results as JSON");
  c->add_flag("-v,--verbose", o.verbose, "print every probe (factor, steps run, largest energy ratio, why unstable)");
  return c;
}

int bench_stability(const BenchOptions& o) {
  const Scene scene = o.scene.empty() ? small_sample() : load_scene(o.scene);
  StabilitySettings s;
  s.steps = o.steps;
  s.tolerance = o.tolerance;
  s.undamped = !o.as_scene;
  const std::vector<StabilityResult> results = stability_table(scene, kSchemes, s);

  if (o.verbose)
    for (const StabilityResult& r : results)
      for (const StabilityProbe& p : r.probes)
        std::cerr << fmt::format("{:<7} {:<14} f = {:<10.5g} {:<9} {:>6} steps, max E/E0 = {:<10.4g} {}\n", r.scheme,
                                 r.law, p.factor, p.stable ? "stable" : "unstable", p.steps, p.energy_ratio, p.reason);
  if (o.json) {
    std::string rows;
    for (const StabilityResult& r : results) {
      if (!rows.empty()) rows += ", ";
      rows += fmt::format(
          "{{\"scheme\": \"{}\", \"law\": \"{}\", \"factor\": {}, \"unstable_factor\": {}, \"time_unit\": {}, "
          "\"dt\": {}, \"particles\": {}, \"probes\": {}}}",
          r.scheme, r.law, r.factor, r.unstable_factor, r.time_unit, r.factor * r.time_unit, r.particles,
          r.probes.size());
    }
    std::cout << fmt::format("{{\"scene\": \"{}\", \"steps\": {}, \"growth\": {}, \"tolerance\": {}, "
                             "\"undamped\": {}, \"results\": [{}]}}\n",
                             scene.source, s.steps, s.growth, s.tolerance, s.undamped, rows);
    return 0;
  }
  std::vector<std::string> laws;
  for (const StabilityResult& r : results)
    if (std::find(laws.begin(), laws.end(), r.law) == laws.end()) laws.push_back(r.law);
  std::cout << fmt::format(
      "largest stable dt / sqrt(m_min/k_n) on {} ({}; {} steps per probe; unstable: energy x{:g} or non-finite; "
      "bracket to {:g} %)\n",
      scene.source, s.undamped ? "undamped, frictionless" : "the scene's damping and friction", s.steps, s.growth,
      100 * s.tolerance);
  std::cout << fmt::format("{:<8}", "scheme");
  for (const std::string& law : laws) std::cout << fmt::format(" {:>24}", law);
  std::cout << "\n";
  for (const std::string& scheme : kSchemes) {
    std::cout << fmt::format("{:<8}", scheme);
    for (const std::string& law : laws)
      for (const StabilityResult& r : results)
        if (r.scheme == scheme && r.law == law)
          std::cout << fmt::format(" {:>24}", r.unstable_factor > 0 ? fmt::format("{:.3f} (<{:.3f})", r.factor,
                                                                                   r.unstable_factor)
                                                                     : fmt::format(">= {:.3f}", r.factor));
    std::cout << "\n";
  }
  for (const std::string& law : laws)
    for (const StabilityResult& r : results)
      if (r.law == law) {
        std::cout << fmt::format("{}: {} particles, sqrt(m_min/k_n) = {:.4g} s\n", law, r.particles, r.time_unit);
        break;
      }
  return 0;
}

CLI::App* add_bench_accuracy(CLI::App& bench, AccuracyOptions& o) {
  auto* c = bench.add_subcommand("accuracy", "work-precision: wall time against error for every scheme and time step "
                                             "(or tolerance) on reference problems");
  c->add_option("--out", o.out, "folder for workprecision.csv (default out/bench)");
  c->add_option("--problem", o.problems,
                "hexagons, cycle49 (law A), cycle49b (law B), table1 (400 grains, hours) (default: the first three)")
      ->check(CLI::IsMember({"hexagons", "cycle49", "cycle49b", "table1"}));
  c->add_option("--table1", o.table1, "scene of problem table1 (default validation/scenes/table1.toml)");
  c->add_flag("--force", o.force, "overwrite an existing workprecision.csv");
  return c;
}

int bench_accuracy(const AccuracyOptions& o) {
  const std::string path = o.out + "/workprecision.csv";
  if (!o.force && std::filesystem::exists(path))
    throw SceneError(path + " exists: pass --force to overwrite it");
  create_folder(o.out);
  AccuracySettings settings;
  settings.cycle_scene = small_sample();
  settings.cycle_scene.loading.period = 0.005;  // tests/data/small.toml's short cycle
  settings.cycle_scene.output.every = 200;
  settings.problems = o.problems;
  if (std::count(o.problems.begin(), o.problems.end(), "table1")) settings.table1_scene = load_scene(o.table1);
  std::cout << fmt::format("{:<9} {:<12} {:>10} {:>8} {:>10} {:>12} {:>11} {:>11}\n", "problem", "scheme", "dt", "rtol",
                           "seconds", "traj err/l", "energy err", "gamma err");
  const std::vector<WorkPrecisionPoint> points = run_accuracy(settings, [](const WorkPrecisionPoint& p) {
    std::cout << fmt::format("{:<9} {:<12} {:>10.4g} {:>8.0e} {:>10.4g} {:>12.4g} {:>11.4g} {:>11.4g}\n", p.problem,
                             p.scheme, p.dt, p.rtol, p.seconds, p.trajectory_error, p.energy_error, p.gamma_error)
              << std::flush;
  });
  std::string csv = "problem,scheme,dt,rtol,seconds,steps_per_second,trajectory_error,energy_error,gamma_error\n";
  for (const WorkPrecisionPoint& p : points)
    csv += fmt::format("{},{},{},{},{},{},{},{},{}\n", p.problem, p.scheme, p.dt, p.rtol, p.seconds, p.steps_per_second,
                       p.trajectory_error, p.energy_error, p.gamma_error);
  write_text_file(path, csv);
  for (const std::string& problem : o.problems) {
    std::cout << fmt::format("Pareto front, {} (fastest first; no other run is both faster and more accurate):\n",
                             problem);
    for (std::size_t k : pareto_front(points, problem)) {
      const WorkPrecisionPoint& p = points[k];
      std::cout << fmt::format("  {:<12} dt {:.4g}{}  {:.4g} s  error {:.3g} l\n", p.scheme, p.dt,
                               p.rtol > 0 ? fmt::format(" rtol {:.0e}", p.rtol) : "", p.seconds, p.trajectory_error);
    }
  }
  std::cout << "wrote " << path << " (plot: validation/plot_workprecision.py " << path << ")\n";
  return 0;
}

CLI::App* add_bench_throughput(CLI::App& bench, ThroughputOptions& o) {
  auto* c = bench.add_subcommand("throughput", "law-B particle-steps/s on a dense packing equivalent to the LAMMPS "
                                               "body/rounded/polygon peer's (contacts per particle, phase split)");
  c->add_option("--particles", o.particles, "number of particles; repeat for several packings (default 400)")
      ->check(CLI::Range(std::size_t{2}, std::size_t{100000000}));
  c->add_option("--steps", o.steps, "timed steps (default 2000)")->check(CLI::PositiveNumber);
  c->add_option("--warmup", o.warmup, "untimed steps before them (default 200)")->check(CLI::NonNegativeNumber);
  c->add_option("--scheme", o.scheme, "integrator of the timed steps (default verlet, as LAMMPS' fix nve/body)")
      ->check(CLI::IsMember({"verlet", "gear4", "gear5"}));
  c->add_option("--seed", o.seed, "seed of the shapes and the grid (default 1)");
  c->add_option("--pressure", o.pressure, "the preparation's target pressure (default 20, the peer's Ptarget)")
      ->check(CLI::PositiveNumber);
  c->add_option("--cache", o.cache,
                "folder of the prepared packings (default $TMPDIR/sprat-throughput or /tmp/sprat-throughput; "
                "\"none\": prepare every time)");
  c->add_flag("--json", o.json, "print one JSON object per packing");
  return c;
}

int bench_throughput(const ThroughputOptions& o) {
  const std::string cache = packing_cache(o.cache);
  if (!o.json)
    std::cout << fmt::format("# law B (spheropolygon, tangential none, viscous damping), {}, walls held, 1 thread; "
                             "the LAMMPS peer's packing (lib/bench/throughput.hpp)\n",
                             o.scheme)
              << fmt::format("{:<6} {:>6} {:>9} {:>8} {:>12} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6}  {}\n", "N",
                             "steps", "dt", "seconds", "psteps_per_s", "z", "frac", "pts/c", "phi", "phi_in", "p",
                             "builds",
                             "predict/neighbours/forces/correct %");
  for (std::size_t n : o.particles) {
    ThroughputSettings s;
    s.particles = n;
    s.steps = o.steps;
    s.warmup = o.warmup;
    s.scheme = o.scheme;
    s.seed = o.seed;
    s.pressure = o.pressure;
    s.cache_dir = cache;
    const ThroughputResult r = run_throughput(s);
    std::cerr << (r.prepare_seconds > 0 ? fmt::format("# N={}: packing prepared in {:.1f} s (untimed){}\n", n,
                                                      r.prepare_seconds,
                                                      r.packing.empty() ? "" : ", cached in " + r.packing)
                                        : fmt::format("# N={}: packing from {}\n", n, r.packing));
    const PhaseTimes& t = r.phases;
    const double other = std::max(0.0, r.seconds - t.total());
    if (o.json) {
      std::cout << fmt::format(
          "{{\"law\": \"spheropolygon\", \"scheme\": \"{}\", \"n\": {}, \"threads\": 1, \"steps\": {}, \"warmup\": {}, "
          "\"dt\": {}, \"contact_time\": {}, \"gamma_n\": {}, \"gamma_t\": {}, \"seconds\": {}, \"cpu_seconds\": {}, "
          "\"particle_steps_per_s\": {}, \"contacts_per_particle\": {}, \"contacts_per_particle_start\": {}, "
          "\"fraction_with_contact\": {}, \"points_per_contact\": {}, \"wall_contacts_per_particle\": {}, "
          "\"candidates_per_particle\": {}, \"phi\": {}, \"phi_interior\": {}, \"pressure\": {}, \"kinetic_energy\": {}, "
          "\"neighbour_builds\": {}, \"phases\": {{\"predict\": {}, \"neighbours\": {}, \"forces\": {}, "
          "\"correct\": {}, \"other\": {}}}, \"prepare_seconds\": {}, \"packing\": \"{}\"}}\n",
          r.scheme, r.particles, r.steps, s.warmup, r.dt, r.contact_time, r.gamma_n, r.gamma_t, r.seconds,
          r.cpu_seconds, r.particle_steps_per_second, r.contacts_per_particle, r.contacts_per_particle_start,
          r.fraction_with_contact, r.points_per_contact, r.wall_contacts_per_particle, r.candidates_per_particle,
          r.phi, r.phi_interior, r.pressure, r.kinetic_energy, r.neighbour_builds, t.predict, t.neighbours, t.forces, t.correct,
          other, r.prepare_seconds, r.packing);
    } else {
      const double pc = r.seconds > 0 ? 100.0 / r.seconds : 0.0;
      std::cout << fmt::format(
          "{:<6} {:>6} {:>9.3e} {:>8.3f} {:>12.4g} {:>6.3f} {:>6.3f} {:>6.2f} {:>6.3f} {:>6.3f} {:>6.3g} {:>6}  "
          "{:.1f}/{:.1f}/{:.1f}/{:.1f} (other {:.1f}), cpu {:.0f} %\n",
          r.particles, r.steps, r.dt, r.seconds, r.particle_steps_per_second, r.contacts_per_particle,
          r.fraction_with_contact, r.points_per_contact, r.phi, r.phi_interior, r.pressure, r.neighbour_builds, pc * t.predict,
          pc * t.neighbours, pc * t.forces, pc * t.correct, pc * other, pc * r.cpu_seconds);
    }
    std::cout << std::flush;
  }
  return 0;
}

CLI::App* add_bench_speed(CLI::App& bench, SpeedOptions& o) {
  auto* c = bench.add_subcommand("speed", "particle-steps/s per contact law, size and thread count on dense packings, "
                                          "with the phase split and the memory per particle; writes speed.csv");
  c->add_option("--n", o.sizes, "particles; repeat for several (default 400 1600 6400 25600)")
      ->check(CLI::Range(std::size_t{2}, std::size_t{100000000}));
  c->add_option("--law", o.laws, "overlap_area and/or spheropolygon (default: both)")
      ->check(CLI::IsMember({"overlap_area", "spheropolygon"}));
  c->add_option("--threads", o.threads, "OpenMP threads; repeat for several (default 1 2)")->check(CLI::Range(1, 256));
  c->add_option("--steps", o.steps, "timed steps per case (default 2e6 / N, at least 50)")->check(CLI::PositiveNumber);
  c->add_option("--warmup", o.warmup, "untimed steps before them (default steps / 10, at least 20)")
      ->check(CLI::PositiveNumber);
  c->add_option("--scheme", o.scheme, "integrator (default verlet)")->check(CLI::IsMember({"verlet", "gear4", "gear5"}));
  c->add_option("--out", o.out, "folder for speed.csv (default out/bench)");
  c->add_option("--cache", o.cache, "folder of the prepared packings (as for bench throughput; \"none\": prepare every time)");
  c->add_option("--tile", o.tile,
                 "N = tile · k² (k ≥ 2) are k × k copies of the tile-particle packing (default 1600; 0: prepare every N)")
      ->check(CLI::Range(std::size_t{0}, std::size_t{100000000}));
  c->add_flag("--quick", o.quick, "a smoke run: N = 400 and 1600, 200 steps (unless --n / --steps are given)");
  c->add_flag("--json", o.json, "print one JSON object per case instead of the table");
  return c;
}

int bench_speed(const SpeedOptions& o) {
  SpeedSettings s;
  s.sizes = o.sizes;
  s.laws = o.laws;
  s.threads = o.threads;
  s.steps = o.steps;
  s.warmup = o.warmup;
  s.scheme = o.scheme;
  s.tile = o.tile;
  s.cache_dir = packing_cache(o.cache);
  if (o.quick) {
    if (o.sizes == SpeedOptions{}.sizes) s.sizes = {400, 1600};
    if (o.steps == 0) s.steps = 200;
  }
  create_folder(o.out);
  const std::string path = o.out + "/speed.csv";
  if (!o.json)
    std::cout << fmt::format("# {}, walls held, the LAMMPS peer's packings (lib/bench/speed.hpp); phases in % of the "
                             "timed wall time\n",
                             s.scheme)
              << fmt::format("{:<14} {:>6} {:>3} {:>6} {:>12} {:>8} {:>6} {:>6} {:>6}  {:<24} {:>8} {:>8}\n", "law",
                             "N", "thr", "steps", "psteps_per_s", "us/step", "z", "builds", "cpu%",
                             "predict/nbrs/forces/corr", "B/part", "table");
  const std::vector<SpeedCase> cases = run_speed(s, [&](const SpeedCase& c) {
    const PhaseTimes& t = c.phases;
    const double other = std::max(0.0, c.seconds - t.total());
    if (o.json) {
      std::cout << fmt::format(
          "{{\"law\": \"{}\", \"scheme\": \"{}\", \"n\": {}, \"threads\": {}, \"steps\": {}, \"warmup\": {}, "
          "\"seconds\": {}, \"cpu_seconds\": {}, \"particle_steps_per_s\": {}, \"contacts_per_particle\": {}, "
          "\"candidates_per_particle\": {}, \"neighbour_builds\": {}, \"phases\": {{\"predict\": {}, "
          "\"neighbours\": {}, \"forces\": {}, \"correct\": {}, \"other\": {}}}, \"bytes_per_particle\": {}, "
          "\"table_bytes_per_particle\": {}, \"tiled\": {}}}\n",
          c.law, c.scheme, c.n, c.threads, c.steps, c.warmup, c.seconds, c.cpu_seconds, c.particle_steps_per_second,
          c.contacts_per_particle, c.candidates_per_particle, c.neighbour_builds, t.predict, t.neighbours, t.forces,
          t.correct, other, c.bytes_per_particle, c.table_bytes_per_particle, c.tiled);
    } else {
      const double pc = c.seconds > 0 ? 100.0 / c.seconds : 0.0;
      std::cout << fmt::format(
          "{:<14} {:>6} {:>3} {:>6} {:>12.4g} {:>8.1f} {:>6.3f} {:>6} {:>6.0f}  {:<24} {:>8.0f} {:>8.0f}\n", c.law, c.n,
          c.threads, c.steps, c.particle_steps_per_second, 1e6 * c.seconds / c.steps, c.contacts_per_particle,
          c.neighbour_builds, pc * c.cpu_seconds,
          fmt::format("{:.0f}/{:.0f}/{:.0f}/{:.0f}", pc * t.predict, pc * t.neighbours, pc * t.forces, pc * t.correct),
          c.bytes_per_particle, c.table_bytes_per_particle);
    }
    std::cout << std::flush;
  });
  write_text_file(path, speed_csv(cases));
  if (!o.json) std::cout << "wrote " << path << "\n";
  return 0;
}

}  // namespace sprat::app
