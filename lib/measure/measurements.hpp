#pragma once
// Macroscopic measurements of the paper's section 3.1, taken at sample times
// only (never inside the step).
//
// Conventions (also written into scene.toml's header by `sprat ratchet`):
// - stresses from the wall forces, compression positive:
//   σ1 = vertical = (F_top − F_bottom)/(2W), σ2 = horizontal = (F_right − F_left)/(2H);
//   p = (σ1 + σ2)/2, q = (σ1 − σ2)/2.
// - strain from the displacement gradient F (∂u_a/∂X_b) that best fits, by
//   area-weighted least squares, the displacements of the RVE particles (centres
//   within rve_radius of the assembly centre in the reference state, touching
//   a grain or a wall there):
//   ε = −sym F (compression positive), ε1 = ε_yy, ε2 = ε_xx, γ = ε1 − ε2,
//   ε_v = ε1 + ε2, ω = (F_xy − F_yx)/2.
// - Φ = (V_p − V_0)/V_b with V_0 the summed overlap areas (particle–particle
//   and particle–wall; law A only — law B's overlaps at δ ≪ r are neglected)
//   and V_b the area inside the walls; V_p sums the swept areas.
// - coordination = 2 × touching particle pairs / N; n_s = sliding / touching pairs.
#include <vector>

#include "measure/energy.hpp"
#include "world/world.hpp"

namespace sprat {

struct StrainReference {
  std::vector<Vec2> position;      // reference centres
  std::vector<std::size_t> rve;    // indices of the RVE particles
};

// Per grain: it touches no grain and no wall (as of the last force evaluation).
std::vector<bool> touches_nothing(const World& world);

// The RVE: the grains whose centres lie within rve_radius of the assembly's
// centre and that touch something now. A grain touching nothing (a rattler
// in its cage) carries no load, and whatever it does later is not the
// skeleton's deformation: a few rattlers knocked about by the cycles move
// 100–250 times the median grain and, in the fit, add ±5e-6 per cycle to γ
// (Table-1 law A at 0.424 p0, cycles 11–20: R² of γ_N 0.75 with the 18
// stopped rattlers, 0.94 without, rate 2.9e-6 → 1.7e-6).
StrainReference make_strain_reference(const World& world, double rve_radius);

struct Measurement {
  double time = 0;
  double sigma1 = 0, sigma2 = 0, p = 0, q = 0;
  double eps_v = 0, gamma = 0, omega = 0;
  double phi = 0;
  double coordination = 0, sliding_fraction = 0;
  double kinetic_energy = 0;
  EnergyLedger energy;
};

Measurement measure(const World& world, const StrainReference& ref);

// Wall stresses only (cheap; used by the preparation loop).
void wall_stresses(const World& world, double& sigma1, double& sigma2);

}  // namespace sprat
