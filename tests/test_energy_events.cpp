// Event restarts ([integrator] event_restart, world/event_restart.cpp): the
// Gear schemes keep their order through contact events.
//
//  1. The oblique, spinning hexagon impact of test_energy's LawBCollision
//     (law B, frictionless, undamped): with event_restart the relative
//     energy change falls by ≥ 2^p/1.5 per halving of Δt (p = 4 gear4,
//     5 gear5) — the criterion — at four phases of the time grid.
//     The same for a disk sliding over a hexagon's corner, whose closest
//     point passes the end of an edge; damped disks get the analytic
//     spring–dashpot restitution to 1e-9.
//  2. Off (the default), the step is the plain Gear step: the same bits as
//     before the feature existed.
//  3. The shipped `sprat collide` scene switches it on through the key; a
//     checkpoint written mid-contact resumes bit for bit.
#include "shapes.hpp"
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "io/checkpoint.hpp"
#include "loading/collision.hpp"
#include "world/world.hpp"

using namespace sprat;

namespace {

constexpr double kN = 1.6e8;  // k_n (N/m), the scene default
constexpr double kPi = std::numbers::pi;

// LawBCollision's bodies: circumradius 5 mm, sweep radius 0.5 mm.
std::vector<test::Flight> hexagons() {
  const double R = 0.005, r = 0.0005;
  return {{test::regular_polygon(6, R), {0, 0}, 0.1, {1.0, 0.2}, 30, r},
          {test::regular_polygon(6, R), {0.0112, 0.004}, 0.4, {-0.5, 0.0}, -20, r}};
}

World hexagon_world(const std::string& scheme, double dt, bool event_restart, double shift) {
  Scene s = test::bare_scene("spheropolygon", scheme, dt, kN);
  s.integrator.event_restart = event_restart;
  for (const test::Flight& b : hexagons()) s.particles.push_back(b.spec(shift));
  return World::from_scene(s);
}

int nominal_order(const std::string& scheme) { return scheme == "gear4" ? 4 : 5; }

}  // namespace

// The impact is one vertex–edge pair entering reach and leaving it 46 µs
// later: 2 events. Δt from 1.6e-6 s (ω0 Δt ≈ 0.10, ω0² = k_n/m_eff) to
// 2e-7 s; below, the round-off of the absolute positions (ulp(1 cm) ≈ 2e-18
// m, each rounding moving the stored energy by k_n δ ulp) adds a random walk
// of a few 1e-13 over the contact, which gear5's error (−1.5e-11 at 2e-7)
// meets at 1e-7. Measured at grid phases 0, 0.25, 0.5, 0.75 (ΔE/E at
// phase 0, then the per-halving ratios' range over the phases):
//   gear5: −4.08e-7, −1.53e-8, −5.00e-10, −1.46e-11; ratios 26.3–28.1, 29.8–30.7, 33.9–34.2
//   gear4: +7.44e-6, +3.82e-7, +2.08e-8, +1.20e-9;   ratios 18.7–19.7, 18.2–18.4, 17.3–17.4
// (without event_restart, test_energy's LawBCollision: ratios from −7 to 12;
// ΔE/E = +1.2e-4 at Δt = 4e-7 instead of −5.0e-10).
class EventRestartCollision : public ::testing::TestWithParam<std::string> {};

TEST_P(EventRestartCollision, EnergyErrorFallsAtTheSchemesOrder) {
  const std::string scheme = GetParam();
  const double criterion = std::pow(2.0, nominal_order(scheme)) / 1.5;
  const World probe = hexagon_world(scheme, 1e-6, true, 0);
  const double omega0 = std::sqrt(kN / effective_mass(probe.particles().mass(0), probe.particles().mass(1)));
  for (const double phase : {0.0, 0.25, 0.5, 0.75}) {
    std::printf("law B hexagons, %s, event_restart, grid phase %.2f: dt, ω0 dt, ΔE/E, ratio (criterion ≥ %.1f), "
                "events, restarts\n",
                scheme.c_str(), phase, criterion);
    double previous = 0;
    for (int halvings = 0; halvings <= 3; ++halvings) {  // Δt = 1.6e-6 .. 2e-7 s
      const double dt = 1.6e-6 / (1 << halvings);
      World w = hexagon_world(scheme, dt, true, phase * dt);
      const CollisionReport c = run_collision(w, 0.05);
      ASSERT_TRUE(c.touched && c.separated) << "dt " << dt;
      const double e = c.relative_energy_change;
      std::printf("  %.4e  %.4f  %+.3e  %6.2f  %llu  %llu\n", dt, omega0 * dt, e, previous == 0 ? 0.0 : previous / e,
                  static_cast<unsigned long long>(w.event_counts().events),
                  static_cast<unsigned long long>(w.event_counts().restarts));
      EXPECT_GE(w.event_counts().events, 2u) << "the contact's start and end were not located";
      if (previous != 0) {
        EXPECT_GE(previous / e, criterion) << "dt " << dt << ", phase " << phase;  // same sign, falling fast enough
      }
      previous = e;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Gear, EventRestartCollision, ::testing::Values("gear4", "gear5"));

// A disk (r = 2 mm, one vertex) sliding at 40 m/s along an edge of a
// hexagon at rest (circumradius 5 mm, r = 0.5 mm) and over its corner: the
// events include a closest point passing the edge's end (its branch
// changes, and with it the Hessian of the distance) besides pairs entering
// and leaving reach — 4 events. Δt from 4e-7 to 1e-7 s (ω0 Δt ≈ 0.05 to
// 0.012). Measured ratios over the grid phases 0, 0.25, 0.5, 0.75 (from
// 8e-7 the first halving gives 23.8–28.5 for gear5, 16.3–18.1 for gear4):
//   gear5: +1.94e-9, +6.45e-11, +2.05e-12 at phase 0; ratios 29.5–30.2, 30.2–31.5
//   gear4: −3.95e-8, −2.40e-9, −1.49e-10 at phase 0;  ratios 16.5–16.8, 16.2–16.5
// (the plain gear5 step, phase 0.3, Δt 1.6e-6 → 2e-7: ΔE/E −8.3e-5,
// +8.3e-6, −8.3e-7, +6.3e-7; ratios −10.1, −10.0, −1.3).
class EventRestartCorner : public ::testing::TestWithParam<std::string> {};

TEST_P(EventRestartCorner, EnergyErrorFallsAtTheSchemesOrder) {
  const std::string scheme = GetParam();
  const double criterion = std::pow(2.0, nominal_order(scheme)) / 1.5;
  const Vec2 corner(0, 0.005), along(std::sqrt(3.0) / 2, 0.5), out(-0.5, std::sqrt(3.0) / 2);  // the upper-left edge
  const test::Flight hexagon{test::regular_polygon(6, 0.005, Vec2::Zero(), kPi / 2), {0, 0}, 0, {0, 0}, 0, 0.0005};
  // 2.6 mm down the edge, 50 µm out of reach, closing at 1 m/s.
  const test::Flight disk{{Vec2::Zero()}, Vec2(corner - 0.0026 * along + 0.00255 * out), 0, Vec2(40 * along - out), 0,
                          0.002};
  for (const double phase : {0.0, 0.25, 0.5, 0.75}) {
    std::printf("law B disk over a hexagon's corner, %s, event_restart, grid phase %.2f: dt, ΔE/E, ratio (criterion "
                "≥ %.1f), events\n",
                scheme.c_str(), phase, criterion);
    double previous = 0;
    for (int halvings = 0; halvings <= 2; ++halvings) {  // Δt = 4e-7 .. 1e-7 s
      const double dt = 4e-7 / (1 << halvings);
      Scene s = test::bare_scene("spheropolygon", scheme, dt, kN);
      s.integrator.event_restart = true;
      s.particles = {hexagon.spec(phase * dt), disk.spec(phase * dt)};
      World w = World::from_scene(s);
      const CollisionReport c = run_collision(w, 0.05);
      ASSERT_TRUE(c.touched && c.separated) << "dt " << dt;
      const double e = c.relative_energy_change;
      std::printf("  %.4e  %+.3e  %6.2f  %llu\n", dt, e, previous == 0 ? 0.0 : previous / e,
                  static_cast<unsigned long long>(w.event_counts().events));
      EXPECT_GE(w.event_counts().events, 4u) << "the corner's events were not all located";
      if (previous != 0) {
        EXPECT_GE(previous / e, criterion) << "dt " << dt << ", phase " << phase;
      }
      previous = e;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Gear, EventRestartCorner, ::testing::Values("gear4", "gear5"));

// Law B disks head on with damping (test_energy's LawBDisks: the force
// jumps at δ = 0, so the plain step's restitution error is first order,
// 1e-3 at Δt = 1e-7 s for ζ = 0.5). With event_restart the jumps are
// stepped across: at Δt = 5e-8 s (ω0 Δt ≈ 3e-3) the restitution is the
// analytic e = exp(−γ_n t_c / 2) to 1e-9. Measured relative errors at
// Δt = 2e-7, 1e-7, 5e-8: gear5 ζ = 0.05: −1.8e-11, −1.4e-12, +9.9e-14;
// ζ = 0.5: −1.2e-10, −8.3e-11, +4.2e-12; gear4 ζ = 0.05: +2.0e-9, +1.2e-10,
// +8.8e-12; ζ = 0.5: −1.3e-8, −9.1e-10, −3.5e-11 (CVODE, rtol 1e-12:
// 1e-11–1e-9).
class EventRestartDamped : public ::testing::TestWithParam<std::string> {};

TEST_P(EventRestartDamped, RestitutionMatchesTheSpringDashpot) {
  const std::string scheme = GetParam();
  const double r = 0.005, dt = 5e-8;
  for (const double zeta : {0.05, 0.5}) {
    Scene bare = test::bare_scene("spheropolygon", scheme, dt, kN);
    bare.integrator.event_restart = true;
    const test::DampedDisks disks = test::damped_disks(bare, r, 1.03e-5 + 0.37 * dt, zeta);
    const double e_expected = disks.restitution;
    World w = World::from_scene(disks.scene);
    const CollisionReport c = run_collision(w, 0.01);
    ASSERT_TRUE(c.touched && c.separated);
    std::printf("law B disks, %s, event_restart, ζ = %.2f, dt = %.0e: e %.12f (analytic %.12f, rel. error %+.2e)\n",
                scheme.c_str(), zeta, dt, c.restitution, e_expected, c.restitution / e_expected - 1);
    EXPECT_NEAR(c.restitution / e_expected, 1.0, 1e-9) << "ζ " << zeta;
  }
}

INSTANTIATE_TEST_SUITE_P(Gear, EventRestartDamped, ::testing::Values("gear4", "gear5"));


// Off, World::step is the plain Gear step: the hexagon impact (gear5, Δt =
// 2e-7) ends in the same bits as at commit be51f16, before event restarts
// existed (positions, angles and velocities printed there with %a by a
// driver linked against that commit's libraries), and nothing is bridged.
// Those bits are the baseline instruction set's: with FMA (-march=x86-64-v3,
// SPRAT_MARCH's default where the CPU has it) Eigen fuses the multiply-adds
// of its small matrix products, so the same step rounds differently. The FMA
// values were printed by this test's build at the commit that made that the
// default, whose baseline build still gave be51f16's: the same operations.
TEST(EventRestartOff, DefaultStepIsUnchanged) {
  World w = hexagon_world("gear5", 2e-7, false, 0);
  const CollisionReport c = run_collision(w, 0.05);
  ASSERT_TRUE(c.touched && c.separated);
  EXPECT_FALSE(w.event_restart());
  EXPECT_EQ(w.event_counts().bridged_steps, 0u);
  const Particles& P = w.particles();
  const double got[] = {P.position[0].x(), P.position[0].y(), P.angle[0], P.velocity[0].x(), P.velocity[0].y(),
                        P.angular_velocity[0], P.position[1].x(), P.position[1].y(), P.angle[1], P.velocity[1].x(),
                        P.velocity[1].y(), P.angular_velocity[1]};
#ifdef __FMA__
  const double before[] = {0x1.e54c7cee5c8f7p-11, 0x1.6b53560ee5bebp-13, 0x1.9c207abb5143bp-6,  0x1.65bf1d9cd8661p-4,
                           -0x1.fa634708957f6p-2, -0x1.b65a0f3569db3p+6, 0x1.602ecbcef1ad7p-7,  0x1.0733318079609p-8,
                           -0x1.6311aa078e179p-6, 0x1.a6903898c9e7cp-2,  0x1.639809eab126cp-1,  -0x1.1408c005c5a32p+7};
#else
  const double before[] = {0x1.e54c7cee5c8f7p-11, 0x1.6b53560ee5beap-13, 0x1.9c207abb5143dp-6,  0x1.65bf1d9cd86a1p-4,
                           -0x1.fa634708957e6p-2, -0x1.b65a0f3569d9bp+6, 0x1.602ecbcef1ad7p-7,  0x1.0733318079609p-8,
                           -0x1.6311aa078e178p-6, 0x1.a6903898c9e5ep-2,  0x1.639809eab1264p-1,  -0x1.1408c005c5a34p+7};
#endif
  EXPECT_EQ(c.steps, 4734u);
  for (std::size_t k = 0; k < std::size(before); ++k) EXPECT_EQ(got[k], before[k]) << "component " << k;
}

// Through the shipped scene, as `sprat collide` reads it (the hexagons
// above, vertices to 10 digits): the key switches the feature on.
TEST(EventRestartScene, CollideSceneUsesIt) {
  const std::filesystem::path file =
      std::filesystem::path(__FILE__).parent_path() / ".." / "validation" / "scenes" / "collide_hexagons_events.toml";
  const Scene scene = load_scene(file.string());
  World w = World::from_scene(scene);
  EXPECT_TRUE(w.event_restart());
  const CollisionReport c = run_collision(w, 0.05);
  ASSERT_TRUE(c.touched && c.separated);
  EXPECT_GE(w.event_counts().events, 2u);
  Scene off = scene;
  off.integrator.event_restart = false;
  World plain = World::from_scene(off);
  const CollisionReport p = run_collision(plain, 0.05);
  std::printf("ΔE/E at dt = 4e-7: %+.3e with event_restart, %+.3e without\n", c.relative_energy_change,
              p.relative_energy_change);
  EXPECT_LT(std::abs(c.relative_energy_change), 2e-9);  // measured −5.0e-10; without: +3.3e-5
  EXPECT_GT(std::abs(p.relative_energy_change), 100 * std::abs(c.relative_energy_change));
}

// A checkpoint written mid-contact and resumed gives the same bits as the
// run that wrote it (the event reference is rebuilt from the state on both
// sides).
TEST(EventRestartCheckpoint, ResumedRunStepsOnBitForBit) {
  const double dt = 4e-7;
  World original = hexagon_world("gear5", dt, true, 0);
  while (original.contacts().pairs().empty() || !original.contacts().pairs()[0].state.touching) original.step();
  for (int k = 0; k < 20; ++k) original.step();  // mid-contact
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "sprat_test_event_restart.ckpt";
  original.prepare_checkpoint();
  CheckpointWriter out;
  original.save(out);
  out.commit(path);
  World restored = hexagon_world("gear5", dt, true, 0);
  CheckpointReader in(path);
  restored.restore(in);
  for (int k = 0; k < 400; ++k) original.step(), restored.step();
  EXPECT_GT(original.event_counts().events, 0u);
  const Particles &a = original.particles(), &b = restored.particles();
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.position[i], b.position[i]);
    EXPECT_EQ(a.velocity[i], b.velocity[i]);
    EXPECT_EQ(a.angle[i], b.angle[i]);
    EXPECT_EQ(a.angular_velocity[i], b.angular_velocity[i]);
  }
  std::filesystem::remove(path);
}
