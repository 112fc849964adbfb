#pragma once
// Contact law B, normal part: the conservative spheropolygon vertex–edge
// potential (DESIGN §1.3; Alonso-Marroquín, EPL 83, 14001, 2008;
// Alonso-Marroquín & Wang, Granular Matter 11, 317, 2009).
//
// Why: law A's overlap-area force has no potential, so an undamped,
// frictionless packing does not conserve energy. Here the pair potential is
//   U_ij = Σ_{vertex–edge pairs} ½ k_n δ²,   δ = max(0, r_i + r_j − d),
// d = |V − X|, X the closest point of the edge E to the vertex V, the sum
// running over the vertices of i against the edges of j and the vertices of
// j against the edges of i. Because d is the distance from V to the segment,
// ∂d/∂V = (V − X)/d and, by the envelope theorem, the force on the edge's
// body is the opposite one applied at X. So each pair contributes the force
// k_n δ (V − X)/d on V's body and its opposite on E's body, along the line
// V–X: forces and torques are the exact gradient of U (tested by finite
// differences in tests/test_spheropolygon.cpp).
//
// Algorithm (points()), for the vertices V of one core against the edges of
// the other (both directions), no allocation, no virtual call:
//   cull V unless |V − position_b| < reach_b + r_i + r_j (reach_b: largest
//     vertex distance of b's core, cached per particle), as a branch-free bit
//     mask over a's vertices (a settled packing's outcomes are as good as
//     random to the branch predictor once it has more than a few hundred
//     grains);
//   line test, branch free over b's edges: s_e = n_e · (V − A_e) with n_e the
//     edge's outward unit normal (cached per particle and step, with the unit
//     tangent τ_e and the length L_e); the segment distance is ≥ |s_e|, so
//     only edges with |s_e| < r_i + r_j are kept (a bit mask, usually 0–2 set);
//   per kept edge: u = τ_e · (V − A_e); inside the edge (0 < u < L_e) the
//     closest point is the foot of the perpendicular, d = |s_e| and the
//     direction V → X is ∓n_e (no root); otherwise X is the nearer end
//     (A_e or B_e) and d = |X − V|; emit a ContactPoint if d < r_i + r_j.
// This is the clamped projection t = clamp((V−A)·(B−A)/|B−A|², 0, 1) of the
// plain algorithm, evaluated with cached data: the same points, equal within
// round-off (a vertex with a non-finite coordinate now finds no edge instead
// of a NaN point). Bodies built without the cache (tests, fuzzers) get the
// frames computed per call.
//
// Rules chosen here (documented because DESIGN leaves them open):
// - Edges: a core with n ≥ 3 vertices has its n edges (k → k+1); a 2-vertex
//   core (stadium) has ONE edge 0 → 1, seen from both sides; a 1-vertex core
//   (disk) has no edge. Two disks would then never meet, so when BOTH cores
//   have one vertex the pair has one degenerate "vertex–vertex" pair (edge
//   0 of j is the point itself): disk–disk gives f_n = k_n (r_i + r_j − d),
//   once. A disk still meets polygons and stadiums through their edges, and
//   their vertices do not see the disk (it has no edge): no double counting.
// - A vertex facing a corner is seen by both edges of the corner (both
//   pairs have X = the corner, the same δ and N): the force is counted twice,
//   as the vertex–edge sum prescribes; it stays the gradient of U.
// - Normal: ContactPoint::normal points from body i to body j: (X − V)/d
//   when V is a vertex of i, (V − X)/d when V is a vertex of j. If d = 0
//   (V exactly on the core edge, a measure-zero deep overlap) the edge's
//   outward normal stands in (line of centres for the disk–disk pair).
// - Point of application: the midpoint of the overlap along the line V–X,
//   i.e. between the vertex disk's surface (r_v from V towards X) and the
//   edge's swept surface (r_e from X towards V): at distance
//   (d + r_v − r_e)/2 from V towards X. Any point of that line gives the same
//   torque; this one is symmetric under exchanging the bodies and is the
//   natural place for the tangential spring and the damping.
// - Overlap reported: δ (a depth, m).
// - Walls (half-plane {x : inward·x ≤ offset}): every vertex of i with
//   s = inward·V − offset < r_i gives δ = r_i − s, potential ½ k_n δ², normal
//   −inward (from the particle into the wall), point at distance r_i − δ/2
//   from V towards the wall (the overlap midpoint again).
//
// Feature keys (the spring's name within the pair, stored in scenes as an
// int, so kept below 2³¹):
//   bits 0–7   edge index (of the edge's owner; 0 for a wall or disk–disk)
//   bits 8–15  vertex index (of the vertex's owner)
//   bits 16–23 number of edges of the edge's owner (1 for a wall/disk)
//   bit  24    set when the vertex belongs to body j (edge of body i)
// Spring continuation: a vertex sliding past a corner moves from edge e to
// e ± 1 of the same body. continues(old, new) is true for the same vertex
// owner and index and neighbouring edges (mod the edge count, n ≥ 3), and
// ComposedLaw then hands the old pair's spring (ξ, anchors) to the new pair
// when the old pair is not itself in reach this step (see composed_law.hpp).
// While both pairs are in reach (a vertex near a corner), each keeps a
// spring of its own and the new one starts from zero — copying ξ would
// create stored energy from nothing. So the hand-over happens when a step
// takes the vertex out of reach of the old edge and into reach of the next
// (fast sliding, short edges); otherwise the old pair's spring ends with it.
//
// Law B needs r_i + r_j > 0 to reach anything: World::from_scene requires
// r > 0 for each particle under this law. A vertex that crosses the other
// core's edge deeply (d → 0 and beyond) is not repelled more: the law is
// meant for overlaps small compared with the radii.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>

#include "contact_models/contact.hpp"
#include "geometry/edge_frame.hpp"
#include "geometry/polygon.hpp"

namespace sprat {

struct SpheropolygonSettings {
  double k_n = 1.6e8;  // N/m
};

class SpheropolygonNormal {
 public:
  // The force has a potential: the ledger uses the point energies.
  static constexpr bool kNeedsWork = false;
  explicit SpheropolygonNormal(SpheropolygonSettings s) : s_(s) {}

  static constexpr std::uint32_t feature(bool vertex_of_j, std::size_t vertex, std::size_t edge, std::size_t edges) {
    return (vertex_of_j ? 1u << 24 : 0u) | (static_cast<std::uint32_t>(edges & 0xFF) << 16) |
           (static_cast<std::uint32_t>(vertex & 0xFF) << 8) | static_cast<std::uint32_t>(edge & 0xFF);
  }
  // Same vertex (owner and index), an edge next to the old one.
  static bool continues(std::uint32_t old_feature, std::uint32_t new_feature);

  template <class Emit>
  void points(const Body& i, const Body& j, Emit&& emit) const {
    const std::size_t ni = i.vertices.size(), nj = j.vertices.size();
    const double reach = i.radius + j.radius;
    if (ni == 1 && nj == 1) {  // disk–disk: the one vertex–vertex pair
      ContactPoint g;
      if (vertex_point(i.vertices[0], i.radius, j.vertices[0], j.radius, reach, Vec2(i.position - j.position), true,
                       g)) {
        g.feature = feature(false, 0, 0, 1);
        emit(g);
      }
      return;
    }
    vertices_against_edges(i, j, false, reach, emit);
    vertices_against_edges(j, i, true, reach, emit);
  }

  template <class Emit>
  void points(const Body& i, const WallBody& w, Emit&& emit) const {
    for (std::size_t k = 0; k < i.vertices.size(); ++k) {
      const Vec2& v = i.vertices[k];
      const double delta = i.radius - (w.inward.dot(v) - w.offset);
      if (!(delta > 0)) continue;
      ContactPoint g;
      g.feature = feature(false, k, 0, 1);
      g.normal = -w.inward;
      g.point = v - (i.radius - 0.5 * delta) * w.inward;
      g.overlap = delta;
      g.fn = s_.k_n * delta;
      g.energy = 0.5 * s_.k_n * delta * delta;
      emit(g);
    }
  }

  // Feature-level neighbour lists (neighbours/feature_lists.hpp). An item
  // names one vertex–edge pair of a body pair: bit 15 set when the vertex
  // belongs to j (the edge to i), bits 8–14 the vertex, bits 0–7 the edge.
  static constexpr bool kFeatureLists = true;
  using NearItem = std::uint16_t;
  static constexpr NearItem near_item(bool vertex_of_j, std::size_t vertex, std::size_t edge) {
    return static_cast<NearItem>((vertex_of_j ? 1u << 15 : 0u) | (static_cast<unsigned>(vertex & 0x7F) << 8) |
                                 static_cast<unsigned>(edge & 0xFF));
  }

  // Every vertex–edge pair of i and j closer than r_i + r_j + margin, in the
  // order points() visits them (vertices of i against edges of j, then the
  // other way; vertex, then edge ascending): add(item) for each. Disk–disk
  // pairs have none (points(i, j, near, emit) does not read the list for them).
  template <class Add>
  void near_features(const Body& i, const Body& j, double margin, Add&& add) const {
    if (i.vertices.size() == 1 && j.vertices.size() == 1) return;
    // A hair more than the margin: round-off in the vertices cannot make a
    // pair at exactly reach + margin come within reach unlisted.
    const double reach = i.radius + j.radius + margin * (1 + 1e-9);
    near_vertices_edges(i, j, false, reach, add);
    near_vertices_edges(j, i, true, reach, add);
  }

  // points(i, j, emit) restricted to the vertex–edge pairs of `near`, a list
  // from near_features() with a margin of at least what the pair's distances
  // have shrunk by since. Each item passes the scan's own tests (cull circle,
  // line, segment distance) in the scan's order, so the points, their order
  // and their bits are those of the full scan.
  template <class Emit>
  void points(const Body& i, const Body& j, std::span<const NearItem> near, Emit&& emit) const {
    const std::size_t ni = i.vertices.size(), nj = j.vertices.size();
    if ((ni == 1 && nj == 1) || (edge_count(ni) > 0 && !i.edges.tangent) ||
        (edge_count(nj) > 0 && !j.edges.tangent) || i.core_reach < 0 || j.core_reach < 0) {
      points(i, j, emit);  // disk–disk, or bodies without the cached frames
      return;
    }
    const double reach = i.radius + j.radius;
    for (const NearItem item : near) {
      const bool vertex_of_j = (item >> 15) != 0;
      const Body& a = vertex_of_j ? j : i;
      const Body& b = vertex_of_j ? i : j;
      const std::size_t k = (item >> 8) & 0x7F, e = item & 0xFF;
      const double cull = b.core_reach + reach;
      const Vec2 v = a.vertices[k];
      if (!((v - b.position).squaredNorm() < cull * cull)) continue;
      if (!(std::abs(line_offset(b.edges.tangent[e], v - b.vertices[e])) < reach)) continue;
      try_vertex_edge(a, b, k, e, edge_count(b.vertices.size()), b.edges[e], vertex_of_j, reach, emit);
    }
  }

  double k_n() const { return s_.k_n; }

  // ContactPoint::branch of a vertex–edge pair: the distance to the segment
  // is smooth within each piece, its Hessian jumps between them.
  static constexpr std::uint8_t kInside = 0, kBeyondStart = 1, kBeyondEnd = 2;

 private:
  // Vertices of `a` against the edges of `b`; vertex_of_j tells whether `a`
  // is body j of the pair (then the normal is flipped to keep i → j).
  template <class Emit>
  void vertices_against_edges(const Body& a, const Body& b, bool vertex_of_j, double reach, Emit& emit) const {
    if (edge_count(b.vertices.size()) == 0) return;
    LocalFrames local;
    scan(a, b, frames_of(b, local), core_reach_of(b), vertex_of_j, reach, emit);
  }

  // b's edge frames: the cached ones, or computed into `local` for a body
  // built without the cache (tests, fuzzers).
  struct LocalFrames {
    std::array<Vec2, kMaxPolygonVertices> tangent;
    std::array<double, kMaxPolygonVertices> length;
  };
  static EdgeFrames frames_of(const Body& b, LocalFrames& local) {
    if (b.edges.tangent) return b.edges;
    edge_frames(b.vertices, local.tangent.data(), local.length.data());
    return {local.tangent.data(), local.length.data()};
  }
  // The largest distance of b's vertices from its position: the cached one,
  // or from the vertices for a body built without the cache.
  static double core_reach_of(const Body& b) {
    if (b.core_reach >= 0) return b.core_reach;
    double c2 = 0;
    for (const Vec2& x : b.vertices) c2 = std::max(c2, (x - b.position).squaredNorm());
    return std::sqrt(c2);
  }

  // Signed distance of V = edge start + w from the edge's line (positive
  // outside): the scan's line test and the feature lists' use the same bits.
  static double line_offset(const Vec2& tangent, const Vec2& w) { return tangent.y() * w.x() - tangent.x() * w.y(); }

  // The scan of vertices_against_edges with b's edge frames and core reach.
  template <class Emit>
  void scan(const Body& a, const Body& b, EdgeFrames f, double core, bool vertex_of_j, double reach,
            Emit& emit) const {
    const std::size_t edges = edge_count(b.vertices.size());
    const double cull = core + reach, cull2 = cull * cull;
    for (std::uint32_t inside = inside_mask(a.vertices, b.position, cull2); inside != 0;) {
      const std::size_t k = take_lowest(inside);
      for (std::uint32_t near = line_mask(a.vertices[k], b.vertices.data(), f.tangent, edges, reach); near != 0;) {
        const std::size_t e = take_lowest(near);
        try_vertex_edge(a, b, k, e, edges, f[e], vertex_of_j, reach, emit);
      }
    }
  }

  // The scan's two filters, as bit masks with no branch (a settled packing's
  // outcomes are as good as random to the branch predictor). inside_mask:
  // bit k set when vertex k is within the cull circle (radius² cull2) about
  // `centre`. line_mask: bit e set when V is within `reach` of edge e's line
  // (|s_e| < reach; the segment distance is at least |s_e|).
  static std::uint32_t inside_mask(std::span<const Vec2> vertices, const Vec2& centre, double cull2) {
    std::uint32_t inside = 0;
    for (std::size_t k = 0; k < vertices.size(); ++k)
      inside |= static_cast<std::uint32_t>((vertices[k] - centre).squaredNorm() < cull2) << k;
    return inside;
  }
  static std::uint32_t line_mask(const Vec2& v, const Vec2* corner, const Vec2* tangent, std::size_t edges,
                                 double reach) {
    std::uint32_t near = 0;
    for (std::size_t e = 0; e < edges; ++e)
      near |= static_cast<std::uint32_t>(std::abs(line_offset(tangent[e], v - corner[e])) < reach) << e;
    return near;
  }
  // The index of the lowest set bit of a non-zero mask, cleared.
  static std::size_t take_lowest(std::uint32_t& mask) {
    const auto k = static_cast<std::size_t>(std::countr_zero(mask));
    mask &= mask - 1;
    return k;
  }

  // Vertex k of a against edge e of b (frame f, of b's `edges`), the line
  // test passed: emits the point if the segment is within reach.
  template <class Emit>
  void try_vertex_edge(const Body& a, const Body& b, std::size_t k, std::size_t e, std::size_t edges,
                       const EdgeFrame& f, bool vertex_of_j, double reach, Emit& emit) const {
    const std::size_t nb = b.vertices.size();
    ContactPoint g;
    if (vertex_edge(a.vertices[k], a.radius, b.vertices[e], b.vertices[e + 1 == nb ? 0 : e + 1], f, b.radius, reach,
                    !vertex_of_j, g)) {
      g.feature = feature(vertex_of_j, k, e, edges);
      emit(g);
    }
  }

  // near_features() for the vertices of `a` against the edges of `b`, by
  // the segment distance, culled by b's core reach (from its vertices).
  // Through scan()'s two masks, then the segment distance only for the edges
  // they leave (the branchy distance for every vertex and edge was two
  // thirds of a law-B rebuild). |s| can exceed the distance by a few ulps (|τ| = 1 up to
  // round-off), far less than the hair in `reach`, so no pair that can come
  // within r_i + r_j + margin is left out.
  template <class Add>
  static void near_vertices_edges(const Body& a, const Body& b, bool vertex_of_j, double reach, Add& add) {
    const std::size_t nb = b.vertices.size(), edges = edge_count(nb);
    if (edges == 0) return;
    LocalFrames local;
    const EdgeFrames frame = frames_of(b, local);
    const double cull = core_reach_of(b) + reach, cull2 = cull * cull;
    const double reach2 = reach * reach;
    for (std::uint32_t inside = inside_mask(a.vertices, b.position, cull2); inside != 0;) {
      const std::size_t k = take_lowest(inside);
      const Vec2 v = a.vertices[k];
      for (std::uint32_t near = line_mask(v, b.vertices.data(), frame.tangent, edges, reach); near != 0;) {
        const std::size_t e = take_lowest(near);
        // The segment distance from the frame: the foot of the
        // perpendicular inside the edge, else the nearer end.
        const Vec2 w = v - b.vertices[e];
        const double u = frame.tangent[e].dot(w), s = line_offset(frame.tangent[e], w);
        const double d2 = u <= 0                 ? w.squaredNorm()
                          : u >= frame.length[e] ? (v - b.vertices[e + 1 == nb ? 0 : e + 1]).squaredNorm()
                                                 : s * s;
        if (d2 < reach2) add(near_item(vertex_of_j, k, e));
      }
    }
  }

  // One vertex–edge pair: V (radius r_v) against the segment [p, q] with
  // frame f (radius r_e), |s| < reach known. vertex_of_i: V belongs to body
  // i. Fills g except its feature.
  bool vertex_edge(const Vec2& v, double r_v, const Vec2& p, const Vec2& q, const EdgeFrame& f, double r_e,
                   double reach, bool vertex_of_i, ContactPoint& g) const {
    const Vec2 w = v - p;
    const Vec2 n = outward(f);
    const double u = f.tangent.dot(w);
    if (!(u > 0 && u < f.length)) {  // beyond an end: the end is the closest point
      g.branch = u > 0 ? kBeyondEnd : kBeyondStart;
      return vertex_point(v, r_v, u > 0 ? q : p, r_e, reach, Vec2(f.length * n), vertex_of_i, g);
    }
    // The foot of the perpendicular: d = |s|, direction V → X = −sign(s) n
    // (−n, the edge's outward normal reversed, also for s = 0).
    const double s = n.dot(w);
    const double d = std::abs(s);
    const Vec2 dir = s < 0 ? n : Vec2(-n);
    fill(v, r_v, r_e, reach, d, dir, vertex_of_i, g);
    return true;
  }

  // V (radius r_v) against the point X (radius r_e). `away` is a direction
  // from X towards V used only if d = 0; vertex_of_i: V belongs to body i.
  bool vertex_point(const Vec2& v, double r_v, const Vec2& x, double r_e, double reach, const Vec2& away,
                    bool vertex_of_i, ContactPoint& g) const {
    const Vec2 dv = x - v;  // from the vertex to its closest point
    const double d2 = dv.squaredNorm();
    if (!(d2 < reach * reach)) return false;
    double d = std::sqrt(d2);
    Vec2 u;  // unit, from V towards X
    if (d2 >= std::numeric_limits<double>::min()) {
      u = dv / d;
    } else if (dv.x() != 0 || dv.y() != 0) {
      // |dv| < ~1e-154: d² is subnormal or 0, and dv / √d² is not a unit
      // vector (found by fuzzing). dv scaled by 2^600 (exact) normalises cleanly.
      const Vec2 scaled = dv * 0x1p600;
      const double length = scaled.norm();
      u = scaled / length;
      d = length * 0x1p-600;
    } else {
      const double al = away.norm();
      u = al > 0 ? Vec2(-away / al) : Vec2(1.0, 0.0);
    }
    fill(v, r_v, r_e, reach, d, u, vertex_of_i, g);
    return true;
  }

  // The point at distance d < reach along the unit direction u (V → X).
  void fill(const Vec2& v, double r_v, double r_e, double reach, double d, const Vec2& u, bool vertex_of_i,
            ContactPoint& g) const {
    const double delta = reach - d;
    g.normal = vertex_of_i ? u : Vec2(-u);
    g.point = v + (0.5 * (d + r_v - r_e)) * u;
    g.overlap = delta;
    g.fn = s_.k_n * delta;
    g.energy = 0.5 * s_.k_n * delta * delta;
  }

  SpheropolygonSettings s_;
};

}  // namespace sprat
