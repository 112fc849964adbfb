#include "system/walls.hpp"

#include "io/checkpoint.hpp"

namespace sprat {

Walls::Walls(std::array<double, 4> p, double wall_mass, double gamma_b)
    : position(p), initial_(p), mass_(wall_mass), gamma_b_(gamma_b) {}

Vec2 Walls::centre() const {
  return {0.5 * (position[kLeft] + position[kRight]), 0.5 * (position[kBottom] + position[kTop])};
}

Vec2 Walls::inward_normal(int w) {
  switch (w) {
    case kLeft: return {1, 0};
    case kRight: return {-1, 0};
    case kBottom: return {0, 1};
    default: return {0, -1};
  }
}

double Walls::kinetic_energy() const {
  double e = 0;
  for (int w = 0; w < kWallCount; ++w) e += 0.5 * mass_ * velocity[w] * velocity[w];
  return e;
}

double Walls::offset(int w) const {
  // inward·x ≤ offset is the wall's material: x ≤ left, x ≥ right, ...
  return w == kLeft || w == kBottom ? position[w] : -position[w];
}

void Walls::hold_all(bool hold) {
  fixed[kRight] = hold;
  fixed[kTop] = hold;
  if (hold) velocity[kRight] = velocity[kTop] = 0;
}

double Walls::applied_force(int w) const {
  // The load pushes the right wall in −x and the top wall in −y.
  switch (w) {
    case kRight: return -sigma2_ * height();
    case kTop: return -sigma1_ * width();
    default: return 0.0;
  }
}

void Walls::finish_forces() {
  for (int w = 0; w < kWallCount; ++w)
    acceleration[w] = fixed[w] ? 0.0 : (force[w] + applied_force(w)) / mass_ - gamma_b_ * velocity[w];
}

void Walls::save(CheckpointWriter& out) const {
  out.section("WALL");
  out.put(position), out.put(velocity), out.put(force), out.put(acceleration), out.put(fixed);
  out.put(initial_), out.put(mass_), out.put(gamma_b_), out.put(sigma1_), out.put(sigma2_);
}

void Walls::restore(CheckpointReader& in) {
  in.section("WALL");
  in.get(position), in.get(velocity), in.get(force), in.get(acceleration), in.get(fixed);
  in.get(initial_), in.get(mass_), in.get(gamma_b_), in.get(sigma1_), in.get(sigma2_);
}

}  // namespace sprat
