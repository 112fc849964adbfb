#include "geometry/clipping.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>

namespace sprat {

namespace {

// ---------------------------------------------------------------------------
// Error-free transformations and exact signs.
//
// A contact decision must not depend on rounding (a vertex sitting on an edge
// is common: shared Voronoi faces, walls), so every sign is exact: a
// floating-point evaluation answers when it is far from zero, an exact
// expansion (Shewchuk 1997) otherwise. Must not be built with -ffast-math,
// which would optimise the error terms of two_sum away.

constexpr double kUnitRoundoff = 0x1p-53;
// Shewchuk's ccwerrboundA: bounds the rounding of fl((a−b)(c−d) − (e−f)(g−h))
// by this times |(a−b)(c−d)| + |(e−f)(g−h)| (computed values).
constexpr double kDetErrorBound = (3.0 + 16.0 * kUnitRoundoff) * kUnitRoundoff;
// Bounds the rounding of fl(fl(nx·px + ny·py) − offset) relative to
// |nx·px| + |ny·py| + |offset| (the rigorous bound is ≈ 3u).
constexpr double kPlaneErrorBound = 4.0 * kUnitRoundoff;

struct TwoDouble {
  double hi, lo;  // value hi + lo, |lo| ≤ ulp(hi)/2
};

inline TwoDouble two_sum(double a, double b) {
  const double s = a + b;
  const double b_virtual = s - a;
  return {s, (a - (s - b_virtual)) + (b - b_virtual)};
}
inline TwoDouble quick_two_sum(double a, double b) {  // needs |a| ≥ |b|
  const double s = a + b;
  return {s, b - (s - a)};
}
inline TwoDouble two_prod(double a, double b) {
  const double p = a * b;
  return {p, std::fma(a, b, -p)};
}

inline int sign_of(double x) { return (x > 0) - (x < 0); }

// Sign of the exact sum of `count` doubles (count ≤ 16): grows a
// nonoverlapping expansion term by term (Shewchuk's grow-expansion with zero
// elimination); its largest, last component carries the sign.
int exact_sum_sign(const double* terms, int count) {
  double e[16];
  int length = 0;
  for (int k = 0; k < count; ++k) {
    double q = terms[k];
    int kept = 0;
    for (int i = 0; i < length; ++i) {  // in place: kept ≤ i
      const TwoDouble s = two_sum(q, e[i]);
      q = s.hi;
      if (s.lo != 0) e[kept++] = s.lo;
    }
    if (q != 0) e[kept++] = q;
    length = kept;
  }
  return length == 0 ? 0 : sign_of(e[length - 1]);
}

// Exact sign of (a − b)(c − d) − (e − f)(g − h): each difference is exactly a
// two-term expansion, each product of two of them eight terms.
int det_sign_exact(double a, double b, double c, double d, double e, double f, double g, double h) {
  const TwoDouble x = two_sum(a, -b), y = two_sum(c, -d), z = two_sum(e, -f), w = two_sum(g, -h);
  double terms[16];
  int k = 0;
  const auto add_product = [&](const TwoDouble& u, const TwoDouble& v, double sign) {
    for (const double s : {u.hi, u.lo})
      for (const double t : {v.hi, v.lo}) {
        const TwoDouble p = two_prod(s, t);
        terms[k++] = sign * p.hi;
        terms[k++] = sign * p.lo;
      }
  };
  add_product(x, y, 1.0);
  add_product(z, w, -1.0);
  return exact_sum_sign(terms, k);
}

inline int det_sign(double a, double b, double c, double d, double e, double f, double g, double h) {
  const double left = (a - b) * (c - d), right = (e - f) * (g - h);
  const double det = left - right;
  const double bound = kDetErrorBound * (std::abs(left) + std::abs(right));
  if (det > bound) return 1;
  if (-det > bound) return -1;
  return det_sign_exact(a, b, c, d, e, f, g, h);
}

// Exact sign of cross(b − a, c − a): +1 when c is left of the line a→b.
inline int orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  return det_sign(b.x(), a.x(), c.y(), a.y(), b.y(), a.y(), c.x(), a.x());
}
// Exact sign of cross(p2 − p1, q2 − q1).
inline int edge_turn(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2) {
  return det_sign(p2.x(), p1.x(), q2.y(), q1.y(), p2.y(), p1.y(), q2.x(), q1.x());
}

// ---------------------------------------------------------------------------
// The perturbed configuration (see the header): P' = P shrunk towards its
// vertex mean c by a factor 1 − ε, Q' = Q shifted by (ε², ε³). Expanding each
// sign in powers of ε gives a sign that is never zero and that all decisions
// share, so they describe one real, non-degenerate configuration.

// Side of P vertex p relative to Q's directed edge q1→q2 (+1: left, inside),
// given raw = orient(q1, q2, p).
inline int side_of_p_vertex(int raw, const Vec2& q1, const Vec2& q2, const Vec2& p_centre) {
  if (raw != 0) return raw;
  // p moves towards the centre: orient(q1, q2, p + ε(c − p)) = ε orient(q1, q2, c).
  const int towards_centre = orient(q1, q2, p_centre);
  if (towards_centre != 0) return towards_centre;
  // Q's shift δ: orient(q1, q2, p − δ) = d.y ε² − d.x ε³ with d = q2 − q1.
  if (q2.y() != q1.y()) return q2.y() > q1.y() ? 1 : -1;
  return q2.x() < q1.x() ? 1 : -1;
}

// Side of Q vertex q relative to P's directed edge p1→p2 (+1: left, inside),
// given raw = orient(p1, p2, q).
inline int side_of_q_vertex(int raw, const Vec2& p1, const Vec2& p2, const Vec2& p_centre) {
  if (raw != 0) return raw;
  // The edge moves inwards, past q: −ε orient(p1, p2, c), and c is inside.
  const int centre_side = orient(p1, p2, p_centre);
  if (centre_side != 0) return -centre_side;
  // Only for a centre on the edge's line (a sliver P): cross(e, δ) = e.x ε³ − e.y ε².
  if (p2.y() != p1.y()) return p2.y() < p1.y() ? 1 : -1;
  return p2.x() > p1.x() ? 1 : -1;
}

// Index of the vertex of P farthest along d (the first of equals).
int support(std::span<const Vec2> P, const Vec2& d) {
  int best = 0;
  double best_dot = P[0].dot(d);
  for (int k = 1; k < static_cast<int>(P.size()); ++k)
    if (const double v = P[static_cast<std::size_t>(k)].dot(d); v > best_dot) best = k, best_dot = v;
  return best;
}

Vec2 vertex_mean(std::span<const Vec2> P) {
  Vec2 sum = Vec2::Zero();
  for (const Vec2& p : P) sum += p;
  return sum / static_cast<double>(P.size());
}

// ---------------------------------------------------------------------------
// Constructed points.

// Double-double arithmetic for the ill-conditioned crossings (nearly parallel
// edges), where the rounding of a plain evaluation grows like u / sin(angle).
inline TwoDouble dd_add(const TwoDouble& a, const TwoDouble& b) {
  TwoDouble s = two_sum(a.hi, b.hi);
  const TwoDouble t = two_sum(a.lo, b.lo);
  s.lo += t.hi;
  s = quick_two_sum(s.hi, s.lo);
  s.lo += t.lo;
  return quick_two_sum(s.hi, s.lo);
}
inline TwoDouble dd_neg(const TwoDouble& a) { return {-a.hi, -a.lo}; }
inline TwoDouble dd_mul(const TwoDouble& a, const TwoDouble& b) {
  TwoDouble p = two_prod(a.hi, b.hi);
  p.lo += a.hi * b.lo + a.lo * b.hi;
  return quick_two_sum(p.hi, p.lo);
}
inline TwoDouble dd_diff(double a, double b) { return two_sum(a, -b); }  // exact

struct PointDD {
  TwoDouble x, y;
};

// num / den (den.hi ≠ 0) to double-double by one Newton correction of the
// plain quotient t0 (relative error a few u): the residual num − t0 den in
// double-double, divided by den, is t − t0 to a relative few u, so t0 plus it
// is good to ~u². One division where a double-double division by long
// division chains three (the crossings of nearly parallel edges, 17 % of a
// Table-1 packing's, were latency-bound on them).
inline TwoDouble dd_quotient(const TwoDouble& num, const TwoDouble& den) {
  const double inverse = 1 / den.hi;
  const double t0 = num.hi * inverse;
  const TwoDouble residual = dd_add(num, dd_neg(dd_mul(den, {t0, 0.0})));
  return quick_two_sum(t0, residual.hi * inverse);
}

// Below this |sin| of the angle between two edges (relative to the products'
// size) the crossing is computed in double-double; above it the plain formula
// is accurate to ~256 u ≈ 6e-14 of the polygon size (a thin overlap's corners
// are refined in double-double anyway). Measured on a Table-1 packing's
// touching pairs: 17 % of the crossings below 1/32, 4.7 % below 1/256, 0.25 %
// below 1/2048; from 1/32 to 1/256 those pairs took 5 % less time.
constexpr double kWellConditioned = 1.0 / 256.0;

// The parameter t of the crossing p1 + t (p2 − p1) of lines p1p2 and q1q2 in
// double-double; false for parallel lines.
bool crossing_parameter_dd(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2, TwoDouble& t) {
  const TwoDouble ex = dd_diff(p2.x(), p1.x()), ey = dd_diff(p2.y(), p1.y());
  const TwoDouble dx = dd_diff(q2.x(), q1.x()), dy = dd_diff(q2.y(), q1.y());
  const TwoDouble wx = dd_diff(q1.x(), p1.x()), wy = dd_diff(q1.y(), p1.y());
  const TwoDouble den = dd_add(dd_mul(ex, dy), dd_neg(dd_mul(ey, dx)));
  if (den.hi == 0) return false;
  t = dd_quotient(dd_add(dd_mul(wx, dy), dd_neg(dd_mul(wy, dx))), den);
  return true;
}

// Parameter t of the intersection p1 + t (p2 − p1) of lines p1p2 and q1q2.
double crossing_parameter(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2) {
  const Vec2 e = p2 - p1, d = q2 - q1, w = q1 - p1;
  const double left = e.x() * d.y(), right = e.y() * d.x();
  const double den = left - right;
  if (std::abs(den) >= kWellConditioned * (std::abs(left) + std::abs(right)))
    return (w.x() * d.y() - w.y() * d.x()) / den;
  TwoDouble t;
  return crossing_parameter_dd(p1, p2, q1, q2, t) ? t.hi : 0;  // parallel: only from the fallback
}

// The point a + t (b − a) in double-double.
PointDD point_along(const Vec2& a, const Vec2& b, const TwoDouble& t) {
  return {dd_add({a.x(), 0.0}, dd_mul(t, dd_diff(b.x(), a.x()))),
          dd_add({a.y(), 0.0}, dd_mul(t, dd_diff(b.y(), a.y())))};
}

// The same crossing in double-double, for the area of thin overlaps.
PointDD crossing_point_dd(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2) {
  TwoDouble t;
  if (!crossing_parameter_dd(p1, p2, q1, q2, t)) return {{p1.x(), 0.0}, {p1.y(), 0.0}};
  return point_along(p1, p2, t);
}

// Crossing of P's edge p1→p2 with Q's edge q1→q2. An endpoint lying exactly
// on the other line (raw side 0) is the crossing itself, returned bit-exact so
// that coincident crossings compare equal and zero-length arcs are recognised.
struct Crossing {
  Vec2 point;
  bool is_input_vertex;  // exact, nothing to refine
};
Crossing crossing_point(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2, int raw_p1, int raw_p2,
                        int raw_q1, int raw_q2) {
  if (raw_p1 == 0) return {p1, true};
  if (raw_p2 == 0) return {p2, true};
  if (raw_q1 == 0) return {q1, true};
  if (raw_q2 == 0) return {q2, true};
  double t = crossing_parameter(p1, p2, q1, q2);
  if (!(t > 0)) t = 0;  // also catches NaN
  if (t > 1) t = 1;
  return {p1 + t * (p2 - p1), false};
}

// ---------------------------------------------------------------------------
// The traced boundary of the overlap: points in CCW order, each with the
// boundary its outgoing edge follows (∂P or the other one).

// Empties an overlap without touching its arrays (a 2 kB copy otherwise).
void clear(Overlap& o) {
  o.area = 0;
  o.centroid = Vec2::Zero();
  o.vertex_count = 0;
  o.crossing_count = 0;
}

inline constexpr int kTraceCapacity = kMaxOverlapVertices + 8;

// Where a traced point comes from: exact (an input vertex, or a point the
// fallback constructed), or a crossing to recompute in double-double when the
// overlap is so thin that the rounding of its corners matters.
enum class Source : std::uint8_t { kExact, kEdgeCrossing, kLineCrossing };

struct Trace {
  std::array<Vec2, kTraceCapacity> point;
  std::array<bool, kTraceCapacity> follows_p;
  std::array<bool, kTraceCapacity> is_p_vertex;  // an input vertex of P (fallback only)
  std::array<Source, kTraceCapacity> source;
  std::array<std::int16_t, kTraceCapacity> edge_p, edge_q;  // edges (by head vertex) of a crossing
  int count = 0;
  bool overflow = false;

  // Two exact points that are equal are one point: the zero-length edge
  // between them goes, the later point's outgoing edge being the real one.
  // A computed crossing is never merged: it is strictly inside both edges, so
  // it is a point of its own even when it rounds onto a neighbour (a sliver
  // an ulp wide keeps its corners for the refined area).
  void emit(const Vec2& x, bool on_p, bool p_vertex = false, Source from = Source::kExact, int i = 0, int j = 0) {
    if (count > 0 && from == Source::kExact && source[count - 1] == Source::kExact && point[count - 1] == x) {
      follows_p[count - 1] = on_p;
      is_p_vertex[count - 1] = is_p_vertex[count - 1] || p_vertex;
      return;
    }
    if (count == kTraceCapacity) {
      overflow = true;
      return;
    }
    point[count] = x;
    follows_p[count] = on_p;
    is_p_vertex[count] = p_vertex;
    source[count] = from;
    edge_p[count] = static_cast<std::int16_t>(i);
    edge_q[count] = static_cast<std::int16_t>(j);
    ++count;
  }
};

// Refines nothing: every traced point is taken as exact.
struct NoRefinement {
  PointDD operator()(const Trace& trace, int k) const { return {{trace.point[k].x(), 0.0}, {trace.point[k].y(), 0.0}}; }
};

// Refines the crossings of P's and Q's edges (named by their heads) in
// double-double.
struct EdgeRefinement {
  std::span<const Vec2> P, Q;
  PointDD operator()(const Trace& t, int k) const {
    if (t.source[k] != Source::kEdgeCrossing) return NoRefinement{}(t, k);
    const int n = static_cast<int>(P.size()), m = static_cast<int>(Q.size());
    const int i = t.edge_p[k], j = t.edge_q[k];
    return crossing_point_dd(P[i == 0 ? n - 1 : i - 1], P[i], Q[j == 0 ? m - 1 : j - 1], Q[j]);
  }
};

// Area and centroid from double-double corners, about the first one.
template <class Refine>
void refined_area_and_centroid(const Trace& trace, int k, const Refine& refine, Overlap& out) {
  const PointDD origin = refine(trace, 0);
  TwoDouble twice_area{0.0, 0.0};
  Vec2 moment = Vec2::Zero();
  const auto offset = [&](int i) {
    const PointDD p = refine(trace, i);
    return PointDD{dd_add(p.x, dd_neg(origin.x)), dd_add(p.y, dd_neg(origin.y))};
  };
  PointDD u = offset(1);
  for (int i = 1; i + 1 < k; ++i) {
    const PointDD v = offset(i + 1);
    const double t = dd_add(dd_mul(u.x, v.y), dd_neg(dd_mul(u.y, v.x))).hi;
    twice_area = dd_add(twice_area, {t, 0.0});
    moment += t * Vec2(u.x.hi + v.x.hi, u.y.hi + v.y.hi);
    u = v;
  }
  if (!(twice_area.hi > 0)) return;
  out.area = 0.5 * twice_area.hi;
  const Vec2 shift = moment / (3 * twice_area.hi);
  out.centroid = Vec2(origin.x.hi + (origin.x.lo + shift.x()), origin.y.hi + (origin.y.lo + shift.y()));
}

// Trace → Overlap: drops the closing duplicate, sums area and centroid about
// the first vertex (small lever arms, accurate far from the origin; refined
// when the overlap is thin), and puts a crossing wherever the followed
// boundary switches, starting at an entry into the other body (a switch onto
// ∂P). False if the trace overflowed.
template <class Refine>
bool finalize(const Trace& trace, Overlap& out, const Refine& refine, double size) {
  clear(out);
  if (trace.overflow) return false;
  int k = trace.count;
  while (k > 1 && trace.source[k - 1] == Source::kExact && trace.source[0] == Source::kExact &&
         trace.point[k - 1] == trace.point[0])
    --k;
  if (k < 3) return true;
  if (k > kMaxOverlapVertices) return false;

  const Vec2 origin = trace.point[0];
  double twice_area = 0, reach2 = 0;
  Vec2 moment = Vec2::Zero();
  for (int i = 1; i + 1 < k; ++i) {
    const Vec2 u = trace.point[i] - origin, v = trace.point[i + 1] - origin;
    const double t = cross(u, v);
    twice_area += t;
    moment += t * (u + v);
    reach2 = std::max(reach2, u.squaredNorm());
  }
  reach2 = std::max(reach2, (trace.point[k - 1] - origin).squaredNorm());
  const double magnitude = origin.cwiseAbs().maxCoeff() + std::sqrt(reach2);
  // u |x| L / w with w = 2A / L (a thin overlap magnifies its corners'
  // rounding by L/w), against detail::kRefineThinAbove × size; an area lost to
  // rounding (corners within an ulp) is refined too.
  const bool thin = kUnitRoundoff * magnitude * reach2 > detail::kRefineThinAbove * size * twice_area || !(twice_area > 0);
  if (thin) {
    refined_area_and_centroid(trace, k, refine, out);
    if (!(out.area > 0)) return true;  // below even double-double: no overlap
  } else {
    out.area = 0.5 * twice_area;
    out.centroid = origin + moment / (3 * twice_area);
  }
  out.vertex_count = k;
  for (int i = 0; i < k; ++i) out.vertices[i] = trace.point[i];

  int first_entry = -1;
  for (int i = 0; i < k && first_entry < 0; ++i)
    if (trace.follows_p[i] && !trace.follows_p[i == 0 ? k - 1 : i - 1]) first_entry = i;
  if (first_entry < 0) return true;  // one boundary throughout: containment
  for (int j = 0, i = first_entry; j < k; ++j, i = i + 1 == k ? 0 : i + 1)  // no division per point
    if (trace.follows_p[i] != trace.follows_p[i == 0 ? k - 1 : i - 1])
      out.crossings[out.crossing_count++] = trace.point[i];
  return true;
}

bool sizes_supported(std::size_t n, std::size_t m) {
  return n >= 3 && m >= 3 && n + m <= static_cast<std::size_t>(kMaxOverlapVertices);
}

struct Box {
  Vec2 lo, hi;
  double extent() const { return (hi - lo).maxCoeff(); }
};

Box box_of(std::span<const Vec2> v) {
  Box b{v[0], v[0]};
  for (const Vec2& p : v) b.lo = b.lo.cwiseMin(p), b.hi = b.hi.cwiseMax(p);
  return b;
}

// Bounding boxes at most touching ⇒ interiors disjoint ⇒ empty (exact).
bool apart(const Box& a, const Box& b) {
  return a.hi.x() <= b.lo.x() || b.hi.x() <= a.lo.x() || a.hi.y() <= b.lo.y() || b.hi.y() <= a.lo.y();
}

// A cheap separating-axis test before the chase: the edges at each polygon's
// support vertex towards the other are the likeliest separating lines. True
// only when all of the other polygon lies beyond one of them by more than
// round-off (1e-12 of the size): then the interiors are disjoint for sure. In
// a dense packing most candidate pairs whose bounding circles overlap do not
// touch, and the chase needs its full 2(n + m) advances to find that out.
bool facing_edges_separate(std::span<const Vec2> P, std::span<const Vec2> Q, double size) {
  const Vec2 d = vertex_mean(Q) - vertex_mean(P);
  auto beyond = [size](std::span<const Vec2> A, std::span<const Vec2> B, const Vec2& dir) {
    const int n = static_cast<int>(A.size());
    const int s = support(A, dir);
    for (const int head : {s, s + 1 == n ? 0 : s + 1}) {
      const Vec2& p1 = A[static_cast<std::size_t>(head == 0 ? n - 1 : head - 1)];
      const Vec2& p2 = A[static_cast<std::size_t>(head)];
      const Vec2 normal(p2.y() - p1.y(), p1.x() - p2.x());  // outward for a CCW polygon
      const double limit = normal.dot(p1) + 1e-12 * size * normal.norm();
      bool all_beyond = true;
      for (const Vec2& q : B) all_beyond = all_beyond && normal.dot(q) > limit;
      if (all_beyond) return true;
    }
    return false;
  };
  return beyond(P, Q, d) || beyond(Q, P, Vec2(-d));
}

// The size the accuracy is measured against: the smaller polygon's.
double common_size(std::span<const Vec2> P, std::span<const Vec2> Q) {
  return std::min(box_of(P).extent(), box_of(Q).extent());
}

// One polygon inside the other (no crossing found): O = P, O = Q or empty.
bool containment(std::span<const Vec2> P, std::span<const Vec2> Q, const Vec2& p_centre, double size, Overlap& out) {
  const int n = static_cast<int>(P.size()), m = static_cast<int>(Q.size());
  Trace trace;
  bool p_in_q = true;
  for (int j = 0; j < m && p_in_q; ++j) {
    const Vec2& q1 = Q[j == 0 ? m - 1 : j - 1];
    p_in_q = side_of_p_vertex(orient(q1, Q[j], P[0]), q1, Q[j], p_centre) > 0;
  }
  if (p_in_q) {
    for (const Vec2& p : P) trace.emit(p, true);
    return finalize(trace, out, NoRefinement{}, size);
  }
  bool q_in_p = true;
  for (int i = 0; i < n && q_in_p; ++i) {
    const Vec2& p1 = P[i == 0 ? n - 1 : i - 1];
    q_in_p = side_of_q_vertex(orient(p1, P[i], Q[0]), p1, P[i], p_centre) > 0;
  }
  if (q_in_p) {
    for (const Vec2& q : Q) trace.emit(q, false);
    return finalize(trace, out, NoRefinement{}, size);
  }
  clear(out);
  return true;
}

// O'Rourke, Chien, Olson & Naddor (1982), as in O'Rourke, "Computational
// Geometry in C", ConvexIntersect. Sketch:
//   Edges A = P[a−1]→P[a] and B = Q[b−1]→Q[b] chase each other round the two
//   boundaries. Each step:
//   1. if A and B cross, emit the crossing; the polygon whose edge head lies
//      inside the other's edge half-plane becomes the "inside" one, i.e. the
//      overlap boundary now follows it;
//   2. advance A or B by the rules below (the edge that "aims" at the other's
//      line, or that lies outside it, moves); when the advanced edge belongs
//      to the inside polygon its head vertex is emitted.
//   The first crossing starts the output; meeting the same pair of edges
//   again closes it. Without any crossing within 2n advances of A or 2m of B
//   the boundaries do not cross: one polygon contains the other, or they are
//   disjoint.
// On the perturbed configuration no side test is zero and no two edges are
// collinear, so the original's special cases (shared edges, collinear
// overlaps, vertex hits) cannot occur. The step count is bounded; exceeding it
// returns false and the caller clips instead.
bool chase(std::span<const Vec2> P, std::span<const Vec2> Q, double size, Overlap& out) {
  clear(out);
  const int n = static_cast<int>(P.size()), m = static_cast<int>(Q.size());
  const Vec2 p_centre = vertex_mean(P);

  enum class Inside : std::uint8_t { kUnknown, kP, kQ };
  Inside inside = Inside::kUnknown;
  Trace trace;
  // Start at the edges that face each other (the heads are each polygon's
  // support vertex towards the other's centre): the algorithm is correct from
  // any pair of edges, and from these the first crossing is a step or two
  // away instead of up to 2(n + m) advances (measured: the chase was half of
  // a dense law-A step from edges 0, 0).
  const Vec2 towards_q = vertex_mean(Q) - p_centre;
  int a = support(P, towards_q), b = support(Q, Vec2(-towards_q));  // heads of the current edges
  int a_advances = 0, b_advances = 0;  // since the first crossing
  int first_a = -1, first_b = -1;
  int crossing_events = 0;
  bool closed = false;

  // Raw and perturbed sides, reused when only the other edge moves.
  int raw_a1 = 0, raw_a = 0, side_a1 = 0, side_a = 0;  // P[a−1], P[a] against B
  int raw_b1 = 0, raw_b = 0, side_b1 = 0, side_b = 0;  // Q[b−1], Q[b] against A
  bool a_sides_valid = false, b_sides_valid = false;

  const int max_steps = 4 * (n + m) + 8;
  for (int step = 0; step < max_steps; ++step) {
    const int a1 = a == 0 ? n - 1 : a - 1, b1 = b == 0 ? m - 1 : b - 1;
    const Vec2 &pa1 = P[a1], &pa = P[a], &qb1 = Q[b1], &qb = Q[b];
    if (!a_sides_valid) {
      raw_a1 = orient(qb1, qb, pa1);
      side_a1 = side_of_p_vertex(raw_a1, qb1, qb, p_centre);
      raw_a = orient(qb1, qb, pa);
      side_a = side_of_p_vertex(raw_a, qb1, qb, p_centre);
    }
    if (!b_sides_valid) {
      raw_b1 = orient(pa1, pa, qb1);
      side_b1 = side_of_q_vertex(raw_b1, pa1, pa, p_centre);
      raw_b = orient(pa1, pa, qb);
      side_b = side_of_q_vertex(raw_b, pa1, pa, p_centre);
    }

    if (side_a1 != side_a && side_b1 != side_b) {
      if (inside == Inside::kUnknown) {
        first_a = a, first_b = b;
        a_advances = b_advances = 0;
      } else if (a == first_a && b == first_b) {
        closed = true;
        break;
      }
      // A crosses B towards B's inside exactly when P[a] is inside B.
      inside = side_a > 0 ? Inside::kP : Inside::kQ;
      const Crossing x = crossing_point(pa1, pa, qb1, qb, raw_a1, raw_a, raw_b1, raw_b);
      trace.emit(x.point, inside == Inside::kP, false, x.is_input_vertex ? Source::kExact : Source::kEdgeCrossing, a,
                 b);
      ++crossing_events;
    }

    const int turn = edge_turn(pa1, pa, qb1, qb);
    // Antiparallel edges each outside the other's half-plane: separated.
    if (turn == 0 && side_a < 0 && side_b < 0 && inside == Inside::kUnknown) return true;

    const bool advance_a = turn >= 0 ? side_b > 0 : side_a <= 0;
    if (advance_a) {
      if (inside == Inside::kP) trace.emit(pa, true);
      a = a + 1 == n ? 0 : a + 1;
      ++a_advances;
      // The old head is the new tail, still against the same B.
      raw_a1 = raw_a, side_a1 = side_a;
      raw_a = orient(qb1, qb, P[a]);
      side_a = side_of_p_vertex(raw_a, qb1, qb, p_centre);
      a_sides_valid = true;
      b_sides_valid = false;
    } else {
      if (inside == Inside::kQ) trace.emit(qb, false);
      b = b + 1 == m ? 0 : b + 1;
      ++b_advances;
      raw_b1 = raw_b, side_b1 = side_b;
      raw_b = orient(pa1, pa, Q[b]);
      side_b = side_of_q_vertex(raw_b, pa1, pa, p_centre);
      b_sides_valid = true;
      a_sides_valid = false;
    }
    if (a_advances >= 2 * n || b_advances >= 2 * m) {
      if (inside == Inside::kUnknown) return containment(P, Q, p_centre, size, out);
      return false;  // a crossing but no closure: give up
    }
  }
  if (!closed) return false;
  if (crossing_events % 2 != 0) return false;
  return finalize(trace, out, EdgeRefinement{P, Q}, size);
}


// ---------------------------------------------------------------------------
// The sign-matrix intersection: the fast path of intersect_convex.
//
// Sketch:
//   1. Every vertex of P against each edge of Q that meets P's bounding box
//      (only those can cross ∂P: a crossing lies in both polygons' boxes),
//      and every vertex of Q against each such edge of P: the floating-point
//      orientation with an error bound (det_sign's arithmetic, one bound
//      per column: left_mask), as bit masks — column j: which P vertices lie left of
//      Q's edge j; other columns only where step 4 or a containment test
//      asks (measured on Table 1: touching pairs −10 %). Straight-line code,
//      no exact fallback: a sign within its bound (a vertex within ~1e-16 of
//      an edge line: touching, shared edges, the test suite's grids) gives up
//      and the caller runs the chase, which decides it exactly. Otherwise the
//      signs are the exact ones, no sign is zero, and the perturbation of the
//      chase changes nothing: both describe the same configuration.
//   2. An empty column (all of P right of an edge of Q, or vice versa) is a
//      separating axis: no overlap (for convex polygons one exists among the
//      edges whenever the interiors are disjoint, so no other test is needed).
//   3. P's edge i (P[i−1]→P[i]) and Q's edge j cross iff the endpoints of
//      each lie on opposite sides of the other's line: two XORs of masks.
//      P enters Q there if P[i] is left of edge j, else it leaves. A segment
//      meets a convex polygon's boundary at most twice (one entry, one exit),
//      so each edge of P has at most one entry and one exit, the entry first
//      along the edge when it has both (then both its ends lie outside), and
//      likewise for Q (∂Q enters P where ∂P leaves Q).
//   4. The overlap's boundary, from the first entry: along ∂P, emitting P's
//      vertices, up to the exit on the current edge; then along ∂Q from that
//      exit's Q edge, emitting Q's vertices, up to the next crossing on the
//      current Q edge (an entry of P); repeat until the first entry comes
//      back. No crossing: P inside Q, Q inside P, or disjoint, by the masks.
// The points and their boundary flags are those the chase traces, the same
// crossings computed by the same function; only the first point of the cycle
// may differ (area and centroid are summed about it: rounding-level changes).
// Cost: at most 2nm filtered orientations without a data-dependent branch,
// then O(k) for an overlap of k corners — against the chase's ≈ n + m advances, each
// with branches on the geometry that a predictor cannot learn. Hand-written
// because CGAL's exact Boolean operations (the test oracle) cost microseconds
// per pair and allocate, and neither Eigen nor FCL intersects polygons.

// Largest polygons it takes (bit masks; the 2nm signs grow faster than the
// chase's n + m advances); larger ones are chased.
constexpr int kMatrixMax = 16;

enum class MatrixResult : std::uint8_t { kTraced, kUnsure };

// Two doubles per operation (GCC/Clang vector extensions: SSE2 on x86-64,
// NEON on ARM, plain code elsewhere). The compilers do not vectorise the mask
// loop below by themselves (measured: scalar, ≈ 17 instructions per sign).
using Lanes = double __attribute__((vector_size(16)));
using LaneBits = std::int64_t __attribute__((vector_size(16)));

// A polygon's coordinates as two arrays (VertexLanes: padded to an even
// count with a copy of the last vertex, whose signs are certain when that
// vertex's are).
struct SoaPolygon {
  const double* x;
  const double* y;
  int count;   // real vertices
  int padded;  // count rounded up to even
};

inline Lanes load_lanes(const double* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline Lanes abs_lanes(Lanes v) { return std::bit_cast<Lanes>(std::bit_cast<LaneBits>(v) & INT64_MAX); }

// Bit k set ⇔ B[k] is strictly left of the directed edge a1→a2, by the
// filter of det_sign (same expression; certain signs are the exact ones);
// `unsure` set when some sign is within its bound (or NaN). The bound is
// semi-static, one per edge: a1 and every B[k] lie in a box of extent
// `extent` (both polygons' box), so by the monotonicity of rounding
// fl(|left|) + fl(|right|) ≤ fl(|dx| extent.y + |dy| extent.x) for every k,
// and det_sign's bound on that sum bounds every sign's error (a few signs
// more than det_sign's are unsure; measured: the per-sign bound was a
// quarter of the mask's work).
inline std::uint32_t left_mask(const Vec2& a1, const Vec2& a2, const SoaPolygon& B, const Vec2& extent, bool& unsure) {
  const double dx = a2.x() - a1.x(), dy = a2.y() - a1.y();
  const double ax = a1.x(), ay = a1.y();
  const double bound = kDetErrorBound * (std::abs(dx) * extent.y() + std::abs(dy) * extent.x());
  LaneBits bits = {0, 0}, weight = {1, 2}, certain = {-1, -1};
  for (int k = 0; k < B.padded; k += 2) {
    const Lanes left = dx * (load_lanes(B.y + k) - ay);
    const Lanes right = dy * (load_lanes(B.x + k) - ax);
    const Lanes det = left - right;
    bits |= (det > bound) & weight;
    certain &= abs_lanes(det) > bound;
    weight <<= 2;
  }
  unsure |= (certain[0] & certain[1]) == 0;
  return static_cast<std::uint32_t>(bits[0] | bits[1]) & ((std::uint32_t{1} << B.count) - 1);
}

// Bit i of the result is bit i−1 of `mask` (cyclic, `count` bits): for
// masks over vertices, bit i then says the same of edge i's tail.
inline std::uint32_t tails(std::uint32_t mask, int count) {
  const std::uint32_t all = (std::uint32_t{1} << count) - 1;
  return ((mask << 1) | (mask >> (count - 1))) & all;
}

// Bit i of the result: bits i−1 and i of `mask` differ (cyclic, `count` bits).
inline std::uint32_t flips(std::uint32_t mask, int count) { return mask ^ tails(mask, count); }

// Edges (bit = head vertex) of V whose bounding boxes meet the box `b`
// (closed: touching counts). An edge that crosses an edge of the other
// polygon meets that polygon's box (the crossing is in both), so only these
// edges need their signs. An edge's box misses b exactly when both its ends
// lie beyond the same side of b: four masks over the vertices, each ANDed
// with itself shifted to the edges' tails (the per-edge min/max test, two
// lanes at a time; measured: the per-edge loop was 9 % of a Table-1 step).
std::uint32_t edges_meeting(const SoaPolygon& V, const Box& b) {
  LaneBits left = {0, 0}, right = {0, 0}, below = {0, 0}, above = {0, 0}, weight = {1, 2};
  for (int k = 0; k < V.padded; k += 2) {
    const Lanes x = load_lanes(V.x + k), y = load_lanes(V.y + k);
    left |= (x < b.lo.x()) & weight;
    right |= (x > b.hi.x()) & weight;
    below |= (y < b.lo.y()) & weight;
    above |= (y > b.hi.y()) & weight;
    weight <<= 2;
  }
  const std::uint32_t all = (std::uint32_t{1} << V.count) - 1;
  const auto beyond = [&](LaneBits side) {
    const std::uint32_t vertices = static_cast<std::uint32_t>(side[0] | side[1]) & all;
    return vertices & tails(vertices, V.count);
  };
  return all & ~(beyond(left) | beyond(right) | beyond(below) | beyond(above));
}

// The sign columns of one polygon's edges against the other's vertices
// (left_mask), each computed when first asked for; `unsure` as left_mask's.
class SignColumns {
 public:
  SignColumns(std::span<const Vec2> edges_of, const SoaPolygon& vertices_of, const Vec2& extent, bool& unsure)
      : V_(edges_of), vertices_(vertices_of), extent_(extent), unsure_(unsure) {}
  std::uint32_t operator()(int j) {
    if (!((have_ >> j) & 1)) {
      const int n = static_cast<int>(V_.size());
      column_[static_cast<std::size_t>(j)] = left_mask(V_[j == 0 ? n - 1 : j - 1], V_[j], vertices_, extent_, unsure_);
      have_ |= std::uint32_t{1} << j;
    }
    return column_[static_cast<std::size_t>(j)];
  }

 private:
  std::span<const Vec2> V_;
  const SoaPolygon& vertices_;
  Vec2 extent_;  // of a box holding both polygons
  bool& unsure_;
  std::array<std::uint32_t, kMatrixMax> column_;
  std::uint32_t have_ = 0;
};

// Steps 1–4. The signs from P and Q (world frame), their coordinates as
// arrays and their boxes; the points from the polygons `local()` returns
// (the same ones moved, see local_origin), asked for only when the overlap
// is not empty.
template <class Local>
MatrixResult matrix_trace(std::span<const Vec2> P, std::span<const Vec2> Q, const SoaPolygon& p_soa,
                          const SoaPolygon& q_soa, const Box& p_box, const Box& q_box, const Local& local,
                          Trace& trace) {
  trace.count = 0;
  trace.overflow = false;
  const int n = static_cast<int>(P.size()), m = static_cast<int>(Q.size());
  const std::uint32_t all_p = (std::uint32_t{1} << n) - 1, all_q = (std::uint32_t{1} << m) - 1;
  // The signs, a column per edge when first needed: q_column(j) which P
  // vertices lie left of Q's edge j, p_column(i) which Q vertices lie left of
  // P's edge i.
  bool unsure = false;
  const Vec2 extent = p_box.hi.cwiseMax(q_box.hi) - p_box.lo.cwiseMin(q_box.lo);  // rounded: see left_mask
  SignColumns q_column{Q, p_soa, extent, unsure}, p_column{P, q_soa, extent, unsure};

  // Crossings, indexed by edge (head vertex): P's edge i leaves Q through Q's
  // edge exit_q[i]; P enters Q through Q's edge j on P's edge entry_p[j].
  // Only edges meeting the other's box are tried; an empty column is a
  // separating axis (empty overlap).
  const std::uint32_t p_edges = edges_meeting(p_soa, q_box), q_edges = edges_meeting(q_soa, p_box);
  for (std::uint32_t e = p_edges; e != 0; e &= e - 1)
    if (p_column(std::countr_zero(e)) == 0 && !unsure) return MatrixResult::kTraced;
  std::array<int, kMatrixMax> exit_q, entry_p;
  exit_q.fill(-1), entry_p.fill(-1);
  int crossings = 0;
  for (std::uint32_t e = q_edges; e != 0; e &= e - 1) {
    const int j = std::countr_zero(e);
    const std::uint32_t column = q_column(j);
    if (column == 0 && !unsure) return MatrixResult::kTraced;
    for (std::uint32_t f = flips(column, n) & p_edges; f != 0; f &= f - 1) {
      const int i = std::countr_zero(f);
      if (!((flips(p_column(i), m) >> j) & 1)) continue;
      ++crossings;
      if ((column >> i) & 1) {
        entry_p[j] = i;
      } else {
        exit_q[i] = j;
      }
    }
  }
  if (unsure) return MatrixResult::kUnsure;
  if (crossings == 0) {
    // Contained (its box inside the other's first), or disjoint.
    const auto inside = [&](const Box& a, const Box& b) {
      return a.lo.x() >= b.lo.x() && a.hi.x() <= b.hi.x() && a.lo.y() >= b.lo.y() && a.hi.y() <= b.hi.y();
    };
    std::uint32_t p_inside = 0, q_inside = 0;
    if (inside(p_box, q_box)) {
      p_inside = all_p;
      for (int j = 0; j < m; ++j) p_inside &= q_column(j);
    }
    if (inside(q_box, p_box)) {
      q_inside = all_q;
      for (int i = 0; i < n; ++i) q_inside &= p_column(i);
    }
    if (unsure) return MatrixResult::kUnsure;
    if (p_inside == all_p) {
      for (const Vec2& p : local().first) trace.emit(p, true);
    } else if (q_inside == all_q) {
      for (const Vec2& q : local().second) trace.emit(q, false);
    }
    return MatrixResult::kTraced;
  }

  // Start at the entry of P into Q on the lowest such Q edge. (The chase's
  // own first crossing, found by replaying its advance from the facing
  // edges, gave the chase's bits; it cost 12 % of a touching pair, and the
  // two paths now differ only in the point area and centroid are summed
  // about: rounding.) Crossings are computed in the frame local() returns.
  // (Not a structured binding: the lambda below captures these, which Clang
  // before 16 refuses for bindings.)
  const std::pair<std::span<const Vec2>, std::span<const Vec2>> moved = local();
  const std::span<const Vec2> P_local = moved.first, Q_local = moved.second;
  int i = -1, j = -1;
  for (std::uint32_t e = q_edges; e != 0 && i < 0; e &= e - 1)
    if (const int edge = std::countr_zero(e); entry_p[edge] >= 0) j = edge, i = entry_p[edge];
  if (i < 0) return MatrixResult::kUnsure;  // crossings but no entry: not convex
  const int first_i = i, first_j = j;
  bool on_p = true;  // P enters Q at the first crossing
  const auto emit_crossing = [&](bool enters_q) {
    const Crossing x =
        crossing_point(P_local[i == 0 ? n - 1 : i - 1], P_local[i], Q_local[j == 0 ? m - 1 : j - 1], Q_local[j], 1, 1, 1, 1);
    trace.emit(x.point, enters_q, false, Source::kEdgeCrossing, i, j);
  };
  emit_crossing(on_p);
  int visited = 1, steps = 0;
  const int max_steps = 2 * (n + m);
  for (;;) {
    if (on_p) {
      while (exit_q[i] < 0) {  // along ∂P inside Q
        trace.emit(P_local[i], true);
        i = i + 1 == n ? 0 : i + 1;
        if (++steps > max_steps) return MatrixResult::kUnsure;
      }
      j = exit_q[i];  // P leaves Q, ∂Q enters P on Q's edge j
    } else {
      while (entry_p[j] < 0) {  // along ∂Q inside P
        trace.emit(Q_local[j], false);
        j = j + 1 == m ? 0 : j + 1;
        if (++steps > max_steps) return MatrixResult::kUnsure;
      }
      i = entry_p[j];  // ∂Q leaves P, P enters Q on P's edge i
    }
    on_p = !on_p;
    if (i == first_i && j == first_j) break;
    emit_crossing(on_p);
    ++visited;
  }
  return visited == crossings ? MatrixResult::kTraced : MatrixResult::kUnsure;
}

// ---------------------------------------------------------------------------
// The local frame. A crossing's rounding grows with the coordinates'
// magnitude (u |x|), and a thin overlap magnifies it by its aspect ratio: far
// from the coordinate origin (Table 1's grains sit 5–15 sizes from it) most
// face-to-face contacts were refined in double-double for the magnitude
// alone. So both polygons are intersected about a local origin o chosen per
// axis so that x − o is exact for every coordinate x of the pair (Sterbenz:
// o/2 ≤ x ≤ 2o, which the box's midpoint satisfies when the box is at least
// its own width from 0; nearer, o = 0 and |x| is of the size anyway). The
// translated polygons are then the same configuration, every sign and so
// every decision is unchanged, and only the constructed points, computed
// small, are more accurate; the results are moved back (rounded once).

using LocalVertices = std::array<Vec2, kMaxOverlapVertices>;

double exact_shift(double lo, double hi) {
  const bool far_from_zero = (lo > 0 && hi <= 2 * lo) || (hi < 0 && lo >= 2 * hi);
  return far_from_zero ? 0.5 * (lo + hi) : 0.0;  // fl(lo + hi) lies in [2 lo, 2 hi]
}

Vec2 local_origin(const Box& a, const Box& b) {
  return {exact_shift(std::min(a.lo.x(), b.lo.x()), std::max(a.hi.x(), b.hi.x())),
          exact_shift(std::min(a.lo.y(), b.lo.y()), std::max(a.hi.y(), b.hi.y()))};
}

std::span<const Vec2> translated(std::span<const Vec2> V, const Vec2& origin, LocalVertices& buffer) {
  if (origin == Vec2::Zero()) return V;
  for (std::size_t k = 0; k < V.size(); ++k) buffer[k] = V[k] - origin;
  return {buffer.data(), V.size()};
}

void move_by(Overlap& o, const Vec2& origin) {
  if (origin == Vec2::Zero() || o.vertex_count == 0) return;
  o.centroid += origin;
  for (int k = 0; k < o.vertex_count; ++k) o.vertices[k] += origin;
  for (int k = 0; k < o.crossing_count; ++k) o.crossings[k] += origin;
}

}  // namespace

namespace detail {

bool intersect_convex_chase(std::span<const Vec2> P, std::span<const Vec2> Q, Overlap& out) {
  if (!sizes_supported(P.size(), Q.size())) {
    clear(out);
    return true;
  }
  const Box p_box = box_of(P), q_box = box_of(Q);
  const Vec2 origin = local_origin(p_box, q_box);
  LocalVertices p_local, q_local;
  const bool done = chase(translated(P, origin, p_local), translated(Q, origin, q_local),
                          std::min(p_box.extent(), q_box.extent()), out);
  move_by(out, origin);
  return done;
}

// Sutherland–Hodgman: clip P by the left half-plane of each edge of Q in turn,
// carrying which boundary each edge follows. Input vertices of P use the same
// perturbed sides as the chase; constructed points use the exact sign of
// their rounded coordinates, on the line counting as inside.
Overlap intersect_convex_clip(std::span<const Vec2> P, std::span<const Vec2> Q) {
  Overlap out;
  if (!sizes_supported(P.size(), Q.size()) || apart(box_of(P), box_of(Q))) return out;
  const int m = static_cast<int>(Q.size());
  const Vec2 p_centre = vertex_mean(P);
  Trace buffers[2];
  Trace* current = &buffers[0];
  Trace* next = &buffers[1];
  for (const Vec2& p : P) current->emit(p, true, true);

  std::array<int, kTraceCapacity> raw{}, side{};
  for (int j = 0; j < m; ++j) {
    const Vec2& q1 = Q[j == 0 ? m - 1 : j - 1];
    const Vec2& q2 = Q[j];
    const int count = current->count;
    for (int i = 0; i < count; ++i) {
      raw[i] = orient(q1, q2, current->point[i]);
      side[i] = current->is_p_vertex[i] ? side_of_p_vertex(raw[i], q1, q2, p_centre) : (raw[i] >= 0 ? 1 : -1);
    }
    next->count = 0;
    next->overflow = current->overflow;
    for (int i = 0; i < count; ++i) {
      const int k = i + 1 == count ? 0 : i + 1;
      const Vec2& s = current->point[i];
      const Vec2& e = current->point[k];
      const bool s_in = side[i] > 0, e_in = side[k] > 0;
      if (s_in) next->emit(s, current->follows_p[i], current->is_p_vertex[i]);
      if (s_in != e_in) {
        const Vec2 x = crossing_point(s, e, q1, q2, raw[i], raw[k], 1, 1).point;
        // Leaving: the overlap continues along Q's line; entering: along s→e.
        next->emit(x, s_in ? false : current->follows_p[i]);
      }
    }
    std::swap(current, next);
    if (current->count == 0) return out;
  }
  if (!finalize(*current, out, NoRefinement{}, common_size(P, Q))) clear(out);
  return out;
}

}  // namespace detail

VertexLanes make_vertex_lanes(std::span<const Vec2> V, double* x, double* y) {
  const std::size_t n = V.size(), padded = lane_count(n);
  double x_lo = V[0].x(), x_hi = x_lo, y_lo = V[0].y(), y_hi = y_lo;
  for (std::size_t k = 0; k < padded; ++k) {
    const Vec2& v = V[std::min(k, n - 1)];
    x[k] = v.x(), y[k] = v.y();
    x_lo = std::min(x_lo, v.x()), x_hi = std::max(x_hi, v.x());
    y_lo = std::min(y_lo, v.y()), y_hi = std::max(y_hi, v.y());
  }
  return {x, y, Vec2(x_lo, y_lo), Vec2(x_hi, y_hi)};  // min and max are exact: the same box as box_of
}

Overlap intersect_convex(std::span<const Vec2> P, std::span<const Vec2> Q) {
  if (!sizes_supported(P.size(), Q.size())) return {};
  if (P.size() > kMatrixMax || Q.size() > kMatrixMax) {  // no fast path: only the boxes are read
    const Box p_box = box_of(P), q_box = box_of(Q);
    return intersect_convex(P, Q, {nullptr, nullptr, p_box.lo, p_box.hi}, {nullptr, nullptr, q_box.lo, q_box.hi});
  }
  std::array<double, kMatrixMax> px, py, qx, qy;
  return intersect_convex(P, Q, make_vertex_lanes(P, px.data(), py.data()), make_vertex_lanes(Q, qx.data(), qy.data()));
}

Overlap intersect_convex(std::span<const Vec2> P, std::span<const Vec2> Q, const VertexLanes& p_lanes,
                         const VertexLanes& q_lanes) {
  Overlap out;
  if (!sizes_supported(P.size(), Q.size())) return out;
  const bool small = P.size() <= kMatrixMax && Q.size() <= kMatrixMax;
  const Box p_box{p_lanes.lo, p_lanes.hi}, q_box{q_lanes.lo, q_lanes.hi};
  if (apart(p_box, q_box)) return out;
  const double size = std::min(p_box.extent(), q_box.extent());
  const Vec2 origin = local_origin(p_box, q_box);
  LocalVertices p_local, q_local;
  std::span<const Vec2> P_local, Q_local;
  const auto local = [&] {
    if (P_local.empty()) P_local = translated(P, origin, p_local), Q_local = translated(Q, origin, q_local);
    return std::pair(P_local, Q_local);
  };
  if (small) {
    const int n = static_cast<int>(P.size()), m = static_cast<int>(Q.size());
    const SoaPolygon p_soa{p_lanes.x, p_lanes.y, n, static_cast<int>(lane_count(P.size()))};
    const SoaPolygon q_soa{q_lanes.x, q_lanes.y, m, static_cast<int>(lane_count(Q.size()))};
    Trace trace;
    if (matrix_trace(P, Q, p_soa, q_soa, p_box, q_box, local, trace) == MatrixResult::kTraced) {
      if (trace.count == 0) return out;  // empty: nothing to move
      const auto moved = local();  // made by matrix_trace already (the overlap is not empty)
      if (finalize(trace, out, EdgeRefinement{moved.first, moved.second}, size)) {
        move_by(out, origin);
        return out;
      }
    }
  }
  local();
  // Unsure signs (nearly degenerate contacts) or large polygons: the exact chase.
  if (facing_edges_separate(P_local, Q_local, std::max(p_box.extent(), q_box.extent()))) {
    clear(out);
    return out;
  }
  if (!chase(P_local, Q_local, size, out)) out = detail::intersect_convex_clip(P_local, Q_local);
  move_by(out, origin);
  return out;
}

Vec2 contact_line(const Overlap& o) {
  Vec2 c = Vec2::Zero();
  for (int k = 0; k + 1 < o.crossing_count; k += 2) c += o.crossings[k + 1] - o.crossings[k];
  return c;
}

namespace {

// Exact sign of n·p − offset.
int plane_sign(const Vec2& n, double offset, const Vec2& p) {
  const double x = n.x() * p.x(), y = n.y() * p.y();
  const double value = (x + y) - offset;
  const double bound = kPlaneErrorBound * (std::abs(x) + std::abs(y) + std::abs(offset));
  if (value > bound) return 1;
  if (-value > bound) return -1;
  const TwoDouble px = two_prod(n.x(), p.x()), py = two_prod(n.y(), p.y());
  const double terms[5] = {px.hi, px.lo, py.hi, py.lo, -offset};
  return exact_sum_sign(terms, 5);
}

// n·p − offset in double-double: accurate even where it nearly cancels.
TwoDouble plane_value(const Vec2& n, double offset, const Vec2& p) {
  return dd_add(dd_add(two_prod(n.x(), p.x()), two_prod(n.y(), p.y())), {-offset, 0.0});
}

}  // namespace

// One Sutherland–Hodgman step, with the same perturbation as intersect_convex:
// a vertex on the line is inside when P's centre is (P shrinks towards it),
// outside when the centre is on the line too (H shrinks by a higher order).
Overlap intersect_half_plane(std::span<const Vec2> P, const Vec2& n, double offset) {
  Overlap out;
  const std::size_t size = P.size();
  if (size < 3 || size > static_cast<std::size_t>(kMaxOverlapVertices)) return out;
  const int count = static_cast<int>(size);
  const int centre_sign = plane_sign(n, offset, vertex_mean(P));
  const int on_line_side = centre_sign != 0 ? centre_sign : 1;

  std::array<int, kMaxOverlapVertices> raw;
  std::array<bool, kMaxOverlapVertices> in;
  int inside_count = 0;
  for (int i = 0; i < count; ++i) {
    raw[i] = plane_sign(n, offset, P[i]);
    in[i] = (raw[i] != 0 ? raw[i] : on_line_side) < 0;
    inside_count += in[i];
  }
  if (inside_count == 0) return out;

  Trace trace;
  for (int i = 0; i < count; ++i) {
    const int k = i + 1 == count ? 0 : i + 1;
    if (in[i]) trace.emit(P[i], true);
    if (in[i] == in[k]) continue;
    Vec2 x;
    if (raw[i] == 0) {
      x = P[i];
    } else if (raw[k] == 0) {
      x = P[k];
    } else {
      const TwoDouble vi = plane_value(n, offset, P[i]), vk = plane_value(n, offset, P[k]);
      const TwoDouble drop = dd_add(vi, dd_neg(vk));
      double t = (vi.hi + vi.lo) / (drop.hi + drop.lo);
      if (!(t > 0)) t = 0;
      if (t > 1) t = 1;
      x = P[i] + t * (P[k] - P[i]);
    }
    // Leaving H the overlap continues along the line; entering, along ∂P.
    const bool exact = raw[i] == 0 || raw[k] == 0;
    trace.emit(x, !in[i], false, exact ? Source::kExact : Source::kLineCrossing, i, k);
  }
  const auto refine = [&](const Trace& t, int k) {
    if (t.source[k] != Source::kLineCrossing) return NoRefinement{}(t, k);
    const Vec2 &a = P[t.edge_p[k]], &b = P[t.edge_q[k]];
    const TwoDouble va = plane_value(n, offset, a);
    return point_along(a, b, dd_quotient(va, dd_add(va, dd_neg(plane_value(n, offset, b)))));
  };
  finalize(trace, out, refine, box_of(P).extent());
  return out;
}

}  // namespace sprat
