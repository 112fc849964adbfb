#pragma once
// Particle state as a structure of arrays. Shapes are stored once, in the body
// frame, in one flat vertex array; world-frame vertices are cached once per
// step (after the predictor) so every pair that touches a particle reads them.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "geometry/clipping.hpp"
#include "geometry/edge_frame.hpp"
#include "geometry/polygon.hpp"
#include "geometry/spheropolygon.hpp"
#include "geometry/vec.hpp"

namespace sprat {

class CheckpointWriter;
class CheckpointReader;

class Particles {
 public:
  // Adds a rigid polygon of areal density `density` (kg/m²) at rest at its
  // centroid, angle 0. Returns its index.
  std::size_t add(const ConvexPolygon& shape, double density);
  // Adds a spheropolygon (law B): core vertices relative to the swept
  // centroid, sweep radius, mass and inertia of the swept shape, bounding
  // radius including r. A polygon added by the overload above has r = 0.
  std::size_t add(const Spheropolygon& shape, double density);
  std::size_t size() const { return mass_.size(); }

  // --- kinematic state (integrated) ---
  std::vector<Vec2> position, velocity, force;
  std::vector<double> angle, angular_velocity, torque;

  // --- constants per particle ---
  double mass(std::size_t i) const { return mass_[i]; }
  double inertia(std::size_t i) const { return inertia_[i]; }
  double area(std::size_t i) const { return area_[i]; }
  double equal_area_radius(std::size_t i) const { return equal_area_radius_[i]; }
  double bounding_radius(std::size_t i) const { return bounding_radius_[i]; }
  double sweep_radius(std::size_t i) const { return sweep_radius_[i]; }
  double max_bounding_radius() const { return max_bounding_radius_; }
  std::span<const double> inverse_mass() const { return inverse_mass_; }
  std::span<const double> inverse_inertia() const { return inverse_inertia_; }

  std::span<const Vec2> body_vertices(std::size_t i) const {
    return {body_vertices_.data() + offset_[i], offset_[i + 1] - offset_[i]};
  }
  // World-frame vertices as of the last update_world_vertices().
  std::span<const Vec2> world_vertices(std::size_t i) const {
    return {world_vertices_.data() + offset_[i], offset_[i + 1] - offset_[i]};
  }
  // World-frame edge frames (geometry/edge_frame.hpp) as of the last
  // update_world_vertices(); kept only for spheropolygons (sweep radius > 0,
  // law B), empty for bare polygons (law A does not use them).
  EdgeFrames world_edges(std::size_t i) const {
    if (!(sweep_radius_[i] > 0)) return {};
    return {world_tangents_.data() + offset_[i], edge_lengths_.data() + offset_[i]};
  }
  // World-frame vertices as coordinate arrays with their box (law A's
  // intersect_convex, geometry/clipping.hpp) as of the last
  // update_world_vertices(); kept only for bare polygons (law B does not
  // read them): a view with null arrays otherwise.
  VertexLanes world_lanes(std::size_t i) const {
    if (sweep_radius_[i] > 0) return {};
    return {lane_x_.data() + lane_offset_[i], lane_y_.data() + lane_offset_[i], box_[i][0], box_[i][1]};
  }
  // (cos θ, sin θ) of the angle θ as of the last update_world_vertices()
  // (the anchored springs' frames turn by the same rotation as the vertices).
  const Vec2& orientation(std::size_t i) const { return orientation_[i]; }
  // Largest distance of a core vertex from the position (rotation invariant).
  double core_reach(std::size_t i) const { return core_reach_[i]; }
  // An upper bound on the distance any of particle i's cached world vertices
  // has moved since it was added, summed over every update (bare polygons;
  // +∞ for spheropolygons, whose update does not track it): while
  // travel(i) + travel(j) stays below a pair's certified separation plus
  // their travel then, the pair cannot touch (geometry/separation.hpp).
  std::span<const double> travel() const { return travel_; }
  void update_world_vertices() { update_world_vertices(0, size()); }
  void update_world_vertices(std::size_t first, std::size_t end);  // of particles [first, end)

  // Flat views for the integrators: translation as 2N doubles, rotation as N.
  std::span<double> translation() { return {position.data()->data(), 2 * size()}; }
  std::span<double> translation_velocity() { return {velocity.data()->data(), 2 * size()}; }
  std::span<double> rotation() { return angle; }
  std::span<double> rotation_velocity() { return angular_velocity; }

  // Checkpoints: the kinematic state (shapes and masses come from the scene;
  // shape_fingerprint() tells whether they are the same).
  void save(CheckpointWriter& out) const;
  void restore(CheckpointReader& in);
  std::uint64_t shape_fingerprint() const;

  double kinetic_energy() const;
  double total_area() const;
  double min_mass() const;
  double mean_mass() const;

 private:
  template <class Shape>
  std::size_t add_shape(const Shape& shape, double density, double sweep_radius);

  std::vector<double> mass_, inverse_mass_, inertia_, inverse_inertia_, area_;
  std::vector<double> equal_area_radius_, bounding_radius_, sweep_radius_, core_reach_, travel_;
  std::vector<std::size_t> offset_{0};
  std::vector<Vec2> body_vertices_, world_vertices_, orientation_;
  // Edge frames (EdgeFrames), same offsets as the vertices.
  std::vector<Vec2> body_tangents_, world_tangents_;
  std::vector<double> edge_lengths_;
  std::vector<std::size_t> lane_offset_{0};             // into lane_x_, lane_y_ (lane_count per particle)
  std::vector<double> lane_x_, lane_y_;
  std::vector<std::array<Vec2, 2>> box_;                // lo, hi of the world vertices (bare polygons)
  double max_bounding_radius_ = 0;
};

}  // namespace sprat
