#pragma once
// Intersection of two convex polygons and the paper's contact line.
//
// Algorithm (O(n+m)): O'Rourke, Chien, Olson & Naddor (1982), "A new linear
// algorithm for intersecting convex polygons" — advance one edge of each
// polygon at a time, emitting vertices and boundary crossings in
// counter-clockwise order of the overlap. Fast path (polygons of ≤ 16
// vertices, every vertex–edge sign clear of its rounding bound, i.e. all but
// nearly degenerate contacts): the 2nm signs as bit masks, computed without
// data-dependent branches, give the crossings directly, and the overlap is
// traced from them: the chase's points in the chase's order, from another
// first point (area and centroid differ by rounding), at about half the
// cost (clipping.cpp, matrix_trace).
//
// Robustness: every decision (side of a line, do two edges cross) is an exact
// sign (floating-point filter, exact fallback), evaluated on a symbolically
// perturbed configuration — P shrunk by an infinitesimal homothety about an
// interior point, then Q shifted by an infinitesimal of higher order — so the
// algorithm never meets a degenerate case. What that perturbation means:
//  * interiors disjoint (touching vertex, shared edge from outside) ⇒ empty
//    overlap: area 0, no vertices, no crossings;
//  * otherwise the limit of the perturbed overlap, i.e. the exact P ∩ Q;
//  * a piece of ∂P lying on ∂Q with both polygons on the same side counts as
//    ∂P inside Q (the arcs of the pairing below are those of ∂P ∩ Q, Q closed);
//  * arcs of zero length (two crossings at one point) are dropped; an arc
//    shorter than an ulp is kept, its two crossings then print alike, and
//    the vertex list may repeat a point for the same reason.
// Only the constructed points (crossings, area, centroid) carry rounding; a
// crossing of nearly parallel edges is computed in double-double, and so are
// area and centroid of a thin overlap (a face-to-face contact), whose corners'
// rounding would otherwise be magnified by its aspect ratio. The points are
// constructed about a local origin near the pair, to which both polygons are
// moved exactly (so the refinement is needed for thin overlaps only, not for
// grains far from the coordinate origin). Tested against
// exact arithmetic to 1e-12 of the smaller polygon's area and size.
// No heap, no exceptions, no state: safe to call from any thread.
#include <array>
#include <cstddef>
#include <span>

#include "geometry/vec.hpp"

namespace sprat {

// Largest number of vertices an overlap polygon can have here (n + m for the
// polygons sprat accepts; Voronoi cells stay far below this). Inputs with
// P.size() + Q.size() > kMaxOverlapVertices (or fewer than 3 vertices) give an
// empty overlap.
inline constexpr int kMaxOverlapVertices = 64;
// Largest number of boundary crossings kept. The paper sees 2, 4 or 6, but two
// convex polygons can cross up to 2 min(n, m) times (two rotated copies of a
// decagon cross 20 times), so this is sized to never overflow.
inline constexpr int kMaxCrossings = kMaxOverlapVertices;

struct Overlap {
  double area = 0;                // area of P ∩ Q (0 when they do not overlap)
  Vec2 centroid = Vec2::Zero();   // centroid of P ∩ Q (point of application)
  int vertex_count = 0;
  std::array<Vec2, kMaxOverlapVertices> vertices{};  // CCW
  // Boundary crossings in CCW order along ∂(P ∩ Q), paired so that
  // crossings[2k] starts and crossings[2k+1] ends an arc of ∂P lying inside Q.
  int crossing_count = 0;
  std::array<Vec2, kMaxCrossings> crossings{};
};

// P and Q: convex, CCW, world frame. Never throws; degenerate contacts
// (touching vertex, shared edge) give area 0 or the exact thin overlap.
Overlap intersect_convex(std::span<const Vec2> P, std::span<const Vec2> Q);

// A polygon's vertices as two coordinate arrays and its bounding box: what
// intersect_convex's fast path reads of each polygon. It builds them per
// call; a caller that meets a polygon in several pairs (a grain in a packing
// meets 6–8 candidates per step) builds them once with make_vertex_lanes and
// passes them. x and y hold lane_count(n) values: the n coordinates, padded
// to an even count with a copy of the last vertex.
struct VertexLanes {
  const double* x = nullptr;
  const double* y = nullptr;
  Vec2 lo = Vec2::Zero(), hi = Vec2::Zero();  // bounding box of the vertices
};
constexpr std::size_t lane_count(std::size_t n) { return (n + 1) & ~std::size_t{1}; }
// Fills x[0..lane_count(V.size())) and y[…] from V (non-empty); returns the
// view with the box.
VertexLanes make_vertex_lanes(std::span<const Vec2> V, double* x, double* y);
// The same result, bit for bit, as intersect_convex(P, Q), with P's and Q's
// lanes made by make_vertex_lanes from these vertices.
Overlap intersect_convex(std::span<const Vec2> P, std::span<const Vec2> Q, const VertexLanes& p_lanes,
                         const VertexLanes& q_lanes);

// The paper's contact line C = C1C2 + C3C4 + C5C6 from the paired crossings;
// n = (C_y, −C_x)/|C| then points from P into Q. Returns the zero vector when
// there is no crossing pair (one polygon inside the other), and can be zero
// for a symmetric contact (two bars crossing as a plus sign). Swapping P and
// Q negates C up to rounding (the sum telescopes round ∂(P ∩ Q)), except that
// a boundary piece shared by both polygons counts for the first argument.
Vec2 contact_line(const Overlap& o);

// Intersection of convex P with the half-plane H = {x : n·x ≤ offset}, with the
// crossings paired the same way (arc of ∂P inside H). Used for particle–wall
// contacts; O(n). n is H's outward normal: it points out of H. The contact
// line then lies along H's boundary and (C_y, −C_x)/|C| = −n/|n| points from P
// into H; its length is the chord of P on that boundary. A P vertex exactly on
// the boundary line is decided by the same shrinking of P as above. n need not
// be a unit vector; P with more than kMaxOverlapVertices vertices gives an
// empty overlap.
Overlap intersect_half_plane(std::span<const Vec2> P, const Vec2& n, double offset);

namespace detail {
// A thin overlap's area and centroid are recomputed from double-double
// corners when the estimated error of its centroid (u |x| L / w: the corners'
// rounding, magnified by the aspect ratio L/w) exceeds this fraction of the
// smaller polygon's size. The estimate overshoots: Table-1-like face-to-face
// overlaps came within 1.5e-13 of the size of exact arithmetic with this
// value, 5.2e-14 with 1e-13 (test Clipping.ThinOverlapsAroundTheRefinementThreshold;
// 1e-12 is the tested bound). 1e-13 until session 20 refined 14 % of a
// Table-1 packing's touching pairs, 4e-13 refines 2 %: one Table-1 cycle on
// two threads 7 % faster (README, Performance).
inline constexpr double kRefineThinAbove = 4e-13;

// The two ways intersect_convex computes, exposed for tests and benchmarks.
// The O'Rourke et al. chase: returns false only if it gave up (never seen for
// valid input); intersect_convex then uses the clip below.
bool intersect_convex_chase(std::span<const Vec2> P, std::span<const Vec2> Q, Overlap& out);
// Sutherland–Hodgman clip of P by Q's edges, O(nm): the fallback.
Overlap intersect_convex_clip(std::span<const Vec2> P, std::span<const Vec2> Q);
}  // namespace detail

}  // namespace sprat
