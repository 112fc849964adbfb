#pragma once
// Shapes the tests build their scenes from.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "contact_models/contact.hpp"
#include "geometry/vec.hpp"
#include "io/scene.hpp"
#include "world/world.hpp"

namespace sprat::test {

// Regular n-gon of circumradius r about `centre`, its first vertex at `phase` (CCW).
inline std::vector<Vec2> regular_polygon(int n, double r, Vec2 centre = Vec2::Zero(), double phase = 0.0) {
  std::vector<Vec2> v;
  for (int k = 0; k < n; ++k) {
    const double a = phase + 2 * std::numbers::pi * k / n;
    v.emplace_back(centre.x() + r * std::cos(a), centre.y() + r * std::sin(a));
  }
  return v;
}

// A convex polygon in the world frame: vertices of `body` (body frame, CCW)
// turned by `angle` about the origin and moved to `centre`.
inline std::vector<Vec2> place(const std::vector<Vec2>& body, Vec2 centre, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  std::vector<Vec2> v;
  for (const Vec2& p : body) v.emplace_back(centre.x() + c * p.x() - s * p.y(), centre.y() + s * p.x() + c * p.y());
  return v;
}

// A rigid body in free flight, started `shift` seconds before the moment it
// has `centre` and `angle` (free flight is exact, so the physical collision
// is the same; only its phase within the time grid moves).
struct Flight {
  std::vector<Vec2> body;
  Vec2 centre = Vec2::Zero();
  double angle = 0;
  Vec2 velocity = Vec2::Zero();
  double spin = 0;
  double radius = 0;  // sweep radius (law B)
  ParticleSpec spec(double shift = 0) const {
    ParticleSpec p;
    p.vertices = place(body, centre - shift * velocity, angle - shift * spin);
    p.radius = radius;
    p.velocity = velocity;
    p.angular_velocity = spin;
    return p;
  }
};

// Free bodies: no walls, no gravity, frictionless and undamped.
inline Scene bare_scene(const std::string& law, const std::string& scheme, double dt, double k_n = 1.6e8) {
  Scene s;
  s.walls.enabled = false;
  s.gravity.enabled = false;
  s.contact.law = law;
  s.contact.k_n = k_n;
  s.contact.tangential = "none";
  s.contact.gamma_n = 0;
  s.contact.gamma_t = 0;
  s.integrator.scheme = scheme;
  s.integrator.dt = dt;
  return s;
}

// Two law-B disks of radius r (points swept by r) closing head on at 1 m/s,
// their surfaces `gap` apart, added to `s`, with the normal damping γ_n at
// ratio zeta of the spring–dashpot (k_n, the pair's effective mass), and that
// model's analytic contact duration t_c = π / √(ω0² − γ_n²/4) and restitution
// e = exp(−γ_n t_c / 2).
struct DampedDisks {
  Scene scene;
  double duration = 0, restitution = 0;
};
inline DampedDisks damped_disks(Scene s, double r, double gap, double zeta) {
  ParticleSpec a, b;
  a.vertices = {{0.0, 0.0}};
  a.radius = r;
  a.velocity = {0.5, 0.0};
  b.vertices = {{2 * r + gap, 0.0}};
  b.radius = r;
  b.velocity = {-0.5, 0.0};
  s.particles = {a, b};
  const double m = World::from_scene(s).particles().mass(0);
  const double omega0 = std::sqrt(s.contact.k_n / effective_mass(m, m));
  s.contact.gamma_n = 2 * zeta * omega0;
  const double gamma = s.contact.gamma_n;
  const double tc = std::numbers::pi / std::sqrt(omega0 * omega0 - gamma * gamma / 4);
  return {s, tc, std::exp(-gamma * tc / 2)};
}

// A world's state, bit for bit, for tests that compare two runs: each
// particle's position, angle and angular velocity, the walls' positions and
// forces, the energy ledger's normal work, damping and sliding.
inline std::vector<double> state_bits(const World& w) {
  std::vector<double> bits;
  const Particles& p = w.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    bits.insert(bits.end(), {p.position[i].x(), p.position[i].y(), p.angle[i], p.angular_velocity[i]});
  for (int k = 0; k < kWallCount; ++k) bits.insert(bits.end(), {w.walls().position[k], w.walls().force[k]});
  bits.insert(bits.end(), {w.energy().normal_work, w.energy().damping, w.energy().sliding});
  return bits;
}

// How many of the first min(a.size(), b.size()) values differ (the callers
// assert the sizes).
inline std::size_t differing(const std::vector<double>& a, const std::vector<double>& b) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) n += a[k] != b[k];
  return n;
}

}  // namespace sprat::test
