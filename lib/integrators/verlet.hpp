#pragma once
// Velocity Verlet for x'' = a(x, x'), the DEM workhorse (DESIGN.md §1.6), in
// the predict/correct shape of the Gear integrator:
//   predict: x ← x + Δt v + Δt²/2 a_n;  v* ← v + Δt a_n   (a_n: the stored accelerations)
//   evaluate a_{n+1} = a(x_{n+1}, v*) at the predicted state;
//   correct: v ← v* + Δt/2 (a_{n+1} − a_n) = v_n + Δt/2 (a_n + a_{n+1});  store a_{n+1}.
// One force evaluation per step. Rotation in 2D is a scalar angle, so the
// same update serves translations, angles and walls.
//
// Why v* and not the half-step velocity v_n + Δt/2 a_n that kick–drift–kick
// codes pass to velocity-dependent forces (damping, springs driven by the
// relative velocity): the half-step velocity lags by Δt/2 and makes the scheme
// first order in the velocity-dependent part (measured: order 1.0 at ζ = 0.1);
// v* is first-order accurate at t_{n+1}, which keeps the scheme second order
// (measured: 2.0), at the same cost and with no extra storage. For a(x) the
// trajectory is exactly velocity Verlet's (symplectic, time reversible).
// Measured in tests/test_verlet.cpp.
#include <optional>
#include <span>
#include <string_view>
#include <vector>
#include "integrators/range.hpp"

namespace sprat {

class CheckpointWriter;
class CheckpointReader;

// Per block of degrees of freedom: the accelerations of the last force
// evaluation (the first half kick of the next step uses them).
struct VerletHistory {
  std::vector<double> a;
  void resize(std::size_t n) { a.resize(n, 0.0); }  // new entries start at zero
  std::size_t size() const { return a.size(); }
  // Forgets the motion of entry i (a held degree of freedom, e.g. a fixed wall).
  void clear(std::size_t i) {
    if (i < a.size()) a[i] = 0.0;
  }
  void save(CheckpointWriter& out) const;  // checkpoints: the stored accelerations
  void restore(CheckpointReader& in);
};

class VelocityVerlet {
 public:
  using History = VerletHistory;  // the integrator interface (integrators/integrator.hpp)

  explicit VelocityVerlet(double dt);
  // The scene's [integrator] scheme "verlet"; nullopt for any other name.
  static std::optional<VelocityVerlet> from_scheme(std::string_view scheme, double dt);

  double dt() const { return dt_; }

  // x, v, a and the history are distinct arrays of equal size (no overlap).
  // First half kick with the stored accelerations, then the drift: v becomes
  // v_{n+1/2}, x becomes x_{n+1}.
  // r: the entries to advance (all by default).
  void predict(std::span<double> x, std::span<double> v, VerletHistory& h, Range r = {}) const;
  // a: accelerations at (x_{n+1}, v_{n+1/2}). Second half kick; stores a.
  // x is not changed (it is part of the common interface).
  void correct(std::span<double> x, std::span<double> v, std::span<const double> a, VerletHistory& h,
               Range r = {}) const;
  // a: accelerations at the initial state; resizes h and stores them.
  void start(std::span<const double> a, VerletHistory& h) const;

 private:
  double dt_;
};

}  // namespace sprat
