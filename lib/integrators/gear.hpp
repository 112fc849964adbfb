#pragma once
// Gear predictor–corrector for second-order equations x'' = a(x, x', t)
// (Allen & Tildesley 1987, appendix E), with 5 or 6 stored values.
//
// Sketch. Keep the scaled derivatives r_k = Δt^k/k! · d^k x/dt^k, k = 0..q.
//   predict: r ← P r with P the Pascal (Taylor) matrix, r_k += Σ_{l>k} C(l,k) r_l;
//   evaluate the acceleration a at the predicted (r0, r1/Δt);
//   correct: Δ = Δt²/2 · a − r2;  r_k += c_k Δ.
// c0 depends on whether the forces depend on velocity (they do in DEM:
// damping, tangential springs); DESIGN.md §1.6 lists both.
//
// Accuracy (measured in tests/test_gear.cpp, checked against a multiprecision
// eigen-analysis): for smooth forces and a consistent start the global error
// of x and v is O(dt^(values−1)), i.e. 4 for 5 values and 5 for 6 values, with
// either c0. With velocity-independent forces, the 3/20 (19/120) c0 makes the
// secular (phase) error one order higher, so that on long runs the observed
// order is ~6 (~5) before settling to 5 (4). Stability of pure viscous
// damping x'' = −γx' needs γ·dt < 0.164 (6 values) or 0.301 (5 values).
#include <array>
#include <optional>
#include <span>
#include <string_view>
#include <vector>
#include "integrators/range.hpp"

namespace sprat {

class CheckpointWriter;
class CheckpointReader;

struct GearSettings {
  int values = 6;                     // 6: fifth order ("gear5"), 5: fourth order ("gear4")
  bool velocity_dependent_forces = true;
};

// Higher scaled derivatives r2..r(q) of one block of degrees of freedom; the
// block's positions and velocities live with their owner (particles, walls).
struct GearHistory {
  std::array<std::vector<double>, 4> r;  // r[0] = r2, ..., r[3] = r5 (unused for 5 values)
  void resize(std::size_t n);            // new entries start at zero
  std::size_t size() const { return r[0].size(); }
  // Forgets the motion of entry i (a held degree of freedom, e.g. a fixed wall).
  void clear(std::size_t i) {
    for (auto& rk : r)
      if (i < rk.size()) rk[i] = 0.0;
  }
  void save(CheckpointWriter& out) const;  // checkpoints: every stored derivative
  void restore(CheckpointReader& in);
};

class GearPredictorCorrector {
 public:
  using History = GearHistory;  // the integrator interface (integrators/integrator.hpp)

  GearPredictorCorrector(GearSettings s, double dt);
  // The scene's [integrator] scheme: "gear5" (6 values) or "gear4" (5 values),
  // with the velocity-dependent c0; nullopt for any other name.
  static std::optional<GearPredictorCorrector> from_scheme(std::string_view scheme, double dt);

  double dt() const { return dt_; }
  int values() const { return values_; }
  const std::array<double, 6>& coefficients() const { return c_; }

  // x, v and a, and the history, are distinct arrays of equal size (no overlap).
  // x, v: positions and velocities (unscaled), updated in place to the predicted values.
  // r: the entries to advance (all by default).
  void predict(std::span<double> x, std::span<double> v, GearHistory& h, Range r = {}) const;
  // a: accelerations evaluated at the predicted state.
  void correct(std::span<double> x, std::span<double> v, std::span<const double> a, GearHistory& h,
               Range r = {}) const;
  // Start of the history (resizes h to a.size()); x, v are the caller's.
  // a: accelerations at the initial (x, v); sets r2 = dt²/2 · a, r3..r5 = 0.
  // Consistent only if the initial jerk x''' vanishes (e.g. rest under
  // constant forces); otherwise the missing r3 leaves a persistent O(dt²)
  // global error (see tests/test_gear.cpp). Passing the jerk too (r3 = dt³/6 · jerk) brings the
  // start error down to O(dt⁴). A jerk estimate with error O(ε²) from two extra
  // force evaluations along the Taylor flow:
  //   jerk ≈ [a(x + εv + ε²a/2, v + εa) − a(x − εv + ε²a/2, v − εa)] / (2ε), ε = dt.
  void start(std::span<const double> a, GearHistory& h) const;
  void start(std::span<const double> a, std::span<const double> jerk, GearHistory& h) const;
  // Restart from known derivatives of the motion (after a contact event,
  // world/event_restart.cpp): r2..r5 = dt^k/k! · (a, a', a'', a'''); the
  // 5-value scheme ignores `crackle` (a''').
  void restart(std::span<const double> a, std::span<const double> jerk, std::span<const double> snap,
               std::span<const double> crackle, GearHistory& h) const;

 private:
  int values_;
  double dt_;
  std::array<double, 6> c_{};
};

}  // namespace sprat
