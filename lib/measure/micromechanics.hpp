#pragma once
// Micromechanical measurements of the paper's section 4 (Figs. 9–15), taken
// from the world's contact table at sample times only (never inside the step).
//
// Conventions:
// - A contact is a touching pair of the contact table: particle–particle
//   (j ≥ 0) or particle–wall (j = −1 − w, w = 0 left, 1 right, 2 bottom,
//   3 top). fn and ft are the table's elastic forces summed over the pair's
//   contact points (law B: several vertex–edge points), ft along t = perp(n)
//   acting on j; n is the normal of the last point, from i to j.
// - tan η = |ft| / fn (the mobilised angle, Fig. 8). A law-A pair slides when
//   its one point is at the Coulomb cap, so tan η = μ there; a law-B pair
//   counts as sliding when any of its points does, so tan η ≤ μ.
// - Angles φ of normals are measured counter-clockwise from +x. Orientation
//   histograms count each contact twice, at φ and φ + π (seen from either
//   grain), so that ∫₀^{2π} Ω dφ = 2 × contacts / N = coordination, as the
//   paper's Ω^s(φ)Δφ = "sliding contacts per particle between φ and φ + Δφ".
// - Fabric tensor F = (1/N_c) Σ n ⊗ n (trace 1; isotropic: I/2).
// - Vorticity follows lib/measure/measurements.hpp: ω = (F_xy − F_yx)/2 with F
//   the displacement gradient ∂u_a/∂X_b, i.e. positive for a clockwise swirl.
// Statistics (distributions, fabric, Ω^s) use particle–particle contacts
// only, like the coordination number; the contact lists keep the walls.
#include <cstdint>
#include <map>
#include <span>
#include <utility>
#include <vector>

#include "geometry/vec.hpp"
#include "world/world.hpp"

namespace sprat {

class CheckpointWriter;
class CheckpointReader;

struct ContactRecord {
  int i = 0, j = 0;  // j < 0: wall −1 − j
  Vec2 normal = Vec2::Zero();
  double fn = 0, ft = 0, tan_eta = 0;
  bool sliding = false;
  int points = 0;
  Vec2 point = Vec2::Zero();  // estimated contact point (see contact_point)
  bool is_wall() const { return j < 0; }
};

// Every touching contact, particle pairs first (table order), then walls.
// with_points: also estimate each contact point (costs a clipping per pair).
std::vector<ContactRecord> touching_contacts(const World& world, bool with_points = true);

// Where the pair's force acts, estimated from the current shapes: law A
// (polygons, r = 0) the centroid of the overlap polygon, exactly the law's
// point; swept grains (law B) the point on the segment between the cores'
// closest points that divides it as r_i : r_j (the middle of the lens). A
// wall contact: the overlap with the wall's half-plane (law A) or the core
// vertex nearest the wall moved r towards it (law B).
Vec2 contact_point(const World& world, int i, int j);

// World-frame vertices of particle i from its current position and angle
// (the particles' cache holds the predictor's positions).
std::vector<Vec2> current_vertices(const Particles& p, std::size_t i);

struct Histogram {
  double lo = 0, hi = 1;
  std::vector<std::size_t> counts;
  double bin_width() const { return (hi - lo) / static_cast<double>(counts.size()); }
  std::size_t total() const;
};

// Equal bins on [lo, hi]; values outside are clamped into the end bins (a
// tan η a rounding above μ belongs to the last bin).
Histogram histogram(std::span<const double> values, int bins, double lo, double hi);

// Fig. 10: f_n on [0, max f_n] and tan η on [0, max(μ, max tan η)], 100 bins
// each as the paper's, over the particle–particle contacts.
struct ForceDistributions {
  Histogram fn, tan_eta;
};
ForceDistributions force_distributions(std::span<const ContactRecord> contacts, double mu, int bins = 100);

Mat2 fabric_tensor(std::span<const Vec2> normals);

// Ω(φ) on [0, 2π): counts per bin (each normal at φ and φ + π), and
// omega[k] = counts[k] / (particles · Δφ).
struct OrientationHistogram {
  std::vector<std::size_t> counts;
  std::vector<double> omega;
  double bin_width() const;
  double bin_centre(std::size_t k) const;
};
OrientationHistogram orientation_histogram(std::span<const Vec2> normals, int bins, std::size_t particles);

// The paper's eq. 7 with its single fabric coefficient:
//   loading:   Ω^s(φ) ≈ (N0 n_s / 2π)(1 − cos 2φ)
//   unloading: Ω^s(φ) ≈ (N0 n_s / 2π)(1 − sin 2φ)
// fitted by least squares in the one coefficient a = N0 n_s / 2π:
// a = Σ Ω_k g_k / Σ g_k², g the phase's shape. The paper does not say from
// which axis its φ is measured; its text (normals along the load leave the
// sliding condition during loading, so Ω^s vanishes there) fits φ measured
// from the load axis. `axis` is that axis' angle from +x (sprat's deviatoric
// load is vertical, π/2: σ1 stays at p0 while σ2 moves away from it); the
// histogram's φ stays measured from +x. Also the free second-order Fourier
// fit Ω ≈ c0 + c_cos cos 2φ + c_sin sin 2φ (φ from +x), independent of any
// reading of eq. 7.
enum class HalfCycle { loading, unloading };
struct Eq7Fit {
  double coefficient = 0;  // a, contacts per particle per radian
  double n_s = 0;          // 2π a / N0
  double r2 = 0;           // 1 − Σ(Ω − a g)² / Σ(Ω − mean Ω)² (0 when Ω is flat)
  double c0 = 0, c_cos = 0, c_sin = 0;
};
Eq7Fit fit_eq7(const OrientationHistogram& h, HalfCycle phase, double coordination, double axis = 0.0);

// Local vorticity of a displacement field per particle: the least-squares
// gradient of the displacements of i's touching particle neighbours relative
// to i's, against their relative reference positions. A particle with fewer
// than two neighbours, or neighbours on one line, gets ω = 0 and
// fitted = false.
struct ParticleVorticity {
  std::vector<double> omega;
  std::vector<int> neighbours;
  std::vector<bool> fitted;
};
ParticleVorticity particle_vorticity(std::span<const Vec2> reference, std::span<const Vec2> displacement,
                                     std::span<const std::pair<int, int>> pairs);

// Plastic slip of particle pairs, the paper's ξ = (Δx_t^c − Δx_t^e)/ℓ
// (Fig. 13), accumulated from sample to sample: the total tangential
// displacement increment is that of the two material points at the contact
// point, (Δx_j + Δθ_j × (c − x_j)) − (Δx_i + Δθ_i × (c − x_i)), along t; the
// elastic part is that of the spring, −f_t / (k_t · points) (law B: the
// pair's points taken to share one elongation). First order in the sample
// interval; a pair starts at 0 when it starts touching and keeps its value
// (frozen) while apart.
class SlipTracker {
 public:
  SlipTracker(double k_t, double length) : k_t_(k_t), length_(length) {}
  // Advances every touching pair of `contacts` (particle pairs only) from the
  // previous sample's positions to the world's current ones.
  void update(const World& world, std::span<const ContactRecord> contacts);
  // ξ of the pair in units of ℓ (0 if never seen).
  double slip(int i, int j) const;
  // Checkpoints: every pair's slip and the positions of the last sample.
  void save(CheckpointWriter& out) const;
  void restore(CheckpointReader& in);

 private:
  struct PairSlip {
    double xi = 0;        // accumulated plastic slip (m)
    double elastic = 0;   // elastic tangential displacement at the last sample (m)
    bool elastic_valid = false;  // touching at the last sample
    bool touching = false;
  };
  double k_t_, length_;
  std::map<std::pair<int, int>, PairSlip> pairs_;
  std::vector<Vec2> position_;
  std::vector<double> angle_;
};

// The k pairs with the highest count (ties: smaller (i, j) first).
std::vector<std::pair<int, int>> most_frequent(const std::map<std::pair<int, int>, int>& counts, int k);

}  // namespace sprat
