// The largest-stable-Δt bisection of `sprat bench stability`
// (lib/bench/stability.hpp) against limits known in advance.
//
//  1. The bracketing/bisection itself on step predicates (known thresholds,
//     above the start, below it, beyond the largest factor allowed).
//  2. A law-B disk (one-vertex spheropolygon) squeezed between two held
//     walls, started at rest off centre: both wall contacts stay closed, so it
//     is a harmonic oscillator with stiffness 2 k_n and
//     E = k_n (δ0² + x²) + ½ m v² (the walls' preload δ0 = 0.1 mm, x0 = δ0/4).
//     - verlet: started at rest, velocity Verlet keeps
//       v² + ω² (1 − (ωΔt)²/4) x² exactly, so E ≤ E(0) for every ωΔt < 2 and
//       E grows exponentially above 2. The limit is ωΔt = 2, i.e.
//       Δt/√(m/k_n) = 2/√2 = √2 exactly, whatever the growth threshold.
//     - gear5, gear4: the same oscillator run through the scheme's own
//       predictor–corrector on one degree of freedom (no world, no contacts,
//       no walls) gives the predicted limit under the same criterion; the
//       world's bisection must find the same bracket. The spectral radius of
//       the one-step map is printed beside it (the limit of an infinite run).
//     - the limit in units of √(m/k_n) does not depend on k_n (k_n × 100).
//  Growth threshold 1.5 here (not the bench's 10): the preload energy k_n δ0²
//  dominates E, and 10 × E(0) would need an amplitude that opens the contacts.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>

#include "bench/stability.hpp"
#include "integrators/gear.hpp"
#include "shapes.hpp"
#include "world/world.hpp"

using namespace sprat;

namespace {

constexpr double kN = 1.6e8;
constexpr double kR = 0.005;       // disk radius (m)
constexpr double kPreload = 1e-4;  // overlap with each wall at x = 0 (m)

StabilitySettings disk_settings() {
  StabilitySettings s;
  s.steps = 2000;
  s.growth = 1.5;
  s.kick = 0;  // started at rest, displaced: the analytic start
  s.tolerance = 2e-3;
  return s;
}

Scene disk_scene(const std::string& scheme, double k_n = kN) {
  Scene s = test::bare_scene("spheropolygon", scheme, 1e-6, k_n);
  s.walls.enabled = true;
  s.walls.position = std::array<double, 4>{-(kR - kPreload), kR - kPreload, -0.05, 0.05};
  ParticleSpec disk;
  disk.vertices = {{kPreload / 4, 0.0}};
  disk.radius = kR;
  s.particles = {disk};
  return s;
}

double disk_mass() { return World::from_scene(disk_scene("gear5")).particles().mass(0); }

// The disk on one degree of freedom through the Gear scheme itself:
// x'' = −ω² x, ω² = 2 k_n/m; the energy as the bench measures it (potential
// at the predicted position — the state of the last force evaluation — and
// kinetic energy at the corrected velocity). Stable: E ≤ growth · E(0) for
// all steps.
bool gear_model_stable(const std::string& scheme, double factor, const StabilitySettings& s) {
  const double m = disk_mass();
  const double dt = factor * std::sqrt(m / kN);
  const double w2 = 2 * kN / m;
  const GearPredictorCorrector g = *GearPredictorCorrector::from_scheme(scheme, dt);
  GearHistory h;
  std::vector<double> x{kPreload / 4}, v{0.0}, a{-w2 * x[0]};
  g.start(a, h);
  auto energy = [&](double x_pred) { return kN * (kPreload * kPreload + x_pred * x_pred) + 0.5 * m * v[0] * v[0]; };
  const double e0 = energy(x[0]);
  for (int k = 0; k < s.steps; ++k) {
    g.predict(x, v, h);
    const double x_pred = x[0];
    a[0] = -w2 * x_pred;
    g.correct(x, v, a, h);
    const double e = energy(x_pred);
    if (!std::isfinite(e) || e > s.growth * e0) return false;
  }
  return true;
}

// Spectral radius of the scheme's one-step map for x'' = −ω² x at ωΔt = h_omega.
double gear_spectral_radius(const std::string& scheme, double h_omega) {
  const GearPredictorCorrector g = *GearPredictorCorrector::from_scheme(scheme, 1.0);  // Δt = 1, ω = h_omega
  const int n = g.values();  // state: x, v, r2..r(n−1)
  Eigen::MatrixXd M(n, n);
  for (int col = 0; col < n; ++col) {
    GearHistory h;
    h.resize(1);
    std::vector<double> x{col == 0 ? 1.0 : 0.0}, v{col == 1 ? 1.0 : 0.0}, a{0.0};
    for (int k = 2; k < n; ++k) h.r[static_cast<std::size_t>(k - 2)][0] = col == k ? 1.0 : 0.0;
    g.predict(x, v, h);
    a[0] = -h_omega * h_omega * x[0];
    g.correct(x, v, a, h);
    M(0, col) = x[0];
    M(1, col) = v[0];
    for (int k = 2; k < n; ++k) M(k, col) = h.r[static_cast<std::size_t>(k - 2)][0];
  }
  return M.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace

TEST(Bisection, FindsAKnownThresholdFromEitherSide) {
  StabilitySettings s;
  s.tolerance = 1e-3;
  for (const double limit : {0.7371, 0.0137, 3.3, 0.1}) {
    std::vector<double> probed;
    const StabilityBracket b = bisect_stability_limit(
        [&](double f) {
          probed.push_back(f);
          return f <= limit;
        },
        s);
    EXPECT_LE(b.stable, limit) << limit;
    EXPECT_GT(b.unstable, limit) << limit;
    EXPECT_LE(b.unstable / b.stable - 1, s.tolerance) << limit;
    EXPECT_EQ(b.probes, static_cast<int>(probed.size()));
    EXPECT_LT(b.probes, 20) << limit;  // ~ log2(range) + log2(1/tolerance)
  }
  // Stable up to max_factor: no unstable factor, the largest one probed.
  const StabilityBracket all = bisect_stability_limit([](double) { return true; }, s);
  EXPECT_EQ(all.unstable, 0.0);
  EXPECT_GE(all.stable, s.max_factor / 2);
  const StabilityBracket none = bisect_stability_limit([](double) { return false; }, s);
  EXPECT_EQ(none.stable, 0.0);
  EXPECT_LE(none.unstable, 2 * s.min_factor);
}

TEST(DiskBetweenWalls, VerletLimitIsOmegaDtEqualsTwo) {
  const StabilityResult r = largest_stable_dt(disk_scene("verlet"), disk_settings());
  std::printf("verlet, disk between walls: stable %.6f, unstable %.6f, analytic sqrt(2) = %.6f (%zu probes)\n", r.factor,
              r.unstable_factor, std::sqrt(2.0), r.probes.size());
  EXPECT_LE(r.factor, std::sqrt(2.0));
  EXPECT_GT(r.unstable_factor, std::sqrt(2.0));
  EXPECT_NEAR(r.time_unit, std::sqrt(disk_mass() / kN), 1e-15);
  // Below the limit the energy never exceeded E(0) (to round-off): the probe
  // measured what the analysis says, not just "less than 1.5".
  for (const StabilityProbe& p : r.probes)
    if (p.stable) {
      EXPECT_LT(p.energy_ratio, 1 + 1e-9) << "f = " << p.factor;
    }
}

class DiskBetweenWallsGear : public ::testing::TestWithParam<std::string> {};

TEST_P(DiskBetweenWallsGear, WorldBisectionMatchesTheOneDegreeOfFreedomScheme) {
  const std::string scheme = GetParam();
  const StabilitySettings s = disk_settings();
  const StabilityResult world = largest_stable_dt(disk_scene(scheme), s);
  const StabilityBracket model = bisect_stability_limit([&](double f) { return gear_model_stable(scheme, f, s); }, s);
  // Spectral limit: the smallest ωΔt on a fine grid whose spectral radius exceeds 1 + 1e-12.
  double spectral = 0;
  for (double hw = 0.01; hw < 4 && spectral == 0; hw += 1e-4)
    if (gear_spectral_radius(scheme, hw) > 1 + 1e-12) spectral = hw;
  const StabilityResult stiff = largest_stable_dt(disk_scene(scheme, 100 * kN), s);
  std::printf("%s, disk between walls: world [%.6f, %.6f], one-dof model [%.6f, %.6f], k_n x 100 [%.6f, %.6f]; "
              "spectral radius > 1 from omega dt = %.4f (factor %.4f)\n",
              scheme.c_str(), world.factor, world.unstable_factor, model.stable, model.unstable, stiff.factor,
              stiff.unstable_factor, spectral, spectral / std::sqrt(2.0));
  ASSERT_GT(model.stable, 0.0);
  ASSERT_GT(model.unstable, 0.0);
  EXPECT_NEAR(world.factor / model.stable, 1.0, s.tolerance);
  EXPECT_NEAR(world.unstable_factor / model.unstable, 1.0, s.tolerance);
  EXPECT_NEAR(stiff.factor / world.factor, 1.0, s.tolerance);
  // The README's statement about Gear on undamped contacts (measured:
  // gear5 0.3130, gear4 0.0159, the first grid point above 1 + 1e-12).
  if (scheme == "gear5") {
    EXPECT_NEAR(spectral, 0.313, 0.005);
  } else {
    EXPECT_LT(spectral, 0.05);
  }
}

INSTANTIATE_TEST_SUITE_P(Gear, DiskBetweenWallsGear, ::testing::Values("gear5", "gear4"));

TEST(Probe, ReportsTheStepAndTheReasonOfAnInstability) {
  StabilitySettings s = disk_settings();
  Scene scene = disk_scene("verlet");
  const StabilityProbe p = probe_stability(scene, 3.0, s);  // ωΔt = 4.2: |λ| ≈ 15 per step
  EXPECT_FALSE(p.stable);
  EXPECT_LT(p.steps, 5u);
  // Either criterion may fire first: the probe's energy growth or the world's
  // own detector (a particle moving 0.1 of its size in one step).
  EXPECT_TRUE(p.reason.find("energy grew") != std::string::npos ||
              p.reason.find("numerically unstable at step") != std::string::npos)
      << p.reason;
  const StabilityProbe q = probe_stability(scene, 1.0, s);
  EXPECT_TRUE(q.stable) << q.reason;
  EXPECT_EQ(q.steps, 2000u);
}
