#pragma once
// A contact law composed from parts, after MercuryDPM: a normal part (the
// geometry and the elastic normal force at each contact point), a tangential
// part (spring and Coulomb cap, its history kept per contact point in the
// contact table) and a damping part. Every combination is a distinct type, so
// the force loop is compiled per combination and a part that is absent costs
// nothing.
//
// Sketch of interact(i, j):
//   for each contact point g the normal part finds (law A: one; law B: one per
//   vertex–edge pair within reach):
//     spring ← the pair's spring of g.feature, or (law B) an unclaimed spring
//              that continues into g.feature, or a new one (start)
//     v ← velocity of j relative to i at g.point; n = g.normal, t = perp(n)
//     f = (f_n + damping_n) n + (spring + damping_t) t   — on j, −f on i
//   springs whose point disappeared are dropped (that point's contact ended).
#include <array>
#include <concepts>
#include <cstdint>
#include <type_traits>

#include "contact_models/contact.hpp"

namespace sprat {

template <class Normal, class Tangential, class Damping>
class ComposedLaw {
 public:
  ComposedLaw(Normal n, Tangential t, Damping d) : normal_(n), tangential_(t), damping_(d) {}

  // Body i against body or wall j. `apply(point, force_on_j)` is called once
  // per contact point. Returns whether they touch.
  //
  // Spring continuation: a normal part may declare
  //   static bool continues(std::uint32_t old_feature, std::uint32_t new_feature)
  // (law B: same vertex, neighbouring edge). Then a point whose feature has
  // no spring is held back until every point of the pair has claimed its own
  // spring by exact match; only then does it take over an unclaimed spring
  // that continues into it (keeping ξ / the anchors), or start a new one. So a
  // pair present in both steps always keeps its own spring, whatever the
  // emission order. At most kMaxDeferred points per pair and step are held
  // back; further ones start new springs at once.
  //
  // `near...`: for a normal part with feature lists (kFeatureLists), the
  // pair's list (neighbours/feature_lists.hpp); the points are the same.
  template <class Other, class Apply, class... Near>
  bool interact(const Body& i, const Other& j, ContactState& state, double dt, EnergyFlows& flows, Apply&& apply,
                Near... near) const {
    unsigned seen = 0;  // springs found again this step (bit k: state.spring[k])
    state.fn = state.ft = state.overlap = 0;
    state.points = 0;
    state.sliding = false;
    // Points held back for spring continuation (no storage unless used; not
    // constructed: zeroing eight points a pair was 2.3 % of a law-B step
    // with friction, session 28).
    [[maybe_unused]] std::conditional_t<Tangential::kHasHistory && kContinues, std::array<HeldPoint, kMaxDeferred>,
                                        std::array<HeldPoint, 0>> deferred;
    [[maybe_unused]] int held = 0;
    const double m_eff = Damping::kActive ? effective_mass(i.mass, j.mass) : 0.0;  // once per pair, not per point
    normal_.points(i, j, near..., [&](const ContactPoint& g) {
      if constexpr (Tangential::kHasHistory) {
        Spring* s = find_spring(state, g.feature, seen);
        if constexpr (kContinues) {
          if (!s && held < kMaxDeferred) {
            deferred[static_cast<std::size_t>(held++)].point = g;
            return;
          }
        }
        Spring scratch;
        if (!s) s = new_spring(state, g, seen, scratch, i, j);
        contact_point(i, j, g, s, m_eff, state, dt, flows, apply);
      } else {
        contact_point(i, j, g, nullptr, m_eff, state, dt, flows, apply);
      }
    });
    if constexpr (Tangential::kHasHistory && kContinues) {
      for (int k = 0; k < held; ++k) {
        const ContactPoint& g = deferred[static_cast<std::size_t>(k)].point;
        Spring scratch;
        Spring* s = continued_spring(state, g.feature, seen);
        if (!s) s = new_spring(state, g, seen, scratch, i, j);
        contact_point(i, j, g, s, m_eff, state, dt, flows, apply);
      }
    }
    if constexpr (Tangential::kHasHistory) drop_unseen(state, seen);
    state.touching = state.points > 0;
    return state.touching;
  }

  // The continuous-time evaluation for adaptive integrators: the same forces
  // at a trial state, without touching the contact table. `xi[k]` is the
  // elongation of state.spring[k] as the ODE state holds it (parts with
  // kSpringInState), `dxi[k]` receives its rate; `power` receives rates
  // (W) instead of energies per step (no sliding: see TangentialRate). A point without a spring (a contact
  // that began inside the event interval) has no tangential force until the
  // world starts its spring at the interval's end. Spring continuation
  // follows interact(): exact matches first, then unclaimed springs that
  // continue into a point's feature (hence a first pass over the points when
  // the law has continuation and the pair has springs).
  template <class Other, class Apply>
  void rates(const Body& i, const Other& j, const ContactState& state, const double* xi, double* dxi,
             EnergyFlows& power, Apply&& apply) const {
    unsigned exact = 0;  // springs some point matches by feature
    if constexpr (Tangential::kHasHistory && kContinues) {
      if (state.springs > 0)
        normal_.points(i, j, [&](const ContactPoint& g) {
          for (int k = 0; k < state.springs; ++k)
            if (state.spring[k].feature == g.feature) exact |= 1u << k;
        });
    }
    unsigned claimed = exact;
    normal_.points(i, j, [&](const ContactPoint& g) {
      const Vec2 n = g.normal;
      const Vec2 t = perp(n);
      double f_n = g.fn, f_t = 0.0;
      if constexpr (Tangential::kHasHistory || Damping::kActive || Normal::kNeedsWork) {
        const Vec2 v = velocity_at(j, g.point) - velocity_at(i, g.point);
        const double v_n = v.dot(n), v_t = v.dot(t);
        if constexpr (Normal::kNeedsWork) power.normal_work += g.fn * v_n;
        if constexpr (Tangential::kHasHistory) {
          int k = -1;
          for (int q = 0; q < state.springs && k < 0; ++q)
            if (state.spring[q].feature == g.feature) k = q;
          if constexpr (kContinues) {
            for (int q = 0; q < state.springs && k < 0; ++q)
              if (!(claimed & (1u << q)) && Normal::continues(state.spring[q].feature, g.feature)) {
                k = q;
                claimed |= 1u << q;
              }
          }
          if (k >= 0) {
            const Spring& s = state.spring[static_cast<std::size_t>(k)];
            const double x = Tangential::kSpringInState ? xi[k] : s.xi;
            const TangentialRate r = tangential_.rate(s, x, i, j, TangentialInput{g.point, t, v_t, g.fn, 0.0});
            f_t = r.force;
            if constexpr (Tangential::kSpringInState) dxi[k] = r.dxi_dt;
            Spring shown = s;
            shown.xi = x;
            power.tangential_energy += tangential_.energy(shown);
          }
        }
        if constexpr (Damping::kActive) {
          const Vec2 d = damping_.force(effective_mass(i.mass, j.mass), v_n, v_t);
          f_n += d.x();
          f_t += d.y();
          power.damping -= d.x() * v_n + d.y() * v_t;
        }
      }
      power.normal_energy += g.energy;
      apply(g.point, Vec2(f_n * n + f_t * t));
    });
    (void)xi, (void)dxi;
  }

  // The contact structure at this configuration, for event detection
  // (world/event_restart.cpp): visit(feature, branch) per contact point,
  // without touching the contact table. The force is smooth while it stays
  // the same; it changes where a point appears or disappears (law B: δ = 0)
  // or changes branch.
  template <class Other, class Visit>
  void structure(const Body& i, const Other& j, Visit&& visit) const {
    normal_.points(i, j, [&](const ContactPoint& g) { visit(g.feature, g.branch); });
  }

  const Normal& normal() const { return normal_; }
  // Whether the normal part reads feature-level neighbour lists.
  static constexpr bool kFeatureLists = requires { requires Normal::kFeatureLists; };
  // Whether the normal part certifies separations: separation_bound(i, j), a
  // lower bound on the distance of two bodies it found not touching.
  static constexpr bool kSeparations = requires(const Normal& n, const Body& b) {
    { n.separation_bound(b, b) } -> std::convertible_to<double>;
  };
  const Tangential& tangential() const { return tangential_; }

 private:
  static constexpr bool kContinues = requires(std::uint32_t f) {
    { Normal::continues(f, f) } -> std::convertible_to<bool>;
  };
  static constexpr int kMaxDeferred = 8;
  // Room for one held-back point, left unconstructed until assigned.
  struct HeldPoint {
    union {
      ContactPoint point;
    };
    HeldPoint() {}  // NOLINT(modernize-use-equals-default): `= default` would construct the point
  };

  // One contact point with its spring `s` (nullptr without history).
  template <class Other, class Apply>
  void contact_point(const Body& i, const Other& j, const ContactPoint& g, Spring* s, double m_eff, ContactState& state,
                     double dt, EnergyFlows& flows, Apply& apply) const {
    const Vec2 n = g.normal;
    const Vec2 t = perp(n);
    double f_n = g.fn, f_t = 0.0;
    if constexpr (Tangential::kHasHistory || Damping::kActive || Normal::kNeedsWork) {
      const Vec2 v = velocity_at(j, g.point) - velocity_at(i, g.point);
      const double v_n = v.dot(n), v_t = v.dot(t);
      if constexpr (Normal::kNeedsWork) flows.normal_work += g.fn * v_n * dt;
      if constexpr (Tangential::kHasHistory) {
        const TangentialOutput o = tangential_.force(*s, i, j, TangentialInput{g.point, t, v_t, g.fn, dt});
        f_t = o.force;
        state.ft += o.force;
        state.sliding |= o.sliding;
        flows.sliding += o.slip_dissipation;
        flows.tangential_energy += tangential_.energy(*s);
      }
      if constexpr (Damping::kActive) {
        const Vec2 d = damping_.force(m_eff, v_n, v_t);
        f_n += d.x();
        f_t += d.y();
        flows.damping -= (d.x() * v_n + d.y() * v_t) * dt;
      }
    }
    (void)s, (void)m_eff;
    state.fn += g.fn;
    state.overlap += g.overlap;
    ++state.points;
    state.normal = n;
    flows.normal_energy += g.energy;
    apply(g.point, Vec2(f_n * n + f_t * t));
  }

  // The spring of `feature` (marked seen), or nullptr.
  static Spring* find_spring(ContactState& c, std::uint32_t feature, unsigned& seen) {
    for (int k = 0; k < c.springs; ++k)
      if (c.spring[k].feature == feature) {
        seen |= 1u << k;
        return &c.spring[k];
      }
    return nullptr;
  }
  // An unclaimed spring that continues into `feature`, renamed to it and
  // marked seen, or nullptr.
  static Spring* continued_spring(ContactState& c, std::uint32_t feature, unsigned& seen) {
    if constexpr (kContinues) {
      for (int k = 0; k < c.springs; ++k)
        if (!(seen & (1u << k)) && Normal::continues(c.spring[k].feature, feature)) {
          seen |= 1u << k;
          c.spring[k].feature = feature;
          return &c.spring[k];
        }
    }
    return nullptr;
  }
  // A new spring for g, started: a new slot (marked seen), or `scratch` when
  // the pair has no slot left (that point then has no memory between steps).
  template <class Other>
  Spring* new_spring(ContactState& c, const ContactPoint& g, unsigned& seen, Spring& scratch, const Body& i,
                     const Other& j) const {
    Spring* s = &scratch;
    if (c.springs < ContactState::kMaxSprings) {
      const int k = c.springs++;
      seen |= 1u << k;
      s = &c.spring[k];
    }
    *s = Spring{};
    s->feature = g.feature;
    tangential_.start(*s, i, j, g.point);
    return s;
  }
  static void drop_unseen(ContactState& c, unsigned seen) {
    int kept = 0;
    for (int k = 0; k < c.springs; ++k)
      if (seen & (1u << k)) c.spring[kept++] = c.spring[k];
    c.springs = kept;
  }
  static Vec2 velocity_at(const Body& b, const Vec2& p) {
    return b.velocity + cross(b.angular_velocity, Vec2(p - b.position));
  }
  static Vec2 velocity_at(const WallBody& w, const Vec2&) { return w.velocity; }

  Normal normal_;
  Tangential tangential_;
  Damping damping_;
};

}  // namespace sprat
