// SUNDIALS CVODE schemes (cvode_adams, cvode_bdf) against analytic results,
// converged fixed-step references and the other schemes.
//
//  1. Law B hexagons, oblique impact with spin, frictionless and undamped:
//     the energy error falls with the tolerance (the adaptive counterpart of
//     the fixed-step order test: CVODE places small steps at the contact
//     corners, where Gear's fixed steps lose their order).
//  2. Law B disks, head on, spring–dashpot: restitution to 1e-6 of analytic.
//  3. Law A with friction (cundall_strack and anchored) and damping: the
//     collision's outcome equals a converged gear5 run, so the springs as ODE
//     states and the interval-end contact rules are right.
//  4. The same 49-polygon load cycle gives the same γ with every scheme,
//     within each scheme's own error estimate.
#include "shapes.hpp"
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <string>
#include <vector>

#include "io/sample_file.hpp"
#include "loading/collision.hpp"
#include "loading/protocol.hpp"
#include "measure/energy.hpp"
#include "world/world.hpp"

using namespace sprat;

namespace {

constexpr double kN = 1.6e8;

Scene hexagon_scene(const std::string& scheme, double dt, double rtol) {
  Scene s = test::bare_scene("spheropolygon", scheme, dt, kN);
  s.integrator.rtol = rtol;
  s.integrator.atol = 1e-2 * rtol;  // positions ~ 1e-2 m, velocities ~ 1 m/s
  const double R = 0.005, r = 0.0005;
  ParticleSpec a, b;
  a.vertices = test::regular_polygon(6, R, {0, 0}, 0.1);
  a.radius = r;
  a.velocity = {1.0, 0.2};
  a.angular_velocity = 30;
  b.vertices = test::regular_polygon(6, R, {0.0112, 0.004}, 0.4);
  b.radius = r;
  b.velocity = {-0.5, 0.0};
  b.angular_velocity = -20;
  s.particles = {a, b};
  return s;
}

}  // namespace

class CvodeScheme : public ::testing::TestWithParam<std::string> {};

// Event interval 1e-5 s (no springs: one restart, at the start), atol =
// 1e-2 rtol. Measured |ΔE/E| for rtol 1e-6 … 1e-13:
//   cvode_adams 8.6e-7 3.0e-7 1.1e-8 1.7e-8 2.1e-9 4.8e-11 4.7e-11 1.0e-12
//               (172 … 330 steps, 241 … 538 right-hand sides), slope 0.82
//   cvode_bdf   2.1e-5 1.9e-6 3.7e-7 2.0e-7 1.2e-8 1.1e-9 1.7e-10 2.6e-11
//               (213 … 647 steps, 454 … 1654 right-hand sides), slope 0.84
// (gear5 needs Δt = 3e-8, ~3,000 steps, for 1e-6: LawBCollision in
// test_energy.cpp). Not smooth in rtol (where the steps land on the contact
// corners matters), but proportional on the whole. Asserted: fitted slope
// of log |ΔE/E| against log rtol ≥ 0.75, every |ΔE/E| < 1000 rtol (measured
// ≤ 200 rtol), and < 1e-10 at rtol 1e-13.
TEST_P(CvodeScheme, LawBImpactEnergyErrorFallsWithTheTolerance) {
  const std::string scheme = GetParam();
  std::vector<double> tol, err;
  std::printf("law B hexagons, %s: rtol, ΔE/E, restitution, CVODE steps, rhs evaluations\n", scheme.c_str());
  for (double rtol = 1e-6; rtol > 1e-13; rtol /= 10) {
    World w = World::from_scene(hexagon_scene(scheme, 1e-5, rtol));
    ASSERT_NE(w.integrator().adaptive(), nullptr);
    const CollisionReport c = run_collision(w, 0.05);
    ASSERT_TRUE(c.touched && c.separated);
    const CvodeStatistics st = w.integrator().adaptive()->statistics();
    std::printf("  %.0e  %+.3e  %.9f  %ld  %ld\n", rtol, c.relative_energy_change, c.restitution, st.steps,
                st.rhs_evaluations);
    tol.push_back(rtol);
    err.push_back(std::abs(c.relative_energy_change));
    EXPECT_LT(err.back(), 1000 * rtol) << "rtol " << rtol;
  }
  // Least-squares slope of log |ΔE/E| against log rtol.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(tol.size());
  for (std::size_t k = 0; k < tol.size(); ++k) {
    const double x = std::log(tol[k]), y = std::log(err[k]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  std::printf("  slope of log|ΔE/E| against log rtol: %.2f\n", slope);
  EXPECT_GE(slope, 0.75);
  EXPECT_LT(err.back(), 1e-10);
}

// Law B disks, head on, ζ = 0.5: e = exp(−γ t_c / 2), t_c = π / √(ω0² − γ²/4).
TEST_P(CvodeScheme, LawBDisksRestitutionMatchesTheSpringDashpot) {
  const double r = 0.005;
  Scene s = test::bare_scene("spheropolygon", GetParam(), 1e-6, kN);
  s.integrator.rtol = 1e-10;
  s.integrator.atol = 1e-14;
  ParticleSpec a, b;
  a.vertices = {{0.0, 0.0}};
  a.radius = r;
  a.velocity = {0.5, 0.0};
  b.vertices = {{2 * r + 1.03e-5, 0.0}};
  b.radius = r;
  b.velocity = {-0.5, 0.0};
  s.particles = {a, b};
  const double m = World::from_scene(s).particles().mass(0);
  const double omega0 = std::sqrt(kN / effective_mass(m, m));
  s.contact.gamma_n = 2 * 0.5 * omega0;
  const double gamma = s.contact.gamma_n;
  const double tc = std::numbers::pi / std::sqrt(omega0 * omega0 - gamma * gamma / 4);
  World w = World::from_scene(s);
  const CollisionReport c = run_collision(w, 0.01);
  std::printf("%s disks ζ = 0.5: e %.9f (analytic %.9f)\n", GetParam().c_str(), c.restitution, std::exp(-gamma * tc / 2));
  EXPECT_NEAR(c.restitution / std::exp(-gamma * tc / 2), 1.0, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Cvode, CvodeScheme, ::testing::Values("cvode_adams", "cvode_bdf"));

namespace {

struct Outcome {
  Vec2 v0, v1;
  double w0 = 0, w1 = 0;
  double sliding = 0;  // J dissipated by sliding
};

Outcome frictional_collision(const std::string& tangential, const std::string& scheme, double dt, double rtol) {
  Scene s = test::bare_scene("overlap_area", scheme, dt, kN);
  s.contact.tangential = tangential;
  s.contact.gamma_n = 4e3;
  s.contact.gamma_t = 8e2;
  s.integrator.rtol = rtol;
  s.integrator.atol = 1e-3 * rtol;
  ParticleSpec a, b;
  a.vertices = test::regular_polygon(6, 0.006, {0.0, 0.0}, 0.1);
  a.velocity = {1.0, 0.2};
  a.angular_velocity = 30;
  b.vertices = test::regular_polygon(5, 0.005, {0.0125, 0.003}, 0.4);
  b.velocity = {-0.5, 0.0};
  b.angular_velocity = -10;
  s.particles = {a, b};
  World w = World::from_scene(s);
  const CollisionReport c = run_collision(w, 0.05);
  EXPECT_TRUE(c.touched && c.separated);
  const Particles& P = w.particles();
  return {P.velocity[0], P.velocity[1], P.angular_velocity[0], P.angular_velocity[1], c.after.sliding};
}

double difference(const Outcome& a, const Outcome& b) {  // relative to the velocity scale 1 m/s, ω R
  const double R = 0.006;
  return std::max({(a.v0 - b.v0).norm(), (a.v1 - b.v1).norm(), std::abs(a.w0 - b.w0) * R, std::abs(a.w1 - b.w1) * R});
}

}  // namespace

class CvodeFriction : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

// The reference is gear5 at Δt = 3.125e-9 s; with the Coulomb cap gear5
// converges at first order, so |gear5(6.25e-9) − reference| estimates the
// reference's own error. The Coulomb rule acts at the end of each event
// interval, a first-order effect of the interval. Measured (outcome
// difference in m/s; sliding dissipation error):
//   gear5 Δt 1e-7 … 6.25e-9: 8.7e-5, 6.7e-5, 1.8e-5, 8.7e-6, 6.8e-6
//   cvode (rtol 1e-10), interval 1e-6: 4.0e-6 (cundall_strack), 1.4e-5
//   (anchored), dissipation +1.7 %; interval 1e-7: 2.3e-6 / 6e-7, +0.18 %.
// Asserted at interval 1e-7: within twice the reference's error estimate
// and the dissipation within 1 %; from 1e-6 to 1e-7 the dissipation error
// falls ≥ 3× (first order in the interval).
TEST_P(CvodeFriction, LawACollisionWithFrictionMatchesConvergedGear) {
  const auto [tangential, scheme] = GetParam();
  const Outcome ref = frictional_collision(tangential, "gear5", 3.125e-9, 0);
  const double ref_error = difference(frictional_collision(tangential, "gear5", 6.25e-9, 0), ref);
  ASSERT_GT(ref.sliding, 0) << "no sliding: the test checks less than it says";
  std::vector<double> dissipation_error;
  for (double interval : {1e-6, 1e-7}) {
    const Outcome cv = frictional_collision(tangential, scheme, interval, 1e-10);
    std::printf("%s %s interval %.0e: |cvode − ref| %.3e (ref error estimate %.3e); sliding J: ref %.6e cvode %.6e\n",
                tangential.c_str(), scheme.c_str(), interval, difference(cv, ref), ref_error, ref.sliding, cv.sliding);
    dissipation_error.push_back(std::abs(cv.sliding / ref.sliding - 1));
    if (interval == 1e-7) {
      EXPECT_LT(difference(cv, ref), 2 * ref_error);
      EXPECT_LT(dissipation_error.back(), 1e-2);
    }
  }
  EXPECT_LT(dissipation_error[1], dissipation_error[0] / 3);
}

INSTANTIATE_TEST_SUITE_P(Cvode, CvodeFriction,
                         ::testing::Combine(::testing::Values("cundall_strack", "anchored"),
                                            ::testing::Values("cvode_adams", "cvode_bdf")));

// ---------------------------------------------------------------------------
// 4. One load cycle of the 49-polygon sample (tests/data/small.toml, law A,
//    friction, damping, stress-controlled walls), prepared once with gear5;
//    then the same cycle with every scheme.
// ---------------------------------------------------------------------------

namespace {

struct CycleRun {
  double gamma = 0, phi = 0, seconds = 0;
};

const Scene& prepared_small_sample() {
  static const Scene prepared = [] {
    const char* env = std::getenv("SPRAT_TEST_DATA");
    const std::string data = env ? env : SPRAT_TEST_DATA_DIR;
    Scene scene = load_scene(data + "/small.toml");
    World world = World::from_scene(scene);
    prepare_sample(world, scene);
    return snapshot_scene(scene, world);
  }();
  return prepared;
}

CycleRun one_cycle(const std::string& scheme, double dt, double rtol, std::uint64_t perturbation_seed = 0) {
  Scene s = prepared_small_sample();
  if (perturbation_seed) {
    s.loading.perturbation = 1e-12;
    s.loading.perturbation_seed = perturbation_seed;
  }
  s.integrator.scheme = scheme;
  s.integrator.dt = dt;
  s.integrator.rtol = rtol;
  s.integrator.atol = 1e-2 * rtol;
  s.loading.cycles = 1;
  World w = World::from_scene(s);
  struct Last : CycleObserver {
    CycleRow row;
    void cycle_done(const CycleRow& r, double, std::uint64_t) override { row = r; }
  } observer;
  const auto start = std::chrono::steady_clock::now();
  run_cycles(w, s, observer);
  if (const CvodeIntegrator* cv = w.integrator().adaptive()) {
    const CvodeStatistics st = cv->statistics();
    std::printf("  %s: %lu intervals, %ld CVODE steps, %ld rhs, %ld restarts, %ld error-test failures, %ld nonlinear failures, order %d\n",
                scheme.c_str(), (unsigned long)w.steps(), st.steps, st.rhs_evaluations, st.restarts, st.error_test_failures, st.nonlinear_failures, st.last_order);
  }
  return {observer.row.state.gamma, observer.row.state.phi,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()};
}

}  // namespace

// γ after the cycle at h, h/2 and h/4 (CVODE: the event interval, with
// rtol, rtol/10, rtol/100). Each scheme's error estimate at h/4 is Roache's
// grid convergence index for three solutions, E = F_s |γ2 − γ4| / (2^p − 1)
// with the safety factor F_s = 1.25 (Roache 1994; ASME V&V 20), and the
// observed order p = log2(|γ1 − γ2| / |γ2 − γ4|) but not above 1: every
// scheme meets the Coulomb cap and the contact onsets once per step (CVODE
// once per event interval), an O(h) error, and an observed order above it
// is a three-point accident that shrinks E below the error left. Plain
// Richardson (F_s = 1, p observed) fell short on the samples of the
// preparation's later rest criteria, measured: cvode_adams 6.000219e-3
// 6.001099e-3 6.001485e-3, p 1.19, E 3.0e-7 for a distance 3.2e-7 to the
// fixed-step schemes' 6.001804e-3 (E 2.9e-9); on the next sample cvode_bdf
// 6.050009e-3 6.050889e-3 6.051310e-3, p 1.07, E 4.2e-7 (at p = 1) for 4.9e-7
// — 15 % short, the estimate's own error from three points. The event
// interval, not rtol, sets CVODE's error: rtol 1e-7 at h = Δt gave
// 6.000163e-3 against 6.000219e-3 at 1e-6. Asserted: every scheme converges
// (the differences shrink, p > 0), and for every pair |γ4_a − γ4_b| ≤
// E_a + E_b.
// Richardson holds only where the error is a smooth power of the step, and
// the two families get there at different steps:
//  * CVODE from its event interval h = Δt = 2.5 µs (rtol 1e-6), e.g.
//    cvode_adams 6.090051e-3 6.091068e-3 6.091475e-3, p 1.32, E 2.7e-7 (an
//    earlier sample, as below);
//  * the fixed-step schemes (the Coulomb cap and contact onsets act once per
//    step) only below ≈ Δt/8. Above it their γ moves in steps — flat over a
//    halving where no slip changes, then a jump — so the last difference can
//    be far below the error left. gear5 against Δt (measured; CVODE's
//    converged γ is 6.09150e-3–6.09156e-3): Δt 6.080388e-3, /2 6.086000e-3,
//    /4 6.086851e-3, /8 6.087793e-3, /16 6.087881e-3, /32 6.089626e-3,
//    /64 6.090854e-3, /128 6.091362e-3 (verlet at /64: 6.090854e-3, gear4
//    the same to 1e-9). From Δt, Δt/2, Δt/4 the estimate was E 1.5e-7 for an
//    error of 4.7e-6 (a round-off change of the overlap kernel moved the
//    plateau; the estimate from those steps had passed before by luck, p
//    0.26, E 1.5e-5). From Δt/16, /32, /64: p 0.51, E 2.9e-6 for an error of
//    7e-7; from /32 on, p 1.27.
// So the fixed-step schemes run at h = Δt/16 (≈ 13 s for the three steps).
TEST(CvodeCycle, EverySchemeGivesTheSameGammaWithinItsErrorEstimate) {
  struct Case {
    std::string scheme;
    double h, rtol;
    double gamma = 0, error = 0, order = 0;
  };
  const double dt = 2.5e-6;
  std::vector<Case> cases = {{"gear5", dt / 16, 0},       {"gear4", dt / 16, 0},     {"verlet", dt / 16, 0},
                             {"cvode_adams", dt, 1e-6}, {"cvode_bdf", dt, 1e-6}};
  for (Case& c : cases) {
    const CycleRun r1 = one_cycle(c.scheme, c.h, c.rtol);
    const CycleRun r2 = one_cycle(c.scheme, c.h / 2, c.rtol / 10);
    const CycleRun r4 = one_cycle(c.scheme, c.h / 4, c.rtol / 100);
    const double d12 = std::abs(r1.gamma - r2.gamma), d24 = std::abs(r2.gamma - r4.gamma);
    c.order = std::log2(d12 / d24);
    c.gamma = r4.gamma;
    constexpr double kSafety = 1.25;  // F_s of the grid convergence index
    c.error = kSafety * d24 / (std::pow(2.0, std::min(c.order, 1.0)) - 1);
    std::printf("%-12s γ %.9e %.9e %.9e  observed order %.2f  E %.2e  (%.2f s / %.2f s / %.2f s)\n", c.scheme.c_str(),
                r1.gamma, r2.gamma, r4.gamma, c.order, c.error, r1.seconds, r2.seconds, r4.seconds);
    EXPECT_LT(d24, d12) << c.scheme << " does not converge";
  }
  for (std::size_t a = 0; a < cases.size(); ++a)
    for (std::size_t b = a + 1; b < cases.size(); ++b)
      EXPECT_LE(std::abs(cases[a].gamma - cases[b].gamma), cases[a].error + cases[b].error)
          << cases[a].scheme << " vs " << cases[b].scheme;
}
