// One event interval of an adaptive scheme (CVODE; integrators/cvode.hpp).
//
// Sketch of World::advance_adaptive:
//   if the layout is stale or someone changed the state between steps
//   (loading protocol, held walls, gravity): pack y, restart the solver
//   integrate y' = f(y) to t + Δt          — f = right_hand_side: forces at a
//                                            trial state, table untouched
//   unpack y; write ξ back to the springs; add the ledger integrals
//   sync: neighbours, then the discrete force routine with Δt = 0, which
//         starts springs of new contact points, drops those of ended ones,
//         continues law-B springs onto neighbouring edges and applies the
//         Coulomb cap (projection, its energy to the sliding ledger)
//   if the sync changed any spring (created, dropped, renamed, capped,
//   anchors moved): restart before the next interval.
// Cost: a restart drops CVODE to order 1 with a fresh initial step, so a
// packing where some contact starts, ends or slides in most intervals pays
// a restart per interval (measured in `sprat bench accuracy`).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include "world/phase_timer.hpp"
#include "world/world.hpp"

namespace sprat {

namespace {
// Ledger integrals (World::kLedgerSize): normal work, damping, wall damping,
// wall work (sliding is booked by the Coulomb rule at the intervals' ends).
constexpr double kUncontrolled = 1e300;  // scale that takes a component out of the error test
}  // namespace

bool World::springs_in_state() const {
  return std::visit([](const auto& law) { return std::decay_t<decltype(law.tangential())>::kSpringInState; }, law_);
}

// Records the springs in table order (pairs, then wall contacts) and the
// offset of each contact's first ξ slot.
void World::layout_springs() {
  AdaptiveState& a = adaptive_;
  a.springs.clear();
  a.spring_values.clear();
  const auto pairs = contacts_.pairs();
  a.pair_offset.resize(pairs.size());
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    a.pair_offset[p] = static_cast<std::uint32_t>(a.springs.size());
    const ContactState& c = pairs[p].state;
    for (int k = 0; k < c.springs; ++k) {
      a.springs.push_back({pairs[p].i, pairs[p].j, c.spring[k].feature});
      a.spring_values.push_back(c.spring[k]);
    }
  }
  const auto walls = contacts_.walls();
  a.wall_offset.resize(walls.size());
  for (std::size_t q = 0; q < walls.size(); ++q) {
    a.wall_offset[q] = static_cast<std::uint32_t>(a.springs.size());
    for (int k = 0; k < walls[q].springs; ++k) {
      const auto w = static_cast<std::uint32_t>(q % kWallCount);
      a.springs.push_back({static_cast<std::uint32_t>(q / kWallCount), ~w, walls[q].spring[k].feature});
      a.spring_values.push_back(walls[q].spring[k]);
    }
  }
}

void World::pack_state(std::vector<double>& y, std::vector<double>& scale) const {
  const Particles& P = particles_;
  const std::size_t n = P.size(), nw = walls_ ? kWallCount : 0;
  const std::size_t ns = springs_in_state() ? adaptive_.springs.size() : 0;
  y.clear();
  scale.clear();
  // atol applies to every component in SI units (m, rad, m/s, rad/s), as
  // CVODE's own convention; the ledger integrals are not error-controlled
  // (they follow the state).
  auto put = [&](double v, double s) {
    y.push_back(v);
    scale.push_back(s);
  };
  for (std::size_t i = 0; i < n; ++i) put(P.position[i].x(), 1), put(P.position[i].y(), 1);
  for (std::size_t i = 0; i < n; ++i) put(P.angle[i], 1);
  for (std::size_t w = 0; w < nw; ++w) put(walls_->position[w], 1);
  for (std::size_t i = 0; i < n; ++i) put(P.velocity[i].x(), 1), put(P.velocity[i].y(), 1);
  for (std::size_t i = 0; i < n; ++i) put(P.angular_velocity[i], 1);
  for (std::size_t w = 0; w < nw; ++w) put(walls_->velocity[w], 1);
  for (std::size_t k = 0; k < ns; ++k) put(adaptive_.spring_values[k].xi, 1);
  for (std::size_t k = 0; k < kLedgerSize; ++k) put(0.0, kUncontrolled);
}

void World::unpack_state(std::span<const double> y) {
  Particles& P = particles_;
  const std::size_t n = P.size(), nw = walls_ ? kWallCount : 0;
  const double* p = y.data();
  for (std::size_t i = 0; i < n; ++i, p += 2) P.position[i] = {p[0], p[1]};
  for (std::size_t i = 0; i < n; ++i) P.angle[i] = *p++;
  for (std::size_t w = 0; w < nw; ++w) walls_->position[w] = *p++;
  for (std::size_t i = 0; i < n; ++i, p += 2) P.velocity[i] = {p[0], p[1]};
  for (std::size_t i = 0; i < n; ++i) P.angular_velocity[i] = *p++;
  for (std::size_t w = 0; w < nw; ++w) walls_->velocity[w] = *p++;
}

// Whether anything the solver integrates, or a parameter of f, was changed
// since the last interval ended (the loading protocol holds walls, switches
// gravity off, resets velocities). Wall stresses are excepted: they change a
// little every interval and enter f as constants over it, as in the
// fixed-step schemes.
bool World::state_changed_outside() const {
  const AdaptiveState& a = adaptive_;
  if (gravity_ != a.gravity) return true;
  if (walls_ && walls_->fixed != a.wall_fixed) return true;
  const Particles& P = particles_;
  const std::size_t n = P.size(), nw = walls_ ? kWallCount : 0;
  const double* p = a.y.data();
  bool same = true;
  for (std::size_t i = 0; i < n; ++i, p += 2) same &= P.position[i].x() == p[0] && P.position[i].y() == p[1];
  for (std::size_t i = 0; i < n; ++i) same &= P.angle[i] == *p++;
  for (std::size_t w = 0; w < nw; ++w) same &= walls_->position[w] == *p++;
  for (std::size_t i = 0; i < n; ++i, p += 2) same &= P.velocity[i].x() == p[0] && P.velocity[i].y() == p[1];
  for (std::size_t i = 0; i < n; ++i) same &= P.angular_velocity[i] == *p++;
  for (std::size_t w = 0; w < nw; ++w) same &= walls_->velocity[w] == *p++;
  return !same;
}

template <class Law>
void World::pair_rates(const Law& law, const double* xi, double* dxi, EnergyFlows& power) {
  Particles& P = particles_;
  const auto pairs = contacts_.pairs();
  [[maybe_unused]] const std::span<const double> travel = P.travel();
  [[maybe_unused]] const std::span<double> clearance = contacts_.clearance();
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const PairContact& c = pairs[p];
    if (circles_apart(c)) continue;
    // Certified apart (see pair_forces): no point, so nothing to add; a
    // spring without a point keeps its rate of 0. The trial states move the
    // vertices through update_world_vertices, whose travel counts them.
    if constexpr (Law::kSeparations)
      if (separations_ && travel[c.i] + travel[c.j] < clearance[p]) continue;
    const std::uint32_t i = c.i, j = c.j, off = adaptive_.pair_offset[p];
    const Body bi = body(i), bj = body(j);
    bool touched = false;
    law.rates(bi, bj, c.state, xi + off, dxi + off, power, [&](const Vec2& point, const Vec2& f) {
      touched = true;
      P.force[j] += f;
      P.force[i] -= f;
      P.torque[j] += cross(Vec2(point - P.position[j]), f);
      P.torque[i] -= cross(Vec2(point - P.position[i]), f);
    });
    if constexpr (Law::kSeparations)
      if (separations_ && !touched) clearance[p] = certify(law.normal(), bi, bj, i, j);
  }
}

template <class Law>
void World::wall_rates(const Law& law, const double* xi, double* dxi, EnergyFlows& power) {
  Particles& P = particles_;
  const std::array<WallBody, 4> wall = {wall_body(0), wall_body(1), wall_body(2), wall_body(3)};
  for (std::size_t i = 0; i < P.size(); ++i)
    for (int w = 0; w < kWallCount; ++w) {
      if (beyond_wall(i, wall[w])) continue;
      const std::uint32_t off = adaptive_.wall_offset[i * kWallCount + static_cast<std::size_t>(w)];
      law.rates(body(i), wall[w], contacts_.wall(i, w), xi + off, dxi + off, power,
                [&](const Vec2& point, const Vec2& f) {
                  walls_->force[w] += Walls::along_axis(w, f);
                  P.force[i] -= f;
                  P.torque[i] -= cross(Vec2(point - P.position[i]), f);
                });
    }
}

void World::right_hand_side(std::span<const double> y, std::span<double> ydot) {
  PhaseTimer timer(times_.forces);
  unpack_state(y);
  Particles& P = particles_;
  P.update_world_vertices();
  const std::size_t n = P.size(), nw = walls_ ? kWallCount : 0;
  for (std::size_t i = 0; i < n; ++i) {
    P.force[i] = P.mass(i) * gravity_;
    P.torque[i] = 0;
  }
  const std::size_t q = 3 * n + nw;  // configuration size
  const std::size_t ns = ydot.size() - 2 * q - kLedgerSize;
  std::vector<double>& xi_eff = adaptive_.xi_effective;
  xi_eff.resize(ns);
  for (std::size_t k = 0; k < ns; ++k) xi_eff[k] = y[2 * q + k] - adaptive_.xi_offset[k];
  const double* xi = xi_eff.data();
  double* dxi = ydot.data() + 2 * q;
  std::fill(dxi, dxi + ns, 0.0);
  EnergyFlows power;
  std::visit([&](const auto& law) { pair_rates(law, xi, dxi, power); }, law_);
  double wall_work = 0, wall_damping = 0;
  if (walls_) {
    walls_->force.fill(0.0);
    std::visit([&](const auto& law) { wall_rates(law, xi, dxi, power); }, wall_law_);
    walls_->finish_forces();
    for (int w = 0; w < kWallCount; ++w) {
      if (walls_->fixed[w]) continue;
      const double v = walls_->velocity[w];
      wall_work += walls_->applied_force(w) * v;
      wall_damping += walls_->mass() * walls_->gamma_b() * v * v;
    }
  }
  // Configuration rates are the velocities, already in y.
  std::copy(y.begin() + static_cast<std::ptrdiff_t>(q), y.begin() + static_cast<std::ptrdiff_t>(2 * q), ydot.begin());
  double* a = ydot.data() + q;
  const auto inv_m = P.inverse_mass();
  const auto inv_i = P.inverse_inertia();
  for (std::size_t i = 0; i < n; ++i, a += 2) {
    a[0] = P.force[i].x() * inv_m[i];
    a[1] = P.force[i].y() * inv_m[i];
  }
  for (std::size_t i = 0; i < n; ++i) *a++ = P.torque[i] * inv_i[i];
  for (std::size_t w = 0; w < nw; ++w) *a++ = walls_->acceleration[w];
  double* ledger = ydot.data() + 2 * q + ns;
  ledger[0] = power.normal_work;
  ledger[1] = power.damping;
  ledger[2] = wall_damping;
  ledger[3] = wall_work;
}

void World::advance_adaptive(CvodeIntegrator& solver) {
  AdaptiveState& a = adaptive_;
  const auto solve_start = std::chrono::steady_clock::now();
  const double forces_before = times_.forces;
  if (!a.valid || state_changed_outside()) {
    layout_springs();
    pack_state(a.y, a.scale);
    solver.restart(time_, a.y, a.scale);
    a.xi_offset.assign(springs_in_state() ? a.springs.size() : 0, 0.0);
    a.ledger.fill(0.0);
    a.gravity = gravity_;
    if (walls_) a.wall_fixed = walls_->fixed;
    a.valid = true;
  }
  a.ydot.resize(a.y.size());
  const double t_out = static_cast<double>(steps_ + 1) * solver.dt();
  solver.advance(t_out, a.y, [this](std::span<const double> y, std::span<double> ydot) { right_hand_side(y, ydot); });
  unpack_state(a.y);
  // The ledger integrals since the last interval.
  const std::size_t ns = springs_in_state() ? a.springs.size() : 0;
  const double* ledger = a.y.data() + a.y.size() - kLedgerSize;
  double* sinks[kLedgerSize] = {&ledger_.normal_work, &ledger_.damping, &ledger_.wall_damping, &ledger_.wall_work};
  for (std::size_t k = 0; k < kLedgerSize; ++k) {
    *sinks[k] += ledger[k] - a.ledger[k];
    a.ledger[k] = ledger[k];
  }
  // ξ back into the springs (table order = layout order until the sync).
  const double* xi = a.y.data() + a.y.size() - kLedgerSize - ns;
  std::size_t k = 0;
  auto write_back = [&](ContactState& c) {
    for (int s = 0; s < c.springs; ++s, ++k) {
      if (ns) c.spring[s].xi = xi[k] - a.xi_offset[k];
      a.spring_values[k] = c.spring[s];
    }
  };
  for (PairContact& c : contacts_.pairs()) write_back(c.state);
  for (ContactState& c : contacts_.walls()) write_back(c);
  const double solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_start).count();
  times_.correct += solve_seconds - (times_.forces - forces_before);  // the solver's own work

  // Sync: neighbours, then the discrete contact rules at Δt = 0.
  particles_.update_world_vertices();
  update_neighbours();
  compute_forces(0.0);
  std::swap(a.springs, a.previous_springs);
  layout_springs();
  // A spring started, dropped or renamed changes the layout: restart. The
  // Coulomb rule (ξ capped, anchors moved on slip) needs none: ξ's offset
  // takes the projection, and the anchors are read from the table.
  const bool same = a.springs == a.previous_springs;
  if (same)
    for (std::size_t s = 0; s < ns; ++s) a.xi_offset[s] = xi[s] - a.spring_values[s].xi;
  if (!same) a.valid = false;
}

}  // namespace sprat
