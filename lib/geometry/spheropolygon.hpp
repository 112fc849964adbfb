#pragma once
// Spheropolygon: a convex core P swept by a disk of radius r, the shape
// P ⊕ D_r of contact law B (DESIGN §1.1, §1.3). The core has
//   1 vertex  — a disk of radius r,
//   2 vertices — a stadium (segment swept by r),
//   ≥ 3 vertices — a convex counter-clockwise polygon (validated like
//                  ConvexPolygon, at most kMaxPolygonVertices) with rounded
//                  corners.
// r > 0 is required for 1 or 2 vertices (the swept shape must have area);
// r = 0 with ≥ 3 vertices is the bare polygon.
//
// Why a class of its own: the mass properties belong to the swept shape, not
// to the core. Its centroid is in general NOT the core's centroid (the swept
// band is uniform along the boundary, the core's area is not), and the
// moment of inertia gains r-dependent terms. They are computed exactly by
// decomposing the swept shape into disjoint pieces:
//   core polygon (area A)
//   + one r × ℓ_k rectangle on the outside of each edge k (area r ℓ_k)
//   + one circular sector of radius r at each vertex, of opening angle equal
//     to the vertex's exterior angle (the turn between the outward normals
//     of its two edges; the angles sum to 2π, area π r² in all)
// so A_swept = A + r L + π r². Each piece's area, centroid and polar moment
// about its own centroid are closed forms; they are summed about a reference
// point (the core's centroid) and shifted to the swept centroid with the
// parallel-axis theorem. A 2-vertex core is treated as a degenerate polygon
// with the two edges p→q and q→p (a rectangle on each side, a half disk at
// each end: L = 2ℓ); a 1-vertex core is a single full disk.
//
// Vertices are stored in the body frame, i.e. relative to the SWEPT centroid
// (the particle's position is the swept shape's centre of mass).
#include <span>
#include <vector>

#include "geometry/polygon.hpp"
#include "geometry/vec.hpp"

namespace sprat {

class Spheropolygon {
 public:
  // Takes the world-frame core vertices w and the sweep radius r; validates
  // them and stores the core relative to the swept centroid. Throws
  // GeometryError (also for coordinates or r beyond ±kMaxCoordinate, or mass
  // properties that overflow or underflow).
  static Spheropolygon from_world(std::span<const Vec2> w, double r);

  // Core vertices relative to the swept centroid (CCW for ≥ 3 vertices).
  std::span<const Vec2> vertices() const { return vertices_; }
  std::size_t size() const { return vertices_.size(); }
  double radius() const { return radius_; }
  // Swept-shape properties.
  double area() const { return area_; }
  // Centroid of the swept shape in the frame the vertices were given in.
  Vec2 origin() const { return origin_; }
  // ∫ |x|² dA of the swept shape about its centroid.
  double polar_moment() const { return polar_moment_; }
  // max |vertex − swept centroid| + r: a rotation-invariant bounding circle.
  double bounding_radius() const { return bounding_radius_; }
  // Radius of the disk of equal (swept) area, √(A_swept / π).
  double equal_area_radius() const;
  // Core properties: area A (0 for 1 or 2 vertices) and perimeter L as
  // counted by the sweep (2ℓ for a stadium's segment, 0 for a disk).
  double core_area() const { return core_area_; }
  double core_perimeter() const { return core_perimeter_; }

 private:
  std::vector<Vec2> vertices_;
  Vec2 origin_ = Vec2::Zero();
  double radius_ = 0, area_ = 0, polar_moment_ = 0, bounding_radius_ = 0;
  double core_area_ = 0, core_perimeter_ = 0;
};

}  // namespace sprat
