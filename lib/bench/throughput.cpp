#include "bench/throughput.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <numbers>
#include <random>

#include <fmt/format.h>

#include "geometry/spheropolygon.hpp"
#include "io/csv.hpp"
#include "io/sample_file.hpp"
#include "measure/measurements.hpp"

namespace sprat {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// A core as gen_polygons.py's make_shape: 4..8 vertices in angular order on an
// ellipse of area π R0² and aspect 1..amax (hence convex, CCW), jittered by
// ±30 % of the regular spacing, rotated at random. Centred on the origin.
std::vector<Vec2> random_core(std::mt19937_64& rng, double r0, double amax) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = std::uniform_int_distribution<int>(4, 8)(rng);
  const double aspect = 1.0 + (amax - 1.0) * u(rng);
  const double a = r0 * std::sqrt(aspect), b = r0 / std::sqrt(aspect);
  const double step = 2 * std::numbers::pi / n;
  std::vector<Vec2> v;
  v.reserve(static_cast<std::size_t>(n));
  std::vector<double> jitter(static_cast<std::size_t>(n));
  for (double& j : jitter) j = (0.6 * u(rng) - 0.3) * step;
  const double th = 2 * std::numbers::pi * u(rng);
  const double c = std::cos(th), s = std::sin(th);
  for (int k = 0; k < n; ++k) {
    const double ang = k * step + jitter[static_cast<std::size_t>(k)];
    v.push_back(rotate(Vec2(a * std::cos(ang), b * std::sin(ang)), c, s));
  }
  return v;
}

// FNV-1a: a cache key that does not depend on the standard library.
std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : text) h = (h ^ ch) * 1099511628211ull;
  return h;
}

std::string preparation_key(const ThroughputSettings& s) {
  return fmt::format("throughput-packing v3 N={} seed={} R0={} ratio={} amax={} spacing={} rho={} k_n={} c_n={} c_t={} "
                     "dtf={} phi1={} p={} t={},{},{} drag={} berendsen={},{}",
                     s.particles, s.seed, s.core_radius, s.radius_ratio, s.aspect_max, s.spacing, s.density, s.k_n,
                     s.c_n, s.c_t, s.dt_fraction, s.phi1, s.pressure, s.t1, s.t2, s.t3, s.drag,
                     s.barostat_period, s.barostat_modulus) +
         (s.law == "spheropolygon" ? std::string() : " law=" + s.law);  // law B's keys as before
}

// −drag·v on every particle (and the same decay rate on its spin), applied
// as a velocity decay over one step: the peer's `fix viscous`.
void apply_drag(Particles& P, double drag, double dt) {
  const auto inv_m = P.inverse_mass();
  for (std::size_t i = 0; i < P.size(); ++i) {
    const double k = std::max(0.0, 1.0 - drag * inv_m[i] * dt);
    P.velocity[i] *= k;
    P.angular_velocity[i] *= k;
  }
}

// (σ1 + σ2) / 2 from the walls' forces at the last evaluation.
double wall_pressure(const World& w) {
  double s1 = 0, s2 = 0;
  wall_stresses(w, s1, s2);
  return 0.5 * (s1 + s2);
}

// Scales the box (walls held) and every centre by f about the box centre.
void scale_affine(World& w, double f) {
  Particles& P = w.particles();
  Walls& W = w.walls();
  const Vec2 c = W.centre();
  for (Vec2& x : P.position) x = c + f * (x - c);
  W.position[kLeft] = c.x() + f * (W.position[kLeft] - c.x());
  W.position[kRight] = c.x() + f * (W.position[kRight] - c.x());
  W.position[kBottom] = c.y() + f * (W.position[kBottom] - c.y());
  W.position[kTop] = c.y() + f * (W.position[kTop] - c.y());
}

struct ContactCount {
  double per_particle = 0, fraction_with_contact = 0, points_per_contact = 0, walls_per_particle = 0;
};

ContactCount count_contacts(const World& w) {
  const std::size_t n = w.particles().size();
  std::vector<char> touched(n, 0);
  std::size_t pairs = 0, points = 0, walls = 0;
  for (const PairContact& c : w.contacts().pairs())
    if (c.state.touching) {
      ++pairs;
      points += static_cast<std::size_t>(c.state.points);
      touched[c.i] = touched[c.j] = 1;
    }
  if (w.has_walls())
    for (const ContactState& c : w.contacts().walls()) walls += c.touching ? 1 : 0;
  ContactCount r;
  if (n == 0) return r;
  const auto nd = static_cast<double>(n);
  r.per_particle = 2.0 * static_cast<double>(pairs) / nd;
  r.fraction_with_contact = static_cast<double>(std::count(touched.begin(), touched.end(), 1)) / nd;
  r.points_per_contact = pairs ? static_cast<double>(points) / static_cast<double>(pairs) : 0.0;
  r.walls_per_particle = static_cast<double>(walls) / nd;
  return r;
}

// Φ away from the walls: the swept areas of the particles whose centres lie
// more than `margin` inside the box, over the area of that inner box.
double interior_fraction(const World& w, double margin) {
  const Particles& P = w.particles();
  const Walls& W = w.walls();
  const double x0 = W.position[kLeft] + margin, x1 = W.position[kRight] - margin;
  const double y0 = W.position[kBottom] + margin, y1 = W.position[kTop] - margin;
  if (!(x1 > x0 && y1 > y0)) return 0.0;
  double a = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const Vec2& x = P.position[i];
    if (x.x() > x0 && x.x() < x1 && x.y() > y0 && x.y() < y1) a += P.area(i);
  }
  return a / ((x1 - x0) * (y1 - y0));
}

std::uint64_t steps_for(double time, double dt) {
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(time / dt)));
}

}  // namespace

Scene throughput_scene(const ThroughputSettings& s) {
  if (s.particles < 2) throw SceneError("bench throughput: needs at least 2 particles");
  const bool law_a = s.law == "overlap_area";
  if (!law_a && s.law != "spheropolygon") throw SceneError("bench throughput: unknown law \"" + s.law + "\"");
  std::mt19937_64 rng(s.seed);
  const double r = s.radius_ratio * s.core_radius;
  std::vector<std::vector<Vec2>> cores;
  std::vector<Spheropolygon> shapes;
  double emax = 0, area = 0;
  for (std::size_t k = 0; k < s.particles; ++k) {
    cores.push_back(random_core(rng, s.core_radius, s.aspect_max));
    shapes.push_back(Spheropolygon::from_world(cores.back(), r));
    emax = std::max(emax, shapes.back().bounding_radius());
    area += shapes.back().area();
  }
  const double S = s.spacing;
  if (2 * emax >= S) throw SceneError(fmt::format("bench throughput: spacing {} too small for extent {}", S, 2 * emax));
  const auto nx = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(s.particles))));
  const std::size_t ny = (s.particles + nx - 1) / nx;
  const double jit = std::min(0.5 * (S - 2 * emax), 0.1 * S);
  std::uniform_real_distribution<double> u(-jit, jit);

  Scene sc;
  sc.source = fmt::format("<bench throughput N={} seed={}{}>", s.particles, s.seed, law_a ? " law A" : "");
  for (std::size_t k = 0; k < s.particles; ++k) {
    const std::size_t row = k / nx, column = k % nx;
    const double jx = u(rng), jy = u(rng);  // sequenced: the draws' order is fixed
    const Vec2 at((static_cast<double>(column) + 0.5) * S + jx, (static_cast<double>(row) + 0.5) * S + jy);
    ParticleSpec p;
    if (law_a) {  // the bare core, scaled about its centroid to the swept area
      const ConvexPolygon core = ConvexPolygon::from_world(cores[k]);
      const double f = std::sqrt(shapes[k].area() / core.area());
      for (const Vec2& v : cores[k]) p.vertices.emplace_back(f * (v - core.origin()) + at);
    } else {
      for (const Vec2& v : cores[k]) p.vertices.emplace_back(v - shapes[k].origin() + at);
      p.radius = r;
    }
    sc.particles.push_back(std::move(p));
  }
  // The model: a mean-mass pair has LAMMPS's damping and contact time.
  const double m_eff = 0.5 * s.density * area / static_cast<double>(s.particles);
  sc.contact.law = s.law;
  sc.contact.tangential = "none";
  sc.contact.k_n = s.k_n;
  sc.contact.k_t = 0;
  sc.contact.mu = 0;
  sc.contact.gamma_n = s.c_n / m_eff;
  sc.contact.gamma_t = s.c_t / m_eff;
  sc.material.density = s.density;
  sc.integrator.scheme = "verlet";
  sc.integrator.dt_factor.reset();
  sc.integrator.dt = s.dt_fraction * std::numbers::pi * std::sqrt(m_eff / s.k_n);
  sc.gravity.enabled = false;
  sc.walls.enabled = true;
  sc.walls.mu = 0;
  sc.walls.position = std::array<double, 4>{0.0, static_cast<double>(nx) * S, 0.0, static_cast<double>(ny) * S};
  sc.loading.p0 = s.pressure;
  sc.loading.cycles = 0;
  return sc;
}

Scene throughput_packing(const ThroughputSettings& s, double& prepare_seconds, std::string& path) {
  prepare_seconds = 0;
  path.clear();
  const Scene base = throughput_scene(s);
  if (!s.cache_dir.empty()) {
    path = fmt::format("{}/packing-N{}-seed{}-{:016x}.toml", s.cache_dir, s.particles, s.seed,
                       fnv1a(preparation_key(s)));
    if (std::filesystem::exists(path)) {
      try {
        return with_sample(base, load_scene(path));
      } catch (const SceneError&) {
        // unreadable cache: prepare again and overwrite it
      }
    }
  }
  const auto start = Clock::now();
  World w = World::from_scene(base);
  Particles& P = w.particles();
  Walls& W = w.walls();
  const double dt = w.dt();
  // 1. Affine compression to phi1, walls held.
  W.hold_all(true);
  const double phi0 = P.total_area() / W.box_area();
  const std::uint64_t n1 = steps_for(s.t1, dt);
  const double f = phi0 < s.phi1 ? std::pow(phi0 / s.phi1, 0.5 / static_cast<double>(n1)) : 1.0;
  for (std::uint64_t k = 0; k < n1; ++k) {
    scale_affine(w, f);
    apply_drag(P, s.drag, dt);
    w.step();
  }
  // 2. The box and every centre dilated each step towards the target
  //    pressure, the walls still held: the peer's `fix press/berendsen iso
  //    … dilate all`, μ = (1 − Δt/τ (p_target − p)/B)^(1/3). The whole
  //    packing is compressed at once, whatever the box's size; walls pushed
  //    by the pressure (before) compress from the sides inwards, which took
  //    longer than t2 in large boxes (25,600 grains: z 2.2 against the
  //    peer's 4.03, p ≈ 0).
  for (std::uint64_t k = 0, n2 = steps_for(s.t2, dt); k < n2; ++k) {
    const double p = wall_pressure(w);
    scale_affine(w, std::cbrt(1.0 - dt / s.barostat_period * (s.pressure - p) / s.barostat_modulus));
    apply_drag(P, s.drag, dt);
    w.step();
  }
  // 3. Relaxation.
  for (std::uint64_t k = 0, n3 = steps_for(s.t3, dt); k < n3; ++k) {
    apply_drag(P, s.drag, dt);
    w.step();
  }
  Scene packed = snapshot_scene(base, w);
  prepare_seconds = seconds_since(start);
  if (!path.empty()) {
    create_folder(s.cache_dir);
    write_text_file(path, write_scene(packed, "prepared by `sprat bench throughput` (lib/bench/throughput.hpp): " +
                                                  preparation_key(s)));
  }
  return packed;
}

ThroughputResult run_throughput(const ThroughputSettings& s) {
  ThroughputResult r;
  r.particles = s.particles;
  r.steps = s.steps;
  r.scheme = s.scheme;
  Scene run = throughput_packing(s, r.prepare_seconds, r.packing);
  run.integrator.scheme = s.scheme;
  // One thread unless asked: the peer runs on one core (and from 1024 pairs
  // World would take every core OpenMP offers when that measures faster).
  const int threads_before = omp_get_max_threads();
  omp_set_num_threads(s.threads);
  World w = World::from_scene(run);
  w.walls().hold_all(true);
  w.initialise();
  const double m_eff = 0.5 * w.particles().mean_mass();
  r.dt = w.dt();
  r.contact_time = std::numbers::pi * std::sqrt(m_eff / s.k_n);
  r.gamma_n = run.contact.gamma_n;
  r.gamma_t = run.contact.gamma_t;
  r.phi = w.particles().total_area() / w.walls().box_area();
  r.pressure = wall_pressure(w);
  r.phi_interior = interior_fraction(w, s.interior_margin * s.core_radius);
  r.contacts_per_particle_start = count_contacts(w).per_particle;
  r.kinetic_energy = w.particles().kinetic_energy();
  w.advance(static_cast<std::uint64_t>(s.warmup));

  const TimedSteps timed = time_steps(w, s.steps);
  r.seconds = timed.seconds;
  r.cpu_seconds = timed.cpu_seconds;
  r.phases = timed.phases;
  r.neighbour_builds = timed.neighbour_builds;
  r.particle_steps_per_second =
      r.seconds > 0 ? static_cast<double>(s.particles) * static_cast<double>(s.steps) / r.seconds : 0.0;
  const ContactCount c = count_contacts(w);
  r.contacts_per_particle = c.per_particle;
  r.fraction_with_contact = c.fraction_with_contact;
  r.points_per_contact = c.points_per_contact;
  r.wall_contacts_per_particle = c.walls_per_particle;
  r.candidates_per_particle = static_cast<double>(w.contacts().pairs().size()) / static_cast<double>(s.particles);
  omp_set_num_threads(threads_before);
  return r;
}

TimedSteps time_steps(World& w, int steps) {
  TimedSteps t;
  const PhaseTimes before = w.phase_times();
  const std::uint64_t builds = w.neighbour_builds();
  const std::clock_t cpu = std::clock();
  const auto start = Clock::now();
  w.advance(static_cast<std::uint64_t>(steps));  // as a cycling run advances (sprat ratchet)
  t.seconds = seconds_since(start);
  t.cpu_seconds = static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC;
  const PhaseTimes& after = w.phase_times();
  t.phases.predict = after.predict - before.predict;
  t.phases.neighbours = after.neighbours - before.neighbours;
  t.phases.forces = after.forces - before.forces;
  t.phases.correct = after.correct - before.correct;
  t.neighbour_builds = w.neighbour_builds() - builds;
  return t;
}

}  // namespace sprat
