// Tangential variants (DESIGN §1.4): McNamara, García-Rojo & Herrmann's closed
// path (PRE 77, 031304, 2008) — the incremental Cundall–Strack spring ends a
// closed loop of relative motion with a different stored energy, the anchored
// spring returns to its start — plus sliding, walls, and agreement of the two
// on a pure tangential translation. Bodies are driven kinematically: each step
// sets the poses and the velocities consistent with the imposed motion, then
// calls law A's interact directly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <variant>
#include <vector>

#include "contact_models/composed_law.hpp"
#include "contact_models/damping/viscous.hpp"
#include "contact_models/overlap_area/overlap_area.hpp"
#include "contact_models/registry.hpp"
#include "contact_models/tangential/anchored.hpp"
#include "contact_models/tangential/cundall_strack.hpp"
#include "world/world.hpp"

using namespace sprat;

namespace {

constexpr double kH = 0.005;     // half side of the squares (m)
constexpr double kGap = 0.0005;  // initial overlap depth along x (m)
constexpr double kKt = 0.528e8;
constexpr double kDt = 1e-6;

struct Pose {
  Vec2 x = Vec2::Zero();
  double angle = 0;
};

std::vector<Vec2> rectangle(double hx, double hy) { return {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}}; }
std::vector<Vec2> square(double h) { return rectangle(h, h); }

// A driven body: its shape in the body frame, its pose and the world vertices
// the law sees.
struct Driven {
  std::vector<Vec2> local, world;
  Pose pose;
  Vec2 velocity = Vec2::Zero();
  double omega = 0;
  explicit Driven(std::vector<Vec2> v, Pose p) : local(std::move(v)), world(local.size()), pose(p) { place(); }
  void place() {
    const double c = std::cos(pose.angle), s = std::sin(pose.angle);
    for (std::size_t k = 0; k < local.size(); ++k) world[k] = pose.x + rotate(local[k], c, s);
  }
  // Moves to `to` in one step of length dt, with the matching velocities.
  void move_to(const Pose& to, double dt) {
    velocity = (to.x - pose.x) / dt;
    omega = (to.angle - pose.angle) / dt;
    pose = to;
    place();
  }
  Body body() const {
    const double area = 4 * kH * kH;
    return {world, pose.x, Vec2(std::cos(pose.angle), std::sin(pose.angle)), velocity, omega, 1.0, std::sqrt(area / std::numbers::pi), 0.0};
  }
};

template <class Tangential>
using LawA = ComposedLaw<OverlapAreaNormal, Tangential, NoDamping>;

template <class Tangential>
LawA<Tangential> law_a(double mu) {
  return LawA<Tangential>(OverlapAreaNormal({1.6e8, 1.0}), Tangential({kKt, mu}), NoDamping{});
}

// Body i fixed at the origin, square j to its right overlapping by kGap; j
// moves. Two equal squares (j raised by kH/5 so that no edges are collinear):
// the contact line joins a corner region of each, so t turns as j moves. A
// tall i (3 kH high): j's left edge pokes into i's right face, the contact
// line lies on that face and t = (0, 1) exactly, whatever j does.
enum class Shape { kSquares, kTallI };

template <class Tangential>
struct Pair {
  LawA<Tangential> law;
  Driven i, j;
  ContactState state;
  EnergyFlows last;
  double sliding = 0;  // summed over steps
  Pair(double mu, Shape shape)
      : law(law_a<Tangential>(mu)),
        i(shape == Shape::kSquares ? square(kH) : rectangle(kH, 3 * kH), Pose{}),
        j(square(kH), Pose{{2 * kH - kGap, shape == Shape::kSquares ? 0.2 * kH : 0.0}, 0}) {}

  bool evaluate() {
    last = EnergyFlows{};
    const bool touching = law.interact(i.body(), j.body(), state, kDt, last, [](const Vec2&, const Vec2&) {});
    sliding += last.sliding;
    return touching;
  }
  // Drives j linearly from its pose to `to` in `steps` steps.
  void drive(const Pose& to, int steps) {
    const Pose from = j.pose;
    for (int k = 1; k <= steps; ++k) {
      const double f = static_cast<double>(k) / steps;
      j.move_to(Pose{from.x + f * (to.x - from.x), from.angle + f * (to.angle - from.angle)}, kDt);
      ASSERT_TRUE(evaluate()) << "contact lost at step " << k;
    }
  }
  double xi() const { return state.spring[0].xi; }
  double energy() const { return last.tangential_energy; }
};

struct LoopResult {
  double start_energy, end_energy, max_energy, start_xi, end_xi;
};

// Preloads the spring by a tangential shift, then runs the closed loop
// translate along t → rotate j → translate back → rotate back.
template <class Tangential>
LoopResult closed_loop(int steps_per_leg = 2000, int loops = 1) {
  Pair<Tangential> p(1e3, Shape::kSquares);  // μ huge: the contact never slides
  EXPECT_TRUE(p.evaluate());
  const Vec2 x0 = p.j.pose.x;
  const Pose preload{x0 + Vec2(0, 0.0005), 0};
  p.drive(preload, 200);
  LoopResult r{p.energy(), 0, 0, p.xi(), 0};
  const double d = 0.002, phi = 0.1;
  const Pose legs[] = {{preload.x + Vec2(0, d), 0}, {preload.x + Vec2(0, d), phi}, {preload.x, phi}, preload};
  for (int l = 0; l < loops; ++l)
    for (const Pose& to : legs) {
      p.drive(to, steps_per_leg);
      r.max_energy = std::max(r.max_energy, p.energy());
    }
  r.end_energy = p.energy();
  r.end_xi = p.xi();
  EXPECT_EQ(p.sliding, 0.0);
  EXPECT_FALSE(p.state.sliding);
  return r;
}

}  // namespace

TEST(ClosedPath, CundallStrackEnergyDependsOnPath) {
  const LoopResult r = closed_loop<CundallStrack>();
  RecordProperty("energy_change", std::to_string(r.end_energy - r.start_energy));
  std::printf("cundall_strack: E start %.6g J, end %.6g J, change %.3g J (max %.3g J); xi %.6g -> %.6g m\n",
              r.start_energy, r.end_energy, r.end_energy - r.start_energy, r.max_energy, r.start_xi, r.end_xi);
  EXPECT_GT(r.start_energy, 0.0);
  EXPECT_GT(std::abs(r.end_energy - r.start_energy), 1e-3 * r.start_energy);
}

TEST(ClosedPath, AnchoredEnergyReturns) {
  const LoopResult r = closed_loop<AnchoredSpring>();
  std::printf("anchored: E start %.17g J, end %.17g J, change %.3g J (max %.3g J); xi %.17g -> %.17g m\n",
              r.start_energy, r.end_energy, r.end_energy - r.start_energy, r.max_energy, r.start_xi, r.end_xi);
  EXPECT_GT(r.start_energy, 0.0);
  EXPECT_NEAR(r.end_xi, r.start_xi, 1e-12 * std::abs(r.start_xi));
  EXPECT_NEAR(r.end_energy, r.start_energy, 1e-10 * r.start_energy);
}

// Pure tangential translation (t stays (0, 1) exactly): both springs are the
// relative displacement along t.
TEST(Tangential, PureTranslationSameXi) {
  Pair<CundallStrack> cs(1e3, Shape::kTallI);
  Pair<AnchoredSpring> an(1e3, Shape::kTallI);
  ASSERT_TRUE(cs.evaluate());
  ASSERT_TRUE(an.evaluate());
  const Vec2 x0 = cs.j.pose.x;
  for (const double y : {0.001, -0.0015, 0.0005}) {
    cs.drive(Pose{x0 + Vec2(0, y), 0}, 500);
    an.drive(Pose{x0 + Vec2(0, y), 0}, 500);
    EXPECT_NEAR(cs.xi(), y, 1e-12);
    EXPECT_NEAR(an.xi(), y, 1e-12);
    EXPECT_NEAR(cs.state.ft, -kKt * y, 1e-9 * kKt * 0.001);
    EXPECT_NEAR(an.state.ft, cs.state.ft, 1e-9 * kKt * 0.001);
  }
}

// Anchored, small μ: once sliding, |k_t ξ| = μ f_n and each step dissipates
// μ f_n × (ξ_trial − cap) with ξ_trial = ξ_prev + Δy (t fixed, pure translation).
TEST(Tangential, AnchoredSlidingCapAndDissipation) {
  const double mu = 0.25;
  Pair<AnchoredSpring> p(mu, Shape::kTallI);
  ASSERT_TRUE(p.evaluate());
  const int steps = 4000;
  const double dy = 1e-6;
  double slid = 0, expected_dissipation = 0;
  int sliding_steps = 0;
  for (int k = 0; k < steps; ++k) {
    const double xi_prev = p.xi();
    p.j.move_to(Pose{p.j.pose.x + Vec2(0, dy), 0}, kDt);
    ASSERT_TRUE(p.evaluate());
    if (!p.state.sliding) continue;
    ++sliding_steps;
    EXPECT_NEAR(std::abs(p.state.ft), mu * p.state.fn, 1e-9 * mu * p.state.fn);
    EXPECT_NEAR(kKt * p.xi(), mu * p.state.fn, 1e-9 * mu * p.state.fn);
    const double slip = xi_prev + dy - p.xi();
    EXPECT_GT(slip, 0.0);
    EXPECT_NEAR(p.last.sliding, mu * p.state.fn * slip, 1e-6 * mu * p.state.fn * dy);
    slid += slip;
    expected_dissipation += mu * p.state.fn * slip;
  }
  EXPECT_GT(sliding_steps, steps / 2);
  // Total: what was driven minus what the spring still holds.
  EXPECT_NEAR(slid, steps * dy - p.xi(), 1e-12);
  EXPECT_NEAR(p.sliding, expected_dissipation, 1e-9 * expected_dissipation);
  // Moving back a little unloads elastically from the moved anchors: no slip.
  const double xi_top = p.xi();
  const double before = p.sliding;
  p.drive(Pose{p.j.pose.x - Vec2(0, 0.5 * xi_top), 0}, 100);
  EXPECT_EQ(p.sliding, before);
  EXPECT_NEAR(p.xi(), 0.5 * xi_top, 1e-12);
}

// A square on the bottom wall (material y ≤ 0). The wall's frame is its
// displacement: moving the wall tangentially stretches the spring, moving
// both together does not; a closed loop of the particle returns ξ.
TEST(Tangential, AnchoredWall) {
  const auto law = law_a<AnchoredSpring>(1e3);
  Driven b(square(kH), Pose{{0, kH - kGap}, 0});
  WallBody wall{Vec2(0, 1), 0.0, Vec2::Zero(), Vec2::Zero(), std::numeric_limits<double>::infinity()};
  ContactState state;
  EnergyFlows flows;
  auto eval = [&] {
    flows = EnergyFlows{};
    return law.interact(b.body(), wall, state, kDt, flows, [](const Vec2&, const Vec2&) {});
  };
  ASSERT_TRUE(eval());
  // n from particle into wall = (0, −1), t = perp(n) = (1, 0): the wall moving
  // +x relative to the particle gives ξ > 0.
  const int steps = 500;
  const double d = 0.001;
  for (int k = 1; k <= steps; ++k) {
    wall.velocity = Vec2(d / steps / kDt, 0);
    wall.displacement = Vec2(d * k / steps, 0);
    ASSERT_TRUE(eval());
  }
  EXPECT_NEAR(state.spring[0].xi, d, 1e-12);
  // Particle and wall together, plus the wall along its normal (offset with it).
  for (int k = 1; k <= steps; ++k) {
    const Vec2 shift(d / steps, 0.2 * kGap / steps);
    wall.velocity = shift / kDt;
    wall.displacement += shift;
    wall.offset += shift.y();
    b.move_to(Pose{b.pose.x + shift, 0}, kDt);
    ASSERT_TRUE(eval());
  }
  EXPECT_NEAR(state.spring[0].xi, d, 1e-12);
  wall.velocity = Vec2::Zero();
  const double e0 = flows.tangential_energy;
  // Closed loop of the particle: slide, rotate, slide back, rotate back.
  const Pose p0 = b.pose;
  const Pose legs[] = {{p0.x + Vec2(0.001, 0), 0}, {p0.x + Vec2(0.001, 0), 0.05}, {p0.x, 0.05}, p0};
  double moved_energy = 0;
  for (const Pose& to : legs) {
    const Pose from = b.pose;
    for (int k = 1; k <= 1000; ++k) {
      const double f = k / 1000.0;
      b.move_to(Pose{from.x + f * (to.x - from.x), from.angle + f * (to.angle - from.angle)}, kDt);
      ASSERT_TRUE(eval());
    }
    moved_energy = std::max(moved_energy, std::abs(flows.tangential_energy - e0));
  }
  EXPECT_GT(moved_energy, 1e-2 * e0);  // the loop did load the spring
  EXPECT_NEAR(state.spring[0].xi, d, 1e-12 * d);
  EXPECT_NEAR(flows.tangential_energy, e0, 1e-10 * e0);
  EXPECT_FALSE(state.sliding);
}

// Sliding against a wall: the cap holds and the dissipation is μ f_n × slip.
TEST(Tangential, AnchoredWallSliding) {
  const double mu = 0.3;
  const auto law = law_a<AnchoredSpring>(mu);
  Driven b(square(kH), Pose{{0, kH - kGap}, 0});
  WallBody wall{Vec2(0, 1), 0.0, Vec2::Zero(), Vec2::Zero(), std::numeric_limits<double>::infinity()};
  ContactState state;
  double dissipated = 0, expected = 0;
  for (int k = 0; k < 2000; ++k) {
    const double xi_prev = state.springs ? state.spring[0].xi : 0.0;
    const double dx = -1e-6;  // particle moves −x: the wall moves +x relative to it
    b.move_to(Pose{b.pose.x + Vec2(dx, 0), 0}, kDt);
    EnergyFlows flows;
    ASSERT_TRUE(law.interact(b.body(), wall, state, kDt, flows, [](const Vec2&, const Vec2&) {}));
    dissipated += flows.sliding;
    if (state.sliding) {
      EXPECT_NEAR(kKt * state.spring[0].xi, mu * state.fn, 1e-9 * mu * state.fn);
      expected += mu * state.fn * (xi_prev - dx - state.spring[0].xi);
    }
  }
  EXPECT_GT(dissipated, 0.0);
  EXPECT_NEAR(dissipated, expected, 1e-9 * expected);
}

// The Cundall–Strack drift is a property of the path, not of the time step
// (it converges as the loop is cut finer) and it ratchets: each loop adds the
// same amount. The anchored spring returns after every loop.
TEST(ClosedPath, CundallStrackDriftConvergesAndAccumulates) {
  const LoopResult coarse = closed_loop<CundallStrack>(2000, 1);
  const LoopResult fine = closed_loop<CundallStrack>(20000, 1);
  const LoopResult three = closed_loop<CundallStrack>(2000, 3);
  const double d1 = coarse.end_xi - coarse.start_xi, d1f = fine.end_xi - fine.start_xi;
  const double d3 = three.end_xi - three.start_xi;
  std::printf("cundall_strack: xi drift per loop %.6g m (2000 steps/leg), %.6g m (20000), 3 loops %.6g m\n", d1, d1f,
              d3);
  EXPECT_GT(std::abs(d1), 1e-3 * coarse.start_xi);
  EXPECT_NEAR(d1, d1f, 0.01 * std::abs(d1f));
  EXPECT_NEAR(d3, 3 * d1, 0.02 * std::abs(3 * d1));
  const LoopResult anchored = closed_loop<AnchoredSpring>(2000, 3);
  EXPECT_NEAR(anchored.end_xi, anchored.start_xi, 1e-12 * anchored.start_xi);
}

// `[contact] tangential = "anchored"` reaches the force loop: a glancing
// collision of two spinning hexagons stretches anchored springs, conserves
// linear momentum, and the scene's choice is the anchored variant.
TEST(Tangential, AnchoredSelectableInWorld) {
  const Scene parsed = parse_scene("[contact]\ntangential = \"anchored\"\n", "anchored.toml");
  EXPECT_EQ(parsed.contact.tangential, "anchored");
  EXPECT_TRUE((std::holds_alternative<ComposedLaw<OverlapAreaNormal, AnchoredSpring, ViscousDamping>>(
      make_contact_law(parsed.contact))));
  Scene s;
  s.integrator.dt = 2.5e-6;
  s.walls.enabled = false;
  s.gravity.enabled = false;
  s.contact.tangential = "anchored";
  s.contact.gamma_n = s.contact.gamma_t = 0;
  ParticleSpec a, b;
  for (int k = 0; k < 6; ++k) {
    const double t = 0.1 + std::numbers::pi * k / 3;
    a.vertices.emplace_back(0.006 * std::cos(t), 0.006 * std::sin(t));
    b.vertices.emplace_back(0.0125 + 0.005 * std::cos(t + 0.3), 0.004 + 0.005 * std::sin(t + 0.3));
  }
  a.velocity = {1.0, 0.2};
  a.angular_velocity = 30;
  b.velocity = {-0.5, 0.0};
  s.particles = {a, b};
  World w = World::from_scene(s);
  const auto momentum = [&] {
    const Particles& p = w.particles();
    return Vec2(p.mass(0) * p.velocity[0] + p.mass(1) * p.velocity[1]);
  };
  const Vec2 before = momentum();
  bool stretched = false;
  for (int k = 0; k < 4000; ++k) {
    w.step();
    for (const PairContact& c : w.contacts().pairs())
      stretched |= c.state.springs > 0 && c.state.spring[0].xi != 0;
  }
  EXPECT_TRUE(stretched) << "the hexagons never met: the test scene is wrong";
  EXPECT_LT((momentum() - before).norm(), 1e-13 * before.norm());
}

// A spring restored from a sample that stored only ξ (prepared with
// cundall_strack): the anchored law anchors it about the point, keeping ξ.
TEST(Tangential, AnchoredAdoptsSpringWithoutAnchors) {
  const AnchoredSpring law({kKt, 1e3});
  Driven i(square(kH), Pose{{0.001, 0.002}, 0.3}), j(square(kH), Pose{{0.01, 0.003}, -0.2});
  Spring s;
  s.xi = 2e-5;
  const TangentialInput in{Vec2(0.0055, 0.0025), Vec2(0.6, 0.8), 0.0, 1e3, kDt};
  const TangentialOutput o = law.force(s, i.body(), j.body(), in);
  EXPECT_NEAR(s.xi, 2e-5, 1e-15);  // round-off of positions ~1e-2 m
  EXPECT_NEAR(o.force, -kKt * 2e-5, 1e-9);
  EXPECT_FALSE(s.anchor_i.isZero(0));
  law.force(s, i.body(), j.body(), in);  // anchored now: same configuration, same ξ
  EXPECT_NEAR(s.xi, 2e-5, 1e-15);  // round-off of positions ~1e-2 m
}
