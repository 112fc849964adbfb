#include "integrators/gear.hpp"

#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "io/checkpoint.hpp"

namespace sprat {

void GearHistory::resize(std::size_t n) {
  for (auto& rk : r) rk.resize(n, 0.0);
}

namespace {

// Corrector coefficients, Allen & Tildesley (1987) table E.2 and DESIGN.md §1.6.
// c0 is the only one that depends on whether the forces depend on velocity.
std::array<double, 6> gear_coefficients(const GearSettings& s) {
  if (s.values == 6) {
    return {s.velocity_dependent_forces ? 3.0 / 16.0 : 3.0 / 20.0,
            251.0 / 360.0,
            1.0,
            11.0 / 18.0,
            1.0 / 6.0,
            1.0 / 60.0};
  }
  if (s.values == 5) {
    return {s.velocity_dependent_forces ? 19.0 / 90.0 : 19.0 / 120.0,
            3.0 / 4.0,
            1.0,
            1.0 / 2.0,
            1.0 / 12.0,
            0.0};
  }
  throw std::invalid_argument("GearPredictorCorrector: values must be 5 or 6, got " +
                              std::to_string(s.values));
}

void check_sizes(std::size_t nx, std::size_t nv, const GearHistory& h) {
  if (nv != nx || h.size() != nx || h.r[1].size() != nx || h.r[2].size() != nx ||
      h.r[3].size() != nx)
    throw std::invalid_argument("GearPredictorCorrector: x, v and history sizes differ");
}

// Q = number of stored values (5 or 6). Scaled derivatives r_k = dt^k/k! x^(k);
// x = r0 and v = r1/dt are kept unscaled in the caller's arrays.
template <int Q>
void predict_impl(std::size_t n, double dt, double* __restrict x, double* __restrict v,
                  double* __restrict r2, double* __restrict r3, double* __restrict r4,
                  const double* __restrict r5) {  // r5 is only read: the top derivative is constant in the predictor
  const double inv_dt = 1.0 / dt;
  if constexpr (Q == 6) {
    for (std::size_t i = 0; i < n; ++i) {
      const double a2 = r2[i], a3 = r3[i], a4 = r4[i], a5 = r5[i];
      x[i] += dt * v[i] + a2 + a3 + a4 + a5;
      v[i] += (2.0 * a2 + 3.0 * a3 + 4.0 * a4 + 5.0 * a5) * inv_dt;
      r2[i] = a2 + 3.0 * a3 + 6.0 * a4 + 10.0 * a5;
      r3[i] = a3 + 4.0 * a4 + 10.0 * a5;
      r4[i] = a4 + 5.0 * a5;
    }
  } else {
    (void)r5;
    for (std::size_t i = 0; i < n; ++i) {
      const double a2 = r2[i], a3 = r3[i], a4 = r4[i];
      x[i] += dt * v[i] + a2 + a3 + a4;
      v[i] += (2.0 * a2 + 3.0 * a3 + 4.0 * a4) * inv_dt;
      r2[i] = a2 + 3.0 * a3 + 6.0 * a4;
      r3[i] = a3 + 4.0 * a4;
    }
  }
}

template <int Q>
void correct_impl(std::size_t n, double dt, const std::array<double, 6>& c,
                  double* __restrict x, double* __restrict v, const double* __restrict a,
                  double* __restrict r2, double* __restrict r3, double* __restrict r4,
                  double* __restrict r5) {
  const double half_dt2 = 0.5 * dt * dt;
  const double c0 = c[0], c1 = c[1] / dt, c3 = c[3], c4 = c[4], c5 = c[5];
  // c2 = 1 for both schemes, so r2 becomes dt²/2 · a exactly.
  for (std::size_t i = 0; i < n; ++i) {
    const double r2_new = half_dt2 * a[i];
    const double d = r2_new - r2[i];
    x[i] += c0 * d;
    v[i] += c1 * d;
    r2[i] = r2_new;
    r3[i] += c3 * d;
    r4[i] += c4 * d;
    if constexpr (Q == 6) r5[i] += c5 * d;
  }
  if constexpr (Q != 6) {
    (void)r5;
    (void)c5;
  }
}

}  // namespace

GearPredictorCorrector::GearPredictorCorrector(GearSettings s, double dt)
    : values_(s.values), dt_(dt), c_(gear_coefficients(s)) {
  if (!(dt > 0.0)) throw std::invalid_argument("GearPredictorCorrector: dt must be > 0");
}

std::optional<GearPredictorCorrector> GearPredictorCorrector::from_scheme(std::string_view scheme, double dt) {
  GearSettings s;
  if (scheme == "gear5")
    s.values = 6;
  else if (scheme == "gear4")
    s.values = 5;
  else
    return std::nullopt;
  return GearPredictorCorrector(s, dt);
}

void GearPredictorCorrector::predict(std::span<double> x, std::span<double> v, GearHistory& h, Range r) const {
  check_sizes(x.size(), v.size(), h);
  const std::size_t k = r.first, n = r.end_within(x.size()) - std::min(k, x.size());
  if (n == 0) return;
  if (values_ == 6)
    predict_impl<6>(n, dt_, &x[k], &v[k], &h.r[0][k], &h.r[1][k], &h.r[2][k], &h.r[3][k]);
  else
    predict_impl<5>(n, dt_, &x[k], &v[k], &h.r[0][k], &h.r[1][k], &h.r[2][k], &h.r[3][k]);
}

void GearPredictorCorrector::correct(std::span<double> x, std::span<double> v, std::span<const double> a,
                                     GearHistory& h, Range r) const {
  check_sizes(x.size(), v.size(), h);
  if (a.size() != x.size())
    throw std::invalid_argument("GearPredictorCorrector: acceleration size differs");
  const std::size_t k = r.first, n = r.end_within(x.size()) - std::min(k, x.size());
  if (n == 0) return;
  if (values_ == 6)
    correct_impl<6>(n, dt_, c_, &x[k], &v[k], &a[k], &h.r[0][k], &h.r[1][k], &h.r[2][k], &h.r[3][k]);
  else
    correct_impl<5>(n, dt_, c_, &x[k], &v[k], &a[k], &h.r[0][k], &h.r[1][k], &h.r[2][k], &h.r[3][k]);
}

void GearPredictorCorrector::start(std::span<const double> a, GearHistory& h) const {
  const std::size_t n = a.size();
  h.resize(n);
  const double half_dt2 = 0.5 * dt_ * dt_;
  for (std::size_t i = 0; i < n; ++i) h.r[0][i] = half_dt2 * a[i];
  for (std::size_t k = 1; k < h.r.size(); ++k)
    for (std::size_t i = 0; i < n; ++i) h.r[k][i] = 0.0;
}

void GearPredictorCorrector::start(std::span<const double> a, std::span<const double> jerk,
                                   GearHistory& h) const {
  if (jerk.size() != a.size())
    throw std::invalid_argument("GearPredictorCorrector: jerk size differs");
  start(a, h);
  const double dt3_6 = dt_ * dt_ * dt_ / 6.0;
  for (std::size_t i = 0; i < a.size(); ++i) h.r[1][i] = dt3_6 * jerk[i];
}

void GearPredictorCorrector::restart(std::span<const double> a, std::span<const double> jerk,
                                     std::span<const double> snap, std::span<const double> crackle,
                                     GearHistory& h) const {
  const std::size_t n = a.size();
  if (jerk.size() != n || snap.size() != n || crackle.size() != n)
    throw std::invalid_argument("GearPredictorCorrector: derivative sizes differ");
  h.resize(n);
  const std::array<std::span<const double>, 4> derivative{a, jerk, snap, crackle};
  double scale = dt_;  // dt^k / k!, k = 2 .. 5
  for (std::size_t k = 0; k < h.r.size(); ++k) {
    scale *= dt_ / static_cast<double>(k + 2);
    const bool stored = static_cast<int>(k) + 2 < values_;
    for (std::size_t i = 0; i < n; ++i) h.r[k][i] = stored ? scale * derivative[k][i] : 0.0;
  }
}

void GearHistory::save(CheckpointWriter& out) const {
  for (const auto& rk : r) out.put(rk);
}

void GearHistory::restore(CheckpointReader& in) {
  for (auto& rk : r) in.get_exact(std::span(rk), "stored Gear derivatives");
}

}  // namespace sprat
