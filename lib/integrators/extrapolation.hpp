#pragma once
// Gragg–Bulirsch–Stoer extrapolation for y' = f(y): a one-step method of
// high order, used to step across contact events (world/event_restart.cpp),
// where the Gear history cannot follow a corner of the force.
//
// Sketch of advance(y, H): for n = 2, 4, 6, 8, 10, 12 substeps, the modified
// midpoint rule over H,
//   z0 = y, z1 = z0 + h f(z0), z(m+1) = z(m−1) + 2h f(z(m)), h = H/n,
//   T(n) = ½ (z(n−1) + z(n) + h f(z(n))),
// whose error expands in even powers of h; Neville's scheme extrapolates
// the T(n) to h → 0 (Hairer, Nørsett & Wanner I, §II.9). Order 12, 43
// evaluations of f per call. Valid only where f is smooth over the step:
// the caller breaks its steps at the events.
#include <array>
#include <cstddef>
#include <functional>
#include <span>
#include <vector>

namespace sprat {

class ExtrapolatedMidpoint {
 public:
  using Rhs = std::function<void(std::span<const double> y, std::span<double> ydot)>;
  static constexpr std::array<int, 6> kSubsteps{2, 4, 6, 8, 10, 12};

  // y ← y(t + H) for y' = rhs(y); H > 0.
  void advance(std::span<double> y, double H, const Rhs& rhs);

 private:
  std::vector<double> z0_, z1_, f_;
  std::array<std::vector<double>, kSubsteps.size()> table_;  // row of Neville's tableau, in place
};

}  // namespace sprat
