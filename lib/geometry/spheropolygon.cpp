#include "geometry/spheropolygon.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace sprat {

namespace {

// Area, first moment and second moment (∫|x|² dA) of a piece about the
// reference origin, accumulated piece by piece.
struct Moments {
  double area = 0;
  Vec2 first = Vec2::Zero();
  double second = 0;
  // A piece of area a, centroid c, polar moment jc about its own centroid.
  void add(double a, const Vec2& c, double jc) {
    area += a;
    first += a * c;
    second += jc + a * c.squaredNorm();
  }
};

// Circular sector of radius r and opening θ with its apex at `apex` and its
// bisector along the unit vector `b`: area ½ r² θ, centroid at distance
// 4 r sin(θ/2) / (3 θ) from the apex, polar moment θ r⁴ / 4 about the apex.
void add_sector(Moments& m, const Vec2& apex, const Vec2& b, double r, double theta) {
  if (!(theta > 0)) return;
  const double a = 0.5 * r * r * theta;
  const double dist = 4 * r * std::sin(0.5 * theta) / (3 * theta);
  const double j_apex = theta * r * r * r * r / 4;
  m.add(a, apex + dist * b, j_apex - a * dist * dist);
}

// Rectangle of width r on the outside of the edge p → q (outward normal n).
void add_band(Moments& m, const Vec2& p, const Vec2& q, const Vec2& n, double r) {
  const double l = (q - p).norm();
  const double a = r * l;
  m.add(a, 0.5 * (p + q) + 0.5 * r * n, a * (l * l + r * r) / 12);
}

}  // namespace

Spheropolygon Spheropolygon::from_world(std::span<const Vec2> w, double r) {
  const std::size_t n = w.size();
  if (n == 0) throw GeometryError("a spheropolygon needs at least 1 vertex, got 0");
  if (!std::isfinite(r) || r < 0) throw GeometryError(fmt::format("sweep radius must be finite and ≥ 0, got {}", r));
  if (r > kMaxCoordinate) throw GeometryError(fmt::format("sweep radius {} is out of range (≤ {} m)", r, kMaxCoordinate));
  if (n < 3 && !(r > 0))
    throw GeometryError(std::string(n == 1 ? "a disk (1 vertex)" : "a stadium (2 vertices)") +
                        " needs a sweep radius > 0");

  // Core, relative to a reference point `ref` (its centroid, or the mean of
  // its vertices for 1 or 2 vertices), with its own moments.
  std::vector<Vec2> core;
  Vec2 ref;
  Moments m;
  if (n >= 3) {
    const ConvexPolygon p = ConvexPolygon::from_world(w);  // validates
    ref = p.origin();
    core.assign(p.vertices().begin(), p.vertices().end());
    m.add(p.area(), Vec2::Zero(), p.polar_moment());
  } else {
    check_vertices(w);
    ref = n == 1 ? w[0] : Vec2(0.5 * (w[0] + w[1]));
    for (const Vec2& v : w) core.emplace_back(v - ref);
    if (n == 2) {
      const double scale = std::max({std::abs(w[0].x()), std::abs(w[0].y()), std::abs(w[1].x()), std::abs(w[1].y()), r});
      if ((w[1] - w[0]).norm() <= 1e-14 * scale) throw GeometryError("vertices 0 and 1 coincide");
    }
  }
  const double core_area = m.area;
  double perimeter = 0;

  if (r > 0) {
    if (n == 1) {
      m.add(std::numbers::pi * r * r, core[0], 0.5 * std::numbers::pi * r * r * r * r);
    } else if (n == 2) {
      const Vec2 e = core[1] - core[0];
      const Vec2 u = e / e.norm();
      const Vec2 nrm(u.y(), -u.x());
      add_band(m, core[0], core[1], nrm, r);
      add_band(m, core[1], core[0], -nrm, r);
      add_sector(m, core[1], u, r, std::numbers::pi);
      add_sector(m, core[0], -u, r, std::numbers::pi);
      perimeter = 2 * e.norm();
    } else {
      // Outward normal of edge k (from vertex k to k+1) of a CCW polygon: the
      // edge direction turned by −90°.
      auto outward = [&](std::size_t k) {
        const Vec2 e = core[(k + 1) % n] - core[k];
        return Vec2(Vec2(e.y(), -e.x()) / e.norm());
      };
      for (std::size_t k = 0; k < n; ++k) {
        const Vec2 nk = outward(k);
        add_band(m, core[k], core[(k + 1) % n], nk, r);
        perimeter += (core[(k + 1) % n] - core[k]).norm();
        // Sector at vertex k+1, between the normals of edges k and k+1.
        const Vec2 nn = outward((k + 1) % n);
        const double theta = std::atan2(std::max(0.0, cross(nk, nn)), nk.dot(nn));
        const Vec2 mid = nk + nn;
        const double ml = mid.norm();
        add_sector(m, core[(k + 1) % n], ml > 0 ? Vec2(mid / ml) : nk, r, theta);
      }
    }
  } else {
    for (std::size_t k = 0; k < n; ++k) perimeter += (core[(k + 1) % n] - core[k]).norm();
  }

  Spheropolygon s;
  const Vec2 c = m.first / m.area;  // swept centroid, relative to ref
  s.origin_ = ref + c;
  s.radius_ = r;
  s.area_ = m.area;
  s.polar_moment_ = m.second - m.area * c.squaredNorm();
  s.core_area_ = core_area;
  s.core_perimeter_ = perimeter;
  s.vertices_.reserve(n);
  double reach = 0;
  for (const Vec2& v : core) {
    s.vertices_.emplace_back(v - c);
    reach = std::max(reach, s.vertices_.back().norm());
  }
  s.bounding_radius_ = reach + r;
  // A huge radius or core overflows the swept area or moment, a tiny one underflows them.
  check_mass_properties(s.area_, s.polar_moment_, s.origin_, s.bounding_radius_, "spheropolygon");
  return s;
}

double Spheropolygon::equal_area_radius() const { return std::sqrt(area_ / std::numbers::pi); }

}  // namespace sprat
