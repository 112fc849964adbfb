// Stability stress suite (issue 4): pathological scenes, each run for both
// contact laws, Chrono style (model × case); then a property test that the
// contact force and torque change continuously (Lipschitz) under small rigid
// motions.
//
// Models: law A (overlap area, bare polygons) and law B (spheropolygon
// vertex–edge potential), each "elastic" (frictionless, undamped) and
// "table1" (Cundall–Strack spring μ = 0.25, k_t = 0.33 k_n, γ_n = 4000 1/s,
// γ_t = 800 1/s — Table 1 of the paper). Integrator gear5.
//
// Law-B grains: the law-A outline eroded by the sweep radius r and swept by r
// (same outline, rounded corners), except where the case is about the core's
// own vertices (nearly coincident vertices: the core is the outline itself,
// and the gaps grow by 2r).
//
// What every run asserts (the bounds are stated here and used below):
//  - nothing throws; every particle coordinate, velocity, angle, angular
//    velocity, force and torque stays finite at every step;
//  - the run did make contact (else the case proves nothing);
//  - walls (held fixed): every centre stays inside the box, and no particle
//    enters a wall by more than half its extent along the wall's normal;
//  - no particle through another: law A — the overlap's mean depth A/|C|
//    (area over contact-line length) stays below `depth_cap` × the thinner
//    body's thickness (its smallest width; 0.5 unless the case starts
//    deeper); law B — the cores never intersect, or never more than at the
//    start (the swept shells overlap, the cores must not: a vertex that
//    crosses the other core's edge is no longer repelled by it, see
//    spheropolygon.hpp);
//  - two free bodies: at the end they are still in contact or separated on
//    the side they came from ((x1 − x0)·n > 0, n the normal of their first
//    contact, from body 0 to body 1);
//  - energy: E = kinetic + elastic (law B: Σ ½ k_n δ², exact; law A, which
//    has no potential: Σ ½ f_n A/|C|, see lib/bench/stability.hpp) never
//    exceeds 1.02 E(0) (kEnergyBound), every model. Law-A cases that start
//    overlapped have no usable E(0); there the kinetic energy must stay below
//    the work bound f_n(0) · diam(O(0)) (see StressCase::overlapped_start).
//
// Δt = dt_factor · √(m_min/k_n) with dt_factor = 0.05 for every case (half
// the paper's 0.1; `sprat bench stability` finds 0.30 for law B and 0.59 for
// law A with gear5 on a dense packing). SPRAT_STRESS_DT_FACTOR overrides it
// for scans. Largest factor of {0.05, 0.075, 0.1, 0.15, 0.2, 0.3, 0.45,
// 0.6, 0.9} up to which the case passed (measured):
//
//   case                              A_elastic A_table1 B_elastic B_table1
//   slender_20_1_end_on_face             0.9      0.9      0.3      0.6
//   slender_20_1_in_box                  0.6      0.9      0.2      0.3
//   needle_tip_on_needle                 0.9      0.9      0.2      0.3
//   needle_falls_on_needle               0.9      0.9      0.45     0.45
//   needles_in_box                       0.3      0.45     0.15     0.3
//   near_coincident_vertex_on_face       0.9      0.9      0.2      0.45
//   near_coincident_vertex_on_vertex     0.9      0.9      0.15     0.2
//   near_coincident_vertex_on_wall       0.9      0.9      0.2      0.3
//   parallel_faces_flush_impact          0.15     0.3      0.075    0.15
//   parallel_faces_stack_in_box          0.15     0.2      0.075    0.1
//   vertex_on_vertex_squares             0.9      0.9      0.1      0.2
//   vertex_on_vertex_triangles           0.9      0.9      0.075    0.3
//   four_point_corner_through_bar        0.9      0.9       -        -
//   four_point_bars_end_through          0.9      0.9       -        -
//   six_point_hexagram                   0.9      0.9       -        -
//   overlap_50_percent                   0.9      0.9      0.1      0.3
//   overlap_50_percent_area               -        -       0.1      0.15
//   mass_ratio_1000_light_hits_heavy     0.9      0.9      0.45     0.9
//   mass_ratio_1000_sandwich_on_wall     0.6      0.45     0.3      0.3
//   stiff_kn_x100_hexagons               0.9      0.9      0.3      0.3
//   stiff_kn_x100_in_box                 0.9      0.9      0.45     0.6
//   impact_10ms_hexagons                 0.9      0.9      0.2      0.2
//   impact_10ms_corner_on_wall           0.9      0.9      0.3      0.45
//   impact_10ms_needle_on_wall           0.9      0.9      0.45     0.45
//
// The first assertion to fail is the 2 % energy bound (the O(Δt²) error of
// contact onset and release, largest where a face contact of law B switches
// on 4 vertex–edge points at once), except in overlap_50_percent_area (law
// B with its cores overlapping at the start, outside the law's range): its
// cores' overlap grows from 0.2 (table1) and the bodies pass through each
// other from 0.3, with the energy already ×2.9. Non-finite values and
// particles through walls appear from 0.6 (law B sandwich: the light grain
// between a wall and the heavy one has 4 points on it, ωΔt beyond gear5's
// limit). Observed at 0.05 (printed by each run):
//  - law A, frictionless and undamped, destroys energy in corner–corner
//    impacts, converged in Δt (same to 4 digits at 0.05, 0.02, 0.005):
//    triangles tip to tip −42 %, hexagons vertex first at 10 m/s −12 %;
//    the symmetric squares corner on corner lose nothing;
//  - law A's stiffness scales with the contact width (k_n w/L_c): a needle's
//    tip (w = 0.1 mm, L_c = 2R = 1.1 mm against a wall) is 11 × softer than
//    k_n and at 10 m/s enters the wall by 86 µm, 0.86 × its width (0.9 % of
//    its length); two needles side by side are 18 × stiffer than k_n, so
//    √(m_min/k_n) understates their frequency by √18 ≈ 4;
//  - law B: largest energy error 0.9 % (near_coincident_vertex_on_vertex:
//    each split corner is seen by three edges and offers two vertices);
//  - every two-body case ends apart on its own side, including the
//    overlapped starts (4- and 6-crossing law-A contacts, 50 % overlaps).
#include "shapes.hpp"
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "bench/stability.hpp"
#include "contact_models/composed_law.hpp"
#include "contact_models/damping/viscous.hpp"
#include "contact_models/overlap_area/overlap_area.hpp"
#include "contact_models/spheropolygon/spheropolygon.hpp"
#include "contact_models/tangential/cundall_strack.hpp"
#include "geometry/clipping.hpp"
#include "geometry/polygon.hpp"
#include "geometry/spheropolygon.hpp"
#include "world/world.hpp"

using namespace sprat;

namespace {

constexpr double kN = 1.6e8;  // k_n (N/m), Table 1
constexpr double kPi = std::numbers::pi;
constexpr double kSquare = 0.008;  // side of the squares (m); ℓ = 1 cm

// ---------------------------------------------------------------------------
// Shapes (body frame: about the origin, CCW).

std::vector<Vec2> rect(double w, double h) { return {{-w / 2, -h / 2}, {w / 2, -h / 2}, {w / 2, h / 2}, {-w / 2, h / 2}}; }

std::vector<Vec2> place(const std::vector<Vec2>& body, Vec2 centre, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  std::vector<Vec2> v;
  for (const Vec2& p : body) v.emplace_back(centre.x() + c * p.x() - s * p.y(), centre.y() + s * p.x() + c * p.y());
  return v;
}

// A square whose corner (a/2, a/2) is split into two vertices `gap` apart.
std::vector<Vec2> split_corner_square(double a, double gap) {
  return {{-a / 2, -a / 2}, {a / 2, -a / 2}, {a / 2, a / 2 - gap}, {a / 2 - gap, a / 2}, {-a / 2, a / 2}};
}

// The convex polygon eroded by r (each edge moved inward by r).
std::vector<Vec2> erode(const std::vector<Vec2>& poly, double r) {
  std::vector<Vec2> out = poly, next;
  const std::size_t n = poly.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 e = poly[(k + 1) % n] - poly[k];
    const Vec2 nrm = Vec2(e.y(), -e.x()) / e.norm();  // outward
    const double limit = nrm.dot(poly[k]) - r;
    next.clear();
    for (std::size_t a = 0, m = out.size(); a < m; ++a) {
      const Vec2& p = out[a];
      const Vec2& q = out[(a + 1) % m];
      const double sp = nrm.dot(p) - limit, sq = nrm.dot(q) - limit;
      if (sp <= 0) next.push_back(p);
      if ((sp < 0 && sq > 0) || (sp > 0 && sq < 0)) next.push_back(p + (sp / (sp - sq)) * (q - p));
    }
    out.swap(next);
  }
  return out;
}

// Smallest width of a convex polygon (over its edge directions).
double thickness(const std::vector<Vec2>& v) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = v.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 e = v[(k + 1) % n] - v[k];
    const Vec2 nrm = Vec2(-e.y(), e.x()) / e.norm();
    double w = 0;
    for (const Vec2& p : v) w = std::max(w, std::abs(nrm.dot(p - v[k])));
    best = std::min(best, w);
  }
  return best;
}

// ---------------------------------------------------------------------------
// Cases.

struct BodySpec {
  std::vector<Vec2> outline;  // law-A polygon, body frame
  Vec2 centre = Vec2::Zero();
  double angle = 0;
  Vec2 velocity = Vec2::Zero();
  double spin = 0;
  double radius_b = 0;      // law-B sweep radius (m)
  bool erode_for_b = true;  // law B: core = outline eroded by r (else the outline itself)
};

struct StressCase {
  std::string name;
  std::vector<BodySpec> bodies;
  std::optional<std::array<double, 4>> walls;  // held walls {left, right, bottom, top}
  double k_n = kN;
  double dt_factor = 0.05;
  double max_time = 0.01;         // s
  bool until_separated = false;   // two free bodies: stop 20 steps after they part
  double depth_cap = 0.5;         // law A: overlap depth / thinner thickness
  // Starts overlapped. Law A then has no usable E(0) (no potential; A/|C| is
  // undefined when the contact line cancels), so its bound is on the kinetic
  // energy: KE ≤ f_n(0) · diam(O(0)), the work of the initial force over the
  // size of the initial overlap (the area, hence f_n, falls as they part).
  // Law B keeps its exact E(0) and the default bound.
  bool overlapped_start = false;
};

StressCase named(std::string name) {
  StressCase c;
  c.name = std::move(name);
  return c;
}

// Largest E(t)/E(0) allowed (every model; overlapped law-A starts: see above).
constexpr double kEnergyBound = 1.02;

struct Model {
  std::string name, law;
  bool dissipative;
};

const std::vector<Model>& models() {
  static const std::vector<Model> m = {{"A_elastic", "overlap_area", false},
                                       {"A_table1", "overlap_area", true},
                                       {"B_elastic", "spheropolygon", false},
                                       {"B_table1", "spheropolygon", true}};
  return m;
}

BodySpec body(std::vector<Vec2> outline, Vec2 centre, double angle, Vec2 velocity = Vec2::Zero(), double spin = 0,
              double radius_b = 0.0004) {
  BodySpec b;
  b.outline = std::move(outline);
  b.centre = centre;
  b.angle = angle;
  b.velocity = velocity;
  b.spin = spin;
  b.radius_b = radius_b;
  return b;
}

// Random velocities (|v_x|, |v_y| ≤ v) and spins (≤ w) for a box of bodies.
void shake(std::vector<BodySpec>& bodies, double v, double w, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (BodySpec& b : bodies) {
    b.velocity = Vec2(v * u(rng), v * u(rng));
    b.spin = w * u(rng);
  }
}

// Every case for law `law` (the geometry of a few depends on it).
std::vector<StressCase> cases(const std::string& law) {
  const bool b = law == "spheropolygon";
  const double a = kSquare;
  std::vector<StressCase> out;

  // Slender 20:1 bars (20 × 1 mm; law B r = 0.15 mm). The end of a falling,
  // spinning bar strikes the face of a bar at rest.
  {
    const double L = 0.02, t = 0.001, th = 1.2, rb = 1.5e-4;
    const double cy = t / 2 + 1e-4 + (L / 2) * std::sin(th) + (t / 2) * std::cos(th);
    StressCase c = named("slender_20_1_end_on_face");
    c.bodies = {body(rect(L, t), {0, 0}, 0, {0, 0}, 0, rb),
                body(rect(L, t), {0.006 + (L / 2) * std::cos(th), cy}, th, {0, -1}, 10, rb)};
    c.until_separated = true;
    c.max_time = 0.02;
    out.push_back(c);
  }
  // Four slender bars shaken in a 30 mm box: bar–bar and bar–wall contacts
  // of every kind (ends, faces, flat landings).
  {
    const double L = 0.02, t = 0.001, rb = 1.5e-4;
    StressCase c = named("slender_20_1_in_box");
    c.bodies = {body(rect(L, t), {0, -0.009}, 0.1, {}, 0, rb), body(rect(L, t), {0, -0.003}, -0.1, {}, 0, rb),
                body(rect(L, t), {0, 0.003}, 0.05, {}, 0, rb), body(rect(L, t), {0, 0.009}, 0, {}, 0, rb)};
    shake(c.bodies, 1.0, 30, 11);
    c.walls = std::array<double, 4>{-0.015, 0.015, -0.015, 0.015};
    c.max_time = 0.02;
    out.push_back(c);
  }
  // Needles 100:1 (10 × 0.1 mm; law B r = 0.02 mm): tip first onto the
  // middle of a needle at rest, slightly tilted.
  {
    const double L = 0.01, t = 1e-4, rb = 2e-5, th = kPi / 2 + 0.02;
    const double cy = t / 2 + 5e-5 + (L / 2) * std::abs(std::sin(th)) + (t / 2) * std::abs(std::cos(th));
    StressCase c = named("needle_tip_on_needle");
    c.bodies = {body(rect(L, t), {0, 0}, 0, {0, 0}, 0, rb), body(rect(L, t), {0.001, cy}, th, {0, -1}, 0, rb)};
    c.until_separated = true;
    c.max_time = 0.01;
    out.push_back(c);
  }
  // A needle falling almost flat (0.3 rad, spinning) onto a needle: corner on
  // face, then long nearly parallel edges.
  {
    const double L = 0.01, t = 1e-4, rb = 2e-5, th = -0.3;
    const double cy = t / 2 + 5e-5 + (L / 2) * std::sin(-th) + (t / 2) * std::cos(th);
    StressCase c = named("needle_falls_on_needle");
    c.bodies = {body(rect(L, t), {0, 0}, 0, {0, 0}, 0, rb), body(rect(L, t), {0.002, cy}, th, {0, -1}, 5, rb)};
    c.until_separated = true;
    c.max_time = 0.01;
    out.push_back(c);
  }
  // Four needles shaken in a 12 mm box.
  {
    const double L = 0.01, t = 1e-4, rb = 2e-5;
    StressCase c = named("needles_in_box");
    c.bodies = {body(rect(L, t), {0, -0.0045}, 0.05, {}, 0, rb), body(rect(L, t), {0, -0.0015}, -0.05, {}, 0, rb),
                body(rect(L, t), {0, 0.0015}, 0.02, {}, 0, rb), body(rect(L, t), {0, 0.0045}, 0, {}, 0, rb)};
    shake(c.bodies, 1.0, 30, 12);
    c.walls = std::array<double, 4>{-0.006, 0.006, -0.006, 0.006};
    c.max_time = 0.01;
    out.push_back(c);
  }
  // Nearly coincident vertices: a square whose corner is split into two
  // vertices 1e-9 ℓ = 1e-11 m apart, split corner first (rotated 5π/4: it
  // points down). Law B keeps the split vertices in its core.
  const double split = 1e-11;
  const double corner = a / std::sqrt(2.0);  // centre-to-corner distance
  const double extra = b ? 2 * 4e-4 : 0.0;   // law B: the outline grows by r on each body
  {
    StressCase c = named("near_coincident_vertex_on_face");
    BodySpec top = body(split_corner_square(a, split), {0.001, 0.002 + corner + 1e-4 + extra}, 5 * kPi / 4, {0, -1});
    top.erode_for_b = false;
    c.bodies = {body(rect(0.02, 0.004), {0, 0}, 0), top};
    c.until_separated = true;
    out.push_back(c);
  }
  {
    StressCase c = named("near_coincident_vertex_on_vertex");
    BodySpec bottom = body(split_corner_square(a, split), {0, 0}, kPi / 4);  // split corner up
    BodySpec top = body(split_corner_square(a, split), {1e-11, 2 * corner + 1e-4 + extra}, 5 * kPi / 4, {0, -1});
    bottom.erode_for_b = top.erode_for_b = false;
    c.bodies = {bottom, top};
    c.until_separated = true;
    out.push_back(c);
  }
  {
    StressCase c = named("near_coincident_vertex_on_wall");
    BodySpec sq = body(split_corner_square(a, split), {0, corner + 1e-4 + extra / 2}, 5 * kPi / 4, {0.1, -1});
    sq.erode_for_b = false;
    c.bodies = {sq};
    c.walls = std::array<double, 4>{-0.01, 0.01, 0, 0.02};
    c.max_time = 0.002;
    out.push_back(c);
  }
  // Parallel edges: two aligned squares face to face, corners exactly level
  // (the top and bottom edges of both lie on the same lines).
  {
    StressCase c = named("parallel_faces_flush_impact");
    c.bodies = {body(rect(a, a), {0, 0}, 0, {0.5, 0}), body(rect(a, a), {a + 1e-4, 0}, 0, {-0.5, 0})};
    c.until_separated = true;
    out.push_back(c);
  }
  // A stack of two squares exactly as wide as the box: every face flush with
  // a wall or the other square (zero overlap, collinear edges), the top one
  // pressed down at 0.2 m/s.
  {
    StressCase c = named("parallel_faces_stack_in_box");
    c.bodies = {body(rect(a, a), {0, a / 2}, 0), body(rect(a, a), {0, 3 * a / 2}, 0, {0, -0.2})};
    c.walls = std::array<double, 4>{-a / 2, a / 2, 0, 3 * a};
    c.max_time = 0.003;
    out.push_back(c);
  }
  // Vertex on vertex: squares turned by π/4, corners meeting exactly on the
  // line of centres; triangles tip to tip, offset by 1e-4 ℓ, spinning.
  {
    StressCase c = named("vertex_on_vertex_squares");
    c.bodies = {body(rect(a, a), {0, 0}, kPi / 4, {0.5, 0}), body(rect(a, a), {2 * corner + 1e-4, 0}, kPi / 4, {-0.5, 0})};
    c.until_separated = true;
    out.push_back(c);
  }
  {
    const double R = 0.005;
    StressCase c = named("vertex_on_vertex_triangles");
    c.bodies = {body(test::regular_polygon(3, R), {0, 0}, 0, {0.5, 0}, 5),
                body(test::regular_polygon(3, R), {2 * R + 1e-4, 1e-6}, kPi, {-0.5, 0}, -5)};
    c.until_separated = true;
    out.push_back(c);
  }
  // Law A's 4- and 6-crossing contacts (the contact line has 2 or 3 pieces;
  // law B has no such notion, its counterpart is the many vertex–edge points
  // of the cases above). They start overlapped, at rest.
  if (!b) {
    {
      // A square's corner poked 0.2 mm through a 1 mm bar: 4 crossings;
      // C = C1C2 + C3C4 points along the bar, n up (into the square).
      StressCase c = named("four_point_corner_through_bar");
      c.bodies = {body(rect(0.02, 0.001), {0, 0}, 0), body(rect(a, a), {0.001, -0.0007 + corner}, kPi / 4)};
      c.until_separated = true;
      c.depth_cap = 0.9;  // starts with A/|C| = 0.7 of the bar's thickness
      c.overlapped_start = true;
      out.push_back(c);
    }
    {
      // A bar's flat end through another bar (both 1 mm thick): the two
      // pieces of the contact line cancel (C = 0) and the normal falls back
      // to the line of centres (offset by 3 mm, so it is defined).
      StressCase c = named("four_point_bars_end_through");
      c.bodies = {body(rect(0.02, 0.001), {0, 0}, 0), body(rect(0.02, 0.001), {0.003, 0.0103}, kPi / 2)};
      c.until_separated = true;
      c.depth_cap = std::numeric_limits<double>::infinity();  // C = 0 at the start: A/|C| undefined
      c.overlapped_start = true;
      out.push_back(c);
    }
    {
      // Star of David: two triangles, one turned by π, centres offset by
      // (0.3, 0.2) mm: 6 crossings, C = C1C2 + C3C4 + C5C6 ≈ 0.
      StressCase c = named("six_point_hexagram");
      c.bodies = {body(test::regular_polygon(3, 0.005), {0, 0}, 0),
                  body(test::regular_polygon(3, 0.005), {0.0003, 0.0002}, kPi)};
      c.until_separated = true;
      c.depth_cap = std::numeric_limits<double>::infinity();  // C ≈ 0 at the start
      c.overlapped_start = true;
      out.push_back(c);
    }
  }
  // 50 % overlap at the start, at rest. Law A: two squares offset by half a
  // side (and slightly turned): half of each area overlaps. Law B: the swept
  // shells overlap by half the reach r_i + r_j (δ = r), cores apart — the
  // law's own measure of overlap (a law-B overlap of half the AREA puts
  // vertices deep inside the other core, beyond the law's reach).
  {
    StressCase c = named("overlap_50_percent");
    if (b)
      c.bodies = {body(rect(a, a), {0, 0}, 0), body(rect(a, a), {a - 4e-4, 2e-4}, 0)};
    else
      c.bodies = {body(rect(a, a), {0, 0}, 0), body(rect(a, a), {a / 2, 2e-4}, 0.01)};
    c.until_separated = true;
    c.depth_cap = 0.6;  // law A starts at A/|C| = 0.5 of the side
    c.overlapped_start = true;
    out.push_back(c);
  }
  // Law B, 50 % of the AREA: the cores overlap by 2.2e-5 m² at the start and
  // vertices lie deep inside the other core, out of the law's reach; the
  // vertex–edge pairs near the edges still push the bodies apart (measured:
  // they part on their own sides, energy conserved to 2.5e-3); asserted: the
  // cores' overlap never grows, the energy bound, their sides.
  if (b) {
    StressCase c = named("overlap_50_percent_area");
    c.bodies = {body(rect(a, a), {0, 0}, 0), body(rect(a, a), {a / 2, 2e-4}, 0.01)};
    c.until_separated = true;
    c.overlapped_start = true;
    out.push_back(c);
  }
  // Mass ratio 1:1000: a square of side a/√1000 (0.25 mm; law B r = 0.0126
  // mm) strikes a resting square corner first; then the heavy square, at 0.5
  // m/s, squeezes the light one against the bottom wall.
  {
    const double s = a / std::sqrt(1000.0), rs = 0.05 * s;
    StressCase c = named("mass_ratio_1000_light_hits_heavy");
    c.bodies = {body(rect(a, a), {0, 0}, 0), body(rect(s, s), {a / 2 + s + 5e-5, 0.001}, 0.3, {-1, 0}, 20, rs)};
    c.until_separated = true;
    out.push_back(c);
  }
  {
    const double s = a / std::sqrt(1000.0), rs = 0.05 * s;
    StressCase c = named("mass_ratio_1000_sandwich_on_wall");
    c.bodies = {body(rect(s, s), {0, s / 2}, 0, {}, 0, rs), body(rect(a, a), {0.001, s + a / 2 + 5e-5}, 0, {0, -0.5})};
    c.walls = std::array<double, 4>{-0.01, 0.01, 0, 0.03};
    c.max_time = 0.001;
    out.push_back(c);
  }
  // k_n × 100: an oblique, spinning hexagon impact and four hexagons shaken in a box.
  {
    const double R = 0.005;
    StressCase c = named("stiff_kn_x100_hexagons");
    c.k_n = 100 * kN;
    c.bodies = {body(test::regular_polygon(6, R), {0, 0}, 0.1, {1.0, 0.2}, 30),
                body(test::regular_polygon(6, R), {0.0112, 0.004}, 0.4, {-0.5, 0.0}, -20)};
    c.until_separated = true;
    out.push_back(c);
  }
  {
    const double R = 0.005;
    StressCase c = named("stiff_kn_x100_in_box");
    c.k_n = 100 * kN;
    c.bodies = {body(test::regular_polygon(6, R), {-0.006, -0.006}, 0), body(test::regular_polygon(6, R), {0.006, -0.006}, 0.3),
                body(test::regular_polygon(6, R), {-0.006, 0.006}, 0.2), body(test::regular_polygon(6, R), {0.006, 0.006}, 0.5)};
    shake(c.bodies, 1.0, 20, 13);
    c.walls = std::array<double, 4>{-0.012, 0.012, -0.012, 0.012};
    c.max_time = 0.005;
    out.push_back(c);
  }
  // Impacts at 10 m/s: hexagons vertex first head on (spinning), a square
  // corner first into a wall, a needle tip first into a wall.
  {
    const double R = 0.005;
    StressCase c = named("impact_10ms_hexagons");
    c.bodies = {body(test::regular_polygon(6, R), {0, 0}, 0, {5, 0}, 50),
                body(test::regular_polygon(6, R), {2 * R + 5e-4, 0.001}, 0.02, {-5, 0}, -50)};
    c.until_separated = true;
    out.push_back(c);
  }
  {
    StressCase c = named("impact_10ms_corner_on_wall");
    c.bodies = {body(rect(a, a), {0, corner + 2e-4}, kPi / 4 + 0.05, {1, -10}, 0)};
    c.walls = std::array<double, 4>{-0.02, 0.02, 0, 0.04};
    c.max_time = 0.001;
    out.push_back(c);
  }
  {
    const double L = 0.01, t = 1e-4, rb = 2e-5, th = kPi / 2 + 0.05;
    StressCase c = named("impact_10ms_needle_on_wall");
    c.bodies = {body(rect(L, t), {0, L / 2 + 2e-4}, th, {0, -10}, 0, rb)};
    c.walls = std::array<double, 4>{-0.01, 0.01, 0, 0.02};
    c.max_time = 0.0005;
    out.push_back(c);
  }
  return out;
}

// ---------------------------------------------------------------------------
// The run and its checks.

struct RunResult {
  bool finite = true, touched = false;
  std::string first_bad;
  double energy0 = 0, energy_max = 0, energy_end = 0;
  double kinetic_max = 0, work_bound = 0;  // overlapped law-A starts: max KE and f_n(0) · diam(O(0))
  double depth_max = 0;          // law A: max (A/|C|) / thinner thickness over pairs
  double core_overlap0 = 0, core_overlap_max = 0;  // law B: core–core overlap area at the start, largest
  double wall_depth_max = 0;     // max wall penetration / the body's extent along the wall normal
  bool centres_inside = true;
  bool end_touching = false;
  double end_side = 0;           // (x1 − x0)·n_first at the end (two bodies)
  std::uint64_t steps = 0;
  double dt = 0;
};


double override_factor(double factor) {
  if (const char* s = std::getenv("SPRAT_STRESS_DT_FACTOR")) return std::atof(s);
  return factor;
}

Scene build_scene(const StressCase& c, const Model& m, std::vector<double>& thick) {
  const bool b = m.law == "spheropolygon";
  Scene s = test::bare_scene(m.law, "gear5", 1e-6, c.k_n);
  if (m.dissipative) {
    s.contact.tangential = "cundall_strack";
    s.contact.mu = 0.25;
    s.contact.k_t = 0.33 * c.k_n;
    s.contact.gamma_n = 4000;
    s.contact.gamma_t = 800;
  }
  s.integrator.dt_factor = override_factor(c.dt_factor);
  if (c.walls) {
    s.walls.enabled = true;
    s.walls.position = *c.walls;
  }
  thick.clear();
  for (const BodySpec& bs : c.bodies) {
    ParticleSpec p;
    const std::vector<Vec2> core = !b ? bs.outline : bs.erode_for_b ? erode(bs.outline, bs.radius_b) : bs.outline;
    p.vertices = place(core, bs.centre, bs.angle);
    p.radius = b ? bs.radius_b : 0.0;
    p.velocity = bs.velocity;
    p.angular_velocity = bs.spin;
    s.particles.push_back(p);
    thick.push_back(thickness(core) + 2 * p.radius);
  }
  return s;
}

RunResult run_case(const StressCase& c, const Model& m) {
  RunResult r;
  const bool b = m.law == "spheropolygon";
  std::vector<double> thick;
  const Scene scene = build_scene(c, m, thick);
  World w = World::from_scene(scene);
  if (w.has_walls()) {
    w.walls().hold_all(true);
    w.initialise();
  }
  r.dt = w.dt();
  const Particles& P = w.particles();
  const std::size_t n = P.size();
  r.energy0 = r.energy_max = stability_energy(w, scene.contact);
  if (c.overlapped_start && !b) {
    for (const PairContact& pc : w.contacts().pairs()) {
      if (!pc.state.touching) continue;
      const Overlap o = intersect_convex(P.world_vertices(pc.i), P.world_vertices(pc.j));
      double diam = 0;
      for (int p = 0; p < o.vertex_count; ++p)
        for (int q = 0; q < p; ++q) diam = std::max(diam, (o.vertices[p] - o.vertices[q]).norm());
      r.work_bound += pc.state.fn * diam;
    }
  }
  Vec2 n_first = Vec2::Zero();
  auto pair01 = [&]() -> const ContactState* {
    for (const PairContact& pc : w.contacts().pairs())
      if (pc.i == 0 && pc.j == 1) return &pc.state;
    return nullptr;
  };
  auto observe = [&] {
    if (const std::string bad = non_finite(w); !bad.empty() && r.finite) {
      r.finite = false;
      r.first_bad = bad + " at step " + std::to_string(w.steps());
    }
    // Overlaps between bodies.
    for (const PairContact& pc : w.contacts().pairs()) {
      if (pc.state.touching) r.touched = true;
      if (!b) {
        if (!pc.state.touching) continue;
        const Overlap o = intersect_convex(P.world_vertices(pc.i), P.world_vertices(pc.j));
        const double chord = contact_line(o).norm();
        const double depth = chord > 0 ? o.area / chord : std::numeric_limits<double>::infinity();
        r.depth_max = std::max(r.depth_max, depth / std::min(thick[pc.i], thick[pc.j]));
      } else if (P.world_vertices(pc.i).size() >= 3 && P.world_vertices(pc.j).size() >= 3) {
        r.core_overlap_max =
            std::max(r.core_overlap_max, intersect_convex(P.world_vertices(pc.i), P.world_vertices(pc.j)).area);
      }
    }
    // Walls: centres inside, penetration of the deepest point.
    if (w.has_walls()) {
      for (const ContactState& s : w.contacts().walls()) r.touched |= s.touching;
      for (std::size_t i = 0; i < n; ++i)
        for (int k = 0; k < kWallCount; ++k) {
          const Vec2 in = Walls::inward_normal(k);
          const double off = w.walls().offset(k);
          if (in.dot(P.position[i]) <= off) r.centres_inside = false;
          // Depth of the deepest point, over the body's extent along the
          // wall normal (a needle tip first into a wall may enter by about
          // its width; through the wall means by its length).
          double deepest = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
          for (const Vec2& v : P.world_vertices(i)) {
            deepest = std::max(deepest, off - (in.dot(v) - P.sweep_radius(i)));
            lo = std::min(lo, in.dot(v)), hi = std::max(hi, in.dot(v));
          }
          r.wall_depth_max = std::max(r.wall_depth_max, deepest / (hi - lo + 2 * P.sweep_radius(i)));
        }
    }
    if (const ContactState* s = pair01(); s && s->touching && n_first == Vec2::Zero()) n_first = s->normal;
    const double e = stability_energy(w, scene.contact);
    r.energy_max = std::max(r.energy_max, e);
    r.energy_end = e;
    r.kinetic_max = std::max(r.kinetic_max, P.kinetic_energy());
  };
  observe();
  r.core_overlap0 = r.core_overlap_max;
  const auto max_steps = static_cast<std::uint64_t>(std::ceil(c.max_time / w.dt()));
  int apart = -1;  // steps since the two bodies parted (until_separated)
  for (std::uint64_t k = 0; k < max_steps && r.finite; ++k) {
    w.step();
    observe();
    if (c.until_separated) {
      const ContactState* s = pair01();
      const bool touching = s && s->touching;
      if (touching) apart = -1;
      else if (n_first != Vec2::Zero() && apart < 0) apart = 0;
      else if (apart >= 0 && ++apart >= 20) break;
    }
  }
  r.steps = w.steps();
  if (n == 2 && !w.has_walls()) {
    const ContactState* s = pair01();
    r.end_touching = s && s->touching;
    r.end_side = (P.position[1] - P.position[0]).dot(n_first);
  }
  return r;
}

struct StressParam {
  Model model;
  StressCase c;
};

std::vector<StressParam> all_params() {
  std::vector<StressParam> out;
  for (const Model& m : models())
    for (const StressCase& c : cases(m.law)) out.push_back({m, c});
  return out;
}

// Failure messages name the run instead of dumping its bytes.
[[maybe_unused]] void PrintTo(const StressParam& p, std::ostream* os) { *os << p.model.name << " " << p.c.name; }

class Stress : public ::testing::TestWithParam<StressParam> {};

}  // namespace

TEST_P(Stress, NoNaNNoPassThroughEnergyBounded) {
  const Model& m = GetParam().model;
  const StressCase& c = GetParam().c;
  const bool b = m.law == "spheropolygon";
  RunResult r;
  ASSERT_NO_THROW(r = run_case(c, m));
  const double bound = kEnergyBound;
  std::printf("%-34s %-10s dt %.3e x %6llu: E_max/E0 %.4f (bound %.2f), E_end/E0 %.4f, KE_max/work bound %.3g, "
              "depth/thickness %.3g, core overlap %.2g, wall depth/extent %.3g, end %s\n",
              c.name.c_str(), m.name.c_str(), r.dt, static_cast<unsigned long long>(r.steps), r.energy_max / r.energy0,
              bound, r.energy_end / r.energy0, r.work_bound > 0 ? r.kinetic_max / r.work_bound : 0.0, r.depth_max, r.core_overlap_max, r.wall_depth_max,
              c.bodies.size() == 2 && !c.walls ? (r.end_touching ? "touching" : (r.end_side > 0 ? "apart, own side" : "apart, PASSED THROUGH"))
                                               : "-");
  EXPECT_TRUE(r.finite) << r.first_bad;
  EXPECT_TRUE(r.touched) << "no contact ever: the case tests nothing";
  EXPECT_TRUE(r.centres_inside) << "a particle left the box";
  EXPECT_LT(r.wall_depth_max, 0.5) << "a particle went more than half its extent into a wall";
  if (b) {
    EXPECT_LE(r.core_overlap_max, r.core_overlap0) << "law-B cores intersected (deeper than at the start)";
  } else {
    if (std::isfinite(c.depth_cap)) {
      EXPECT_LT(r.depth_max, c.depth_cap) << "overlap deeper than the cap";
    }
  }
  if (c.overlapped_start && !b) {
    EXPECT_GT(r.work_bound, 0.0);
    EXPECT_LE(r.kinetic_max, r.work_bound) << "released more than f_n(0) · diam(O(0))";
  } else {
    EXPECT_LE(r.energy_max, bound * r.energy0);
  }
  if (c.bodies.size() == 2 && !c.walls) {
    EXPECT_TRUE(r.end_touching || r.end_side > 0) << "the bodies passed through each other";
  }
}

INSTANTIATE_TEST_SUITE_P(Pathological, Stress, ::testing::ValuesIn(all_params()),
                         [](const ::testing::TestParamInfo<StressParam>& p) {
                           return p.param.model.name + "_" + p.param.c.name;
                         });

// ---------------------------------------------------------------------------
// Property: the contact force and torque are Lipschitz in the configuration.
//
// Two touching bodies; body j is moved by a random rigid motion (translation
// u, rotation θ about its centre) with ε = |u| + |θ| R_j = 1e-8 × 5 mm
// (R_j: its largest vertex distance, so no point of j moves by more than
// ε). Force F and torque T on j (about its centre) are evaluated by the
// law's interact() before and after; asserted: |ΔF| ≤ L_F ε and
// |ΔT| ≤ L_T ε + a round-off floor of 1e-11 k_n × 5 mm (× 5 mm for the
// torque), with L from the geometry of the two configurations (the larger):
//
// Law A (F = f_n n, f_n = k_n A/L_c, n ⟂ the contact line C):
//   |ΔA| ≤ per(O) ε (the boundary of the overlap O moves by ≤ ε), so
//   |Δf_n| ≤ (k_n/L_c) per(O) ε — the brief's k_n·chord/L_c, with the
//   whole perimeter as the chord length that can move;
//   |Δn| ≤ 2|ΔC|/|C| and each crossing of C slides by ≤ ε/sin α along the
//   fixed edge (α the angle between the crossing edges), so
//   f_n |Δn| ≤ (k_n/L_c) (2A/|C|) Σ_k 1/sin α_k ε;
//   L_F = (k_n/L_c) [per(O) + (2A/|C|) Σ_k 1/sin α_k];
//   the centroid c moves by ≤ per(O) diam(O) ε / A, so
//   L_T = (k_n/L_c) per(O) diam(O) + f_n + ρ L_F, ρ = max_{x∈O} |x − x_j|.
// Law B (per vertex–edge point: f = k_n δ N, δ = r_i + r_j − d):
//   |Δδ| ≤ ε and |ΔN| ≤ 2ε/d, so L_F = k_n Σ_p (1 + 2δ_p/d_p) over the
//   points of either configuration (matched by feature; a point that
//   appears or vanishes has δ ≤ ε); the point of application moves by
//   ≤ ε (2.5 + |r_i − r_j|/d_p), so
//   L_T = k_n Σ_p [δ_p (3.5 + |r_i − r_j|/d_p) + ρ_p (1 + 2δ_p/d_p)].
// Both bounds are first order in ε (second-order terms are ~ε/size ≈ 1e-8
// of them). They are not vacuous: the median of L_F ε/|F| is asserted
// below 1e-3 in every family (measured 1e-6 … 1e-4), so a jump of the
// force by more than 0.1 % of itself (a normal that flips, a point counted
// once then twice, a fallback that switches in) would fail the test in
// most configurations. They diverge only where the law is singular:
// C → 0 (law A's normal then falls back to the line of centres), d → 0
// (law B's vertex on the other core's edge); such configurations are
// counted and skipped.
//
// Families (each for both laws; random convex 3–8-gons, rectangles up to
// 20:1 and regular polygons of ≈ 5 mm): "generic" (random orientation and
// approach), "parallel" (an edge of j turned antiparallel to an edge of i,
// tilted by 0, 1e-9, 1e-6 or 1e-3 rad, offset along it, corners often
// level), "vertex_vertex" (a vertex of j facing a vertex of i, tip to tip,
// lateral offsets 0 … 1e-3 of the size). Overlaps: law A area 1e-5 … 5 % of
// the smaller body, law B depth 2 … 95 % of r_i + r_j.

namespace {

constexpr double kSize = 0.005;

struct Shape {
  std::vector<Vec2> local;  // about the (swept) centroid
  double radius = 0, equal_area_radius = 0, area = 0, extent = 0;
};

Shape make_shape(const std::vector<Vec2>& world, double r) {
  Shape s;
  if (r > 0) {
    const Spheropolygon p = Spheropolygon::from_world(world, r);
    s.local.assign(p.vertices().begin(), p.vertices().end());
    s.equal_area_radius = p.equal_area_radius();
    s.area = p.area();
  } else {
    const ConvexPolygon p = ConvexPolygon::from_world(world);
    s.local.assign(p.vertices().begin(), p.vertices().end());
    s.equal_area_radius = p.equal_area_radius();
    s.area = p.area();
  }
  s.radius = r;
  for (const Vec2& v : s.local) s.extent = std::max(s.extent, v.norm());
  return s;
}

std::vector<Vec2> random_convex(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  const int kind = static_cast<int>(u(rng) * 3);
  if (kind == 0) {  // rectangle, aspect 1 … 20
    const double aspect = std::exp(u(rng) * std::log(20.0));
    const double h = 2 * kSize / std::sqrt(aspect) / 2;
    return rect(h * aspect, h);
  }
  if (kind == 1) return test::regular_polygon(3 + static_cast<int>(u(rng) * 6), kSize);
  const int n = 3 + static_cast<int>(u(rng) * 6);
  std::vector<double> a;
  while (true) {
    a.clear();
    for (int k = 0; k < n; ++k) a.push_back(2 * kPi * u(rng));
    std::sort(a.begin(), a.end());
    bool ok = true;
    for (int k = 0; k < n; ++k) {
      const double gap = k + 1 < n ? a[k + 1] - a[k] : a[0] + 2 * kPi - a[k];
      ok &= gap > 0.2 && gap < kPi - 0.1;
    }
    if (ok) break;
  }
  const double sx = 0.6 + 0.8 * u(rng), sy = 0.6 + 0.8 * u(rng), sh = 0.4 * (u(rng) - 0.5);
  std::vector<Vec2> v;
  for (double t : a) v.emplace_back(kSize * (sx * std::cos(t) + sh * std::sin(t)), kSize * sy * std::sin(t));
  return v;
}

struct Pose {
  Vec2 x = Vec2::Zero();
  double angle = 0;
};

std::vector<Vec2> world_of(const Shape& s, const Pose& p) {
  const double c = std::cos(p.angle), sn = std::sin(p.angle);
  std::vector<Vec2> w;
  for (const Vec2& v : s.local) w.push_back(p.x + rotate(v, c, sn));
  return w;
}

Body body_of(const Shape& s, const Pose& p, const std::vector<Vec2>& world) {
  return Body{world, p.x, Vec2(std::cos(p.angle), std::sin(p.angle)), Vec2::Zero(), 0.0, 1.0, s.equal_area_radius, s.radius};
}

using LawA = ComposedLaw<OverlapAreaNormal, NoTangential, NoDamping>;
using LawB = ComposedLaw<SpheropolygonNormal, NoTangential, NoDamping>;

struct Evaluation {
  Vec2 force = Vec2::Zero();  // on j
  double torque = 0;          // on j, about its centre
  std::vector<ContactPoint> points;
};

template <class Law>
Evaluation evaluate(const Law& law, const Shape& si, const Pose& pi, const Shape& sj, const Pose& pj) {
  const std::vector<Vec2> wi = world_of(si, pi), wj = world_of(sj, pj);
  const Body bi = body_of(si, pi, wi), bj = body_of(sj, pj, wj);
  Evaluation e;
  ContactState state;
  EnergyFlows flows;
  law.interact(bi, bj, state, 0.0, flows, [&](const Vec2& p, const Vec2& f) {
    e.force += f;
    e.torque += cross(Vec2(p - pj.x), f);
  });
  law.normal().points(bi, bj, [&](const ContactPoint& g) { e.points.push_back(g); });
  return e;
}

double point_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 e = b - a;
  const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
  return (a + t * e - p).norm();
}

// Distance between the segments [p1, p2] and [q1, q2].
double segment_distance(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2) {
  const double d1 = cross(Vec2(p2 - p1), Vec2(q1 - p1)), d2 = cross(Vec2(p2 - p1), Vec2(q2 - p1));
  const double d3 = cross(Vec2(q2 - q1), Vec2(p1 - q1)), d4 = cross(Vec2(q2 - q1), Vec2(p2 - q1));
  if (((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0))) return 0.0;  // they cross
  return std::min({point_segment(p1, q1, q2), point_segment(p2, q1, q2), point_segment(q1, p1, p2),
                   point_segment(q2, p1, p2)});
}

// Law A's Lipschitz constants at one configuration; false where singular.
// `jump`: where singular because of collinear edges, a bound on the jump of
// |F| instead: each end of C moves by at most the overlap's depth A/|C|, so
// n turns by at most 4A/|C|², plus the area term.
bool lipschitz_a(const Shape& si, const Pose& pi, const Shape& sj, const Pose& pj, double k_n, double eps, double& lf,
                 double& lt, double& jump) {
  jump = std::numeric_limits<double>::infinity();
  const std::vector<Vec2> P = world_of(si, pi), Q = world_of(sj, pj);
  const Overlap o = intersect_convex(P, Q);
  if (!(o.area > 0)) {  // not touching: |F| = 0 here, the other configuration bounds the change
    lf = lt = 0;
    return true;
  }
  const double lc = 2 * si.equal_area_radius * sj.equal_area_radius / (si.equal_area_radius + sj.equal_area_radius);
  const double chord = contact_line(o).norm();
  if (!(chord > 1e-9 * kSize)) return false;
  double per = 0, diam = 0, rho = 0;
  for (int k = 0; k < o.vertex_count; ++k) {
    per += (o.vertices[(k + 1) % o.vertex_count] - o.vertices[k]).norm();
    rho = std::max(rho, (o.vertices[k] - pj.x).norm());
    for (int l = 0; l < k; ++l) diam = std::max(diam, (o.vertices[k] - o.vertices[l]).norm());
  }
  // Σ 1/sin α over the pairs (edge of P, edge of Q) that cross, or that can
  // come to cross within a motion of size eps: segments closer than 2 eps,
  // each within 2 eps of the overlap. The second kind matters where two
  // nearly parallel edges (level corners of parallel faces) bound the same
  // end of the overlap: there the end of the contact line can move from one
  // corner to the other, across the overlap's depth, within a motion of
  // (depth × sin α). Exactly parallel such edges (sin α = 0) make law A's
  // normal jump (by depth/|C| rad): singular.
  double inv_sin = 0;
  const double near = 2 * eps + 1e-9 * kSize;
  auto near_overlap = [&](const Vec2& a, const Vec2& b) {
    for (int k = 0; k < o.vertex_count; ++k)
      if (point_segment(o.vertices[k], a, b) <= near) return true;
    return false;
  };
  for (std::size_t a = 0; a < P.size(); ++a) {
    const Vec2 &p1 = P[a], &p2 = P[(a + 1) % P.size()];
    if (!near_overlap(p1, p2)) continue;
    for (std::size_t b = 0; b < Q.size(); ++b) {
      const Vec2 &q1 = Q[b], &q2 = Q[(b + 1) % Q.size()];
      if (!near_overlap(q1, q2) || segment_distance(p1, p2, q1, q2) > near) continue;
      const Vec2 e = p2 - p1, d = q2 - q1;
      const double sine = std::abs(cross(e, d)) / (e.norm() * d.norm());
      if (!(sine > 1e-12)) {
        jump = (k_n / lc) * (per * eps + 4 * o.area * o.area / (chord * chord));
        return false;
      }
      inv_sin += 1 / sine;
    }
  }
  const double fn = k_n * o.area / lc;
  lf = (k_n / lc) * (per + 2 * o.area / chord * inv_sin);
  lt = (k_n / lc) * per * diam + fn + rho * lf;
  return true;
}

// Law B's: sums over the points of both configurations, matched by feature.
bool lipschitz_b(const Evaluation& e0, const Evaluation& e1, const Shape& si, const Shape& sj, const Pose& pj,
                 double k_n, double eps, double& lf, double& lt) {
  const double reach = si.radius + sj.radius, dr = std::abs(si.radius - sj.radius);
  std::vector<std::uint32_t> features;
  for (const auto* e : {&e0, &e1})
    for (const ContactPoint& g : e->points)
      if (std::find(features.begin(), features.end(), g.feature) == features.end()) features.push_back(g.feature);
  lf = lt = 0;
  for (const std::uint32_t f : features) {
    double delta = 0, rho = 0;
    for (const auto* e : {&e0, &e1})
      for (const ContactPoint& g : e->points)
        if (g.feature == f) {
          delta = std::max(delta, g.overlap);
          rho = std::max(rho, (g.point - pj.x).norm() + eps);
        }
    const double d = reach - delta;
    if (!(d > 1e-6 * reach)) return false;
    lf += k_n * (1 + 2 * delta / d);
    lt += k_n * (delta * (3.5 + dr / d) + rho * (1 + 2 * delta / d));
  }
  return true;
}

// Overlap measure along a placement line: law A area, law B depth of the
// closest core pair (reach − core distance; reach when the cores intersect).
double overlap_measure(bool b, const Shape& si, const Pose& pi, const Shape& sj, const Pose& pj) {
  const std::vector<Vec2> P = world_of(si, pi), Q = world_of(sj, pj);
  const double area = intersect_convex(P, Q).area;
  if (!b) return area;
  const double reach = si.radius + sj.radius;
  if (area > 0) return reach;
  double d = std::numeric_limits<double>::infinity();
  for (const Vec2& v : P)
    for (std::size_t k = 0; k < Q.size(); ++k) d = std::min(d, point_segment(v, Q[k], Q[(k + 1) % Q.size()]));
  for (const Vec2& v : Q)
    for (std::size_t k = 0; k < P.size(); ++k) d = std::min(d, point_segment(v, P[k], P[(k + 1) % P.size()]));
  return std::max(0.0, reach - d);
}

// Moves j along `dir` from `base` (s = 0: deep overlap) until the overlap
// measure equals `target`; false if the line never reaches it.
bool place_along(bool b, const Shape& si, const Pose& pi, const Shape& sj, Pose& pj, const Vec2& base, const Vec2& dir,
                 double target) {
  double lo = 0, hi = 2 * (si.extent + sj.extent) + si.radius + sj.radius;
  auto at = [&](double s) {
    Pose p = pj;
    p.x = base + s * dir;
    return overlap_measure(b, si, pi, sj, p);
  };
  if (at(lo) < target) return false;
  for (int k = 0; k < 80; ++k) {
    const double mid = 0.5 * (lo + hi);
    (at(mid) >= target ? lo : hi) = mid;
  }
  pj.x = base + lo * dir;
  return at(lo) > 0;
}

struct LipschitzStats {
  int configurations = 0, motions = 0, singular = 0;
  double worst_force = 0, worst_torque = 0;  // max |ΔF|/(L_F ε + floor), |ΔT|/(L_T ε + floor)
  double worst_jump = 0, largest_jump = 0;    // singular (law A, level corners): |ΔF| / jump bound, |ΔF|/|F|
  std::vector<double> relative_bound;        // L_F ε / |F|
};

class Lipschitz : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

}  // namespace

TEST_P(Lipschitz, ForceAndTorqueChangeByAtMostLTimesEpsilon) {
  const auto& [law, family] = GetParam();
  const bool b = law == "spheropolygon";
  const double k_n = kN, eps = 1e-8 * kSize;
  const LawA law_a(OverlapAreaNormal({k_n, 1.0}), NoTangential{}, NoDamping{});
  const LawB law_b(SpheropolygonNormal({k_n}), NoTangential{}, NoDamping{});
  std::mt19937_64 rng(std::hash<std::string>{}(law + family) % 1000003);
  std::uniform_real_distribution<double> u(0, 1);
  LipschitzStats st;
  const double floor_f = 1e-11 * k_n * kSize, floor_t = floor_f * kSize;
  for (int trial = 0; trial < 400; ++trial) {
    const double r = b ? kSize * (0.01 + 0.09 * u(rng)) : 0.0;
    const std::vector<Vec2> outline_i = random_convex(rng);
    // Parallel family: every other j is a copy of i (aligned faces of equal
    // length, both corner pairs level when centred).
    const std::vector<Vec2> outline_j = family == "parallel" && trial % 2 ? outline_i : random_convex(rng);
    const Shape si = make_shape(outline_i, r), sj = make_shape(outline_j, b ? kSize * (0.01 + 0.09 * u(rng)) : 0.0);
    Pose pi{Vec2::Zero(), 2 * kPi * u(rng)}, pj;
    const double target = b ? (si.radius + sj.radius) * (0.02 + 0.93 * u(rng))
                            : std::min(si.area, sj.area) * std::pow(10.0, -5 + 3.7 * u(rng));
    Vec2 base, dir;
    if (family == "generic") {
      pj.angle = 2 * kPi * u(rng);
      const double phi = 2 * kPi * u(rng);
      dir = Vec2(std::cos(phi), std::sin(phi));
      base = pi.x;
    } else if (family == "parallel") {
      // Edge a of i (outward normal n_i) and edge c of j, turned antiparallel.
      const std::vector<Vec2> wi = world_of(si, pi);
      const std::size_t a = static_cast<std::size_t>(u(rng) * wi.size()) % wi.size();
      const Vec2 ei = wi[(a + 1) % wi.size()] - wi[a];
      const Vec2 ni = Vec2(ei.y(), -ei.x()) / ei.norm();
      const std::size_t c = static_cast<std::size_t>(u(rng) * sj.local.size()) % sj.local.size();
      const Vec2 ej = sj.local[(c + 1) % sj.local.size()] - sj.local[c];
      const double tilts[] = {0.0, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3, -1e-3};
      // j's edge direction must be −e_i: angle(R ej) = angle(ei) + π.
      pj.angle = std::atan2(ei.y(), ei.x()) + kPi - std::atan2(ej.y(), ej.x()) + tilts[trial % 7];
      const std::vector<Vec2> wj0 = world_of(sj, pj);  // at x = 0
      const Vec2 mid_i = 0.5 * (wi[a] + wi[(a + 1) % wi.size()]);
      const Vec2 mid_j = 0.5 * (wj0[c] + wj0[(c + 1) % wj0.size()]);
      const double li = ei.norm(), lj = ej.norm();
      // Offset along the edge: random, or with a pair of corners level.
      const double choices[] = {(u(rng) - 0.5) * (li + lj) * 0.9, 0.5 * (li - lj), -0.5 * (li - lj), 0.0};
      const double offset = choices[trial % 4];
      base = mid_i + offset * (ei / li) - mid_j - (si.extent + sj.extent) * ni;
      dir = ni;  // from deep inside outwards along i's normal
    } else {
      // Vertex k of i facing vertex m of j, tip to tip along i's vertex direction.
      const std::vector<Vec2> wi = world_of(si, pi);
      const std::size_t k = static_cast<std::size_t>(u(rng) * wi.size()) % wi.size();
      const Vec2 d = (wi[k] - pi.x).normalized();
      const std::size_t m = static_cast<std::size_t>(u(rng) * sj.local.size()) % sj.local.size();
      const Vec2 vj = sj.local[m];
      pj.angle = std::atan2(-d.y(), -d.x()) - std::atan2(vj.y(), vj.x()) + 0.3 * (u(rng) - 0.5);
      const std::vector<Vec2> wj0 = world_of(sj, pj);
      const double laterals[] = {0.0, 1e-9, 1e-6, 1e-3};
      base = wi[k] + laterals[trial % 4] * kSize * perp(d) - wj0[m] - 0.5 * kSize * d;
      dir = d;
    }
    if (!place_along(b, si, pi, sj, pj, base, dir, target)) continue;
    ++st.configurations;
    const Evaluation e0 = b ? evaluate(law_b, si, pi, sj, pj) : evaluate(law_a, si, pi, sj, pj);
    for (int k = 0; k < 4; ++k) {
      const double share = u(rng), phi = 2 * kPi * u(rng);
      Pose moved = pj;
      moved.x += share * eps * Vec2(std::cos(phi), std::sin(phi));
      moved.angle += (u(rng) < 0.5 ? -1 : 1) * (1 - share) * eps / sj.extent;
      const Evaluation e1 = b ? evaluate(law_b, si, pi, sj, moved) : evaluate(law_a, si, pi, sj, moved);
      double lf = 0, lt = 0;
      if (b) {
        if (!lipschitz_b(e0, e1, si, sj, pj, k_n, eps, lf, lt)) {
          ++st.singular;
          continue;
        }
      } else {
        double lf0, lt0, lf1, lt1, j0, j1;
        const bool ok0 = lipschitz_a(si, pi, sj, pj, k_n, eps, lf0, lt0, j0);
        const bool ok1 = lipschitz_a(si, pi, sj, moved, k_n, eps, lf1, lt1, j1);
        if (!ok0 || !ok1) {
          ++st.singular;
          const double jump = std::min(j0, j1);  // the jump bound of a singular configuration
          const double df = (e1.force - e0.force).norm();
          st.worst_jump = std::max(st.worst_jump, df / (jump + floor_f));
          st.largest_jump = std::max(st.largest_jump, df / e0.force.norm());
          EXPECT_LE(df, jump + floor_f) << "trial " << trial << ": a jump larger than the overlap's depth allows";
          continue;
        }
        lf = std::max(lf0, lf1), lt = std::max(lt0, lt1);
      }
      ++st.motions;
      const double df = (e1.force - e0.force).norm(), dt = std::abs(e1.torque - e0.torque);
      const double rf = df / (lf * eps + floor_f), rt = dt / (lt * eps + floor_t);
      st.worst_force = std::max(st.worst_force, rf);
      st.worst_torque = std::max(st.worst_torque, rt);
      EXPECT_LE(rf, 1.0) << law << " " << family << " trial " << trial << ": |dF| " << df << ", L_F eps " << lf * eps
                         << ", |F| " << e0.force.norm() << ", points " << e0.points.size() << "/" << e1.points.size();
      EXPECT_LE(rt, 1.0) << law << " " << family << " trial " << trial << ": |dT| " << dt << ", L_T eps " << lt * eps;
      if (e0.force.norm() > 0) st.relative_bound.push_back(lf * eps / e0.force.norm());
    }
  }
  std::sort(st.relative_bound.begin(), st.relative_bound.end());
  const double median = st.relative_bound.empty() ? std::numeric_limits<double>::infinity()
                                                  : st.relative_bound[st.relative_bound.size() / 2];
  std::printf("Lipschitz %s %s: %d configurations, %d motions (+ %d singular); max |dF|/(L_F eps) %.3g, "
              "max |dT|/(L_T eps) %.3g; median L_F eps/|F| %.2g; singular: max |dF|/jump bound %.3g, max |dF|/|F| %.3g\n",
              law.c_str(), family.c_str(), st.configurations, st.motions, st.singular, st.worst_force, st.worst_torque,
              median, st.worst_jump, st.largest_jump);
  EXPECT_GE(st.motions, 800);
  EXPECT_LE(st.singular, st.motions / 10);
  if (family == "parallel" && !b) {
    EXPECT_GT(st.singular, 0) << "level corners (collinear side edges) should occur and be recognised";
  }
  EXPECT_LT(median, 1e-3) << "the bound is too loose to catch a jump";
}

INSTANTIATE_TEST_SUITE_P(Laws, Lipschitz,
                         ::testing::Combine(::testing::Values("overlap_area", "spheropolygon"),
                                            ::testing::Values("generic", "parallel", "vertex_vertex")),
                         [](const auto& p) { return std::get<0>(p.param) + "_" + std::get<1>(p.param); });

// Law A's normal at level corners. Where two parallel faces overlap and a
// corner of each sits at the same place along the face, their side edges
// are collinear and bound the same end of the overlap. Which one bounds it
// depends on the sign of an arbitrarily small sideways offset, and the
// crossing that ends the contact line C sits at the top of that end (on i's
// face) or at its bottom (on j's face): C's end moves by the overlap depth h,
// so n turns by ≈ h/|C| for an infinitesimal motion — a jump, the one
// discontinuity the property test above finds (counted as singular there).
// Measured: squares of 8 and 6 mm, h = 10 µm, left corners level: the normal
// turns by 1.667e-3 rad = h/|C| between offsets of −1e-13 and +1e-13 m.
// Asserted: the jump exists and is at most 1.01 h/|C| (small for the shallow
// overlaps of a DEM contact, 1e-3 rad here), and away from the level
// position (offset 1e-7 m) the normal does not move.
TEST(LawANormal, JumpsByDepthOverWidthWhereLevelCornersMeet) {
  const double a = 0.008, b = 0.006, h = 1e-5;
  const OverlapAreaNormal law({kN, 1.0});
  auto normal = [&](double offset) {
    const std::vector<Vec2> P = place(rect(a, a), {0, 0}, 0);
    const std::vector<Vec2> Q = place(rect(b, b), {-a / 2 + b / 2 + offset, a / 2 + b / 2 - h}, 0);
    const ConvexPolygon pp = ConvexPolygon::from_world(P), qq = ConvexPolygon::from_world(Q);
    const Body bi{P, pp.origin(), Vec2(1, 0), Vec2::Zero(), 0, 1, pp.equal_area_radius(), 0};
    const Body bj{Q, qq.origin(), Vec2(1, 0), Vec2::Zero(), 0, 1, qq.equal_area_radius(), 0};
    ContactPoint g;
    EXPECT_TRUE(law.geometry(bi, bj, g));
    return std::atan2(g.normal.y(), g.normal.x());
  };
  const double jump = std::abs(normal(1e-13) - normal(-1e-13));
  const double away = std::abs(normal(1e-7) - normal(1e-7 + 1e-13));
  std::printf("law A normal at level corners: jump %.4e rad for a motion of 2e-13 m (h/|C| = %.4e); away from it %.3e\n",
              jump, h / b, away);
  EXPECT_GT(jump, 0.5 * h / b);
  EXPECT_LE(jump, 1.01 * h / b);
  EXPECT_LT(away, 1e-12);
}
