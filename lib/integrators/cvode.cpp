#include "integrators/cvode.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

namespace sprat {

// One CVODE memory with its vectors and solvers, for one state size.
struct CvodeIntegrator::Solver {
  SUNContext context = nullptr;
  N_Vector y = nullptr, abstol = nullptr;
  void* memory = nullptr;
  SUNNonlinearSolver nonlinear = nullptr;
  SUNLinearSolver linear = nullptr;
  const Rhs* rhs = nullptr;  // set for the duration of advance()
  std::size_t size = 0;

  Solver(const CvodeSettings& s, std::size_t n) : size(n) {
    check(SUNContext_Create(nullptr, &context), "SUNContext_Create");
    y = N_VNew_Serial(static_cast<sunindextype>(n), context);
    abstol = N_VNew_Serial(static_cast<sunindextype>(n), context);
    if (!y || !abstol) throw std::runtime_error("CVODE: cannot allocate the state vector");
    N_VConst(0.0, y);
    memory = CVodeCreate(s.bdf ? CV_BDF : CV_ADAMS, context);
    if (!memory) throw std::runtime_error("CVODE: CVodeCreate failed");
    check(CVodeInit(memory, &Solver::f, 0.0, y), "CVodeInit");
    check(CVodeSetUserData(memory, this), "CVodeSetUserData");
    check(CVodeSetMaxNumSteps(memory, s.max_steps), "CVodeSetMaxNumSteps");
    if (s.bdf) {
      // Newton (CVODE's default) with GMRES, no preconditioner, J·v by
      // difference quotients: no Jacobian is ever formed.
      linear = SUNLinSol_SPGMR(y, SUN_PREC_NONE, 0, context);
      check(CVodeSetLinearSolver(memory, linear, nullptr), "CVodeSetLinearSolver");
    } else {
      nonlinear = SUNNonlinSol_FixedPoint(y, 0, context);
      check(CVodeSetNonlinearSolver(memory, nonlinear), "CVodeSetNonlinearSolver");
    }
  }
  ~Solver() {
    if (memory) CVodeFree(&memory);
    if (nonlinear) SUNNonlinSolFree(nonlinear);
    if (linear) SUNLinSolFree(linear);
    if (y) N_VDestroy(y);
    if (abstol) N_VDestroy(abstol);
    if (context) SUNContext_Free(&context);
  }
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  static void check(int flag, const char* what) {
    if (flag < 0) throw std::runtime_error(std::string("CVODE: ") + what + " failed: " + CVodeGetReturnFlagName(flag));
  }
  static int f(sunrealtype, N_Vector y, N_Vector ydot, void* data) {
    const auto* self = static_cast<const Solver*>(data);
    const std::span<const double> in(NV_DATA_S(y), self->size);
    const std::span<double> out(NV_DATA_S(ydot), self->size);
    try {
      (*self->rhs)(in, out);
    } catch (...) {
      return -1;  // unrecoverable: CVODE returns CV_RHSFUNC_FAIL
    }
    return 0;
  }
  CvodeStatistics statistics() const {
    CvodeStatistics s;
    long v = 0;
    CVodeGetNumSteps(memory, &v), s.steps = v;
    CVodeGetNumRhsEvals(memory, &v), s.rhs_evaluations = v;
    CVodeGetNumErrTestFails(memory, &v), s.error_test_failures = v;
    CVodeGetNumNonlinSolvConvFails(memory, &v), s.nonlinear_failures = v;
    if (linear) {
      long lin = 0;
      CVodeGetNumLinRhsEvals(memory, &lin);  // the J·v difference quotients
      s.rhs_evaluations += lin;
    }
    int q = 0;
    CVodeGetLastOrder(memory, &q), s.last_order = q;
    double h = 0;
    CVodeGetLastStep(memory, &h), s.last_step = h;
    return s;
  }
};

namespace {
// Counters of one solver added to running totals (CVodeReInit and a new
// solver start the solver's own counters from zero).
void add_counts(CvodeStatistics& total, const CvodeStatistics& s) {
  total.steps += s.steps;
  total.rhs_evaluations += s.rhs_evaluations;
  total.error_test_failures += s.error_test_failures;
  total.nonlinear_failures += s.nonlinear_failures;
}
}  // namespace

CvodeIntegrator::CvodeIntegrator(CvodeSettings s) : settings_(s) {
  if (!(s.interval > 0.0)) throw std::invalid_argument("CVODE: the event interval (dt) must be > 0");
  if (!(s.rtol > 0.0) || !(s.atol > 0.0)) throw std::invalid_argument("CVODE: rtol and atol must be > 0");
}
CvodeIntegrator::CvodeIntegrator(CvodeIntegrator&&) noexcept = default;
CvodeIntegrator& CvodeIntegrator::operator=(CvodeIntegrator&&) noexcept = default;
CvodeIntegrator::~CvodeIntegrator() = default;

std::optional<CvodeIntegrator> CvodeIntegrator::from_scheme(std::string_view scheme, double dt, double rtol,
                                                            double atol) {
  if (scheme != "cvode_adams" && scheme != "cvode_bdf") return std::nullopt;
  CvodeSettings s;
  s.bdf = scheme == "cvode_bdf";
  s.interval = dt;
  s.rtol = rtol;
  s.atol = atol;
  return CvodeIntegrator(s);
}

bool CvodeIntegrator::started() const { return solver_ != nullptr; }

void CvodeIntegrator::restart(double t0, std::span<const double> y0, std::span<const double> scale) {
  if (scale.size() != y0.size()) throw std::invalid_argument("CVODE: state and scale sizes differ");
  if (!solver_ || solver_->size != y0.size()) {
    if (solver_) add_counts(totals_, solver_->statistics());
    solver_.reset();  // free the old one first: one context at a time
    solver_ = std::make_unique<Solver>(settings_, y0.size());
  }
  Solver& s = *solver_;
  std::copy(y0.begin(), y0.end(), NV_DATA_S(s.y));
  double* tol = NV_DATA_S(s.abstol);
  for (std::size_t k = 0; k < scale.size(); ++k) tol[k] = settings_.atol * scale[k];
  // CVodeReInit keeps the options and solvers, and resets the statistics:
  // fold them into the totals first.
  add_counts(totals_, s.statistics());
  Solver::check(CVodeReInit(s.memory, t0, s.y), "CVodeReInit");
  Solver::check(CVodeSVtolerances(s.memory, settings_.rtol, s.abstol), "CVodeSVtolerances");
  ++totals_.restarts;
}

void CvodeIntegrator::advance(double t_out, std::span<double> y, const Rhs& rhs) {
  if (!solver_) throw std::logic_error("CVODE: advance() before restart()");
  Solver& s = *solver_;
  if (y.size() != s.size) throw std::invalid_argument("CVODE: state size changed without restart()");
  s.rhs = &rhs;
  Solver::check(CVodeSetStopTime(s.memory, t_out), "CVodeSetStopTime");
  double t = 0;
  const int flag = CVode(s.memory, t_out, s.y, &t, CV_NORMAL);
  s.rhs = nullptr;
  Solver::check(flag, "CVode");
  std::copy(NV_DATA_S(s.y), NV_DATA_S(s.y) + s.size, y.begin());
}

CvodeStatistics CvodeIntegrator::statistics() const {
  CvodeStatistics s = totals_;
  if (solver_) {
    const CvodeStatistics now = solver_->statistics();
    add_counts(s, now);
    s.last_order = now.last_order;
    s.last_step = now.last_step;
  }
  return s;
}

}  // namespace sprat
