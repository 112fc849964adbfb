#pragma once
// Four rigid walls forming a box. Each wall moves only along its normal and
// has a mass, a viscous damping γ_b and an applied stress. The left and bottom
// walls are held fixed (they are the frame of reference of the strain); the
// right and top walls are stress controlled: σ2 × current height on the right
// wall, σ1 × current width on the top wall.
#include <array>
#include <span>

#include "geometry/vec.hpp"

namespace sprat {

class CheckpointWriter;
class CheckpointReader;

enum WallId : int { kLeft = 0, kRight = 1, kBottom = 2, kTop = 3 };
inline constexpr int kWallCount = 4;

class Walls {
 public:
  Walls() = default;
  Walls(std::array<double, 4> position, double wall_mass, double gamma_b);

  // Coordinates: x of the left/right walls, y of the bottom/top walls.
  std::array<double, 4> position{}, velocity{}, force{}, acceleration{};
  std::array<bool, 4> fixed{true, false, true, false};

  double mass() const { return mass_; }
  double gamma_b() const { return gamma_b_; }
  double width() const { return position[kRight] - position[kLeft]; }
  double height() const { return position[kTop] - position[kBottom]; }
  double box_area() const { return width() * height(); }
  double kinetic_energy() const;  // of the four walls, J
  Vec2 centre() const;

  // Inward unit normal of wall w (pointing into the box); the wall's material
  // is the half-plane {x : inward(w)·x ≤ offset(w)}.
  static Vec2 inward_normal(int w);
  double offset(int w) const;  // inward·x on the wall's face
  double normal_velocity(int w) const { return velocity[w]; }  // along its axis
  // The component of v along wall w's axis: x for left/right, y for bottom/top.
  static double along_axis(int w, const Vec2& v) { return w == kLeft || w == kRight ? v.x() : v.y(); }

  // Stress control: σ1 on the top wall, σ2 on the right wall (N/m).
  void set_stress(double sigma1, double sigma2) { sigma1_ = sigma1, sigma2_ = sigma2; }
  double sigma1() const { return sigma1_; }
  double sigma2() const { return sigma2_; }
  // Fixes (true) or frees the stress-controlled walls, e.g. during deposition.
  void hold_all(bool hold);

  // The applied load on wall w along its axis (N).
  double applied_force(int w) const;
  // Displacement of wall w along its axis since construction.
  double displacement(int w) const { return position[w] - initial_[w]; }

  // After `force` holds the contact forces along each axis: adds the applied
  // load and damping and sets `acceleration` (zero for fixed walls).
  void finish_forces();

  void save(CheckpointWriter& out) const;  // the whole state, for checkpoints
  void restore(CheckpointReader& in);

  std::span<double> positions() { return position; }
  std::span<double> velocities() { return velocity; }
  std::span<const double> accelerations() const { return acceleration; }

 private:
  std::array<double, 4> initial_{};
  double mass_ = 1.0, gamma_b_ = 0.0;
  double sigma1_ = 0.0, sigma2_ = 0.0;
};

}  // namespace sprat
