#pragma once
// Convex polygon in its body frame: counter-clockwise vertices, centroid at the
// origin. Construction validates the input and reports what is wrong, so a
// malformed particle in a scene file is named rather than simulated.
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/vec.hpp"

namespace sprat {

class GeometryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Signed area (positive for counter-clockwise order) and area centroid of a
// closed polygon given by its vertices.
double signed_area(std::span<const Vec2> v);
Vec2 area_centroid(std::span<const Vec2> v);
// Second moment of area about the origin, ∫ |x|² dA (multiply by the areal
// density to get the moment of inertia).
double polar_moment(std::span<const Vec2> v);

// Largest |coordinate| (and sweep radius) accepted, m: far beyond any grain,
// and small enough that squares and products of coordinates (squared
// distances, areas, k_n δ²) cannot overflow in the contact kernels.
inline constexpr double kMaxCoordinate = 1e100;
// Throws GeometryError unless every coordinate is finite and within ±kMaxCoordinate.
void check_vertices(std::span<const Vec2> v);
// Throws GeometryError naming `shape` unless area and polar moment are finite
// and > 0 and origin and bounding radius finite (coordinates whose mass
// properties overflow or underflow double precision).
void check_mass_properties(double area, double polar_moment, const Vec2& origin, double bounding_radius,
                           const char* shape);

// The clipping kernel works in fixed-size buffers of n + m ≤ 64 vertices.
inline constexpr std::size_t kMaxPolygonVertices = 32;

class ConvexPolygon {
 public:
  // Takes world-frame vertices, validates them (≥ 3 finite vertices,
  // counter-clockwise, convex, area > 0) and stores them relative to the
  // centroid. Throws GeometryError with the reason (also for coordinates
  // beyond ±kMaxCoordinate, or mass properties that overflow or underflow).
  static ConvexPolygon from_world(std::span<const Vec2> world_vertices);

  std::span<const Vec2> vertices() const { return vertices_; }
  std::size_t size() const { return vertices_.size(); }
  double area() const { return area_; }
  double perimeter() const { return perimeter_; }
  // Centroid of the input vertices in the frame they were given in.
  Vec2 origin() const { return origin_; }
  // ∫ |x|² dA about the centroid.
  double polar_moment() const { return polar_moment_; }
  // Largest centroid-vertex distance: a rotation-invariant bounding circle.
  double bounding_radius() const { return bounding_radius_; }
  // Radius of the disk of equal area, √(A/π).
  double equal_area_radius() const;

 private:
  std::vector<Vec2> vertices_;
  Vec2 origin_ = Vec2::Zero();
  double area_ = 0, perimeter_ = 0, polar_moment_ = 0, bounding_radius_ = 0;
};

}  // namespace sprat
