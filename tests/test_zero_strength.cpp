// A part of the contact law at zero strength gives the same bits as the part
// left out (issue 7: the force loop compiles friction and damping in only
// when a scene has them, contact_models/registry.hpp; this is what makes
// leaving them out exact). For both normal laws, on the real motion of a
// dense sample (a World steps it, with friction and damping): at every step
// each candidate pair is evaluated by a law with the part at zero strength
// and by the law without it, each with a contact state of its own, and the
// emitted (point, force) sequences must be identical, bit for bit (law B
// with friction: the same points, in another order; see check_parts).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "contact_models/registry.hpp"
#include "packing/sample.hpp"
#include "world/world.hpp"

using namespace sprat;

namespace {

constexpr double kKn = 1.6e8, kKt = 0.528e8, kMu = 0.25;

struct Emitted {
  std::vector<double> values;  // point x, y, force x, y per contact point
  bool touching = false;
};

Body body_of(const Particles& P, std::size_t i) {
  return {P.world_vertices(i), P.position[i], P.orientation(i), P.velocity[i], P.angular_velocity[i], P.mass(i),
          P.equal_area_radius(i), P.sweep_radius(i), P.world_edges(i), P.core_reach(i)};
}

template <class Law>
Emitted evaluate(const Law& law, const Body& i, const Body& j, ContactState& state, double dt) {
  Emitted e;
  EnergyFlows flows;
  e.touching = law.interact(i, j, state, dt, flows, [&](const Vec2& p, const Vec2& f) {
    for (const double v : {p.x(), p.y(), f.x(), f.y()}) e.values.push_back(v);
  });
  return e;
}

// The points as 4-tuples, sorted (by their bits): for comparing the points
// whatever the order they were emitted in.
std::vector<std::array<double, 4>> sorted_points(const Emitted& e) {
  std::vector<std::array<double, 4>> p(e.values.size() / 4);
  for (std::size_t k = 0; k < p.size(); ++k) std::memcpy(p[k].data(), &e.values[4 * k], sizeof(p[k]));
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return std::memcmp(&a, &b, sizeof(a)) < 0; });
  return p;
}

// in_order: the same sequence; otherwise the same points in any order.
bool same_bits(const Emitted& a, const Emitted& b, bool in_order) {
  if (a.touching != b.touching || a.values.size() != b.values.size()) return false;
  if (a.values.empty()) return true;  // (memcmp must not see the null data of empty vectors)
  if (in_order) return std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(double)) == 0;
  const auto x = sorted_points(a), y = sorted_points(b);
  return std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0;
}

struct Comparison {
  int touching = 0;   // evaluations of `with_part` that found contact points
  int differing = 0;  // evaluations whose points or forces differ
  std::string first;  // where the first difference was
};

// Runs a 12 × 12 sample packed slightly closer than touching for `steps`
// steps and compares `with_part` against `without` on every candidate pair of
// every step.
template <class With, class Without>
Comparison compare_along_a_run(const std::string& law_name, const With& with_part, const Without& without, int steps,
                               bool in_order = true) {
  Scene s;
  SampleSettings sample;
  sample.cells_x = sample.cells_y = 12;
  sample.spacing = 0.995;
  if (law_name == "spheropolygon") sample.radius = 0.05 * sample.cell_size;
  s.sample = sample;
  s.contact.law = law_name;
  s.integrator.dt = 1e-6;
  World w = World::from_scene(s);
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::pair<ContactState, ContactState>> states;
  Comparison r;
  for (int k = 0; k < steps; ++k) {
    w.step();
    const Particles& P = w.particles();
    for (const PairContact& c : w.contacts().pairs()) {
      auto& [a, b] = states[{c.i, c.j}];
      const Body bi = body_of(P, c.i), bj = body_of(P, c.j);
      const Emitted x = evaluate(with_part, bi, bj, a, 1e-6), y = evaluate(without, bi, bj, b, 1e-6);
      r.touching += x.touching;
      if (same_bits(x, y, in_order)) continue;
      if (r.differing++ == 0)
        r.first = "pair (" + std::to_string(c.i) + ", " + std::to_string(c.j) + ") at step " + std::to_string(k);
    }
  }
  return r;
}

// friction_in_order: whether a law with a spring history emits its points in
// the order of the law without. Law B's does not: a point whose feature has
// no spring yet is held back until the others have claimed theirs (spring
// continuation, composed_law.hpp), so the same points come in another order
// and the pair's summed force differs in its last bits. Leaving friction out
// of law B is exact point by point, not as a sum.
template <class Normal>
void check_parts(const std::string& law_name, const Normal& normal, bool friction_in_order) {
  const ComposedLaw absent(normal, NoTangential{}, NoDamping{});
  const int steps = 150;
  const bool o = friction_in_order;
  auto expect_same = [&](const Comparison& r, const char* what) {
    EXPECT_GT(r.touching, 1000) << what << ": too few contacts to compare";
    EXPECT_EQ(r.differing, 0) << what << ": first difference " << r.first;
  };
  expect_same(compare_along_a_run(law_name, ComposedLaw(normal, CundallStrack({kKt, 0.0}), NoDamping{}), absent, steps, o),
              "Cundall–Strack with mu = 0");
  expect_same(compare_along_a_run(law_name, ComposedLaw(normal, CundallStrack({0.0, kMu}), NoDamping{}), absent, steps, o),
              "Cundall–Strack with k_t = 0");
  expect_same(compare_along_a_run(law_name, ComposedLaw(normal, AnchoredSpring({kKt, 0.0}), NoDamping{}), absent, steps, o),
              "anchored spring with mu = 0");
  expect_same(
      compare_along_a_run(law_name, ComposedLaw(normal, NoTangential{}, ViscousDamping({0.0, 0.0})), absent, steps),
      "damping with gamma = 0");
  // The comparison can fail: parts that are not zero change the forces.
  EXPECT_GT(compare_along_a_run(law_name, ComposedLaw(normal, NoTangential{}, ViscousDamping({1.0, 0.0})), absent, 20)
                .differing,
            0);
  EXPECT_GT(compare_along_a_run(law_name, ComposedLaw(normal, CundallStrack({kKt, kMu}), NoDamping{}), absent, 20, o)
                .differing,
            0);
}

}  // namespace

TEST(ZeroStrength, LawAPartsAtZeroAreThePartsLeftOut) {
  check_parts("overlap_area", OverlapAreaNormal({kKn, 1.0}), true);
}

TEST(ZeroStrength, LawBPartsAtZeroAreThePartsLeftOut) {
  check_parts("spheropolygon", SpheropolygonNormal({kKn}), false);
}

// The registry picks the variants without the parts for such scenes.
TEST(ZeroStrength, RegistryLeavesZeroPartsOut) {
  ContactSettings c;
  c.mu = 0;
  c.gamma_n = c.gamma_t = 0;
  EXPECT_TRUE((std::holds_alternative<ComposedLaw<OverlapAreaNormal, NoTangential, NoDamping>>(make_contact_law(c))));
  c = ContactSettings{};
  c.k_t = 0;
  EXPECT_TRUE((std::holds_alternative<ComposedLaw<OverlapAreaNormal, NoTangential, ViscousDamping>>(make_contact_law(c))));
  c = ContactSettings{};
  c.law = "spheropolygon";
  c.gamma_n = c.gamma_t = 0;
  EXPECT_TRUE((std::holds_alternative<ComposedLaw<SpheropolygonNormal, CundallStrack, NoDamping>>(make_contact_law(c))));
}
