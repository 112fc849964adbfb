#include "integrators/verlet.hpp"

#include <algorithm>
#include <cstddef>
#include <stdexcept>

#include "io/checkpoint.hpp"

namespace sprat {

namespace {

void check_sizes(std::size_t nx, std::size_t nv, const VerletHistory& h) {
  if (nv != nx || h.size() != nx) throw std::invalid_argument("VelocityVerlet: x, v and history sizes differ");
}

}  // namespace

VelocityVerlet::VelocityVerlet(double dt) : dt_(dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("VelocityVerlet: dt must be > 0");
}

std::optional<VelocityVerlet> VelocityVerlet::from_scheme(std::string_view scheme, double dt) {
  if (scheme == "verlet") return VelocityVerlet(dt);
  return std::nullopt;
}

void VelocityVerlet::predict(std::span<double> x, std::span<double> v, VerletHistory& h, Range r) const {
  check_sizes(x.size(), v.size(), h);
  const std::size_t first = r.first, end = r.end_within(x.size());
  const double dt = dt_, half_dt = 0.5 * dt_;
  double* __restrict xp = x.data();
  double* __restrict vp = v.data();
  const double* __restrict ap = h.a.data();
  for (std::size_t i = first; i < end; ++i) {
    xp[i] += dt * (vp[i] + half_dt * ap[i]);  // x_{n+1} = x_n + Δt v_n + Δt²/2 a_n
    vp[i] += dt * ap[i];                       // v* = v_n + Δt a_n: the forces see this velocity
  }
}

void VelocityVerlet::correct(std::span<double> x, std::span<double> v, std::span<const double> a, VerletHistory& h,
                             Range r) const {
  check_sizes(x.size(), v.size(), h);
  if (a.size() != x.size()) throw std::invalid_argument("VelocityVerlet: acceleration size differs");
  const std::size_t first = r.first, end = r.end_within(x.size());
  const double half_dt = 0.5 * dt_;
  double* __restrict vp = v.data();
  const double* __restrict ap = a.data();
  double* __restrict hp = h.a.data();
  for (std::size_t i = first; i < end; ++i) {
    vp[i] += half_dt * (ap[i] - hp[i]);  // v_{n+1} = v* + Δt/2 (a_{n+1} − a_n) = v_n + Δt/2 (a_n + a_{n+1})
    hp[i] = ap[i];
  }
}

void VelocityVerlet::start(std::span<const double> a, VerletHistory& h) const {
  h.a.resize(a.size());
  std::copy(a.begin(), a.end(), h.a.begin());
}


void VerletHistory::save(CheckpointWriter& out) const { out.put(a); }
void VerletHistory::restore(CheckpointReader& in) { in.get_exact(std::span(a), "stored Verlet accelerations"); }

}  // namespace sprat
