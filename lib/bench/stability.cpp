#include "bench/stability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <fmt/format.h>

#include "geometry/clipping.hpp"
#include "io/sample_file.hpp"
#include "loading/protocol.hpp"
#include "measure/energy.hpp"

namespace sprat {

namespace {

bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }


// Random velocities (translation and spin, each component uniform) added to
// the particles', scaled so that they carry `energy` joules.
void kick(World& w, double energy, std::uint64_t seed) {
  Particles& P = w.particles();
  if (!(energy > 0) || P.size() == 0) return;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec2> v(P.size());
  std::vector<double> spin(P.size());
  double e = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    v[i] = Vec2(u(rng), u(rng));
    spin[i] = u(rng) / P.bounding_radius(i);
    e += 0.5 * (P.mass(i) * v[i].squaredNorm() + P.inertia(i) * spin[i] * spin[i]);
  }
  const double scale = std::sqrt(energy / e);
  for (std::size_t i = 0; i < P.size(); ++i) {
    P.velocity[i] += scale * v[i];
    P.angular_velocity[i] += scale * spin[i];
  }
}

}  // namespace

std::string non_finite(const World& w) {
  const Particles& P = w.particles();
  for (std::size_t i = 0; i < P.size(); ++i) {
    const char* what = !finite(P.position[i])           ? "position"
                       : !finite(P.velocity[i])         ? "velocity"
                       : !std::isfinite(P.angle[i])     ? "angle"
                       : !std::isfinite(P.angular_velocity[i]) ? "angular velocity"
                       : !finite(P.force[i])            ? "force"
                       : !std::isfinite(P.torque[i])    ? "torque"
                                                        : nullptr;
    if (what) return fmt::format("non-finite {} of particle {}", what, i);
  }
  if (w.has_walls())
    for (int k = 0; k < kWallCount; ++k)
      if (!std::isfinite(w.walls().position[k]) || !std::isfinite(w.walls().velocity[k]))
        return fmt::format("non-finite state of wall {}", k);
  return {};
}

double stability_energy(const World& w, const ContactSettings&) {
  const EnergyLedger l = energy_ledger(w);
  double elastic = 0;
  if (w.normal_has_potential()) {
    elastic = w.energy().last.normal_energy;
  } else {
    // Law A: ½ f_n · A/|C| per touching contact, A/|C| the mean depth of the
    // overlap (its area over the contact line's length).
    const Particles& P = w.particles();
    auto depth_energy = [](double fn, const Overlap& o) {
      const double chord = contact_line(o).norm();
      return chord > 0 ? 0.5 * fn * o.area / chord : 0.0;
    };
    for (const PairContact& c : w.contacts().pairs())
      if (c.state.touching)
        elastic += depth_energy(c.state.fn, intersect_convex(P.world_vertices(c.i), P.world_vertices(c.j)));
    if (w.has_walls())
      for (std::size_t i = 0; i < P.size(); ++i)
        for (int k = 0; k < kWallCount; ++k) {
          const ContactState& c = w.contacts().wall(i, k);
          if (c.touching)
            elastic += depth_energy(c.fn, intersect_half_plane(P.world_vertices(i), Walls::inward_normal(k),
                                                               w.walls().offset(k)));
        }
  }
  return l.translational + l.rotational + l.wall_kinetic + elastic + l.tangential;
}

Scene stability_scene(const Scene& scene, const std::string& scheme, double factor, const StabilitySettings& s) {
  Scene run = scene;
  run.integrator.scheme = scheme;
  run.integrator.dt_factor = factor;
  run.gravity.enabled = false;
  if (s.undamped) {
    run.contact.tangential = "none";
    run.contact.gamma_n = 0;
    run.contact.gamma_t = 0;
    run.walls.gamma_b = 0;
    run.contacts.clear();  // no springs without friction
  }
  return run;
}

StabilityProbe probe_stability(const Scene& scene, double factor, const StabilitySettings& s) {
  StabilityProbe p;
  p.factor = factor;
  const Scene run = stability_scene(scene, scene.integrator.scheme, factor, s);
  World w = World::from_scene(run);
  if (w.has_walls()) w.walls().hold_all(true);
  w.initialise();
  const double elastic = stability_energy(w, run.contact) - w.particles().kinetic_energy();
  kick(w, s.kick * elastic, s.seed);
  w.initialise();  // the Gear history restarts from the kicked state
  const double e0 = stability_energy(w, run.contact);
  p.energy_ratio = 1;
  for (int k = 1; k <= s.steps; ++k) {
    try {
      w.step();
    } catch (const InstabilityError& e) {  // the world's own detector fired first
      p.stable = false;
      p.steps = static_cast<std::uint64_t>(k);
      p.energy_ratio = std::numeric_limits<double>::infinity();
      p.reason = e.what();
      return p;
    }
    p.steps = static_cast<std::uint64_t>(k);
    const std::string bad = non_finite(w);
    const double e = stability_energy(w, run.contact);
    if (!bad.empty() || !std::isfinite(e)) {
      p.stable = false;
      p.energy_ratio = std::numeric_limits<double>::infinity();
      p.reason = fmt::format("{} at step {}", bad.empty() ? std::string("non-finite energy") : bad, k);
      return p;
    }
    if (e0 > 0) p.energy_ratio = std::max(p.energy_ratio, e / e0);
    if (e0 > 0 && e > s.growth * e0) {
      p.stable = false;
      p.reason = fmt::format("energy grew {:g}x at step {}", s.growth, k);
      return p;
    }
  }
  return p;
}

StabilityBracket bisect_stability_limit(const std::function<bool(double)>& stable, const StabilitySettings& s) {
  StabilityBracket b;
  auto probe = [&](double f) {
    ++b.probes;
    return stable(f);
  };
  double f = s.start;
  if (probe(f)) {
    b.stable = f;
    while (true) {
      f *= 2;
      if (f > s.max_factor) return b;  // stable up to the largest factor allowed
      if (!probe(f)) break;
      b.stable = f;
    }
    b.unstable = f;
  } else {
    b.unstable = f;
    while (true) {
      f /= 2;
      if (f < s.min_factor) return b;  // unstable down to the smallest factor allowed
      if (probe(f)) break;
      b.unstable = f;
    }
    b.stable = f;
  }
  while (b.unstable / b.stable - 1 > s.tolerance) {
    const double mid = 0.5 * (b.stable + b.unstable);
    if (probe(mid))
      b.stable = mid;
    else
      b.unstable = mid;
  }
  return b;
}

StabilityResult largest_stable_dt(const Scene& scene, const StabilitySettings& s) {
  StabilityResult r;
  r.scheme = scene.integrator.scheme;
  r.law = scene.contact.law;
  {
    const World w = World::from_scene(stability_scene(scene, scene.integrator.scheme, 1.0, s));
    r.time_unit = std::sqrt(w.particles().min_mass() / scene.contact.k_n);
    r.particles = w.particles().size();
  }
  const StabilityBracket b = bisect_stability_limit(
      [&](double f) {
        r.probes.push_back(probe_stability(scene, f, s));
        return r.probes.back().stable;
      },
      s);
  r.factor = b.stable;
  r.unstable_factor = b.unstable;
  return r;
}

Scene dense_packing(const Scene& scene, const std::string& law) {
  if (!scene.particles.empty()) return scene;
  Scene s = scene;
  s.contact.law = law;
  s.contacts.clear();
  if (s.sample) s.sample->radius = law == "spheropolygon" ? scene.compare.radius * s.sample->cell_size : 0.0;
  World probe = World::from_scene(s);
  const double safe = 0.05 * std::sqrt(probe.particles().min_mass() / s.contact.k_n);
  if (resolve_time_step(s, probe.particles()) > safe) s.integrator.dt_factor = 0.05;
  World world = World::from_scene(s);
  prepare_sample(world, s);
  Scene packed = snapshot_scene(s, world);
  packed.integrator.dt_factor = scene.integrator.dt_factor;  // the probes set their own
  return packed;
}

std::vector<StabilityResult> stability_table(const Scene& scene, const std::vector<std::string>& schemes,
                                             const StabilitySettings& s) {
  std::vector<std::string> laws{"overlap_area", "spheropolygon"};
  if (!scene.particles.empty()) laws = {scene.contact.law};
  std::vector<StabilityResult> out;
  for (const std::string& law : laws) {
    Scene packed = dense_packing(scene, law);
    for (const std::string& scheme : schemes) {
      packed.integrator.scheme = scheme;
      out.push_back(largest_stable_dt(packed, s));
    }
  }
  return out;
}

}  // namespace sprat
