// Event restarts for the Gear schemes ([integrator] event_restart).
//
// Why: law B's force is smooth only while the contact structure stays the
// same — the set of vertex–edge pairs within reach and, for each, whether
// the closest point is the foot of the perpendicular or an end of the edge.
// Where it changes, x''' jumps (δ = 0 at a non-zero rate; the Hessian of the
// segment distance jumps). Gear's history is a polynomial fit of the past
// and cannot follow the corner: the step containing it makes an O(Δt²)
// error whose coefficient depends on where in the step the event falls.
//
// Sketch of World::step_with_events:
//   Gear predict; structure at the predicted state (ComposedLaw::structure)
//   same as the history's reference → forces, correct: the plain step.
//   else → back to the step's start, and bridge the step:
//     integrate the adaptive state vector y (world/adaptive_step.cpp) over Δt
//       with Gragg–Bulirsch–Stoer (order 12, integrators/extrapolation.hpp),
//       breaking at each event: where a step's end has another structure
//       than its start, bisect its length (re-integrating from the start)
//       to ~1e-14 Δt, integrate up to 1e-12 Δt short of it in pieces that
//       close in ten-fold, and cross it by an Euler step;
//     ledger integrals and ξ back, neighbours, discrete sync (Δt = 0), as
//       CVODE's event intervals do;
//     restart the history at the grid point: accelerations sampled at
//       t + kτ, k = 0..5, τ = Δt/8 (GBS again), give a', a'', a''' by
//       one-sided differences of order 6 − j, so r3..r5 are far more
//       accurate than the order p needs (r_k with relative error ε costs
//       ~ε Δt^(k−1) in the velocity); if the samples see another structure
//       (the next event is within 5τ), the next step is bridged too.
// The grid stays regular (time = steps · Δt). Why restart at the grid point
// and not at the event: a Gear step of a rescaled length from a rescaled
// history makes a velocity error O(Δt^p) that depends on the event's phase
// in the step — the very thing to remove. The errors left are O(Δt^p) with
// a coefficient that is a smooth function of the event time, so the energy
// error falls at the scheme's order (tests/test_energy_events.cpp).
// Limits: an event that comes and goes within one step (a graze shorter
// than Δt) is not seen. Friction keeps its first order (the Coulomb cap
// acts at step ends, as with CVODE). Damping's force jump at δ = 0 is
// stepped across like the corners (the graded approach in
// integrate_across_events): the disks' restitution is analytic to ~1e-11.
// Cost: every step pays one extra narrow phase (the structure); a bridged
// step ~43 force evaluations per GBS step, ~60 GBS steps per event
// (bisection and the graded approach), 6 more per restart. Meant for collisions and few-body scenes; a packing
// where some contact changes every step would be bridged every step.
#include <algorithm>
#include <array>
#include <stdexcept>
#include <type_traits>

#include "world/world.hpp"

namespace sprat {

namespace {

constexpr double kSampleSpacing = 1.0 / 8.0;  // τ / Δt of the restart samples
constexpr double kBisectionFloor = 1e-14;     // event located to this fraction of the step
constexpr int kMaxEventsPerStep = 64;         // beyond: accept the rest of the step unbroken
constexpr double kGradedStop = 1e-12;         // the graded approach to an event stops this fraction of Δt short
constexpr int kMaxGapDoublings = 30;          // stepping past an event: 1e-12 Δt · 2^30 ≈ 1e-3 Δt at most

// One-sided differentiation weights for samples at k = 0..5 (spacing 1):
// f^(j)(0) ≈ Σ_k w[j−1][k] f(k), exact for polynomials of degree 5.
constexpr double kDerivativeWeights[3][6] = {
    {-137.0 / 60, 5.0, -5.0, 10.0 / 3, -5.0 / 4, 1.0 / 5},
    {15.0 / 4, -77.0 / 6, 107.0 / 6, -13.0, 61.0 / 12, -5.0 / 6},
    {-17.0 / 4, 71.0 / 4, -59.0 / 2, 49.0 / 2, -41.0 / 4, 7.0 / 4},
};

}  // namespace

void World::enable_event_restart() {
  if (!integrator_.holds<GearPredictorCorrector>())
    throw std::invalid_argument("event restarts need a Gear scheme (gear4 or gear5)");
  const bool law_b = std::visit(
      [](const auto& law) { return std::is_same_v<std::decay_t<decltype(law.normal())>, SpheropolygonNormal>; }, law_);
  if (!law_b) throw std::invalid_argument("event restarts need contact law B (spheropolygon)");
  events_.enabled = true;
  initialised_ = false;  // initialise() rebuilds the history from sampled derivatives
}

void World::contact_structure(std::vector<StructureKey>& out) const {
  out.clear();
  const Particles& P = particles_;
  std::visit([&](const auto& law) {
    for (const PairContact& c : contacts_.pairs()) {
      if (circles_apart(c)) continue;  // the cull of pair_forces
      law.structure(body(c.i), body(c.j), [&](std::uint32_t feature, std::uint8_t branch) {
        out.push_back({c.i, c.j, feature, branch});
      });
    }
  }, law_);
  if (!walls_) return;
  const std::array<WallBody, 4> wall = {wall_body(0), wall_body(1), wall_body(2), wall_body(3)};
  std::visit([&](const auto& law) {
    for (std::size_t i = 0; i < P.size(); ++i)
      for (int w = 0; w < kWallCount; ++w) {
        if (beyond_wall(i, wall[w])) continue;  // wall_forces' cull
        law.structure(body(i), wall[w], [&](std::uint32_t feature, std::uint8_t branch) {
          out.push_back({static_cast<std::uint32_t>(i), ~static_cast<std::uint32_t>(w), feature, branch});
        });
      }
  }, wall_law_);
}

void World::structure_at(std::span<const double> y, std::vector<StructureKey>& out) {
  unpack_state(y);
  particles_.update_world_vertices();
  contact_structure(out);
}

void World::step_with_events() {
  EventState& e = events_;
  if (!e.bridging) {
    // Keep the kinematics: an event sends the step back to its start.
    Particles& P = particles_;
    const std::size_t nw = walls_ ? kWallCount : 0;
    e.saved.clear();
    for (auto s : {P.translation(), P.rotation(), P.translation_velocity(), P.rotation_velocity()})
      e.saved.insert(e.saved.end(), s.begin(), s.end());
    if (walls_) {
      e.saved.insert(e.saved.end(), walls_->position.begin(), walls_->position.end());
      e.saved.insert(e.saved.end(), walls_->velocity.begin(), walls_->velocity.end());
    }
    predict();
    update_neighbours();
    contact_structure(e.now);
    if (e.now == e.reference) {
      compute_forces(integrator_.dt());
      correct();
      return;
    }
    const double* p = e.saved.data();
    for (auto s : {P.translation(), P.rotation(), P.translation_velocity(), P.rotation_velocity()}) {
      std::copy(p, p + s.size(), s.begin());
      p += s.size();
    }
    for (std::size_t w = 0; w < nw; ++w) walls_->position[w] = p[w];
    for (std::size_t w = 0; w < nw; ++w) walls_->velocity[w] = p[nw + w];
    particles_.update_world_vertices();
  }
  bridge_step();
}

// One step of Δt with the one-step method, broken at the events, then the
// sync of an adaptive interval and an attempt to restart the Gear history.
void World::bridge_step() {
  EventState& e = events_;
  ++e.counts.bridged_steps;
  layout_springs();
  pack_state(e.y, e.scale);
  const std::size_t ns = springs_in_state() ? adaptive_.springs.size() : 0;
  adaptive_.xi_offset.assign(ns, 0.0);
  integrate_across_events(e.y, integrator_.dt());
  unpack_state(e.y);
  const double* ledger = e.y.data() + e.y.size() - kLedgerSize;
  ledger_.normal_work += ledger[0];
  ledger_.damping += ledger[1];
  ledger_.wall_damping += ledger[2];
  ledger_.wall_work += ledger[3];
  if (ns) {
    const double* xi = ledger - ns;
    std::size_t k = 0;
    for (PairContact& c : contacts_.pairs())
      for (int s = 0; s < c.state.springs; ++s) c.state.spring[s].xi = xi[k++];
    for (ContactState& c : contacts_.walls())
      for (int s = 0; s < c.springs; ++s) c.spring[s].xi = xi[k++];
  }
  particles_.update_world_vertices();
  update_neighbours();
  compute_forces(0.0);  // springs started/dropped, Coulomb cap, as after a CVODE interval
  e.bridging = !restart_history();
}

// y ← y after `span` seconds, the integration broken at every contact event.
void World::integrate_across_events(std::vector<double>& y, double span) {
  EventState& e = events_;
  const ExtrapolatedMidpoint::Rhs rhs = [this](std::span<const double> z, std::span<double> dz) {
    right_hand_side(z, dz);
  };
  std::vector<StructureKey> start;
  structure_at(y, start);
  double done = 0;
  for (int events = 0;; ++events) {
    const double rest = span - done;
    e.trial = y;
    e.stepper.advance(e.trial, rest, rhs);
    structure_at(e.trial, e.probe);
    if (e.probe == start || events == kMaxEventsPerStep) {
      y.swap(e.trial);
      return;
    }
    // Bisection: `lo` keeps the start's structure, `hi` (state e.best) does not.
    double lo = 0, hi = rest;
    e.best = e.trial;
    while (hi - lo > kBisectionFloor * span) {
      const double mid = 0.5 * (lo + hi);
      e.trial = y;
      e.stepper.advance(e.trial, mid, rhs);
      structure_at(e.trial, e.probe);
      if (e.probe == start) {
        lo = mid;
      } else {
        hi = mid;
        e.best.swap(e.trial);
      }
    }
    // Go on from just past the event. The bisection's states will not do
    // where the force jumps (damping at δ = 0): the midpoint rule's last
    // point is off the trajectory by O(h_sub² a), so the final force
    // evaluation (weighted by Gragg's smoothing) may fall past the event
    // although the integration ends before it — an O(h_sub · jump) velocity
    // error (measured: restitution off by 1e-6–1e-3). So: integrate again
    // up to the event in pieces whose distance to it shrinks ten-fold each
    // (each piece's last point then stays before the event), stop
    // kGradedStop Δt short of it, and cross by an Euler step over a gap
    // doubled until the positions (resolved to an ulp) are past it: the
    // jump then costs O(gap). Continuous forces (undamped law B) need none
    // of this but lose nothing by it.
    double before = lo;  // distance from the piece's end to lo
    e.low = y;
    while (before > kGradedStop * span) {
      const double next = std::max(0.1 * before, 0.5 * kGradedStop * span);
      e.stepper.advance(e.low, before - next, rhs);
      before = next;
    }
    e.ydot.resize(y.size());
    right_hand_side(e.low, e.ydot);
    double gap = before + (hi - lo);
    bool crossed = false;
    for (int k = 0; k < kMaxGapDoublings && !crossed; ++k, gap *= 2) {
      for (std::size_t i = 0; i < y.size(); ++i) y[i] = e.low[i] + gap * e.ydot[i];
      structure_at(y, e.probe);
      crossed = e.probe != start;
    }
    if (crossed) {
      done += lo - before + 0.5 * gap;  // the loop doubled gap once more after the crossing
    } else {
      y.swap(e.best);  // not crossed within the doublings: e.best is past it
      done += hi;
    }
    structure_at(y, start);
    ++e.counts.events;
  }
}

// Rebuilds the Gear history at the current state from sampled derivatives;
// false (history untouched) if the samples cross another event.
bool World::restart_history() {
  EventState& e = events_;
  const double tau = kSampleSpacing * integrator_.dt();
  const ExtrapolatedMidpoint::Rhs rhs = [this](std::span<const double> z, std::span<double> dz) {
    right_hand_side(z, dz);
  };
  layout_springs();
  pack_state(e.y, e.scale);
  adaptive_.xi_offset.assign(springs_in_state() ? adaptive_.springs.size() : 0, 0.0);
  const std::size_t n = particles_.size(), nw = walls_ ? kWallCount : 0;
  const std::size_t q = 3 * n + nw;  // configuration size; accelerations are ydot[q, 2q)
  structure_at(e.y, e.reference);
  e.ydot.resize(e.y.size());
  e.trial = e.y;
  bool clean = true;
  for (std::size_t k = 0; k < e.acceleration.size() && clean; ++k) {
    if (k > 0) {
      e.stepper.advance(e.trial, tau, rhs);
      structure_at(e.trial, e.probe);
      clean = e.probe == e.reference;
    }
    right_hand_side(e.trial, e.ydot);
    e.acceleration[k].assign(e.ydot.begin() + static_cast<std::ptrdiff_t>(q),
                             e.ydot.begin() + static_cast<std::ptrdiff_t>(2 * q));
  }
  // Back to the grid point: positions, forces and the table's flags as a step leaves them.
  unpack_state(e.y);
  particles_.update_world_vertices();
  compute_forces(0.0);
  if (!clean) return false;
  double scale = 1;
  for (std::size_t j = 0; j < e.derivative.size(); ++j) {
    scale /= tau;
    std::vector<double>& d = e.derivative[j];
    d.assign(q, 0.0);
    for (std::size_t k = 0; k < e.acceleration.size(); ++k)
      for (std::size_t i = 0; i < q; ++i) d[i] += kDerivativeWeights[j][k] * e.acceleration[k][i];
    for (double& x : d) x *= scale;
  }
  auto restart = [&](Block b, std::span<const double> a, std::size_t from) {
    const std::size_t m = a.size();
    integrator_.restart(b, a, std::span(e.derivative[0]).subspan(from, m), std::span(e.derivative[1]).subspan(from, m),
                        std::span(e.derivative[2]).subspan(from, m));
  };
  restart(Block::translation, translation_acceleration_, 0);
  restart(Block::rotation, rotation_acceleration_, 2 * n);
  if (walls_) {
    restart(Block::walls, walls_->accelerations(), 3 * n);
    for (int w = 0; w < kWallCount; ++w)
      if (walls_->fixed[w]) integrator_.clear(Block::walls, static_cast<std::size_t>(w));
  }
  ++e.counts.restarts;
  return true;
}

}  // namespace sprat
