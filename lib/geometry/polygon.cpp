#include "geometry/polygon.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace sprat {

double signed_area(std::span<const Vec2> v) {
  double a = 0;
  for (std::size_t k = 0, n = v.size(); k < n; ++k) a += cross(v[k], v[(k + 1) % n]);
  return 0.5 * a;
}

Vec2 area_centroid(std::span<const Vec2> v) {
  // Triangle fan about v[0] keeps the sums small for polygons far from the origin.
  Vec2 c = Vec2::Zero();
  double a = 0;
  for (std::size_t k = 1; k + 1 < v.size(); ++k) {
    const double t = cross(v[k] - v[0], v[k + 1] - v[0]);
    a += t;
    c += t * (v[k] + v[k + 1] - 2 * v[0]);
  }
  return v[0] + c / (3 * a);
}

double polar_moment(std::span<const Vec2> v) {
  double j = 0;
  for (std::size_t k = 0, n = v.size(); k < n; ++k) {
    const Vec2& p = v[k];
    const Vec2& q = v[(k + 1) % n];
    j += cross(p, q) * (p.squaredNorm() + p.dot(q) + q.squaredNorm());
  }
  return j / 12.0;
}

void check_vertices(std::span<const Vec2> v) {
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (!std::isfinite(v[k].x()) || !std::isfinite(v[k].y()))
      throw GeometryError("vertex " + std::to_string(k) + " is not finite");
    // Coordinates near the double range make any arithmetic on them overflow.
    if (std::abs(v[k].x()) > kMaxCoordinate || std::abs(v[k].y()) > kMaxCoordinate)
      throw GeometryError(fmt::format("vertex {} = ({}, {}) is out of range: coordinates must be within ±{} m", k,
                                      v[k].x(), v[k].y(), kMaxCoordinate));
  }
}

void check_mass_properties(double area, double polar_moment, const Vec2& origin, double bounding_radius,
                           const char* shape) {
  if (std::isfinite(area) && area > 0 && std::isfinite(polar_moment) && polar_moment > 0 && origin.allFinite() &&
      std::isfinite(bounding_radius))
    return;
  throw GeometryError(fmt::format("{} is too large or too small for double precision (area {}, polar moment {})",
                                  shape, area, polar_moment));
}

ConvexPolygon ConvexPolygon::from_world(std::span<const Vec2> w) {
  const std::size_t n = w.size();
  if (n < 3) throw GeometryError("a polygon needs at least 3 vertices, got " + std::to_string(n));
  if (n > kMaxPolygonVertices)
    throw GeometryError("a polygon may have at most " + std::to_string(kMaxPolygonVertices) + " vertices, got " +
                        std::to_string(n));
  check_vertices(w);
  const double a = signed_area(w);
  if (!(a > 0)) {
    if (a < 0) throw GeometryError("vertices are clockwise; sprat expects counter-clockwise order");
    throw GeometryError("polygon has zero area");
  }
  // Convexity: every turn is a left turn (collinear vertices are allowed but
  // coincident ones are not: they leave a zero-length edge).
  double scale = 0;
  for (const Vec2& p : w) scale = std::max(scale, (p - w[0]).norm());
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 e0 = w[(k + 1) % n] - w[k];
    const Vec2 e1 = w[(k + 2) % n] - w[(k + 1) % n];
    if (e0.norm() <= 1e-14 * scale)
      throw GeometryError("vertices " + std::to_string(k) + " and " + std::to_string((k + 1) % n) +
                          " coincide");
    if (cross(e0, e1) < -1e-12 * e0.norm() * e1.norm())
      throw GeometryError("polygon is not convex at vertex " + std::to_string((k + 1) % n));
  }
  // A star-shaped self-intersecting loop turns left everywhere but winds twice.
  double turning = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 e0 = w[(k + 1) % n] - w[k];
    const Vec2 e1 = w[(k + 2) % n] - w[(k + 1) % n];
    turning += std::atan2(cross(e0, e1), e0.dot(e1));
  }
  if (turning > 2 * std::numbers::pi + 1e-6) throw GeometryError("polygon winds more than once");

  ConvexPolygon p;
  p.origin_ = area_centroid(w);
  p.vertices_.reserve(n);
  for (const Vec2& v : w) p.vertices_.emplace_back(v - p.origin_);
  p.area_ = signed_area(p.vertices_);
  p.polar_moment_ = sprat::polar_moment(p.vertices_);
  for (std::size_t k = 0; k < n; ++k) {
    p.perimeter_ += (p.vertices_[(k + 1) % n] - p.vertices_[k]).norm();
    p.bounding_radius_ = std::max(p.bounding_radius_, p.vertices_[k].norm());
  }
  // Finite vertices can still be too large (the moment ∝ size⁴ overflows
  // from ~1e77, the area from ~1e154) or too small (both underflow): the body
  // would get an infinite or zero mass or inertia, and NaN forces.
  check_mass_properties(p.area_, p.polar_moment_, p.origin_, p.bounding_radius_, "polygon");
  return p;
}

double ConvexPolygon::equal_area_radius() const { return std::sqrt(area_ / std::numbers::pi); }

}  // namespace sprat
