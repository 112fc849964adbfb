// Convex clipping against exact oracles: CGAL's exact Boolean operations for
// the overlap polygon (area, centroid, vertices), exact segment intersections
// for the crossings, and an exact rational construction of the arcs of ∂P
// inside Q (which also defines the crossings in degenerate contacts).
// Inputs are doubles, hence exactly representable in the exact kernels.
#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/convex_hull_2.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <ranges>
#include <string>
#include <vector>

#include "geometry/clipping.hpp"

namespace {

using sprat::Overlap;
using sprat::Vec2;
using Poly = std::vector<Vec2>;

using Exact = CGAL::Exact_predicates_exact_constructions_kernel;
using ExactPoint = Exact::Point_2;
using ExactPolygon = CGAL::Polygon_2<Exact>;
using ExactPolygonWithHoles = CGAL::Polygon_with_holes_2<Exact>;
using Inexact = CGAL::Exact_predicates_inexact_constructions_kernel;  // exact predicates
using Rational = CGAL::Exact_rational;

constexpr double kTolerance = 1e-12;  // relative to polygon area / size

// ---------------------------------------------------------------------------
// Small geometry helpers (double).

double area_of(const Poly& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) a += sprat::cross(p[i] - p[0], p[(i + 1) % p.size()] - p[0]);
  return 0.5 * a;
}

double size_of(const Poly& p) {  // diameter of the vertex set
  double d = 0;
  for (const Vec2& a : p)
    for (const Vec2& b : p) d = std::max(d, (a - b).norm());
  return d;
}

Poly translated(Poly p, const Vec2& t) {
  for (Vec2& v : p) v += t;
  return p;
}

Poly rotated(Poly p, double angle, const Vec2& about = Vec2::Zero()) {
  const double c = std::cos(angle), s = std::sin(angle);
  for (Vec2& v : p) v = about + sprat::rotate(v - about, c, s);
  return p;
}

Poly regular(int n, double radius, double phase = 0, const Vec2& centre = Vec2::Zero()) {
  Poly p;
  for (int k = 0; k < n; ++k) {
    const double t = phase + 2 * std::numbers::pi * k / n;
    p.push_back(centre + radius * Vec2(std::cos(t), std::sin(t)));
  }
  return p;
}

Poly box(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

// Strictly convex and CCW, decided exactly.
bool strictly_convex(const Poly& p) {
  const std::size_t n = p.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const Inexact::Point_2 a(p[i].x(), p[i].y()), b(p[(i + 1) % n].x(), p[(i + 1) % n].y()),
        c(p[(i + 2) % n].x(), p[(i + 2) % n].y());
    if (CGAL::orientation(a, b, c) != CGAL::LEFT_TURN) return false;
  }
  // Turning once: the angles of the edges increase by 2π in total.
  double turning = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 e0 = p[(i + 1) % n] - p[i], e1 = p[(i + 2) % n] - p[(i + 1) % n];
    turning += std::atan2(sprat::cross(e0, e1), e0.dot(e1));
  }
  return turning < 2 * std::numbers::pi + 1e-6;
}

// No right turn (180° vertices allowed), decided exactly.
bool weakly_convex(const Poly& p) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Inexact::Point_2 a(p[i].x(), p[i].y()), b(p[(i + 1) % n].x(), p[(i + 1) % n].y()),
        c(p[(i + 2) % n].x(), p[(i + 2) % n].y());
    if (CGAL::orientation(a, b, c) == CGAL::RIGHT_TURN) return false;
  }
  return true;
}

// ---------------------------------------------------------------------------
// Random convex polygons.

class Generator {
 public:
  explicit Generator(std::uint64_t seed) : rng_(seed) {}

  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }
  double log_uniform(double lo_exp, double hi_exp) { return std::pow(10.0, uniform(lo_exp, hi_exp)); }
  Vec2 unit() {
    const double t = uniform(0, 2 * std::numbers::pi);
    return {std::cos(t), std::sin(t)};
  }

  // 3–10 vertices, circumradius `radius`, around `centre`: half inscribed
  // in a random ellipse, half by Valtr's algorithm (uniform in a square).
  Poly convex(double radius, const Vec2& centre) {
    for (;;) {
      const int n = integer(3, 10);
      Poly p = integer(0, 1) == 0 ? on_ellipse(n) : valtr(n);
      double r = 0;
      for (const Vec2& v : p) r = std::max(r, v.norm());
      const double angle = uniform(0, 2 * std::numbers::pi);
      for (Vec2& v : p) v = centre + sprat::rotate(v * (radius / r), std::cos(angle), std::sin(angle));
      // Keep the size asked for: clustered vertices would give a much smaller
      // polygon, whose ulp far from the origin exceeds 1e-12 of its size.
      if (strictly_convex(p) && size_of(p) >= radius) return p;
    }
  }

  // Convex hull of random points of the integer grid [0, g]², scaled by 2^-6
  // and shifted by a multiple of it, so every degeneracy survives exactly in
  // doubles. Sometimes keeps a 180° vertex (an edge midpoint, also exact).
  Poly grid_convex(int g, const Vec2& shift) {
    for (;;) {
      std::vector<Inexact::Point_2> pts, hull;
      const int count = integer(3, 8);
      for (int k = 0; k < count; ++k) pts.emplace_back(integer(0, g), integer(0, g));
      CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull));
      if (hull.size() < 3) continue;
      Poly p;
      for (const auto& h : hull) p.push_back(shift + 0x1p-6 * Vec2(h.x(), h.y()));
      if (integer(0, 3) == 0) {
        const std::size_t i = static_cast<std::size_t>(integer(0, static_cast<int>(p.size()) - 1));
        p.insert(p.begin() + static_cast<long>(i) + 1, 0.5 * (p[i] + p[(i + 1) % p.size()]));
      }
      return p;
    }
  }

  // Each coordinate moved by up to two ulps: near-degenerate, so the
  // floating-point filters fail and the exact signs decide. Kept only if
  // still convex. Zeros stay: a denormal coordinate would make the products
  // underflow, where no double-based exact sign is exact.
  Poly nudged(const Poly& p) {
    Poly q = p;
    for (Vec2& v : q)
      for (int c = 0; c < 2; ++c)
        for (int k = v[c] == 0 ? 0 : integer(-2, 2); k != 0; k += k > 0 ? -1 : 1)
          v[c] = std::nextafter(v[c], k > 0 ? 1e300 : -1e300);
    return weakly_convex(q) && area_of(q) > 0 ? q : p;
  }

 private:
  Poly on_ellipse(int n) {
    std::vector<double> t(static_cast<std::size_t>(n));
    for (double& x : t) x = uniform(0, 2 * std::numbers::pi);
    std::sort(t.begin(), t.end());
    const double aspect = uniform(0.15, 1.0);
    Poly p;
    for (double x : t) p.emplace_back(std::cos(x), aspect * std::sin(x));
    return p;
  }

  Poly valtr(int n) {
    std::vector<double> xs(static_cast<std::size_t>(n)), ys(static_cast<std::size_t>(n));
    for (double& x : xs) x = uniform(-1, 1);
    for (double& y : ys) y = uniform(-1, 1);
    std::sort(xs.begin(), xs.end());
    std::sort(ys.begin(), ys.end());
    const auto chains = [&](const std::vector<double>& s) {
      std::vector<double> steps;
      double top = s.front(), bottom = s.front();
      for (std::size_t i = 1; i + 1 < s.size(); ++i) {
        if (integer(0, 1)) {
          steps.push_back(s[i] - top);
          top = s[i];
        } else {
          steps.push_back(bottom - s[i]);
          bottom = s[i];
        }
      }
      steps.push_back(s.back() - top);
      steps.push_back(bottom - s.back());
      return steps;
    };
    std::vector<double> dx = chains(xs), dy = chains(ys);
    std::shuffle(dy.begin(), dy.end(), rng_);
    Poly steps;
    for (std::size_t i = 0; i < dx.size(); ++i) steps.emplace_back(dx[i], dy[i]);
    std::sort(steps.begin(), steps.end(),
              [](const Vec2& a, const Vec2& b) { return std::atan2(a.y(), a.x()) < std::atan2(b.y(), b.x()); });
    Poly p;
    Vec2 at = Vec2::Zero(), mean = Vec2::Zero();
    for (const Vec2& s : steps) {
      p.push_back(at);
      at += s;
    }
    for (const Vec2& v : p) mean += v;
    mean /= static_cast<double>(p.size());
    for (Vec2& v : p) v -= mean;
    return p;
  }

  std::mt19937_64 rng_;
};

// ---------------------------------------------------------------------------
// Exact oracles.

double to_double(const Exact::FT& x) { return CGAL::to_double(x.exact()); }
ExactPoint exact_point(const Vec2& v) { return {v.x(), v.y()}; }  // doubles are exact in the kernel

struct ExactOverlap {
  double area = 0;
  Vec2 centroid = Vec2::Zero();
  std::vector<Vec2> vertices;
  std::vector<std::pair<Vec2, Vec2>> boundary;  // edges of the overlap
};

// P ∩ Q with CGAL's exact (regularised) Boolean intersection.
ExactOverlap boolean_overlap(const Poly& P, const Poly& Q) {
  ExactPolygon p, q;
  for (const Vec2& v : P) p.push_back(exact_point(v));
  for (const Vec2& v : Q) q.push_back(exact_point(v));
  std::vector<ExactPolygonWithHoles> pieces;
  CGAL::intersection(p, q, std::back_inserter(pieces));
  ExactOverlap r;
  EXPECT_LE(pieces.size(), 1u) << "convex ∩ convex is one piece";
  if (pieces.empty()) return r;
  EXPECT_EQ(pieces[0].number_of_holes(), 0u);
  const ExactPolygon& o = pieces[0].outer_boundary();
  const std::size_t n = o.size();
  // Area and centroid in plain rationals from the exact vertices (cheaper
  // than growing the lazy kernel's expression graph).
  std::vector<std::pair<Rational, Rational>> corners;
  for (std::size_t i = 0; i < n; ++i) {
    const ExactPoint& a = o.vertex(static_cast<int>(i));
    corners.emplace_back(CGAL::exact(a.x()), CGAL::exact(a.y()));
  }
  Rational twice_area = 0, mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto &a = corners[i], &b = corners[(i + 1) % n];
    const Rational c = a.first * b.second - b.first * a.second;
    twice_area += c;
    mx += (a.first + b.first) * c;
    my += (a.second + b.second) * c;
  }
  r.area = CGAL::to_double(Rational(twice_area / 2));
  r.centroid = {CGAL::to_double(Rational(mx / (3 * twice_area))), CGAL::to_double(Rational(my / (3 * twice_area)))};
  // Only the corners: CGAL keeps an input's 180° vertex lying on an edge.
  for (std::size_t i = 0; i < n; ++i) {
    const ExactPoint &before = o.vertex(static_cast<int>((i + n - 1) % n)), &a = o.vertex(static_cast<int>(i)),
                     &after = o.vertex(static_cast<int>((i + 1) % n));
    if (!CGAL::collinear(before, a, after)) r.vertices.emplace_back(to_double(a.x()), to_double(a.y()));
  }
  for (std::size_t i = 0; i < r.vertices.size(); ++i)
    r.boundary.emplace_back(r.vertices[i], r.vertices[(i + 1) % r.vertices.size()]);
  return r;
}

// Exact intersection points of the boundary segments of P and Q, each with
// whether ∂P enters Q there (for transversal crossings).
struct BoundaryPoint {
  Vec2 point;
  bool entering;
};
std::vector<BoundaryPoint> segment_intersections(const Poly& P, const Poly& Q) {
  std::vector<ExactPoint> found;
  std::vector<BoundaryPoint> out;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const Inexact::Segment_2 fast_a({P[i].x(), P[i].y()}, {P[(i + 1) % P.size()].x(), P[(i + 1) % P.size()].y()});
    const Exact::Segment_2 a(exact_point(P[i]), exact_point(P[(i + 1) % P.size()]));
    for (std::size_t j = 0; j < Q.size(); ++j) {
      const Inexact::Segment_2 fast_b({Q[j].x(), Q[j].y()}, {Q[(j + 1) % Q.size()].x(), Q[(j + 1) % Q.size()].y()});
      if (!CGAL::do_intersect(fast_a, fast_b)) continue;  // exact predicate, cheap
      const Exact::Segment_2 b(exact_point(Q[j]), exact_point(Q[(j + 1) % Q.size()]));
      const auto result = CGAL::intersection(a, b);
      if (!result) continue;
      const ExactPoint* x = boost::get<ExactPoint>(&*result);
      if (x == nullptr) continue;  // a shared segment: not transversal
      if (std::find(found.begin(), found.end(), *x) != found.end()) continue;
      found.push_back(*x);
      // ∂P enters Q when P's edge crosses Q's edge from its right to its left.
      const bool entering = CGAL::determinant(b.to_vector(), a.to_vector()) > 0;
      out.push_back({{to_double(x->x()), to_double(x->y())}, entering});
    }
  }
  return out;
}

// A closed half-plane {x : a x + b y + c ≥ 0}, exact.
struct HalfPlane {
  Rational a, b, c;
  Rational at(const Rational& x, const Rational& y) const { return a * x + b * y + c; }
};

HalfPlane left_of(const Vec2& q1, const Vec2& q2) {
  // cross(q2 − q1, x − q1) ≥ 0
  const Rational dx = Rational(q2.x()) - q1.x(), dy = Rational(q2.y()) - q1.y();
  return {-dy, dx, dy * q1.x() - dx * q1.y()};
}

std::vector<HalfPlane> half_planes_of(const Poly& Q) {
  std::vector<HalfPlane> h;
  for (std::size_t j = 0; j < Q.size(); ++j) h.push_back(left_of(Q[j], Q[(j + 1) % Q.size()]));
  return h;
}

// The maximal arcs of positive length of ∂P ∩ R, R the intersection of the
// closed half-planes, CCW along ∂P: (start, end). Empty when ∂P ⊂ R or
// ∂P ∩ R has no length. This is what the crossings must pair up.
std::vector<std::pair<Vec2, Vec2>> arcs_inside(const Poly& P, const std::vector<HalfPlane>& region) {
  struct Piece {
    bool exists = false;
    Rational t0, t1;
  };
  const std::size_t n = P.size();
  std::vector<Piece> pieces(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 &p = P[i], &q = P[(i + 1) % n];
    const Rational px = p.x(), py = p.y(), ex = Rational(q.x()) - p.x(), ey = Rational(q.y()) - p.y();
    Rational t0 = 0, t1 = 1;
    bool empty = false;
    for (const HalfPlane& h : region) {
      const Rational f0 = h.at(px, py), slope = h.a * ex + h.b * ey;  // f(t) = f0 + slope t ≥ 0
      if (slope == 0) {
        if (f0 < 0) empty = true;
      } else {
        const Rational bound = -f0 / slope;
        if (slope > 0 && bound > t0) t0 = bound;
        if (slope < 0 && bound < t1) t1 = bound;
      }
      if (empty || t0 >= t1) {
        empty = true;
        break;
      }
    }
    if (!empty) pieces[i] = {true, t0, t1};
  }
  const auto continues = [&](std::size_t i) {  // piece i runs on into piece i+1
    const Piece &a = pieces[i], &b = pieces[(i + 1) % n];
    return a.exists && b.exists && a.t1 == 1 && b.t0 == 0;
  };
  const auto point_at = [&](std::size_t i, const Rational& t) {
    const Vec2 &p = P[i], &q = P[(i + 1) % n];
    return Vec2(CGAL::to_double(p.x() + t * (Rational(q.x()) - p.x())),
                CGAL::to_double(p.y() + t * (Rational(q.y()) - p.y())));
  };
  std::vector<std::pair<Vec2, Vec2>> arcs;
  for (std::size_t i = 0; i < n; ++i) {
    if (!pieces[i].exists || continues((i + n - 1) % n)) continue;  // not the start of an arc
    std::size_t j = i;
    while (continues(j)) j = (j + 1) % n;
    arcs.emplace_back(point_at(i, pieces[i].t0), point_at(j, pieces[j].t1));
  }
  return arcs;
}

// P ∩ R by exact rational Sutherland–Hodgman: area and centroid.
std::pair<double, Vec2> exact_clip(const Poly& P, const std::vector<HalfPlane>& region) {
  std::vector<std::pair<Rational, Rational>> poly;
  for (const Vec2& v : P) poly.emplace_back(v.x(), v.y());
  for (const HalfPlane& h : region) {
    std::vector<std::pair<Rational, Rational>> next;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const auto &s = poly[i], &e = poly[(i + 1) % poly.size()];
      const Rational fs = h.at(s.first, s.second), fe = h.at(e.first, e.second);
      if (fs >= 0) next.push_back(s);
      if ((fs > 0 && fe < 0) || (fs < 0 && fe > 0)) {
        const Rational t = fs / (fs - fe);
        next.emplace_back(s.first + t * (e.first - s.first), s.second + t * (e.second - s.second));
      }
    }
    poly = std::move(next);
  }
  if (poly.size() < 3) return {0.0, Vec2::Zero()};
  Rational twice_area = 0, mx = 0, my = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto &a = poly[i], &b = poly[(i + 1) % poly.size()];
    const Rational c = a.first * b.second - b.first * a.second;
    twice_area += c;
    mx += (a.first + b.first) * c;
    my += (a.second + b.second) * c;
  }
  if (twice_area == 0) return {0.0, Vec2::Zero()};
  return {CGAL::to_double(twice_area / 2),
          {CGAL::to_double(mx / (3 * twice_area)), CGAL::to_double(my / (3 * twice_area))}};
}

std::string describe(const char* name, const Poly& p) {
  std::string s = std::string(name) + " = {";
  char buf[80];
  for (const Vec2& v : p) {
    std::snprintf(buf, sizeof buf, "{%.17g, %.17g}, ", v.x(), v.y());
    s += buf;
  }
  return s + "}";
}

double distance_to_segment(const Vec2& x, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((x - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - x).norm();
}

// ---------------------------------------------------------------------------
// Comparison of one result with the oracles.

struct Errors {  // largest relative errors seen, for the log
  double area = 0, centroid = 0, vertex = 0, crossing = 0, area_of_overlap = 0;
  long pairs = 0, overlapping = 0, crossing_points = 0;
  long by_crossings[8] = {};
  void print(const char* name) const {
    std::printf(
        "[%s] %ld pairs, %ld overlapping, %ld crossings; crossing counts 0/2/4/6/8+: %ld/%ld/%ld/%ld/%ld\n"
        "[%s] max relative errors: area %.2e (of the overlap itself %.2e), centroid %.2e, vertex %.2e, "
        "crossing %.2e\n",
        name, pairs, overlapping, crossing_points, by_crossings[0], by_crossings[2], by_crossings[4], by_crossings[6],
        by_crossings[7], name, area, area_of_overlap, centroid, vertex, crossing);
  }
};

struct CheckOptions {
  bool generic = true;                  // no degeneracy: compare vertices and crossings as exact sets too
  double point_tolerance = kTolerance;  // centroid, vertices, crossings
  double area_tolerance = kTolerance;
};

// Compares o = intersect_*(P, Q) with the exact overlap, its vertices, and the
// arcs of ∂P inside Q; area relative to the smaller polygon, points relative
// to the smaller polygon's size.
void compare_with_exact(const Poly& P, const Poly& Q, const Overlap& o, Errors& err, const CheckOptions& opt) {
  const ExactOverlap ref = boolean_overlap(P, Q);
  const double area_scale = std::min(area_of(P), area_of(Q));
  const double length_scale = std::min(size_of(P), size_of(Q));
  ++err.pairs;

  const double area_error = std::abs(o.area - ref.area) / area_scale;
  err.area = std::max(err.area, area_error);
  EXPECT_LE(area_error, opt.area_tolerance) << "area " << o.area << " vs exact " << ref.area;
  if (ref.area == 0) {
    EXPECT_EQ(o.area, 0.0);
    EXPECT_EQ(o.vertex_count, 0);
    EXPECT_EQ(o.crossing_count, 0);
    return;
  }
  ++err.overlapping;
  err.area_of_overlap = std::max(err.area_of_overlap, std::abs(o.area - ref.area) / ref.area);
  const double centroid_error = (o.centroid - ref.centroid).norm() / length_scale;
  err.centroid = std::max(err.centroid, centroid_error);
  EXPECT_LE(centroid_error, opt.point_tolerance);

  // Vertices: each exact vertex is one of ours; each of ours lies on the exact
  // boundary (degenerate contacts may keep a vertex in the middle of an edge).
  EXPECT_LE(o.vertex_count, static_cast<int>(P.size() + Q.size()));
  if (opt.generic) {
    EXPECT_EQ(o.vertex_count, static_cast<int>(ref.vertices.size()));
  }
  for (const Vec2& v : ref.vertices) {
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < o.vertex_count; ++i) best = std::min(best, (o.vertices[i] - v).norm());
    err.vertex = std::max(err.vertex, best / length_scale);
    EXPECT_LE(best, opt.point_tolerance * length_scale) << "exact vertex (" << v.x() << ", " << v.y() << ") missing";
  }
  for (int i = 0; i < o.vertex_count; ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [a, b] : ref.boundary) best = std::min(best, distance_to_segment(o.vertices[i], a, b));
    EXPECT_LE(best, opt.point_tolerance * length_scale) << "vertex " << i << " off the exact boundary";
  }
  // Our vertices run CCW: every turn is left, up to the rounding δ of the
  // vertices, which can move a turn by δ (|b − a| + |c − b|).
  for (int i = 0; i < o.vertex_count; ++i) {
    const Vec2 a = o.vertices[i], b = o.vertices[(i + 1) % o.vertex_count], c = o.vertices[(i + 2) % o.vertex_count];
    const double rounding = 8 * std::numeric_limits<double>::epsilon() *
                            std::max({a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), c.cwiseAbs().maxCoeff()});
    EXPECT_GE(sprat::cross(b - a, c - b), -rounding * ((b - a).norm() + (c - b).norm())) << "not convex CCW at " << i;
  }

  // Crossings: paired arcs of ∂P ∩ Q, in CCW order, against the exact arcs.
  const auto arcs = arcs_inside(P, half_planes_of(Q));
  err.by_crossings[std::min(o.crossing_count, 7)]++;
  err.crossing_points += o.crossing_count;
  ASSERT_EQ(o.crossing_count, 2 * static_cast<int>(arcs.size()));
  if (!arcs.empty()) {
    // Align the cycles by the best rotation (arcs shorter than an ulp make
    // "the arc nearest to our first crossing" ambiguous).
    std::size_t first = 0;
    double best_fit = std::numeric_limits<double>::infinity();
    for (std::size_t r = 0; r < arcs.size(); ++r) {
      double fit = 0;
      for (std::size_t k = 0; k < arcs.size(); ++k) {
        const auto& arc = arcs[(r + k) % arcs.size()];
        fit = std::max({fit, (o.crossings[2 * k] - arc.first).norm(), (o.crossings[2 * k + 1] - arc.second).norm()});
      }
      if (fit < best_fit) best_fit = fit, first = r;
    }
    for (std::size_t k = 0; k < arcs.size(); ++k) {
      const auto& arc = arcs[(first + k) % arcs.size()];
      const double e0 = (o.crossings[2 * k] - arc.first).norm() / length_scale;
      const double e1 = (o.crossings[2 * k + 1] - arc.second).norm() / length_scale;
      err.crossing = std::max({err.crossing, e0, e1});
      EXPECT_LE(e0, opt.point_tolerance) << "arc " << k << " start";
      EXPECT_LE(e1, opt.point_tolerance) << "arc " << k << " end";
    }
  }
  if (opt.generic) {
    // And as a set against the exact boundary-segment intersections, with
    // the pairing: even crossings are where ∂P enters Q.
    const auto points = segment_intersections(P, Q);
    ASSERT_EQ(o.crossing_count, static_cast<int>(points.size()));
    for (int i = 0; i < o.crossing_count; ++i) {
      const BoundaryPoint* best = nullptr;
      for (const BoundaryPoint& b : points)
        if (best == nullptr || (b.point - o.crossings[i]).norm() < (best->point - o.crossings[i]).norm()) best = &b;
      EXPECT_LE((best->point - o.crossings[i]).norm(), opt.point_tolerance * length_scale);
      EXPECT_EQ(best->entering, i % 2 == 0) << "crossing " << i << " has the wrong pairing";
    }
  }
}

// Interiors overlap, by separating axes (double: only to place test pairs).
bool interiors_overlap(const Poly& P, const Poly& Q) {
  for (const Poly* A : {&P, &Q})
    for (std::size_t i = 0; i < A->size(); ++i) {
      const Vec2 e = (*A)[(i + 1) % A->size()] - (*A)[i];
      const Vec2 axis(e.y(), -e.x());
      double p_lo = 1e300, p_hi = -1e300, q_lo = 1e300, q_hi = -1e300;
      for (const Vec2& v : P) p_lo = std::min(p_lo, axis.dot(v)), p_hi = std::max(p_hi, axis.dot(v));
      for (const Vec2& v : Q) q_lo = std::min(q_lo, axis.dot(v)), q_hi = std::max(q_hi, axis.dot(v));
      if (p_hi <= q_lo || q_hi <= p_lo) return false;
    }
  return true;
}

Vec2 vertex_mean(const Poly& p) {
  Vec2 m = Vec2::Zero();
  for (const Vec2& v : p) m += v;
  return m / static_cast<double>(p.size());
}

// Largest shift s along u with Q + s u still overlapping P (which it does at
// s = 0), by bisection.
double touching_shift(const Poly& P, const Poly& Q, const Vec2& u) {
  double lo = 0, hi = 2 * (size_of(P) + size_of(Q));
  for (int k = 0; k < 80; ++k) {
    const double mid = 0.5 * (lo + hi);
    (interiors_overlap(P, translated(Q, mid * u)) ? lo : hi) = mid;
  }
  return lo;
}

// The comparison, naming the polygons when it fails (formatting them for
// every pair would dominate the run time).
void check_against_exact(const Poly& P, const Poly& Q, const Overlap& o, Errors& err, const CheckOptions& opt = {}) {
  const int failures_before = ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
  compare_with_exact(P, Q, o, err, opt);
  if (::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count() != failures_before)
    ADD_FAILURE() << "for\n" << describe("P", P) << "\n" << describe("Q", Q);
}

// Q moved out of P along a random direction until it touches, then back by a
// depth spanning 1e-6..1e-1 of the smaller size, or anywhere in between;
// sizes 3 mm..3 cm, Q down to 1/16 of P, half of them up to 0.3 m from the
// origin (a sample's box). Much smaller grains that far out would have
// coordinates whose ulp exceeds 1e-12 of their size.
std::pair<Poly, Poly> random_pair(Generator& g) {
  const double rp = g.log_uniform(-2.5, -1.5);
  const double rq = rp * g.log_uniform(-1.2, 0.3);
  const Vec2 origin = g.integer(0, 1) ? Vec2(g.uniform(-0.3, 0.3), g.uniform(-0.3, 0.3)) : Vec2::Zero();
  const Poly P = g.convex(rp, origin);
  Poly Q = g.convex(rq, origin);
  Q = translated(Q, vertex_mean(P) - vertex_mean(Q) + g.uniform(0, 0.5) * rq * g.unit());
  const Vec2 u = g.unit();
  const double touch = touching_shift(P, Q, u);
  const double shift =
      g.integer(0, 2) == 0 ? g.uniform(0, 1) * touch : touch - g.log_uniform(-6, -1) * std::min(rp, rq);
  return {P, translated(Q, shift * u)};
}

// ---------------------------------------------------------------------------
// Named cases.

constexpr double kStep = 0x1p-7;  // exact grid step, coordinates ≈ 1e-2

TEST(Clipping, TouchingVertexGivesNothing) {
  const Poly P = box(0, 0, 8 * kStep, 8 * kStep);
  for (const Poly& Q :
       {box(8 * kStep, 8 * kStep, 12 * kStep, 12 * kStep),                               // corner to corner
        Poly{{8 * kStep, 4 * kStep}, {12 * kStep, 2 * kStep}, {12 * kStep, 6 * kStep}},  // vertex on an edge
        Poly{{4 * kStep, 8 * kStep}, {6 * kStep, 12 * kStep}, {2 * kStep, 12 * kStep}}}) {
    for (const auto& [a, b] : {std::pair{P, Q}, std::pair{Q, P}}) {
      const Overlap o = sprat::intersect_convex(a, b);
      EXPECT_EQ(o.area, 0.0);
      EXPECT_EQ(o.vertex_count, 0);
      EXPECT_EQ(o.crossing_count, 0);
      Overlap chased;
      EXPECT_TRUE(sprat::detail::intersect_convex_chase(a, b, chased));
      EXPECT_EQ(chased.area, 0.0);
      EXPECT_EQ(sprat::detail::intersect_convex_clip(a, b).area, 0.0);
    }
  }
}

TEST(Clipping, SharedEdgeFromOutsideGivesNothing) {
  const Poly P = box(0, 0, 8 * kStep, 8 * kStep);
  for (const Poly& Q : {box(8 * kStep, 0, 16 * kStep, 8 * kStep), box(8 * kStep, 4 * kStep, 16 * kStep, 12 * kStep),
                        Poly{{8 * kStep, 2 * kStep}, {12 * kStep, 4 * kStep}, {8 * kStep, 6 * kStep}}}) {
    EXPECT_EQ(sprat::intersect_convex(P, Q).area, 0.0);
    EXPECT_EQ(sprat::intersect_convex(Q, P).area, 0.0);
    EXPECT_EQ(sprat::intersect_convex(P, Q).crossing_count, 0);
  }
}

TEST(Clipping, CollinearOverlappingEdges) {
  // Side by side with bottoms and tops on common lines: the arc of ∂P in Q
  // runs from (4h, 0) round P's right side to (4h, 4h).
  const Poly P = box(0, 0, 8 * kStep, 4 * kStep), Q = box(4 * kStep, 0, 12 * kStep, 4 * kStep);
  const Overlap o = sprat::intersect_convex(P, Q);
  EXPECT_EQ(o.area, 16 * kStep * kStep);
  EXPECT_EQ(o.centroid, Vec2(6 * kStep, 2 * kStep));
  ASSERT_EQ(o.crossing_count, 2);
  EXPECT_EQ(o.crossings[0], Vec2(4 * kStep, 0));
  EXPECT_EQ(o.crossings[1], Vec2(4 * kStep, 4 * kStep));
  const Vec2 c = sprat::contact_line(o);
  EXPECT_EQ(Vec2(c.y(), -c.x()).normalized(), Vec2(1, 0)) << "normal from P (left) into Q (right)";
  // Swapped, the normal turns round.
  const Vec2 c_swapped = sprat::contact_line(sprat::intersect_convex(Q, P));
  EXPECT_EQ(c_swapped, -c);
  Errors err;
  check_against_exact(P, Q, o, err, {.generic = false});
  // Identical polygons: the overlap is P itself, no crossing.
  const Overlap same = sprat::intersect_convex(P, P);
  EXPECT_EQ(same.area, area_of(P));
  EXPECT_EQ(same.crossing_count, 0);
  EXPECT_EQ(same.vertex_count, 4);
}

TEST(Clipping, OneInsideTheOther) {
  const Poly P = regular(7, 1e-2, 0.3, {0.2, -0.1});
  const Poly Q = regular(5, 4e-3, 1.1, {0.2 + 1e-3, -0.1 - 2e-3});
  Errors err;
  for (const auto& [a, b] : {std::pair{P, Q}, std::pair{Q, P}}) {
    const Overlap o = sprat::intersect_convex(a, b);
    EXPECT_NEAR(o.area, area_of(Q), kTolerance * area_of(Q));
    EXPECT_EQ(o.crossing_count, 0);
    EXPECT_EQ(sprat::contact_line(o), Vec2::Zero());
    ASSERT_EQ(o.vertex_count, 5);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(o.vertices[i], Q[static_cast<std::size_t>(i)]) << "Q's own vertices";
    check_against_exact(a, b, o, err);
  }
  // Inside but sharing part of an edge: ∂P ∩ Q is the shared piece, so with P
  // outside it is the one arc; with P inside, ∂P ⊂ Q and there is none.
  const Poly outer = box(0, 0, 8 * kStep, 8 * kStep), inner = box(2 * kStep, 0, 5 * kStep, 3 * kStep);
  const Overlap o = sprat::intersect_convex(outer, inner);
  EXPECT_EQ(o.area, 9 * kStep * kStep);
  ASSERT_EQ(o.crossing_count, 2);
  EXPECT_EQ(o.crossings[0], Vec2(2 * kStep, 0));
  EXPECT_EQ(o.crossings[1], Vec2(5 * kStep, 0));
  check_against_exact(outer, inner, o, err, {.generic = false});
  const Overlap swapped = sprat::intersect_convex(inner, outer);
  EXPECT_EQ(swapped.area, 9 * kStep * kStep);
  EXPECT_EQ(swapped.crossing_count, 0);
  check_against_exact(inner, outer, swapped, err, {.generic = false});
}

TEST(Clipping, SharedCornerWithOverlap) {
  // Q's vertex on P's vertex, Q's edges running into P.
  const Poly P = box(0, 0, 8 * kStep, 8 * kStep);
  const Poly Q{{0, 0}, {16 * kStep, 4 * kStep}, {4 * kStep, 16 * kStep}};
  Errors err;
  for (const auto& [a, b] : {std::pair{P, Q}, std::pair{Q, P}})
    check_against_exact(a, b, sprat::intersect_convex(a, b), err, {.generic = false});
}

// A face-to-face contact as in a dense packing: Q is P mirrored across one
// of its edges (drawn at random), turned by a tiny angle about a point of that
// edge and pushed in by a tiny depth, so the two faces are nearly
// antiparallel and cross. The angle's and the depth's (in units of r)
// powers of ten are drawn uniformly from the ranges given; `normal`: the
// edge's outward normal.
struct FaceToFace {
  Poly Q;
  Vec2 normal;
};
FaceToFace face_to_face(Generator& g, const Poly& P, double r, std::pair<double, double> log_angle,
                        std::pair<double, double> log_depth) {
  const std::size_t i = static_cast<std::size_t>(g.integer(0, static_cast<int>(P.size()) - 1));
  const Vec2& a = P[i];
  const Vec2& b = P[(i + 1) % P.size()];
  const Vec2 t = (b - a).normalized(), normal(t.y(), -t.x());
  Poly Q;
  for (const Vec2& p : std::ranges::reverse_view(P)) {  // a reflection reverses the order
    const Vec2 d = p - a;
    Q.push_back(a + d.dot(t) * t - d.dot(normal) * normal);
  }
  const double angle = (g.integer(0, 1) ? 1 : -1) * g.log_uniform(log_angle.first, log_angle.second);
  const double depth = g.log_uniform(log_depth.first, log_depth.second) * r;
  return {translated(rotated(Q, angle, a + g.uniform(0.2, 0.8) * (b - a)), -depth * normal), normal};
}

TEST(Clipping, NearParallelEdges) {
  Generator g(7);
  Errors err;
  for (int trial = 0; trial < 1000; ++trial) {
    const double r = g.log_uniform(-3, -1.5);
    const Vec2 origin = Vec2(g.uniform(-0.3, 0.3), g.uniform(-0.3, 0.3));
    const Poly P = g.convex(r, origin);
    const auto [Q, normal] = face_to_face(g, P, r, {-12, -2}, {-9, -3});
    if (!strictly_convex(Q)) continue;
    check_against_exact(P, Q, sprat::intersect_convex(P, Q), err, {.generic = false});
    // Plain double sliding along a face: Q is P shifted along the face normal.
    const Poly shifted = translated(P, normal * (g.log_uniform(-8, -3) * r));
    check_against_exact(P, shifted, sprat::intersect_convex(P, shifted), err);
  }
  err.print("near-parallel");
}

// The thin face-to-face overlaps of a Table-1 packing (grains of 1 cm, 5 to
// 20 sizes from the origin, overlaps 10⁻⁶ to 10⁻²·⁵ of the radius deep, faces
// turned by up to 10⁻⁴), against exact arithmetic: around the band where
// finalize's error estimate crosses detail::kRefineThinAbove (12 % of a
// Table-1 packing's touching pairs lie between 1e-13 and 4e-13, no longer
// refined since session 20) and below it (without the refinement, the
// deepest fail). Worst centroid error seen: 5.2e-14 of the size with the
// threshold at 1e-13, 1.5e-13 at 4e-13; in the band alone (depths 10⁻⁴ to
// 10⁻²·⁵) 4.4e-14 at 1e-13, 6.2e-14 at 2e-13, 7.6e-14 at 4e-13, 1.7e-13 at
// 1e-12.
TEST(Clipping, ThinOverlapsAroundTheRefinementThreshold) {
  Generator g(11);
  Errors err;
  for (int trial = 0; trial < 3000; ++trial) {
    const double r = 0.005;
    const Vec2 origin = Vec2(g.uniform(0.05, 0.2), g.uniform(0.05, 0.2));
    const Poly P = g.convex(r, origin);
    const Poly Q = face_to_face(g, P, r, {-8, -4}, {-6, -2.5}).Q;
    if (!strictly_convex(Q)) continue;
    check_against_exact(P, Q, sprat::intersect_convex(P, Q), err, {.generic = false});
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GT(err.overlapping, 2500);
  err.print("thin, Table-1 sizes");
}

TEST(Clipping, FourAndSixCrossings) {
  Errors err;
  // A plus sign: 4 crossings, and the two arcs of ∂P cancel in the contact line.
  const Poly bar = box(-32 * kStep, -2 * kStep, 32 * kStep, 2 * kStep);
  const Poly post = box(-2 * kStep, -32 * kStep, 2 * kStep, 32 * kStep);
  const Overlap plus = sprat::intersect_convex(bar, post);
  EXPECT_EQ(plus.crossing_count, 4);
  EXPECT_EQ(plus.area, 16 * kStep * kStep);
  EXPECT_EQ(sprat::contact_line(plus), Vec2::Zero());
  check_against_exact(bar, post, plus, err, {.generic = false});
  // The same, tilted: generic.
  const Poly tilted = rotated(post, 0.2, {0.001, 0.002});
  const Overlap tilted_plus = sprat::intersect_convex(bar, tilted);
  EXPECT_EQ(tilted_plus.crossing_count, 4);
  check_against_exact(bar, tilted, tilted_plus, err);
  // A triangle over a hexagon: each edge of the triangle cuts a corner off.
  const Poly hexagon = regular(6, 1e-2, 0.0, {0.05, 0.05});
  const Poly triangle = regular(3, 1.2e-2, std::numbers::pi / 2, {0.05, 0.05});
  for (const auto& [a, b] : {std::pair{hexagon, triangle}, std::pair{triangle, hexagon}}) {
    const Overlap o = sprat::intersect_convex(a, b);
    EXPECT_EQ(o.crossing_count, 6);
    check_against_exact(a, b, o, err);
  }
  // Star of David (6), two hexagons (12) and two decagons turned by half a step (20): more
  // crossings than the paper ever sees, all kept.
  const Poly star = regular(3, 1.2e-2, -std::numbers::pi / 2, {0.05, 0.05});
  EXPECT_EQ(sprat::intersect_convex(triangle, star).crossing_count, 6);
  check_against_exact(triangle, star, sprat::intersect_convex(triangle, star), err);
  const Poly turned = regular(6, 1e-2, std::numbers::pi / 6, {0.05, 0.05});
  EXPECT_EQ(sprat::intersect_convex(hexagon, turned).crossing_count, 12);
  check_against_exact(hexagon, turned, sprat::intersect_convex(hexagon, turned), err);
  const Poly d1 = regular(10, 1e-2, 0.0), d2 = regular(10, 1e-2, std::numbers::pi / 10);
  const Overlap stars = sprat::intersect_convex(d1, d2);
  EXPECT_EQ(stars.crossing_count, 20);
  check_against_exact(d1, d2, stars, err);
}

// ---------------------------------------------------------------------------
// Random pairs.

TEST(Clipping, RandomPairsMatchExactBooleanOperations) {
  Generator g(20240601);
  Errors err;
  const int pairs = 10000;
  int chase_gave_up = 0;
  for (int trial = 0; trial < pairs; ++trial) {
    const auto [P, Q] = random_pair(g);
    const Overlap o = sprat::intersect_convex(P, Q);
    check_against_exact(P, Q, o, err);
    Overlap chased;
    chase_gave_up += !sprat::detail::intersect_convex_chase(P, Q, chased);
    // Swapping the polygons negates the contact line (the sum telescopes).
    const Vec2 c = sprat::contact_line(o), c_swapped = sprat::contact_line(sprat::intersect_convex(Q, P));
    EXPECT_LE((c + c_swapped).norm(), 4 * kTolerance * std::min(size_of(P), size_of(Q)));
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "first failing pair: trial " << trial;
      break;
    }
  }
  EXPECT_EQ(chase_gave_up, 0);
  EXPECT_GT(err.overlapping, pairs * 3 / 4) << "most pairs should overlap";
  EXPECT_GT(err.by_crossings[4], 0);
  err.print("random");
}

// intersect_convex's sign-matrix fast path traces the chase's own cycle, from
// another first point: the same corners and crossings bit for bit, in the same
// cyclic order (the crossings' pairing kept), and area and centroid, summed
// about that first point, within rounding — so switching paths (a sign within
// its error bound sends a pair to the chase) moves a simulation by rounding
// only. The bounds: the area's rounding, a few ulps of the size squared; the
// centroid's, up to the estimate above which finalize refines a thin overlap
// in double-double (detail::kRefineThinAbove of the size) for each of the two.
TEST(Clipping, FastPathTracesTheChasesCycle) {
  Generator g(31);
  int compared = 0, rotated = 0;
  double worst_area = 0, worst_centroid = 0;
  // The offset r with b[k] = a[(k + r) % count] for every k, or -1.
  const auto rotation = [](const auto& a, const auto& b, int count, int step) {
    for (int r = 0; r < std::max(count, 1); r += step) {
      bool same = true;
      for (int k = 0; k < count && same; ++k) same = b[k] == a[(k + r) % count];
      if (same) return r;
    }
    return -1;
  };
  for (int trial = 0; trial < 20000 && !::testing::Test::HasFailure(); ++trial) {
    const auto [P, Q] = random_pair(g);
    const Overlap fast = sprat::intersect_convex(P, Q);
    Overlap chased;
    ASSERT_TRUE(sprat::detail::intersect_convex_chase(P, Q, chased));
    ASSERT_EQ(fast.vertex_count, chased.vertex_count) << "trial " << trial;
    ASSERT_EQ(fast.crossing_count, chased.crossing_count) << "trial " << trial;
    const int r = rotation(chased.vertices, fast.vertices, fast.vertex_count, 1);
    EXPECT_GE(r, 0) << "trial " << trial << ": not the chase's corners in the chase's order";
    EXPECT_GE(rotation(chased.crossings, fast.crossings, fast.crossing_count, 2), 0)
        << "trial " << trial << ": not the chase's crossings, paired alike";
    const double size = std::min(size_of(P), size_of(Q));
    const double area_error = std::abs(fast.area - chased.area) / (size * size);
    const double centroid_error = (fast.centroid - chased.centroid).norm() / size;
    EXPECT_LE(area_error, 1e-14) << "trial " << trial;
    EXPECT_LE(centroid_error, 2 * sprat::detail::kRefineThinAbove) << "trial " << trial;
    EXPECT_LE((sprat::contact_line(fast) - sprat::contact_line(chased)).norm(), 1e-14 * size) << "trial " << trial;
    worst_area = std::max(worst_area, area_error), worst_centroid = std::max(worst_centroid, centroid_error);
    compared += fast.area > 0;
    rotated += r > 0;
  }
  EXPECT_GT(compared, 15000);
  EXPECT_GT(rotated, 1000) << "the first points should differ often (else this tests little)";
  std::printf("fast path against the chase: area %.2g, centroid %.2g of the size (worst); %d of %d cycles rotated\n",
              worst_area, worst_centroid, rotated, compared);
}

TEST(Clipping, SutherlandHodgmanFallbackMatchesToo) {
  Generator g(99);
  Errors err;
  for (int trial = 0; trial < 2000 && !::testing::Test::HasFailure(); ++trial) {
    const auto [P, Q] = random_pair(g);
    // Its points are cut from already rounded segments and it does not refine
    // thin overlaps: less accurate, which a fallback may be.
    check_against_exact(P, Q, sprat::detail::intersect_convex_clip(P, Q), err,
                        {.point_tolerance = 1e-10, .area_tolerance = 1e-10});
  }
  err.print("fallback");
}

TEST(Clipping, DegenerateGridPairsMatchExactBooleanOperations) {
  // Vertices on a coarse common grid: touching vertices, shared and collinear
  // edges, containment, identical polygons and 180° vertices all occur; every
  // other pair is then moved by a few ulps, to nearly-degenerate. Every
  // other two pairs lie 5–10 sizes from the origin, where intersect_convex
  // works about a local origin: its translation must be exact for these
  // degeneracies to survive.
  Generator g(5);
  Errors err;
  int chase_gave_up = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const int far = trial % 4 < 2 ? 0 : (trial % 8 < 4 ? 1 : -1) * g.integer(60, 60 * 10);
    const Vec2 shift = 0x1p-6 * Vec2(g.integer(-20, 20) + far, g.integer(-20, 20) + far / 2);
    Poly P = g.grid_convex(6, shift);
    Poly Q = g.grid_convex(6, shift + 0x1p-6 * Vec2(g.integer(-4, 4), g.integer(-4, 4)));
    if (trial % 2 == 1) P = g.nudged(P), Q = g.nudged(Q);
    const Overlap o = sprat::intersect_convex(P, Q);
    check_against_exact(P, Q, o, err, {.generic = false});
    Overlap chased;
    chase_gave_up += !sprat::detail::intersect_convex_chase(P, Q, chased);
    const Overlap clipped = sprat::detail::intersect_convex_clip(P, Q);
    EXPECT_NEAR(clipped.area, o.area, kTolerance * std::min(area_of(P), area_of(Q)));
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "first failing pair: trial " << trial;
      break;
    }
  }
  EXPECT_EQ(chase_gave_up, 0);
  err.print("grid");
}

TEST(Clipping, ContactLineNormalPointsFromPIntoQ) {
  // P on the left, Q on the right: n ≈ +x; and turned by any angle, n turns with it.
  Generator g(3);
  for (int trial = 0; trial < 200; ++trial) {
    const double angle = g.uniform(0, 2 * std::numbers::pi);
    const Poly P = rotated(box(-1e-2, -5e-3, 0, 5e-3), angle);
    const Poly Q = rotated(translated(box(0, -4e-3, 1e-2, 4e-3), {-g.log_uniform(-6, -3), 0}), angle);
    const Vec2 c = sprat::contact_line(sprat::intersect_convex(P, Q));
    const Vec2 n = Vec2(c.y(), -c.x()).normalized();
    EXPECT_NEAR(n.dot(Vec2(std::cos(angle), std::sin(angle))), 1.0, 1e-12);
  }
  // Translates of a random polygon: the normal has a positive component along
  // the translation (the arc of ∂P inside Q is P's front).
  for (int trial = 0; trial < 2000; ++trial) {
    const Poly P = g.convex(g.log_uniform(-3, -1.5), Vec2::Zero());
    const Vec2 u = g.unit();
    const Poly Q = translated(P, g.uniform(0.05, 0.999) * touching_shift(P, P, u) * u);
    const Overlap o = sprat::intersect_convex(P, Q);
    const Vec2 c = sprat::contact_line(o);
    ASSERT_GT(c.norm(), 0) << describe("P", P) << "\n"
                           << describe("Q", Q) << "\n"
                           << o.crossing_count << " crossings, area " << o.area;
    EXPECT_GT(Vec2(c.y(), -c.x()).dot(u), 0);
  }
}

// ---------------------------------------------------------------------------
// Half-plane.

// Checks o = intersect_half_plane(P, n, offset) against exact rational clipping
// of P by {x : n·x ≤ offset} and the exact arc of ∂P inside it.
void compare_half_plane(const Poly& P, const Vec2& n, double offset, const Overlap& o, Errors& err) {
  const std::vector<HalfPlane> region{{-Rational(n.x()), -Rational(n.y()), Rational(offset)}};
  const auto [area, centroid] = exact_clip(P, region);
  const double length_scale = size_of(P);
  ++err.pairs;
  const double area_error = std::abs(o.area - area) / area_of(P);
  err.area = std::max(err.area, area_error);
  EXPECT_LE(area_error, kTolerance);
  if (area == 0) {
    EXPECT_EQ(o.area, 0.0);
    EXPECT_EQ(o.crossing_count, 0);
    return;
  }
  ++err.overlapping;
  err.area_of_overlap = std::max(err.area_of_overlap, std::abs(o.area - area) / area);
  const double centroid_error = (o.centroid - centroid).norm() / length_scale;
  err.centroid = std::max(err.centroid, centroid_error);
  EXPECT_LE(centroid_error, kTolerance);
  const auto arcs = arcs_inside(P, region);
  ASSERT_LE(arcs.size(), 1u);
  ASSERT_EQ(o.crossing_count, 2 * static_cast<int>(arcs.size()));
  err.by_crossings[o.crossing_count]++;
  err.crossing_points += o.crossing_count;
  if (arcs.empty()) return;
  const double e0 = (o.crossings[0] - arcs[0].first).norm() / length_scale;
  const double e1 = (o.crossings[1] - arcs[0].second).norm() / length_scale;
  err.crossing = std::max({err.crossing, e0, e1});
  EXPECT_LE(e0, kTolerance);
  EXPECT_LE(e1, kTolerance);
  // The contact line lies along the boundary and its normal is −n/|n|.
  const Vec2 c = sprat::contact_line(o);
  EXPECT_NEAR(Vec2(c.y(), -c.x()).normalized().dot(-n.normalized()), 1.0, 1e-9);
}

void check_half_plane(const Poly& P, const Vec2& n, double offset, const Overlap& o, Errors& err) {
  const int failures_before = ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
  compare_half_plane(P, n, offset, o, err);
  if (::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count() != failures_before) {
    char line[120];
    std::snprintf(line, sizeof line, "n = {%.17g, %.17g}, offset = %.17g", n.x(), n.y(), offset);
    ADD_FAILURE() << "for\n" << describe("P", P) << "\n" << line;
  }
}

TEST(Clipping, HalfPlaneMatchesExactClipping) {
  Generator g(11);
  Errors err;
  for (int trial = 0; trial < 5000 && !::testing::Test::HasFailure(); ++trial) {
    const double r = g.log_uniform(-3, -1.5);
    const Poly P = g.convex(r, Vec2(g.uniform(-0.3, 0.3), g.uniform(-0.3, 0.3)));
    const Vec2 n = g.unit() * (g.integer(0, 1) ? 1.0 : g.uniform(0.1, 10));  // not necessarily unit
    double low = 1e300, high = -1e300;
    for (const Vec2& v : P) low = std::min(low, n.dot(v)), high = std::max(high, n.dot(v));
    // Depth into the wall from 1e-6 of the size to all of P, or a miss.
    const double offset =
        g.integer(0, 9) == 0 ? low - 1e-3 * (high - low) : low + g.log_uniform(-6, 0.1) * (high - low);
    check_half_plane(P, n, offset, sprat::intersect_half_plane(P, n, offset), err);
  }
  err.print("half-plane");
}

TEST(Clipping, HalfPlaneDegenerateAndSign) {
  Errors err;
  const Poly P = box(0, -kStep, 8 * kStep, 7 * kStep);
  // A floor {y ≤ 0}: the normal from P into the wall is −n = −y.
  const Overlap floor = sprat::intersect_half_plane(P, {0, 1}, 0);
  EXPECT_EQ(floor.area, 8 * kStep * kStep);
  ASSERT_EQ(floor.crossing_count, 2);
  EXPECT_EQ(floor.crossings[0], Vec2(0, 0));
  EXPECT_EQ(floor.crossings[1], Vec2(8 * kStep, 0));
  const Vec2 c = sprat::contact_line(floor);
  EXPECT_EQ(Vec2(c.y(), -c.x()).normalized(), Vec2(0, -1));
  check_half_plane(P, {0, 1}, 0, floor, err);
  // Along an edge from outside: nothing; from inside: all of P, no crossing.
  const Overlap touching = sprat::intersect_half_plane(P, {0, 1}, -kStep);
  EXPECT_EQ(touching.area, 0.0);
  EXPECT_EQ(touching.crossing_count, 0);
  const Overlap all = sprat::intersect_half_plane(P, {0, 1}, 7 * kStep);
  EXPECT_EQ(all.area, area_of(P));
  EXPECT_EQ(all.crossing_count, 0);
  // Through vertices: a diagonal cut, and a line touching a corner only.
  check_half_plane(P, {1, -1}, kStep, sprat::intersect_half_plane(P, {1, -1}, kStep), err);
  check_half_plane(P, {1, 1}, -kStep, sprat::intersect_half_plane(P, {1, 1}, -kStep), err);
  EXPECT_EQ(sprat::intersect_half_plane(P, {1, 1}, -kStep).area, 0.0);
  const Poly tri{{0, 0}, {8 * kStep, 0}, {4 * kStep, 8 * kStep}};
  for (const Vec2& n : {Vec2(1, 0), Vec2(-1, 0), Vec2(0, 1), Vec2(0, -1)})
    for (int k = -1; k <= 9; ++k) {
      check_half_plane(tri, n, k * kStep, sprat::intersect_half_plane(tri, n, k * kStep), err);
      check_half_plane(tri, n, -k * kStep, sprat::intersect_half_plane(tri, n, -k * kStep), err);
    }
}

// ---------------------------------------------------------------------------
// Hostile input: must return, never crash or spin.

TEST(Clipping, SurvivesHostileInput) {
  const Poly P = box(0, 0, 1, 1);
  EXPECT_EQ(sprat::intersect_convex(P, Poly{{0, 0}, {1, 1}}).area, 0.0);  // too few vertices
  EXPECT_EQ(sprat::intersect_convex(P, regular(70, 1)).area, 0.0);        // beyond the capacity
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const Poly& Q : {Poly{{nan, 0}, {1, 0}, {0, 1}}, Poly{{0, 0}, {inf, 0}, {0, 1}},
                        Poly{{1e300, 1e300}, {-1e300, 1e300}, {0, -1e300}}, Poly{{0, 0}, {2, 2}, {1, 1}},
                        Poly{{0.5, 0.5}, {0.5, 0.5}, {0.5, 0.5}}, Poly{{0, 0}, {0, 1}, {1, 0}} /* clockwise */}) {
    const Overlap o = sprat::intersect_convex(P, Q);
    EXPECT_LE(o.vertex_count, sprat::kMaxOverlapVertices);
    (void)sprat::intersect_convex(Q, P);
    (void)sprat::intersect_half_plane(Q, {0, 1}, 0.5);
  }
  // Slightly reflex vertices, as the polygon validator tolerates: terminates
  // and stays close to the exact answer.
  Generator g(13);
  for (int trial = 0; trial < 500; ++trial) {
    auto [A, B] = random_pair(g);
    for (Vec2& v : A) v += 1e-13 * size_of(A) * g.unit();
    const Overlap o = sprat::intersect_convex(A, B);
    EXPECT_LE(o.area, std::min(area_of(A), area_of(B)) * (1 + 1e-9));
  }
}

TEST(Clipping, Throughput) {
  // Not a benchmark, a tripwire: prints the cost per call of typical contacts.
  Generator g(17);
  std::vector<std::pair<Poly, Poly>> pairs;
  for (int k = 0; k < 1000; ++k) pairs.push_back(random_pair(g));
  double sink = 0;
  const int rounds = 50;
  const auto start = std::chrono::steady_clock::now();
  for (int r = 0; r < rounds; ++r)
    for (const auto& [P, Q] : pairs) sink += sprat::intersect_convex(P, Q).area;
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count() /
                    (rounds * static_cast<double>(pairs.size()));
  std::printf("[throughput] intersect_convex: %.0f ns per pair (checksum %.3e)\n", ns, sink);
  EXPECT_GT(sink, 0);
}

}  // namespace
