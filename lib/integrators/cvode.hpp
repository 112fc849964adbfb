#pragma once
// SUNDIALS CVODE (v6) as a sprat scheme: "cvode_adams" (variable-order
// Adams–Moulton, 1–12, with fixed-point iteration: no Jacobian) and
// "cvode_bdf" (BDF 1–5, Newton with matrix-free GMRES: the Jacobian–vector
// products come from CVODE's difference quotients of the right-hand side).
//
// Unlike the fixed-step schemes, CVODE chooses its own steps and order to
// meet rtol/atol. The world advances it one *event interval* at a time (the
// scene's Δt): inside an interval the contact structure is frozen (which
// pairs are candidates, which contact points own a tangential spring); at the
// interval's end the world starts and drops springs, applies the Coulomb cap
// and rebuilds neighbour lists, and calls restart() only if that changed the
// state or its layout (world/adaptive_step.cpp). The state vector is the
// world's business; this class only owns the solver.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string_view>

namespace sprat {

class CheckpointWriter;
class CheckpointReader;

struct CvodeSettings {
  bool bdf = false;   // false: Adams + fixed point; true: BDF + Newton–GMRES
  double rtol = 1e-8;
  double atol = 1e-12;  // absolute tolerance of a component with scale 1 (see restart)
  double interval = 2.5e-6;  // s: the event interval (scene Δt)
  long max_steps = 100000;   // CVODE steps allowed per interval
};

struct CvodeStatistics {
  long steps = 0;         // internal steps, summed over restarts
  long rhs_evaluations = 0;
  long restarts = 0;      // restart() calls (the first start included)
  long error_test_failures = 0;
  long nonlinear_failures = 0;
  int last_order = 0;
  double last_step = 0;
};

// A scheme without stored derivatives of its own: CVODE keeps them.
struct NoHistory {
  void resize(std::size_t n) { n_ = n; }
  std::size_t size() const { return n_; }
  void clear(std::size_t) {}
  // Checkpoints: nothing to keep. CVODE's own history (its Nordsieck array,
  // step and order) is not reachable through its API, so a checkpoint
  // restarts the solver — in the run that writes it as in the run that
  // resumes from it (World::prepare_checkpoint).
  void save(CheckpointWriter&) const {}
  void restore(CheckpointReader&) {}

 private:
  std::size_t n_ = 0;
};

class CvodeIntegrator {
 public:
  using History = NoHistory;  // the integrator interface (integrators/integrator.hpp)
  // ydot = f(y); called by CVODE at trial states, so it must not keep state.
  using Rhs = std::function<void(std::span<const double> y, std::span<double> ydot)>;

  explicit CvodeIntegrator(CvodeSettings s);
  CvodeIntegrator(CvodeIntegrator&&) noexcept;
  CvodeIntegrator& operator=(CvodeIntegrator&&) noexcept;
  ~CvodeIntegrator();

  // "cvode_adams" or "cvode_bdf" (dt = the event interval); nullopt otherwise.
  static std::optional<CvodeIntegrator> from_scheme(std::string_view scheme, double dt, double rtol, double atol);

  double dt() const { return settings_.interval; }
  const CvodeSettings& settings() const { return settings_; }

  // (Re)starts the solution at time t0 from y0, forgetting the history
  // (CVodeReInit, or a new solver when the size changed). scale[k] > 0 is the
  // typical size of component k: its absolute tolerance is atol · scale[k].
  void restart(double t0, std::span<const double> y0, std::span<const double> scale);
  // Integrates to t_out (never past it) and writes y(t_out). Throws
  // std::runtime_error with CVODE's flag name if the solver fails.
  void advance(double t_out, std::span<double> y, const Rhs& rhs);
  bool started() const;
  CvodeStatistics statistics() const;

 private:
  struct Solver;  // SUNDIALS objects: kept out of this header
  CvodeSettings settings_;
  std::unique_ptr<Solver> solver_;
  CvodeStatistics totals_;  // of solvers already freed (size changes)
};

}  // namespace sprat
