#include "contact_models/overlap_area/overlap_area.hpp"

#include <cmath>

#include "geometry/clipping.hpp"
#include "geometry/separation.hpp"

namespace sprat {

namespace {

// The paper's contact line gives the normal; when it is undefined (one polygon
// swallowed the other, no boundary crossing) fall back to the line of centres.
Vec2 normal_from(const Overlap& o, const Vec2& from, const Vec2& to) {
  const Vec2 c = contact_line(o);
  const double len = c.norm();
  if (len > 0) return Vec2(c.y(), -c.x()) / len;
  const Vec2 d = to - from;
  const double dl = d.norm();
  return dl > 0 ? Vec2(d / dl) : Vec2(1.0, 0.0);
}

}  // namespace

bool OverlapAreaNormal::geometry(const Body& i, const Body& j, ContactPoint& g) const {
  const Overlap o = i.lanes.x && j.lanes.x ? intersect_convex(i.vertices, j.vertices, i.lanes, j.lanes)
                                           : intersect_convex(i.vertices, j.vertices);
  if (!(o.area > 0)) return false;
  g.overlap = o.area;
  g.point = o.centroid;
  g.normal = normal_from(o, i.position, j.position);
  g.fn = s_.k_n * o.area / characteristic_length(i.equal_area_radius, j.equal_area_radius);
  return true;
}

double OverlapAreaNormal::separation_bound(const Body& i, const Body& j) const {
  return sprat::separation_bound(i.vertices, j.vertices);
}

bool OverlapAreaNormal::geometry(const Body& i, const WallBody& w, ContactPoint& g) const {
  const Overlap o = intersect_half_plane(i.vertices, w.inward, w.offset);
  if (!(o.area > 0)) return false;
  g.overlap = o.area;
  g.point = o.centroid;
  g.normal = -w.inward;  // from the particle into the wall: the face is the contact line
  g.fn = s_.k_n * o.area / (s_.lc_factor * 2 * i.equal_area_radius);
  return true;
}

}  // namespace sprat
