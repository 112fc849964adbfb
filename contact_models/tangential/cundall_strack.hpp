#pragma once
// Incremental tangential spring (Cundall & Strack 1979; the paper's eqs. 1–3).
// In 2D the spring is a scalar along the current tangent t, so it follows the
// rotating contact line by construction.
//   ξ_trial = ξ + v_t Δt;   ξ = sign(ξ_trial) · min(μ f_n / k_t, |ξ_trial|)
// (the Coulomb cap; the point is "sliding" when the cap is active). The
// energy a capped step removes, μ f_n (|ξ_trial| − cap), is the sliding
// dissipation of the ledger.
//
// Continuous form (adaptive integrators; ξ is an ODE state): dξ/dt = v_t,
// force −k_t · clamp(ξ, ±cap); the cap is applied to ξ at the end of each
// event interval (TangentialRate).
#include <algorithm>
#include <cmath>

#include "contact_models/contact.hpp"

namespace sprat {

class CundallStrack {
 public:
  static constexpr bool kHasHistory = true;
  static constexpr bool kSpringInState = true;  // ξ is integrated (ODE state)
  explicit CundallStrack(SpringSettings s) : s_(s) {}

  template <class Other>
  void start(Spring& s, const Body&, const Other&, const Vec2&) const {
    s.xi = 0;
  }
  template <class Other>
  TangentialOutput force(Spring& s, const Body&, const Other&, const TangentialInput& in) const {
    TangentialOutput out;
    double xi = s.xi + in.v_t * in.dt;
    const double cap = s_.mu * in.fn / s_.k_t;
    if (std::abs(xi) >= cap) {
      out.sliding = true;
      out.slip_dissipation = s_.mu * in.fn * (std::abs(xi) - cap);
      xi = std::copysign(cap, xi);
    }
    s.xi = xi;
    out.force = -s_.k_t * xi;
    return out;
  }
  template <class Other>
  TangentialRate rate(const Spring&, double xi, const Body&, const Other&, const TangentialInput& in) const {
    const double cap = s_.mu * in.fn / s_.k_t;
    return {-s_.k_t * std::clamp(xi, -cap, cap), in.v_t};
  }
  double energy(const Spring& s) const { return 0.5 * s_.k_t * s.xi * s.xi; }

 private:
  SpringSettings s_;
};

// Frictionless contacts: no spring, nothing stored.
struct NoTangential {
  static constexpr bool kHasHistory = false;
  static constexpr bool kSpringInState = false;
  template <class Other>
  void start(Spring&, const Body&, const Other&, const Vec2&) const {}
  template <class Other>
  TangentialOutput force(Spring&, const Body&, const Other&, const TangentialInput&) const {
    return {};
  }
  template <class Other>
  TangentialRate rate(const Spring&, double, const Body&, const Other&, const TangentialInput&) const {
    return {};
  }
  double energy(const Spring&) const { return 0.0; }
};

}  // namespace sprat
