// libFuzzer target: the geometry kernels on arbitrary doubles (NaN, ±inf,
// denormals, huge and tiny coordinates). Built only with SPRAT_FUZZ=ON
// (scripts/fuzz). The contract checked:
//  * ConvexPolygon / Spheropolygon::from_world either throw GeometryError or
//    return a shape whose every property is finite and positive;
//  * on shapes they accepted, the clipping kernels, the contact line and the
//    two normal contact laws return finite results (no NaN), overlap areas
//    within the polygons' and independent of the argument order and of the
//    algorithm (chase or clip) up to rounding, unit contact normals;
//  * on anything else (unvalidated vertex lists) they do not crash, hang or
//    hit undefined behaviour (ASan + UBSan).
// A crashing input goes into tests/test_bad_input.cpp as a regression test.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "contact_models/contact.hpp"
#include "contact_models/overlap_area/overlap_area.hpp"
#include "contact_models/spheropolygon/spheropolygon.hpp"
#include "fuzz_input.hpp"
#include "geometry/clipping.hpp"
#include "geometry/polygon.hpp"
#include "geometry/spheropolygon.hpp"

using namespace sprat;
using sprat::fuzz::check;
using sprat::fuzz::dump;
using sprat::fuzz::finite;
using sprat::fuzz::Input;

namespace {

std::vector<Vec2> any_polygon(Input& in, std::size_t min_vertices) {
  return in.byte() < 96 ? in.raw_polygon(kMaxPolygonVertices + 2) : in.convex_polygon(min_vertices, kMaxPolygonVertices);
}

void check_polygon(const ConvexPolygon& p, std::size_t n) {
  check(p.size() == n, "polygon: vertex count changed");
  check(std::isfinite(p.area()) && p.area() > 0, "polygon: area not finite and > 0");
  check(std::isfinite(p.polar_moment()) && p.polar_moment() > 0, "polygon: polar moment not finite and > 0");
  check(std::isfinite(p.perimeter()) && p.perimeter() > 0, "polygon: perimeter not finite and > 0");
  check(std::isfinite(p.bounding_radius()) && p.bounding_radius() > 0, "polygon: bounding radius not finite and > 0");
  check(std::isfinite(p.equal_area_radius()) && p.equal_area_radius() > 0, "polygon: equal-area radius");
  check(finite(p.origin()), "polygon: origin not finite");
  for (const Vec2& v : p.vertices()) check(finite(v), "polygon: vertex not finite");
}

void check_spheropolygon(const Spheropolygon& s, std::size_t n) {
  check(s.size() == n, "spheropolygon: vertex count changed");
  check(std::isfinite(s.area()) && s.area() > 0, "spheropolygon: area not finite and > 0");
  check(std::isfinite(s.polar_moment()) && s.polar_moment() > 0, "spheropolygon: polar moment not finite and > 0");
  check(std::isfinite(s.bounding_radius()) && s.bounding_radius() > 0, "spheropolygon: bounding radius");
  check(std::isfinite(s.equal_area_radius()) && s.equal_area_radius() > 0, "spheropolygon: equal-area radius");
  check(std::isfinite(s.core_area()) && s.core_area() >= 0, "spheropolygon: core area");
  check(std::isfinite(s.core_perimeter()) && s.core_perimeter() >= 0, "spheropolygon: core perimeter");
  check(finite(s.origin()), "spheropolygon: origin not finite");
  for (const Vec2& v : s.vertices()) check(finite(v), "spheropolygon: vertex not finite");
}

std::optional<ConvexPolygon> make_polygon(const std::vector<Vec2>& v) {
  sprat::fuzz::dump("polygon", v);
  try {
    ConvexPolygon p = ConvexPolygon::from_world(v);
    check_polygon(p, v.size());
    return p;
  } catch (const GeometryError&) {
    return std::nullopt;
  }
}

std::optional<Spheropolygon> make_spheropolygon(const std::vector<Vec2>& v, double r) {
  sprat::fuzz::dump("spheropolygon", v);
  sprat::fuzz::dump("radius", r);
  try {
    Spheropolygon s = Spheropolygon::from_world(v, r);
    check_spheropolygon(s, v.size());
    return s;
  } catch (const GeometryError&) {
    return std::nullopt;
  }
}

// The structural promises of an Overlap; `area_limit` bounds its area
// (already including the rounding allowance).
void check_overlap(const Overlap& o, double area_limit) {
  check(std::isfinite(o.area) && o.area >= 0, "overlap: area not finite and ≥ 0");
  check(o.area <= area_limit, "overlap: area larger than a polygon");
  check(o.vertex_count >= 0 && o.vertex_count <= kMaxOverlapVertices, "overlap: vertex count out of range");
  check(o.crossing_count >= 0 && o.crossing_count <= kMaxCrossings && o.crossing_count % 2 == 0,
        "overlap: crossing count out of range or odd");
  check((o.area > 0) == (o.vertex_count >= 3), "overlap: area > 0 exactly when there are vertices");
  check(o.area > 0 || o.crossing_count == 0, "overlap: crossings of an empty overlap");
  check(finite(o.centroid), "overlap: centroid not finite");
  for (int k = 0; k < o.vertex_count; ++k) check(finite(o.vertices[k]), "overlap: vertex not finite");
  for (int k = 0; k < o.crossing_count; ++k) check(finite(o.crossings[k]), "overlap: crossing not finite");
  check(finite(contact_line(o)), "contact line not finite");
}

double max_abs(std::span<const Vec2> v) {
  double m = 0;
  for (const Vec2& p : v) m = std::max(m, p.cwiseAbs().maxCoeff());
  return m;
}

double extent(std::span<const Vec2> v) {
  Vec2 lo = v[0], hi = v[0];
  for (const Vec2& p : v) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return (hi - lo).maxCoeff();
}

// P ∩ Q on accepted polygons, both ways and both algorithms.
void clip_pair(const std::vector<Vec2>& P, const ConvexPolygon& p, const std::vector<Vec2>& Q, const ConvexPolygon& q) {
  constexpr double u = 0x1p-53;
  const double smaller = std::min(p.area(), q.area());
  // Allowance for rounding. The decisions are exact, the constructed points
  // are not: each carries ~u |x| (|x| up to the largest coordinate M), which
  // moves the area by ~u M × the overlap's perimeter (≤ the smaller
  // perimeter). Beyond that the kernels are accurate to ~1e-12 of the
  // smaller area (tests/test_clipping.cpp); the inputs may also be
  // non-convex by from_world's tolerance.
  const double magnitude = std::max(max_abs(P), max_abs(Q));
  const double rounding = 64 * u * magnitude * std::min(p.perimeter(), q.perimeter());
  const double tolerance = 1e-9 * smaller + rounding;
  const Overlap pq = intersect_convex(P, Q);
  check_overlap(pq, smaller + tolerance);
  const Overlap qp = intersect_convex(Q, P);
  check_overlap(qp, smaller + tolerance);
  check(std::abs(pq.area - qp.area) <= tolerance, "overlap: area depends on the argument order");
  // The Sutherland–Hodgman fallback builds its crossings on the edges of
  // the larger polygon, so its rounding grows with the size ratio (a polygon
  // 1e20 times smaller than the other is lost): compared where that stays small.
  const double ratio = std::max(extent(P), extent(Q)) / std::min(extent(P), extent(Q));
  const double clip_tolerance = tolerance * std::max(1.0, ratio);
  const Overlap clip = detail::intersect_convex_clip(P, Q);
  check_overlap(clip, smaller + clip_tolerance);
  Overlap chased;
  const bool chase_ok = detail::intersect_convex_chase(P, Q, chased);
  if (chase_ok) check_overlap(chased, smaller + tolerance);
  if (clip_tolerance < 1e-3 * smaller) {
    check(std::abs(pq.area - clip.area) <= clip_tolerance, "overlap: chase and clip disagree");
    if (chase_ok) check(std::abs(chased.area - clip.area) <= clip_tolerance, "overlap: chase and clip disagree");
  }
  if (pq.area > 0) {
    // The centroid lies in both bounding boxes (up to rounding).
    Vec2 lo = P[0], hi = P[0], qlo = Q[0], qhi = Q[0];
    for (const Vec2& v : P) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    for (const Vec2& v : Q) qlo = qlo.cwiseMin(v), qhi = qhi.cwiseMax(v);
    lo = lo.cwiseMax(qlo), hi = hi.cwiseMin(qhi);
    const double slack = 1e-6 * (hi - lo).cwiseAbs().maxCoeff() + 1024 * u * magnitude;
    check((pq.centroid.array() >= lo.array() - slack).all() && (pq.centroid.array() <= hi.array() + slack).all(),
          "overlap: centroid outside the polygons");
  }
}

Vec2 unit_from(Input& in) {
  if (in.byte() < 200) {
    const double a = in.byte() * (2 * std::numbers::pi / 256);
    return {std::cos(a), std::sin(a)};
  }
  return in.vec2();
}

Body body_of(const std::vector<Vec2>& world, const Vec2& position, double area, double radius) {
  return Body{world, position, Vec2(1.0, 0.0), Vec2::Zero(), 0.0, area, std::sqrt(area / std::numbers::pi), radius};
}

// World vertices of a shape rotated by (c, s) about its position.
std::vector<Vec2> placed(std::span<const Vec2> body, const Vec2& position, double c, double s) {
  std::vector<Vec2> out;
  for (const Vec2& v : body) out.push_back(position + rotate(v, c, s));
  return out;
}

void check_point(const ContactPoint& g, double reach) {
  check(finite(g.normal) && std::abs(g.normal.norm() - 1) <= 1e-9, "contact point: normal not a unit vector");
  check(finite(g.point), "contact point: point not finite");
  check(std::isfinite(g.overlap) && g.overlap > 0, "contact point: overlap not finite and > 0");
  check(!(reach > 0) || g.overlap <= reach, "contact point: overlap deeper than r_i + r_j");
  check(!std::isnan(g.fn) && g.fn >= 0, "contact point: fn NaN or negative");
  check(!std::isnan(g.energy) && g.energy >= 0, "contact point: energy NaN or negative");
}

void law_b(Input& in) {
  const std::vector<Vec2> a = any_polygon(in, 1), b = any_polygon(in, 1);
  const double ra = in.length(), rb = in.length();
  const auto sa = make_spheropolygon(a, ra);
  const auto sb = make_spheropolygon(b, rb);
  if (!sa || !sb) return;
  const double angle = in.byte() * (2 * std::numbers::pi / 256);
  const std::vector<Vec2> wa(a.begin(), a.end());
  const std::vector<Vec2> wb = placed(sb->vertices(), sb->origin(), std::cos(angle), std::sin(angle));
  const Body i = body_of(wa, sa->origin(), sa->area(), ra), j = body_of(wb, sb->origin(), sb->area(), rb);
  const SpheropolygonNormal law(SpheropolygonSettings{});
  const double reach = ra + rb;
  law.points(i, j, [&](const ContactPoint& g) { check_point(g, reach); });
  law.points(j, i, [&](const ContactPoint& g) { check_point(g, reach); });
  const Vec2 inward = unit_from(in);
  const double offset = in.number();
  // Walls, like vertices, within ±kMaxCoordinate.
  if (!finite(inward) || !(std::abs(offset) <= kMaxCoordinate) || std::abs(inward.norm() - 1) > 1e-12) return;
  const WallBody wall{inward, offset, Vec2::Zero(), Vec2::Zero(), 1.0};
  // A vertex past the wall's face goes deeper than r (δ = r − s, s < 0): no depth bound.
  law.points(i, wall, [&](const ContactPoint& g) { check_point(g, 0.0); });
}

void law_a(Input& in) {
  const std::vector<Vec2> P = any_polygon(in, 3), Q = any_polygon(in, 3);
  const auto p = make_polygon(P), q = make_polygon(Q);
  if (!p || !q) return;
  const Body i = body_of(P, p->origin(), p->area(), 0), j = body_of(Q, q->origin(), q->area(), 0);
  const OverlapAreaNormal law(OverlapAreaSettings{});
  ContactPoint g;
  if (law.geometry(i, j, g)) {
    check(std::isfinite(g.overlap) && g.overlap > 0, "law A: overlap");
    check(finite(g.point), "law A: point not finite");
    check(finite(g.normal) && std::abs(g.normal.norm() - 1) <= 1e-9, "law A: normal not a unit vector");
    check(!std::isnan(g.fn) && g.fn >= 0, "law A: fn NaN or negative");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Input in(data, size);
  switch (in.byte() % 7) {
    case 0: {  // polygon validation on anything
      const std::vector<Vec2> v = any_polygon(in, 3);
      (void)make_polygon(v);
      break;
    }
    case 1: {  // spheropolygon validation on anything
      const std::vector<Vec2> v = any_polygon(in, 1);
      (void)make_spheropolygon(v, in.length());
      break;
    }
    case 2: {  // clipping of accepted polygons, the second rotated about its centroid
      const std::vector<Vec2> P = any_polygon(in, 3), Q0 = any_polygon(in, 3);
      const auto p = make_polygon(P);
      const auto q0 = make_polygon(Q0);
      if (!p || !q0) break;
      const double angle = in.byte() < 128 ? 0.0 : in.byte() * (2 * std::numbers::pi / 256);
      const Vec2 shift = in.byte() < 128 ? Vec2(Vec2::Zero()) : in.vec2();
      const std::vector<Vec2> Q = placed(q0->vertices(), Vec2(q0->origin() + shift), std::cos(angle), std::sin(angle));
      const auto q = make_polygon(Q);
      if (q) clip_pair(P, *p, Q, *q);
      break;
    }
    case 3: {  // clipping of arbitrary vertex lists: only memory safety and termination
      const std::vector<Vec2> P = in.raw_polygon(40), Q = in.raw_polygon(40);
      const Overlap o = intersect_convex(P, Q);
      (void)contact_line(o);
      (void)detail::intersect_convex_clip(P, Q);
      Overlap chased;
      (void)detail::intersect_convex_chase(P, Q, chased);
      (void)intersect_half_plane(P, in.vec2(), in.number());
      break;
    }
    case 4: {  // half-plane (walls) on an accepted polygon
      const std::vector<Vec2> P = any_polygon(in, 3);
      const auto p = make_polygon(P);
      const Vec2 n = unit_from(in);
      const double offset = in.number();
      if (!p || !finite(n) || !std::isfinite(offset)) break;
      dump("plane normal", std::vector<Vec2>{n});
      dump("plane offset", offset);
      const Overlap o = intersect_half_plane(P, n, offset);
      check_overlap(o, p->area() * (1 + 1e-9));
      break;
    }
    case 5: law_b(in); break;
    case 6: law_a(in); break;
  }
  return 0;
}
