#include "measure/measurements.hpp"

#include <Eigen/LU>

namespace sprat {

std::vector<bool> touches_nothing(const World& world) {
  const std::size_t n = world.particles().size();
  const ContactTable& C = world.contacts();
  std::vector<bool> free(n, true);
  for (const PairContact& c : C.pairs())
    if (c.state.touching) free[c.i] = free[c.j] = false;
  const auto walls = C.walls();  // wall(i, w) = walls[i · walls per particle + w]
  for (std::size_t k = 0; k < walls.size(); ++k)
    if (walls[k].touching) free[k / (walls.size() / n)] = false;
  return free;
}

StrainReference make_strain_reference(const World& world, double rve_radius) {
  const Particles& P = world.particles();
  StrainReference ref;
  ref.position.assign(P.position.begin(), P.position.end());
  Vec2 centre = Vec2::Zero();
  if (world.has_walls()) {
    centre = world.walls().centre();
  } else {
    for (const Vec2& x : P.position) centre += x;
    centre /= static_cast<double>(std::max<std::size_t>(1, P.size()));
  }
  const std::vector<bool> free = touches_nothing(world);
  for (std::size_t i = 0; i < P.size(); ++i)
    if (!free[i] && (P.position[i] - centre).norm() < rve_radius) ref.rve.push_back(i);
  return ref;
}

void wall_stresses(const World& world, double& sigma1, double& sigma2) {
  sigma1 = sigma2 = 0;
  if (!world.has_walls()) return;
  const Walls& W = world.walls();
  sigma1 = (W.force[kTop] - W.force[kBottom]) / (2 * W.width());
  sigma2 = (W.force[kRight] - W.force[kLeft]) / (2 * W.height());
}

Measurement measure(const World& world, const StrainReference& ref) {
  const Particles& P = world.particles();
  Measurement m;
  m.time = world.time();
  wall_stresses(world, m.sigma1, m.sigma2);
  m.p = 0.5 * (m.sigma1 + m.sigma2);
  m.q = 0.5 * (m.sigma1 - m.sigma2);

  // Least-squares displacement gradient: F = (Σ w u' X'ᵀ)(Σ w X' X'ᵀ)⁻¹.
  double wsum = 0;
  Vec2 xbar = Vec2::Zero(), ubar = Vec2::Zero();
  for (std::size_t i : ref.rve) {
    const double w = P.area(i);
    wsum += w;
    xbar += w * ref.position[i];
    ubar += w * (P.position[i] - ref.position[i]);
  }
  if (ref.rve.size() >= 3 && wsum > 0) {
    xbar /= wsum;
    ubar /= wsum;
    Mat2 A = Mat2::Zero(), B = Mat2::Zero();
    for (std::size_t i : ref.rve) {
      const double w = P.area(i);
      const Vec2 X = ref.position[i] - xbar;
      const Vec2 u = P.position[i] - ref.position[i] - ubar;
      A += w * u * X.transpose();
      B += w * X * X.transpose();
    }
    const Mat2 F = A * B.inverse();
    const double eps1 = -F(1, 1), eps2 = -F(0, 0);
    m.gamma = eps1 - eps2;
    m.eps_v = eps1 + eps2;
    m.omega = 0.5 * (F(0, 1) - F(1, 0));
  }

  double overlap = 0;
  std::size_t touching = 0, sliding = 0;
  for (const PairContact& c : world.contacts().pairs()) {
    if (!c.state.touching) continue;
    ++touching;
    sliding += c.state.sliding ? 1 : 0;
    overlap += c.state.overlap;
  }
  for (const ContactState& s : world.contacts().walls())
    if (s.touching) overlap += s.overlap;
  // Law B reports overlap depths, not areas; its lens-shaped overlaps at
  // δ ≪ r are negligible and left out of V_0.
  if (world.normal_has_potential()) overlap = 0;
  if (world.has_walls()) m.phi = (P.total_area() - overlap) / world.walls().box_area();
  m.coordination = P.size() ? 2.0 * static_cast<double>(touching) / static_cast<double>(P.size()) : 0.0;
  m.sliding_fraction = touching ? static_cast<double>(sliding) / static_cast<double>(touching) : 0.0;
  m.kinetic_energy = P.kinetic_energy();
  m.energy = energy_ledger(world);
  return m;
}

}  // namespace sprat
