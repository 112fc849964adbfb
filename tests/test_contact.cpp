// Law A (overlap area + Cundall–Strack + viscous damping) in small scenes:
// conservation laws of a collision and the static overlap on a wall.
#include "shapes.hpp"
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "world/world.hpp"

using namespace sprat;

namespace {


struct Momenta {
  Vec2 linear = Vec2::Zero();
  double angular = 0;
};

Momenta momenta(const Particles& p) {
  Momenta m;
  for (std::size_t i = 0; i < p.size(); ++i) {
    m.linear += p.mass(i) * p.velocity[i];
    m.angular += p.mass(i) * cross(p.position[i], p.velocity[i]) + p.inertia(i) * p.angular_velocity[i];
  }
  return m;
}

Scene collision_scene(const std::string& tangential, double gamma, double dt = 2.5e-6,
                      const std::string& scheme = "gear5") {
  Scene s;
  s.integrator.dt = dt;
  s.integrator.scheme = scheme;
  s.walls.enabled = false;
  s.gravity.enabled = false;
  s.contact.tangential = tangential;
  s.contact.gamma_n = gamma;
  s.contact.gamma_t = gamma / 5;
  ParticleSpec a, b;
  a.vertices = test::regular_polygon(6, 0.006, {0.0, 0.0}, 0.1);
  a.velocity = {1.0, 0.2};
  a.angular_velocity = 30;
  b.vertices = test::regular_polygon(5, 0.005, {0.0125, 0.003}, 0.4);
  b.velocity = {-0.5, 0.0};
  b.angular_velocity = -10;
  s.particles = {a, b};
  return s;
}

}  // namespace

class Collision : public ::testing::TestWithParam<std::tuple<std::string, double>> {};
class CollisionScheme : public ::testing::TestWithParam<std::tuple<std::string, double, std::string>> {};

namespace {

struct Drift {
  double linear = 0, angular = 0;  // relative to the momenta's scales
};

// Runs a collision for a fixed time and reports the momentum drift.
Drift collide(const std::string& tangential, double gamma, double dt, const std::string& scheme) {
  World w = World::from_scene(collision_scene(tangential, gamma, dt, scheme));
  const Momenta before = momenta(w.particles());
  double scale_p = 0, scale_l = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    const Particles& p = w.particles();
    scale_p += p.mass(i) * p.velocity[i].norm();
    scale_l += p.mass(i) * p.position[i].norm() * p.velocity[i].norm() + p.inertia(i) * std::abs(p.angular_velocity[i]);
  }
  bool touched = false;
  const auto steps = static_cast<int>(std::lround(0.01 / dt));
  for (int k = 0; k < steps; ++k) {
    w.step();
    for (const PairContact& c : w.contacts().pairs()) touched |= c.state.touching;
  }
  EXPECT_TRUE(touched) << "the polygons never met: the test scene is wrong";
  const Momenta after = momenta(w.particles());
  return {(after.linear - before.linear).norm() / scale_p, std::abs(after.angular - before.angular) / scale_l};
}

}  // namespace

// Forces act pairwise, equal and opposite, at one point, and each evaluation
// balances Σ (x × F + τ) to round-off (tested below), so:
// - Σ m v is conserved to round-off by every scheme (all are linear in the forces);
// - velocity Verlet conserves Σ (x × m v + I ω) to round-off too, with
//   friction and damping: a kick changes it by Δt/2 Σ (x × F + τ) = 0 and a
//   drift leaves x × m v unchanged (v × v = 0);
// - the Gear corrector keeps that quadratic invariant only up to its
//   truncation error (no linear multistep or Taylor predictor–corrector
//   conserves quadratic invariants exactly): near round-off for the
//   frictionless elastic impact, otherwise an error that must fall with Δt.
// Measured (|ΔL| / Σ(|x||mv| + I|ω|), Δt = 2.5e-6, 4,000 steps): verlet
// 5e-14 … 1.8e-13 in every case (round-off, below); gear5 2e-14 frictionless
// and undamped, up to 1.5e-11 with friction or damping (falls with Δt).
TEST_P(CollisionScheme, ConservesMomentum) {
  const auto [tangential, gamma, scheme] = GetParam();
  const Drift d = collide(tangential, gamma, 2.5e-6, scheme);
  std::printf("%s %s gamma %g: |dp| %.2e |dL| %.2e\n", scheme.c_str(), tangential.c_str(), gamma, d.linear, d.angular);
  EXPECT_LT(d.linear, 1e-13);
  if (scheme == "verlet") {
    // Round-off accumulates with the number of steps (measured: 1e-15 … 2e-13
    // at 4,000 steps, 4e-13 … 1e-12 at 16,000, growing as Δt falls, the
    // signature of round-off): bound steps · ε, at two Δt.
    for (double dt : {2.5e-6, 6.25e-7}) {
      const double steps = 0.01 / dt;
      const double dl = dt == 2.5e-6 ? d.angular : collide(tangential, gamma, dt, scheme).angular;
      EXPECT_LT(dl, steps * std::numeric_limits<double>::epsilon()) << "dt " << dt;
    }
    return;
  }
  EXPECT_LT(d.angular, 1e-10);
  if (d.angular > 1e-13) {  // above the round-off floor: it must converge
    const Drift fine = collide(tangential, gamma, 1.25e-6, scheme);
    EXPECT_LT(fine.angular, 0.5 * d.angular) << "angular momentum error does not fall with the time step";
  }
}

INSTANTIATE_TEST_SUITE_P(LawA, CollisionScheme,
                         ::testing::Combine(::testing::Values("cundall_strack", "anchored", "none"),
                                            ::testing::Values(0.0, 4.0e3), ::testing::Values("gear5", "verlet")));

INSTANTIATE_TEST_SUITE_P(LawA, Collision,
                         ::testing::Combine(::testing::Values("cundall_strack", "anchored", "none"),
                                            ::testing::Values(0.0, 4.0e3)));

// A square resting on the bottom wall: k_n a δ / L_c = m g with L_c = 2R
// (R = a/√π, the wall has R = ∞), so δ = 2 R m g / (k_n a).
TEST(LawA, SquareRestsOnWallAtPredictedOverlap) {
  const double a = 0.01, rho = 1000, g = 9.81, k_n = 1e5;
  Scene s;
  s.contact.k_n = k_n;
  s.contact.gamma_n = 400;
  s.contact.gamma_t = 80;
  s.integrator.dt = 1e-5;
  s.gravity.g = {0, -g};
  s.walls.position = std::array<double, 4>{-0.05, 0.05, 0.0, 0.1};
  ParticleSpec p;
  p.vertices = {{-a / 2, 0.0001}, {a / 2, 0.0001}, {a / 2, a + 0.0001}, {-a / 2, a + 0.0001}};
  s.particles = {p};
  World w = World::from_scene(s);
  w.walls().hold_all(true);
  for (int k = 0; k < 40000; ++k) w.step();
  const double m = rho * a * a;
  const double R = a / std::sqrt(std::numbers::pi);
  const double delta = 2 * R * m * g / (k_n * a);
  const double measured = -(w.particles().position[0].y() - a / 2);
  EXPECT_NEAR(measured, delta, 1e-6 * delta);
  EXPECT_NEAR(w.particles().velocity[0].norm(), 0, 1e-9);
  EXPECT_NEAR(w.walls().force[kBottom], -m * g, 1e-6 * m * g);
}

// Each force evaluation balances exactly: for two overlapping polygons (with
// friction and damping, moving and spinning) the contact forces sum to zero
// and their torques about the origin, Σ (x × F + τ), vanish to round-off.
TEST_P(Collision, ForcesAndTorquesBalanceAtEveryEvaluation) {
  const auto [tangential, gamma] = GetParam();
  Scene s = collision_scene(tangential, gamma);
  s.particles[1].vertices = test::regular_polygon(5, 0.005, {0.0085, 0.002}, 0.4);  // already overlapping
  World w = World::from_scene(s);
  for (int k = 0; k < 5; ++k) w.step();  // load the tangential spring
  w.initialise();  // forces at this very state (Δt = 0: the springs stay as they are)
  const Particles& p = w.particles();
  const ContactState& c = w.contacts().pairs()[0].state;
  ASSERT_TRUE(c.touching);
  if (tangential != "none") {
    EXPECT_NE(c.ft, 0.0) << "the spring carries no force: the test checks less than it says";
  }
  Vec2 f = Vec2::Zero();
  double torque = 0, scale_f = 0, scale_t = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    f += p.force[i];
    torque += cross(p.position[i], p.force[i]) + p.torque[i];
    scale_f += p.force[i].norm();
    scale_t += p.position[i].norm() * p.force[i].norm() + std::abs(p.torque[i]);
  }
  EXPECT_LT(f.norm(), 1e-15 * scale_f);
  EXPECT_LT(std::abs(torque), 1e-15 * scale_t);
}
