#include "measure/energy.hpp"

namespace sprat {

EnergyLedger EnergyLedger::since(const EnergyLedger& s) const {
  EnergyLedger d = *this;
  d.wall_work -= s.wall_work;
  d.damping -= s.damping;
  d.sliding -= s.sliding;
  d.wall_damping -= s.wall_damping;
  d.residual_offset = 0;
  d.residual_offset = d.residual() - (residual() - s.residual());
  return d;
}

EnergyLedger energy_ledger(const World& world) {
  const Particles& P = world.particles();
  const EnergyAccumulators& acc = world.energy();
  EnergyLedger e;
  for (std::size_t i = 0; i < P.size(); ++i) {
    e.translational += 0.5 * P.mass(i) * P.velocity[i].squaredNorm();
    e.rotational += 0.5 * P.inertia(i) * P.angular_velocity[i] * P.angular_velocity[i];
    e.gravity -= P.mass(i) * world.gravity().dot(P.position[i]);
  }
  if (world.has_walls()) e.wall_kinetic = world.walls().kinetic_energy();
  e.normal = world.normal_has_potential() ? acc.last.normal_energy : -acc.normal_work;
  e.tangential = acc.last.tangential_energy;
  e.wall_work = acc.wall_work;
  e.damping = acc.damping;
  e.sliding = acc.sliding;
  e.wall_damping = acc.wall_damping;
  return e;
}

}  // namespace sprat
