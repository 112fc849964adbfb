#include "bench/speed.hpp"

#include <malloc.h>
#include <omp.h>

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "bench/throughput.hpp"

namespace sprat {

namespace {

// Heap bytes in use (glibc's mallinfo2: arena blocks in use + mmapped
// blocks). Unlike the resident set it does not depend on whether freed pages
// of an earlier case are reused.
double heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return static_cast<double>(m.uordblks) + static_cast<double>(m.hblkhd);
}

// k with n = tile · k², k ≥ 2, or 0.
std::size_t tiles_per_side(std::size_t n, std::size_t tile) {
  if (tile == 0 || n <= tile || n % tile != 0) return 0;
  const std::size_t copies = n / tile;  // exact: n % tile == 0
  const auto k = static_cast<std::size_t>(std::llround(std::sqrt(static_cast<double>(copies))));
  return k * k * tile == n ? k : 0;
}

// k × k copies of a prepared packing side by side, one box around them all.
Scene tiled(const Scene& base, std::size_t k) {
  const std::array<double, 4> w = *base.walls.position;  // left, right, bottom, top
  const double dx = w[1] - w[0], dy = w[3] - w[2];
  Scene out = base;
  out.particles.clear();
  out.contacts.clear();  // frictionless packings store no springs
  out.particles.reserve(base.particles.size() * k * k);
  for (std::size_t b = 0; b < k; ++b)
    for (std::size_t a = 0; a < k; ++a) {
      const Vec2 shift(static_cast<double>(a) * dx, static_cast<double>(b) * dy);
      for (ParticleSpec p : base.particles) {
        for (Vec2& v : p.vertices) v += shift;
        out.particles.push_back(std::move(p));
      }
    }
  out.walls.position = std::array<double, 4>{w[0], w[0] + static_cast<double>(k) * dx, w[2],
                                             w[2] + static_cast<double>(k) * dy};
  out.source = fmt::format("{} tiled {}x{}", base.source, k, k);
  return out;
}

double touching_per_particle(const World& w) {
  std::size_t pairs = 0;
  for (const PairContact& c : w.contacts().pairs()) pairs += c.state.touching ? 1 : 0;
  return 2.0 * static_cast<double>(pairs) / static_cast<double>(w.particles().size());
}

SpeedCase run_case(const Scene& packing, const SpeedSettings& s, const std::string& law, std::size_t n, int threads,
                   bool was_tiled) {
  SpeedCase r;
  r.law = law;
  r.scheme = s.scheme;
  r.n = n;
  r.threads = threads;
  r.tiled = was_tiled;
  r.steps = s.steps > 0 ? s.steps : std::max(50, static_cast<int>(2e6 / static_cast<double>(n)));
  r.warmup = s.warmup > 0 ? s.warmup : std::max(20, r.steps / 10);
  Scene run = packing;
  run.integrator.scheme = s.scheme;
  omp_set_num_threads(threads);
  const double heap0 = heap_in_use();
  World w = World::from_scene(run);
  w.walls().hold_all(true);
  w.initialise();
  w.advance(static_cast<std::uint64_t>(r.warmup));
  const double heap1 = heap_in_use();
  const auto nd = static_cast<double>(n);
  r.bytes_per_particle = heap1 > heap0 ? (heap1 - heap0) / nd : 0.0;
  r.table_bytes_per_particle = (static_cast<double>(w.contacts().pairs().size()) * sizeof(PairContact) +
                                static_cast<double>(w.contacts().walls().size()) * sizeof(ContactState)) /
                               nd;

  const TimedSteps timed = time_steps(w, r.steps);
  r.seconds = timed.seconds;
  r.cpu_seconds = timed.cpu_seconds;
  r.phases = timed.phases;
  r.neighbour_builds = timed.neighbour_builds;
  r.particle_steps_per_second = r.seconds > 0 ? nd * static_cast<double>(r.steps) / r.seconds : 0.0;
  r.contacts_per_particle = touching_per_particle(w);
  r.candidates_per_particle = static_cast<double>(w.contacts().pairs().size()) / nd;
  return r;
}

}  // namespace

Scene speed_packing(const SpeedSettings& s, const std::string& law, std::size_t n) {
  ThroughputSettings t;
  t.law = law;
  t.cache_dir = s.cache_dir;
  const std::size_t k = tiles_per_side(n, s.tile);
  t.particles = k ? s.tile : n;
  double prepare_seconds = 0;
  std::string path;
  const Scene base = throughput_packing(t, prepare_seconds, path);
  return k ? tiled(base, k) : base;
}

std::vector<SpeedCase> run_speed(const SpeedSettings& s, const std::function<void(const SpeedCase&)>& report) {
  std::vector<SpeedCase> cases;
  const int threads_before = omp_get_max_threads();
  for (const std::string& law : s.laws)
    for (std::size_t n : s.sizes) {
      const Scene packing = speed_packing(s, law, n);
      const bool was_tiled = tiles_per_side(n, s.tile) > 0;
      for (int threads : s.threads) {
        cases.push_back(run_case(packing, s, law, n, threads, was_tiled));
        if (report) report(cases.back());
      }
    }
  omp_set_num_threads(threads_before);
  return cases;
}

std::string speed_csv(const std::vector<SpeedCase>& cases) {
  std::string csv =
      "law,scheme,n,threads,steps,seconds,cpu_seconds,particle_steps_per_s,contacts_per_particle,"
      "candidates_per_particle,neighbour_builds,predict_s,neighbours_s,forces_s,correct_s,other_s,bytes_per_particle,"
      "table_bytes_per_particle,tiled\n";
  for (const SpeedCase& c : cases) {
    const PhaseTimes& t = c.phases;
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", c.law, c.scheme, c.n, c.threads,
                       c.steps, c.seconds, c.cpu_seconds, c.particle_steps_per_second, c.contacts_per_particle,
                       c.candidates_per_particle, c.neighbour_builds, t.predict, t.neighbours, t.forces, t.correct,
                       std::max(0.0, c.seconds - t.total()), c.bytes_per_particle, c.table_bytes_per_particle,
                       c.tiled ? 1 : 0);
  }
  return csv;
}

}  // namespace sprat
