// Energy conservation, Chrono-validation style: each test asserts a physical
// quantity to a stated tolerance and prints the measured table it rests on.
//
//  1. Law B (spheropolygon potential), frictionless and undamped: the energy
//     error of an oblique, spinning hexagon impact vanishes as Δt → 0 — with
//     the plain Gear step at second order, not at the integrator's order (see
//     LawBCollision); with [integrator] event_restart at the integrator's
//     order (tests/test_energy_events.cpp). A contact whose set of vertex–edge
//     pairs never changes converges at the integrator's order either way
//     (LawBSmoothContact).
//  2. Law B disks, head on, linear spring–dashpot: duration and restitution
//     equal the analytic values to 1e-3.
//  3. Law A (overlap area): vertex-into-edge and face-to-face impacts conserve
//     energy as Δt → 0; impacts in which both polygons have a corner inside
//     the other converge to a non-zero energy change.
//  4. A dense, undamped, frictionless law-B packing in fixed walls keeps its
//     total energy within a bound, without a drift trend.
#include "shapes.hpp"
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "loading/collision.hpp"
#include "measure/energy.hpp"
#include "world/world.hpp"

using namespace sprat;

namespace {

constexpr double kN = 1.6e8;  // k_n (N/m), the scene default
constexpr double kPi = std::numbers::pi;

using test::Flight;
using test::place;
std::vector<Vec2> rectangle(double w, double h) { return {{-w / 2, -h / 2}, {w / 2, -h / 2}, {w / 2, h / 2}, {-w / 2, h / 2}}; }

Scene bare_scene(const std::string& law, const std::string& scheme, double dt) {
  return test::bare_scene(law, scheme, dt, kN);
}

CollisionReport collide(const std::string& law, const std::string& scheme, double dt, const std::vector<Flight>& bodies,
                        double shift = 0) {
  Scene s = bare_scene(law, scheme, dt);
  for (const Flight& b : bodies) s.particles.push_back(b.spec(shift));
  World w = World::from_scene(s);
  EXPECT_EQ(w.contacts().pairs().empty() ? 0 : w.contacts().pairs()[0].state.points, 0)
      << "the bodies overlap at the start: the scene is wrong";
  CollisionReport r = run_collision(w, 0.05);
  EXPECT_TRUE(r.touched && r.separated) << law << " dt " << dt;
  return r;
}

// Least-squares slope of log y against log x.
double log_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double lx = std::log(x[k]), ly = std::log(y[k]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

int nominal_order(const std::string& scheme) { return scheme == "gear4" ? 4 : 5; }

}  // namespace

// ---------------------------------------------------------------------------
// 1. Law B: convergence of the energy error with Δt.
//
// Two hexagons (circumradius 5 mm, sweep radius r = 0.5 mm = 0.05 × size),
// oblique impact with spin, frictionless and undamped, with the plain Gear
// step (event_restart off, the default). The criterion — the error
// falls by ≥ 2^p/1.5 from Δt to Δt/2 (p = 5 gear5, 4 gear4) — does NOT
// hold here, for either scheme: each vertex–edge pair's force k_n δ starts
// and ends with δ = 0 at a non-zero rate, so the acceleration has a corner
// there (x''' jumps by ~k_n v_n / m_eff). Gear's Nordsieck history is a
// polynomial fit of the past steps and cannot follow the corner: the step
// that contains it makes a velocity error ~ C(φ) (k_n/m_eff) v_n Δt², φ the
// position of the event within the step (a phase scan of a disk–disk impact
// shows C(φ) sweeping through zero, sawtooth-like). So the relative energy
// change is O((ω0 Δt)²), ω0² = k_n/m_eff, with a coefficient that jumps as
// the event phases move when Δt is halved — per-halving ratios measured from
// −7 to 12. What is true and asserted: averaged over the grid phase (the
// same impact started at M shifts of the time grid), the error falls at
// order 2 (fitted order ≥ 1.8, measured ≈ 2.0 for both schemes over five
// halvings), and every single run stays below 0.5 (ω0 Δt)² (measured ≤
// 0.25). With event_restart = true the criterion holds for this very impact
// (tests/test_energy_events.cpp: the steps containing an event are bridged
// by an accurate one-step method broken at the event, and the history is
// rebuilt after it; ratios 26–35 for gear5, 17–20 for gear4, every grid
// phase). LawBSmoothContact shows the nominal order where the contact set
// does not change.
// ---------------------------------------------------------------------------

class LawBCollision : public ::testing::TestWithParam<std::string> {};

TEST_P(LawBCollision, EnergyErrorVanishesAtSecondOrderInDt) {
  const std::string scheme = GetParam();
  const double R = 0.005, r = 0.0005;
  const std::vector<Flight> hexagons = {{test::regular_polygon(6, R), {0, 0}, 0.1, {1.0, 0.2}, 30, r},
                                        {test::regular_polygon(6, R), {0.0112, 0.004}, 0.4, {-0.5, 0.0}, -20, r}};
  const int phases = 8;
  double omega0 = 0;
  std::vector<double> dts, mean_error;
  double worst = 0;  // max over runs of |ΔE/E| / (ω0 Δt)²
  std::printf("law B hexagons, %s: dt, ΔE/E (grid phase 0), mean |ΔE/E| over %d phases, ratio to the previous dt "
              "(issue's criterion ≥ %.1f), mean/(ω0 dt)²\n",
              scheme.c_str(), phases, std::pow(2.0, nominal_order(scheme)) / 1.5);
  for (double dt = 1e-6; dt > 3e-8; dt /= 2) {
    double sum = 0, first = 0;
    for (int k = 0; k < phases; ++k) {
      const CollisionReport c = collide("spheropolygon", scheme, dt, hexagons, k * dt / phases);
      if (omega0 == 0) {
        Scene s = bare_scene("spheropolygon", scheme, dt);
        s.particles = {hexagons[0].spec(), hexagons[1].spec()};
        const World w = World::from_scene(s);
        omega0 = std::sqrt(kN / effective_mass(w.particles().mass(0), w.particles().mass(1)));
      }
      if (k == 0) first = c.relative_energy_change;
      sum += std::abs(c.relative_energy_change);
      worst = std::max(worst, std::abs(c.relative_energy_change) / std::pow(omega0 * dt, 2));
    }
    const double mean = sum / phases;
    std::printf("  %.4e  %+.3e  %.3e  %6.2f  %.3f\n", dt, first, mean, mean_error.empty() ? 0.0 : mean_error.back() / mean,
                mean / std::pow(omega0 * dt, 2));
    dts.push_back(dt);
    mean_error.push_back(mean);
  }
  const double order = log_slope(dts, mean_error);
  std::printf("  fitted order %.2f; max |ΔE/E|/(ω0 dt)² = %.3f\n", order, worst);
  EXPECT_GE(order, 1.8);
  EXPECT_LE(order, 2.6);  // not the nominal order: the contact events dominate
  EXPECT_LT(worst, 0.5);
  EXPECT_LT(mean_error.back(), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Gear, LawBCollision, ::testing::Values("gear4", "gear5"));

// The integrator's nominal order, where it applies: a law-B disk (r = 5 mm)
// squeezed between two fixed walls (overlap 0.1 mm ± 0.05 mm, never zero),
// started at rest off centre. The force is linear and smooth, so once the
// start transient has passed (the history starts with r3..r5 = 0 although
// x'''' ≠ 0, an O(Δt⁴) start error) the energy drift over 1 ms (≈ 10
// periods) must fall by ≥ 2^p/1.5 per halving of Δt — the issue's
// criterion. Measured ratios: gear5 31.0, 31.8, 32.0; gear4 30.7, 29.7, 28.0
// (its fifth-order secular term, settling towards 16 at smaller Δt).
class LawBSmoothContact : public ::testing::TestWithParam<std::string> {};

TEST_P(LawBSmoothContact, EnergyDriftConvergesAtTheIntegratorsOrder) {
  const std::string scheme = GetParam();
  auto drift = [&](double dt) {
    Scene s = bare_scene("spheropolygon", scheme, dt);
    s.walls.enabled = true;
    s.walls.position = std::array<double, 4>{-0.0049, 0.0049, -0.05, 0.05};
    ParticleSpec disk;
    disk.vertices = {{5e-5, 0.0}};
    disk.radius = 0.005;
    s.particles = {disk};
    World w = World::from_scene(s);
    w.walls().hold_all(true);
    for (long k = std::lround(2e-4 / dt); k > 0; --k) w.step();
    const double e0 = energy_ledger(w).stored();
    for (long k = std::lround(1e-3 / dt); k > 0; --k) w.step();
    return (energy_ledger(w).stored() - e0) / e0;
  };
  const double criterion = std::pow(2.0, nominal_order(scheme)) / 1.5;
  std::printf("law B disk between walls, %s: dt, ΔE/E over 1 ms, ratio (criterion ≥ %.1f)\n", scheme.c_str(), criterion);
  double previous = 0;
  for (double dt = 1e-6; dt > 1e-7; dt /= 2) {
    const double e = drift(dt);
    std::printf("  %.4e  %+.3e  %6.2f\n", dt, e, previous == 0 ? 0.0 : previous / e);
    if (previous != 0) {
      EXPECT_GE(previous / e, criterion) << "dt " << dt;  // same sign, and falling faster than 2^p/1.5
    }
    previous = e;
  }
}

INSTANTIATE_TEST_SUITE_P(Gear, LawBSmoothContact, ::testing::Values("gear4", "gear5"));

// ---------------------------------------------------------------------------
// 2. Law B disks, head on, linear spring–dashpot.
//
// Two disks (one-vertex spheropolygons, r = 5 mm, ρ = 1000 kg/m³) approach at
// 1 m/s. With f = k_n δ − m_eff γ_n δ' the overlap obeys
// δ'' + γ_n δ' + ω0² δ = 0, ω0² = k_n/m_eff, so the overlap returns to zero
// after t_c = π/√(ω0² − γ_n²/4) and the restitution is e = exp(−γ_n t_c/2)
// (the force turns attractive just before the end, as the law is written).
// γ_n = 2 ζ ω0 with ζ ∈ {0, 0.05, 0.5, 0.9}. The contact start and end are
// the zero crossings of the gap |x_j − x_i| − 2r, interpolated by a quadratic
// through three steps around each (run_collision's own duration counts
// whole steps; it is checked to one Δt). The restitution is read 10 steps
// after the end: the Gear history needs a few steps to forget the contact,
// and the velocity at the first free step (run_collision's) is off by up to
// 1e-3 of e at Δt = 1e-7, ζ = 0.5 (checked to 1e-3 too).
// Δt = 1e-9 s (5·10⁴–1.1·10⁵ steps per contact, ≈ 0.25 s for all four):
// with damping the force jumps at contact start and end (the dashpot acts
// at δ = 0, δ' ≠ 0), so the restitution error is first order, O(γ_n Δt),
// with a phase-dependent coefficient — measured at Δt = 1e-7: 5e-4
// (ζ = 0.05), 2e-3 (ζ = 0.5), 1.5e-3 (ζ = 0.9); it needs Δt ≲ 1e-8 to stay
// below 1e-3. Measured at Δt = 1e-9: duration errors ≤ 2e-10, restitution
// errors 5e-10, 1.1e-6, 3.3e-5, 8.7e-5 for ζ = 0, 0.05, 0.5, 0.9. (With
// [integrator] event_restart the jumps are stepped across: 1e-11 at
// Δt = 5e-8, tests/test_energy_events.cpp.)
// ---------------------------------------------------------------------------

class LawBDisks : public ::testing::TestWithParam<double> {};

namespace {

// Root of the quadratic through (t_k, g_k), k = 0..2, lying in [t0, t2].
double zero_crossing(const double (&t)[3], const double (&g)[3]) {
  // Newton form: g(t) = g0 + d01 (t − t0) + d012 (t − t0)(t − t1).
  const double d01 = (g[1] - g[0]) / (t[1] - t[0]), d12 = (g[2] - g[1]) / (t[2] - t[1]);
  const double d012 = (d12 - d01) / (t[2] - t[0]);
  double x = t[1] - g[1] / d12;  // the secant through the last two steps, then Newton on the quadratic
  for (int k = 0; k < 20; ++k) {
    const double f = g[0] + d01 * (x - t[0]) + d012 * (x - t[0]) * (x - t[1]);
    const double df = d01 + d012 * ((x - t[0]) + (x - t[1]));
    x -= f / df;
  }
  return x;
}

}  // namespace

TEST_P(LawBDisks, DurationAndRestitutionMatchTheSpringDashpot) {
  const double zeta = GetParam();
  const double r = 0.005, dt = 1e-9;
  const test::DampedDisks disks = test::damped_disks(bare_scene("spheropolygon", "gear5", dt), r, 1.03e-5, zeta);
  const Scene& s = disks.scene;
  const double gamma = s.contact.gamma_n, tc = disks.duration, e_expected = disks.restitution;

  World w = World::from_scene(s);
  Particles& P = w.particles();
  auto gap = [&] { return (P.position[1] - P.position[0]).norm() - 2 * r; };
  const double vn_before = (P.velocity[1] - P.velocity[0]).x();
  double t[3] = {0, 0, w.time()}, g[3] = {0, 0, gap()};
  double start = -1, end = -1;
  for (int k = 0; k < 1000000 && end < 0; ++k) {
    w.step();
    t[0] = t[1], g[0] = g[1], t[1] = t[2], g[1] = g[2];
    t[2] = w.time(), g[2] = gap();
    if (k < 2) continue;
    // The crossing lies between t1 and t2 (or t0 and t1): the quadratic uses the three latest steps.
    if (start < 0 && g[2] < 0) start = zero_crossing(t, g);
    if (start >= 0 && g[2] >= 0 && g[1] < 0) end = zero_crossing(t, g);
  }
  ASSERT_GT(start, 0);
  ASSERT_GT(end, start);
  for (int k = 0; k < 10; ++k) w.step();  // well apart
  const double restitution = -(P.velocity[1] - P.velocity[0]).x() / vn_before;
  const double duration = end - start;

  // run_collision on the same scene: same restitution, duration to one step.
  World w2 = World::from_scene(s);
  const CollisionReport c = run_collision(w2, 0.01);

  std::printf("law B disks ζ = %.2f (γ_n = %.4g 1/s): t_c %.6e s (analytic %.6e, rel. error %.2e; run_collision %.6e), "
              "e %.6f (analytic %.6f, rel. error %.2e; run_collision %.6f)\n",
              zeta, gamma, duration, tc, duration / tc - 1, c.contact_duration, restitution, e_expected,
              restitution / e_expected - 1, c.restitution);
  EXPECT_NEAR(duration / tc, 1.0, 1e-3);
  EXPECT_NEAR(restitution / e_expected, 1.0, 1e-3);
  EXPECT_NEAR(c.restitution / e_expected, 1.0, 1e-3);
  EXPECT_NEAR(c.contact_duration, tc, dt * 1.001);
}

INSTANTIATE_TEST_SUITE_P(Damping, LawBDisks, ::testing::Values(0.0, 0.05, 0.5, 0.9));

// ---------------------------------------------------------------------------
// 3. Law A (overlap area), frictionless and undamped.
//
// Where one polygon's boundary inside the other is a single straight
// segment (a vertex into an edge, a face into a wider face) the overlap is
// P_i ∩ H, H the half-plane of P_j's edge, and law A is exactly the gradient
// of W = (k_n/L_c) ∫_{P_i ∩ H} depth dA: for a rigid virtual motion u of P_i,
// dW = (k_n/L_c) ∫ ∇depth·u dA = −(k_n/L_c) A N·(U + Ω × (c − x_i)), i.e. the
// force k_n A/L_c along the edge normal N at the overlap centroid c — law A.
// Such impacts conserve energy as Δt → 0 (the lead's finding, confirmed).
//
// When BOTH polygons have a corner inside the other (corner–corner, or
// faces offset sideways so that each has one corner in the other) the
// contact line joins two crossings on different edges and law A has no
// potential: at fixed angles, with a, b the overlaps along the two edge
// directions, the force is (k_n/L_c) A ∇A/|∇A| (∇A = (b, a) for two
// axis-aligned squares), whose curl ∝ ab(b² − a²)/(a² + b²)^{3/2} ≠ 0.
// A reduced two-degree-of-freedom model of exactly that force (translations
// only) predicts −18.5 % of the relative kinetic energy for the
// "corner-corner, simultaneous" case, which sprat reproduces to 4 digits
// when rotation is suppressed (inertia × 10⁶, checked outside this file);
// with rotation the limit is −5.96 % of the total energy.
//
// NB: this needed a fix in run_collision (lib/loading/collision.cpp): law A's
// ledger entry for "stored" normal energy is minus the work of its normal
// force, which after separation is exactly the energy the law created or
// destroyed; counting it as stored made relative_energy_change ≈ 0 for every
// law-A impact, by construction. It is now zero once the bodies separated.
// ---------------------------------------------------------------------------

namespace {

struct LawACase {
  const char* name;
  std::vector<Flight> bodies;
};

const double kSquare = 0.008;  // side (m)

std::vector<LawACase> conservative_cases() {
  const double R = 0.005, a = kSquare;
  return {
      {"hexagons_oblique_spin", {{test::regular_polygon(6, R), {0, 0}, 0.1, {1.0, 0.2}, 30}, {test::regular_polygon(6, R), {0.0105, 0.004}, 0.4, {-0.5, 0}, -20}}},
      {"corner_into_face_spin",
       {{rectangle(0.02, 0.02), {0, 0}, 0, {0, 0}, 0},
        {rectangle(a, a), {0.01 + a / std::sqrt(2.0) + 1e-4, 0.002}, kPi / 4 + 0.1, {-0.5, 0.1}, 20}}},
      {"triangles_spin", {{test::regular_polygon(3, R), {0, 0}, 0.3, {0.5, 0}, 40}, {test::regular_polygon(3, R), {0.0095, 0.002}, 1.2, {-0.5, 0}, -30}}},
      {"bars_spin", {{rectangle(0.02, 0.004), {0, 0}, 0.2, {0.4, 0}, 50}, {rectangle(0.02, 0.004), {0.006, 0.009}, -0.3, {0, -0.5}, -40}}},
      {"face_to_face_centred",
       {{rectangle(0.02, 0.02), {0, 0}, 0, {0, 0}, 0}, {rectangle(0.006, 0.006), {0.0131, 0.001}, 0, {-0.5, 0}, 0}}},
  };
}

std::vector<LawACase> corner_corner_cases() {
  const double a = kSquare;
  return {
      // Corners meet at once (gaps 0.25 mm and 0.1 mm closed at 0.5 and 0.2 m/s).
      {"corner_corner_simultaneous", {{rectangle(a, a), {0, 0}, 0, {0, 0}, 0}, {rectangle(a, a), {a + 2.5e-4, a + 1e-4}, 0, {-0.5, -0.2}, 0}}},
      // x overlaps first: a thin corner–corner overlap, wide along x.
      {"corner_corner_staggered", {{rectangle(a, a), {0, 0}, 0, {0, 0}, 0}, {rectangle(a, a), {a + 1e-4, a + 2e-4}, 0, {-0.5, -0.2}, 0}}},
      {"corner_corner_spin", {{rectangle(a, a), {0, 0}, 0, {0, 0}, 0}, {rectangle(a, a), {a + 1e-4, a + 2e-4}, 0.05, {-0.5, -0.3}, 10}}},
      // Faces offset sideways by half a side: each square has one corner in the other.
      {"faces_offset_half", {{rectangle(a, a), {0, 0}, 0, {0, 0}, 0}, {rectangle(a, a), {a + 1e-4, a / 2}, 0, {-0.5, 0}, 0}}},
  };
}

}  // namespace

// Measured (gear5), ΔE/E at dt = 2.5e-7 … 1.5625e-8:
//   hexagons_oblique_spin  −5.2e-9 … −1.6e-12     corner_into_face_spin −1.4e-10 … −9e-13
//   triangles_spin         −4.7e-9 … −6.0e-13     bars_spin             −3.7e-10 … +1e-13
//   face_to_face_centred   +2.85e-5, 1.20e-5, 3.00e-6, 8.1e-7, 2.1e-7 (order ≈ 2)
// Asserted: at the finest Δt, |ΔE/E| < 1e-6 and at least 50× below the
// coarsest Δt's (or at the round-off floor, 1e-11).
class LawAConservative : public ::testing::TestWithParam<LawACase> {};

TEST_P(LawAConservative, EnergyChangeVanishesAsDtShrinks) {
  const LawACase& c = GetParam();
  std::vector<double> e;
  std::printf("law A %s: dt, ΔE/E\n", c.name);
  for (double dt = 2.5e-7; dt > 1e-8; dt /= 2) {
    e.push_back(collide("overlap_area", "gear5", dt, c.bodies).relative_energy_change);
    std::printf("  %.4e  %+.4e\n", dt, e.back());
  }
  EXPECT_LT(std::abs(e.back()), 1e-6);
  EXPECT_TRUE(std::abs(e.back()) < 1e-11 || std::abs(e.back()) < std::abs(e.front()) / 50)
      << "coarsest " << e.front() << ", finest " << e.back();
}

INSTANTIATE_TEST_SUITE_P(LawA, LawAConservative, ::testing::ValuesIn(conservative_cases()),
                         [](const ::testing::TestParamInfo<LawACase>& p) { return std::string(p.param.name); });

// Measured (gear5) limits, reference dt = 7.8125e-9:
//   corner_corner_simultaneous −5.957e-2   corner_corner_staggered −2.1083e-3
//   corner_corner_spin         −1.6524e-2  faces_offset_half       −4.972e-4
// Asserted: |limit| ≥ 1e-4 (≥ 10⁵ × the vertex–edge cases' errors at the
// same Δt) and ΔE/E at dt = 6.25e-8, 3.125e-8, 1.5625e-8 within 0.5 % of
// the reference (measured ≤ 0.2 %).
class LawACornerCorner : public ::testing::TestWithParam<LawACase> {};

TEST_P(LawACornerCorner, EnergyChangeConvergesToANonZeroLimit) {
  const LawACase& c = GetParam();
  const double reference = collide("overlap_area", "gear5", 7.8125e-9, c.bodies).relative_energy_change;
  std::printf("law A %s: limit (dt = 7.8125e-9) %+.6e; dt, ΔE/E, relative difference\n", c.name, reference);
  EXPECT_GT(std::abs(reference), 1e-4);
  for (double dt = 6.25e-8; dt > 1e-8; dt /= 2) {
    const double e = collide("overlap_area", "gear5", dt, c.bodies).relative_energy_change;
    std::printf("  %.4e  %+.6e  %.2e\n", dt, e, std::abs(e / reference - 1));
    EXPECT_NEAR(e / reference, 1.0, 5e-3) << "dt " << dt;
  }
}

INSTANTIATE_TEST_SUITE_P(LawA, LawACornerCorner, ::testing::ValuesIn(corner_corner_cases()),
                         [](const ::testing::TestParamInfo<LawACase>& p) { return std::string(p.param.name); });

// ---------------------------------------------------------------------------
// 4. A dense, undamped, frictionless law-B packing (the test 5).
//
// 10 × 10 law-B squares (side ℓ = 1 cm, sweep radius 0.5 mm, ρ = 1000) on a
// square lattice whose pitch is 2 µm less than ℓ, in fixed walls 2 µm inside
// the outer faces: every face is in contact (≈ 218 contacts, ≈ 1440
// vertex–edge points), with random velocities (|v_x|, |v_y| ≤ 0.1 m/s) and
// spins (≤ 20 1/s); E0 ≈ 0.53 J, 92 % of it elastic. Gear5, Δt = 2.5e-7 s,
// 10⁵ steps (25 ms, ≈ 500 contact periods), energy sampled every 100 steps.
// Measured for velocity seeds 1, 2 (the one used), 3: max |E/E0 − 1| =
// 1.1e-4, 3.7e-5, 5.0e-5; slope × duration of a line fitted to E/E0 =
// +5.1e-5, −6.9e-5, −2.3e-5.
// Asserted: |E/E0 − 1| < 3e-4 throughout; |slope × duration| < 1.5e-4 (half
// the bound); ≥ 200 contacts on average. Runs ≈ 3 s.
//
// At Δt = 1e-6 (the step suggested for law B) the same packing is stable
// but drifts: E/E0 falls steadily by ≈ 2e-3 in 25 ms (2.5 × 10⁴ steps) for
// each seed tried, i.e. a drift trend, not a bounded fluctuation — the
// contact events' O(Δt²) errors have a systematic sign here, and gear5's
// own dissipation of the stiffest lattice modes (face contacts of four
// vertex–edge points: ω Δt ≈ 0.1–0.3) adds to it; gear4 is unstable there
// (+68 % in 0.1 s). So "no drift over 10⁵ steps" holds at 2.5e-7, not at
// 1e-6; and even at 2.5e-7 the fitted trend (−6.9e-5 for the seed used, about
// (1/4)² of the −2e-3 at 1e-6) is that same discretisation drift, merely
// below half the bound — not an absence of drift.
// ---------------------------------------------------------------------------

TEST(LawBPacking, TotalEnergyStaysBoundedWithoutDrift) {
  const int n = 10;
  const double l = 0.01, r = 5e-4, h = l / 2 - r, squeeze = 2e-6, pitch = l - squeeze;
  Scene s = bare_scene("spheropolygon", "gear5", 2.5e-7);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      ParticleSpec p;
      p.vertices = place(rectangle(2 * h, 2 * h), {i * pitch, j * pitch}, 0.0);
      p.radius = r;
      p.velocity = {0.1 * u(rng), 0.1 * u(rng)};
      p.angular_velocity = 20 * u(rng);
      s.particles.push_back(p);
    }
  const double lo = -l / 2 + squeeze, hi = (n - 1) * pitch + l / 2 - squeeze;
  s.walls.enabled = true;
  s.walls.position = std::array<double, 4>{lo, hi, lo, hi};
  World w = World::from_scene(s);
  w.walls().hold_all(true);
  const double e0 = energy_ledger(w).stored();

  const long steps = 100000, every = 100;
  double worst = 0, contacts = 0;
  std::vector<double> t, e;
  for (long k = 1; k <= steps; ++k) {
    w.step();
    if (k % every) continue;
    const EnergyLedger l_now = energy_ledger(w);
    t.push_back(w.time());
    e.push_back(l_now.stored() / e0 - 1);
    worst = std::max(worst, std::abs(e.back()));
    for (const PairContact& c : w.contacts().pairs()) contacts += c.state.touching;
    for (const ContactState& c : w.contacts().walls()) contacts += c.touching;
  }
  contacts /= static_cast<double>(t.size());
  double st = 0, se = 0, stt = 0, ste = 0;
  const double m = static_cast<double>(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) st += t[k], se += e[k], stt += t[k] * t[k], ste += t[k] * e[k];
  const double slope = (m * ste - st * se) / (m * stt - st * st);
  const double trend = slope * (t.back() - t.front());
  std::printf("law B packing: %zu particles, E0 %.4e J, %.0f contacts on average, %ld steps of %.2e s: "
              "max |E/E0 - 1| %.3e, fitted slope x duration %+.3e\n",
              w.particles().size(), e0, contacts, steps, w.dt(), worst, trend);
  EXPECT_GE(w.particles().size(), 100u);
  EXPECT_GE(contacts, 200.0);
  EXPECT_LT(worst, 3e-4);
  EXPECT_LT(std::abs(trend), 1.5e-4);
}
