// Bad input never crashes (issue 6): the inputs the fuzzers (tests/fuzz,
// scripts/fuzz) found, kept as regression tests, and the rejected inputs
// whose messages tests/test_scene.cpp does not cover yet. Every rejection is
// checked for what it names (file:line, key or particle) and what it expected.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "contact_models/contact.hpp"
#include "contact_models/overlap_area/overlap_area.hpp"
#include "contact_models/spheropolygon/spheropolygon.hpp"
#include "geometry/clipping.hpp"
#include "geometry/polygon.hpp"
#include "geometry/spheropolygon.hpp"
#include "bench/stability.hpp"
#include "io/scene.hpp"
#include "neighbours/verlet_list.hpp"
#include "packing/sample.hpp"
#include "system/particles.hpp"
#include "shapes.hpp"
#include "world/world.hpp"

using namespace sprat;

namespace {

constexpr double kPi = std::numbers::pi;

template <class F>
std::string geometry_error(F&& make) {
  try {
    (void)make();
  } catch (const GeometryError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no GeometryError";
  return "";
}

std::string polygon_error(const std::vector<Vec2>& v) {
  return geometry_error([&] { return ConvexPolygon::from_world(v); });
}
std::string spheropolygon_error(const std::vector<Vec2>& v, double r) {
  return geometry_error([&] { return Spheropolygon::from_world(v, r); });
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// The SceneError of parsing `text` as bad.toml, or of building its world.
std::string scene_error(const std::string& text) {
  try {
    const Scene s = parse_scene(text, "bad.toml");
    (void)World::from_scene(s);
  } catch (const SceneError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no SceneError for:\n" << text;
  return "";
}

// Expects a SceneError starting with "bad.toml:LINE:" and containing every one of `parts`.
void expect_scene_error(const std::string& text, int line, std::initializer_list<std::string> parts) {
  const std::string msg = scene_error(text);
  const std::string where = "bad.toml:" + std::to_string(line) + ":";
  EXPECT_EQ(msg.rfind(where, 0), 0u) << "expected prefix '" << where << "' in: " << msg;
  for (const std::string& p : parts) EXPECT_TRUE(contains(msg, p)) << "'" << p << "' not in: " << msg;
}

Body body(const std::vector<Vec2>& world, const Vec2& position, double radius) {
  return Body{world, position, Vec2(1.0, 0.0), Vec2::Zero(), 0.0, 1.0, 1.0, radius};
}

}  // namespace

// --- inputs found by fuzz_geometry ----------------------------------------

// An 18-gon of size ~1e90: finite vertices, finite area (~1e180), but its
// polar moment (∝ size⁴) overflowed to inf and was accepted; the particle
// would have had an infinite moment of inertia.
TEST(FuzzRegression, PolygonWhoseMomentOverflowsIsRejected) {
  const std::vector<Vec2> v = {
      {0x1.f6b0f092959c7p+298, 0x0p+0},
      {0x1.d8600c0b4b634p+298, 0x1.57dc6b526b048p+297},
      {0x1.8115727a233cfp+298, 0x1.431fa7ed6acd8p+298},
      {0x1.f6b0f092959c9p+297, 0x1.b357e4187308dp+298},
      {0x1.5d2a6644a0991p+296, 0x1.ef0ddd96a04fdp+298},
      {-0x1.5d2a6644a098dp+296, 0x1.ef0ddd96a04fdp+298},
      {-0x1.f6b0f092959c3p+297, 0x1.b357e4187308ep+298},
      {-0x1.8115727a233cep+298, 0x1.431fa7ed6acdap+298},
      {-0x1.d8600c0b4b633p+298, 0x1.57dc6b526b04bp+297},
      {-0x1.f6b0f092959c7p+298, 0x1.15400dc25f64fp+246},
      {-0x1.d8600c0b4b634p+298, -0x1.57dc6b526b047p+297},
      {-0x1.8115727a233cfp+298, -0x1.431fa7ed6acd8p+298},
      {-0x1.f6b0f092959cfp+297, -0x1.b357e4187308bp+298},
      {-0x1.5d2a6644a09acp+296, -0x1.ef0ddd96a04fcp+298},
      {0x1.5d2a6644a0961p+296, -0x1.ef0ddd96a04ffp+298},
      {0x1.f6b0f092959adp+297, -0x1.b357e41873095p+298},
      {0x1.8115727a233c4p+298, -0x1.431fa7ed6ace7p+298},
      {0x1.d8600c0b4b62cp+298, -0x1.57dc6b526b072p+297},
  };
  const std::string e = polygon_error(v);
  EXPECT_TRUE(contains(e, "polygon is too large or too small for double precision")) << e;
  EXPECT_TRUE(contains(e, "polar moment inf")) << e;
  // The same shape as a spheropolygon core.
  EXPECT_TRUE(contains(spheropolygon_error(v, 1.0), "too large or too small")) << spheropolygon_error(v, 1.0);
  // Scaled down to a size of ~10 m it is an ordinary polygon.
  std::vector<Vec2> small = v;
  for (Vec2& p : small) p *= 0x1p-296;
  const ConvexPolygon p = ConvexPolygon::from_world(small);
  EXPECT_TRUE(std::isfinite(p.polar_moment()) && p.polar_moment() > 0);
}

// The other end: a triangle of size 1e-100 has area 5e-201 > 0 but a polar
// moment that underflows to 0 (a zero moment of inertia).
TEST(FuzzRegression, PolygonWhoseMomentUnderflowsIsRejected) {
  const std::string e = polygon_error({{0, 0}, {1e-100, 0}, {0, 1e-100}});
  EXPECT_TRUE(contains(e, "too large or too small for double precision")) << e;
  EXPECT_TRUE(contains(e, "polar moment 0")) << e;
  // A spheropolygon whose sweep is that small too.
  EXPECT_TRUE(contains(spheropolygon_error({{0, 0}}, 1e-160), "spheropolygon is too large or too small"));
}

// A disk at (1.1e308, −1.8e308): finite, accepted, and every contact
// computation with it overflowed (its wall contact point was inf).
// Coordinates and radii are now limited to ±1e100 m.
TEST(FuzzRegression, CoordinatesNearTheDoubleRangeAreRejected) {
  const std::string e = spheropolygon_error({{0x1.1ccf385ebc8ap+1023, -0x1.fffffffffffffp+1023}}, 0x1.61p-20);
  EXPECT_TRUE(contains(e, "vertex 0 = (")) << e;
  EXPECT_TRUE(contains(e, "is out of range: coordinates must be within ±1e+100 m")) << e;
  EXPECT_TRUE(contains(polygon_error({{0, 0}, {1, 0}, {0, 2e100}}), "vertex 2 = (0, 2e+100) is out of range"))
      << polygon_error({{0, 0}, {1, 0}, {0, 2e100}});
  EXPECT_TRUE(contains(spheropolygon_error({{0, 0}}, 1e101), "sweep radius 1e+101 is out of range (≤ 1e+100 m)"))
      << spheropolygon_error({{0, 0}}, 1e101);
  // Just inside the range is fine.
  const Spheropolygon s = Spheropolygon::from_world(std::vector<Vec2>{{1e100, -1e100}}, 1.0);
  EXPECT_EQ(s.origin(), Vec2(1e100, -1e100));
}

// Two disks whose centres are 4e-162 apart: |dv|² is subnormal, and dv/√|dv|²
// gave a "unit" normal of length 0.68 (the force scaled with it).
TEST(FuzzRegression, DiskNormalIsUnitWhenCentresNearlyCoincide) {
  const Vec2 a(-0x1.418b3bc6d7a91p-996, 0x1.236e2dc9463dbp-996);
  const Vec2 b(0x1.e2b5d3806f63ep-539, 0x1.1dbe13cd37809p-536);
  const std::vector<Vec2> va{a}, vb{b};
  const double ra = 0x1.9ep-6, rb = 0x1.7ep-6;
  const SpheropolygonNormal law(SpheropolygonSettings{});
  int count = 0;
  law.points(body(va, a, ra), body(vb, b, rb), [&](const ContactPoint& g) {
    ++count;
    EXPECT_NEAR(g.normal.norm(), 1.0, 1e-15);
    // Along b − a (from i to j): b dominates, a is ~1e-300.
    const Vec2 dir = Vec2(b * 0x1p600).normalized();
    EXPECT_NEAR(g.normal.dot(dir), 1.0, 1e-15);
    EXPECT_DOUBLE_EQ(g.overlap, ra + rb);
    EXPECT_TRUE(std::isfinite(g.point.x()) && std::isfinite(g.point.y()));
  });
  EXPECT_EQ(count, 1);
  // A disk exactly on a stadium's axis still gets the edge's normal.
  const std::vector<Vec2> seg{{-1, 0}, {1, 0}}, on{{0, 0x1p-600}};
  count = 0;
  law.points(body(on, on[0], 0.5), body(seg, Vec2::Zero(), 0.5), [&](const ContactPoint& g) {
    ++count;
    EXPECT_NEAR(g.normal.norm(), 1.0, 1e-15);
    EXPECT_NEAR(std::abs(g.normal.y()), 1.0, 1e-15);
  });
  EXPECT_EQ(count, 1);
}

// A 13-gon (size ~1e50) inside a triangle 1e20 times larger. The
// Sutherland–Hodgman fallback loses it (its crossings lie on the large
// polygon's edges, rounded to u·1e70 ≫ 1e50); intersect_convex, whose chase
// decides containment exactly, must return the small polygon itself.
TEST(FuzzRegression, TinyPolygonInsideHugeOneIsItsOwnOverlap) {
  const std::vector<Vec2> P = {{-0x1.21dd3156d4b9ap+233, 0x1.2004234f9f3f6p+233},
                               {0x1.f0d141f4d482dp+232, -0x1.4b5194ee75812p+233},
                               {0x1.1b39f4b88ca56p+233, 0x1.27d8b6676dbecp+233}};
  const std::vector<Vec2> Q = {
      {-0x1.0f11ad1fae0b1p+167, 0x1.bcebd62f1748p+166},   {-0x1.002703fadce0cp+167, -0x1.def85bc298c84p+166},
      {0x1.47055f87f7e8cp+165, -0x1.5500d6c6195a3p+167},  {-0x1.d977f4ceccfbap+166, 0x1.02b261246e941p+167},
      {-0x1.e0cab8f2d9e2cp+166, 0x1.fe98740adc5f2p+166},  {-0x1.e8048108846fp+166, 0x1.f7b19d42ddf3cp+166},
      {-0x1.ef24ecefd7273p+166, 0x1.f0b099c171204p+166},  {-0x1.f62b9dda3b28dp+166, 0x1.e995c6b359ff2p+166},
      {-0x1.fd18364f6563ap+166, 0x1.e261829cba052p+166},  {-0x1.01f52d191905ep+167, 0x1.db142d5426a4cp+166},
      {-0x1.0550d762b700fp+167, 0x1.d3ae27fdae5a4p+166},  {-0x1.089eed5846f88p+167, 0x1.cc2fd505cc63p+166},
      {-0x1.0bdf43022971ep+167, 0x1.c499981c4b65cp+166},
  };
  const ConvexPolygon q = ConvexPolygon::from_world(Q);
  (void)ConvexPolygon::from_world(P);
  for (const Overlap& o : {intersect_convex(P, Q), intersect_convex(Q, P)}) {
    EXPECT_NEAR(o.area, q.area(), 1e-12 * q.area());
    EXPECT_EQ(o.vertex_count, 13);
    EXPECT_EQ(o.crossing_count, 0);
    EXPECT_EQ(contact_line(o), Vec2::Zero());
  }
}

// --- inputs found by fuzz_world ---------------------------------------------

// Two hexagons (one with a vertex stretched 5 m out) at Δt = 25 ms: law A
// blew up within a few steps, and the NaN positions made the neighbour grid
// 4096 × 4096 cells, swept at every rebuild (a 10 s "hang" under the
// fuzzer). Now the neighbour grid is bounded (next test) and the run stops
// at the first step as unstable, naming the step, the particle and Δt.
TEST(FuzzRegression, BlownUpWorldStopsAsUnstable) {
  const std::string text = R"(# Two hexagons (law A, fricabled = false

[integrator]
dt = 2.5e-2

[[particle]]
vertices = [[0.006, 0.0], [0.003, 0.0051961524], [-0.003, 0.0051961524], [-0.006, 0.0], [-0.003, -0.0051961524], [0.003, -0.0051961524]]
velocity = [1.0, 0.0]
angular_velocity = 20.0

[[particle]]
vertices = [[5.0195, 0.004], [0.0165, 0.0091961524], [0.0105, 0.0091961524], [0.0075, 0.004], [0.0105, -0.0011961524], [0.0165, -0.0011961523]]
velocity = [-1.0, 0.0]
angular_velocity = 0.0
)";
  World world = World::from_scene(parse_scene(text, "fuzz.toml"));
  world.initialise();
  try {
    for (int k = 0; k < 8; ++k) world.step();
    ADD_FAILURE() << "no InstabilityError";
  } catch (const InstabilityError& e) {
    const std::string m = e.what();
    EXPECT_TRUE(contains(m, "numerically unstable at step 1")) << m;
    EXPECT_TRUE(contains(m, "particle 0")) << m;
    EXPECT_TRUE(contains(m, "The time step 0.025 s is too large")) << m;
  }
}

// A 4 × 2 Voronoi sample with the defaults (law A, gear5, no walls): a stale
// fuzz_world binary of the previous session crashed freeing the contact
// table after 8 steps of it (ASan at ~ContactTable); rebuilt from this
// session's code it does not. Kept so the asan preset checks the case.
TEST(FuzzRegression, SmallDefaultSampleStepsAndTearsDown) {
  const std::string text = "#A(parinf.ndrts)7.\n[sample]\ncells_x = 4#\ncells_y = 2\nseed = 1";
  {
    World world = World::from_scene(parse_scene(text, "fuzz.toml"));
    world.initialise();
    for (int k = 0; k < 8; ++k) world.step();
    EXPECT_EQ(world.particles().size(), 8u);
    EXPECT_EQ(non_finite(world), "");
  }
}

namespace {
Particles triangles(const std::vector<Vec2>& centres) {
  Particles p;
  for (const Vec2& c : centres)
    (void)p.add(ConvexPolygon::from_world(test::regular_polygon(3, 0.01, c)), 1000.0);
  return p;
}
}  // namespace

TEST(FuzzRegression, NeighbourGridStaysSmallWhenParticlesFlyApart) {
  VerletSettings cells;
  cells.broad_phase = BroadPhase::cell_list;  // the grid under test (three particles would get every pair)
  VerletList list(cells);
  std::vector<ParticlePair> pairs;
  // Neighbours near the origin, one particle 1 km away: the grid used to be
  // 4096 cells along x for three particles.
  Particles p = triangles({{0, 0}, {0.015, 0}, {1000, 0}});
  list.build(p, pairs);
  EXPECT_LE(list.cells(), 3u * 12 + 50);
  EXPECT_EQ(pairs, (std::vector<ParticlePair>{{0, 1}}));
  // Far apart in both directions (1e30 m: the cell index of the far one is
  // beyond the int64 range, undefined to convert — UBSan in the asan preset).
  p = triangles({{0, 0}, {0.015, 0}, {0.03, 0}});
  p.position[2] = Vec2(1e30, -1e30);
  list.build(p, pairs);
  EXPECT_LE(list.cells(), 3u * 12 + 50);
  EXPECT_EQ(pairs, (std::vector<ParticlePair>{{0, 1}}));
  // NaN positions (a blown-up run): no pair with the NaN particle; when the
  // NaN decides the grid's extent, a single cell.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  p.position[2] = Vec2(nan, 0.0);
  list.build(p, pairs);
  EXPECT_LE(list.cells(), 3u * 12 + 50);
  EXPECT_EQ(pairs, (std::vector<ParticlePair>{{0, 1}}));
  p = triangles({{0, 0}, {0.015, 0}, {0.03, 0}});
  p.position[0] = Vec2(nan, nan);
  list.build(p, pairs);
  EXPECT_EQ(list.cells(), 1u);
  EXPECT_EQ(pairs, (std::vector<ParticlePair>{{1, 2}}));
}

// --- every particle rejection names file:line, the particle and the reason --

TEST(BadParticles, GeometryErrorsNameFileLineAndParticle) {
  const std::string ok = "[[particle]]\nvertices = [[0, 0], [0.01, 0], [0, 0.01]]\n";
  // Law A (bare polygons).
  expect_scene_error(ok + "[[particle]]\nvertices = [[1, 0], [1.01, 0]]\n", 3,
                     {"particle 1: a polygon needs at least 3 vertices, got 2"});
  expect_scene_error(ok + "\n[[particle]]\nvertices = [[1, 0], [1, 0.01], [1.01, 0]]\n", 4,
                     {"particle 1: vertices are clockwise; sprat expects counter-clockwise order"});
  expect_scene_error(ok + "[[particle]]\nvertices = [[1, 0], [1.01, 0], [1.02, 0]]\n", 3,
                     {"particle 1: polygon has zero area"});
  expect_scene_error(ok + "[[particle]]\nvertices = [[1, 0], [1.01, 0], [1.01, 0], [1, 0.01]]\n", 3,
                     {"particle 1: vertices 1 and 2 coincide"});
  expect_scene_error(ok + "[[particle]]\nvertices = [[0, 0], [2, 0], [1, 0.2], [2, 2], [0, 2]]\n", 3,
                     {"particle 1: polygon is not convex at vertex 2"});
  // A pentagram turns left everywhere but winds twice.
  std::string star = "[[particle]]\nvertices = [";
  for (int k = 0; k < 5; ++k) star += fmt::format("[{}, {}], ", std::cos(4 * kPi * k / 5), std::sin(4 * kPi * k / 5));
  star += "]\n";
  expect_scene_error(star, 1, {"particle 0: polygon winds more than once"});
  std::string many = "[[particle]]\nvertices = [";
  for (const Vec2& p : test::regular_polygon(33, 0.01)) many += fmt::format("[{}, {}], ", p.x(), p.y());
  many += "]\n";
  expect_scene_error(many, 1, {"particle 0: a polygon may have at most 32 vertices, got 33"});
  expect_scene_error(ok + "[[particle]]\nvertices = [[0, 0], [1e101, 0], [0, 1]]\n", 3,
                     {"particle 1: vertex 1 = (1e+101, 0) is out of range: coordinates must be within ±1e+100 m"});
  expect_scene_error(ok + "[[particle]]\nvertices = [[0, 0], [1e90, 0], [1e90, 1e90], [0, 1e90]]\n", 3,
                     {"particle 1: polygon is too large or too small for double precision (area 9.99", "polar moment inf)"});
  expect_scene_error("[[particle]]\nvertices = [[0, 0], [1e-100, 0], [0, 1e-100]]\n", 1,
                     {"particle 0: polygon is too large or too small for double precision", "polar moment 0"});
  // A radius needs law B, law B needs a radius.
  expect_scene_error(ok + "[[particle]]\nvertices = [[1, 0]]\nradius = 0.01\n", 3,
                     {"particle 1: radius > 0 (a spheropolygon) needs contact.law = \"spheropolygon\""});
  const std::string law_b = "[contact]\nlaw = \"spheropolygon\"\n\n";
  expect_scene_error(law_b + "[[particle]]\nvertices = [[0, 0]]\n", 4,
                     {"particle 0: contact.law = \"spheropolygon\" needs radius > 0"});
  // Law B shapes.
  expect_scene_error(law_b + "[[particle]]\nvertices = [[0, 0], [0, 0]]\nradius = 0.01\n", 4,
                     {"particle 0: vertices 0 and 1 coincide"});
  expect_scene_error(law_b + "[[particle]]\nvertices = [[0, 0], [0, 1], [1, 0]]\nradius = 0.01\n", 4,
                     {"particle 0: vertices are clockwise"});
  expect_scene_error(law_b + "[[particle]]\nvertices = [[0, 0]]\nradius = 1e101\n", 4,
                     {"particle 0: sweep radius 1e+101 is out of range (≤ 1e+100 m)"});
  expect_scene_error(law_b + "[[particle]]\nvertices = [[0, 0]]\nradius = 1e-170\n", 4,
                     {"particle 0: spheropolygon is too large or too small for double precision"});
}

// A [sample] whose sweep radius erodes a Voronoi cell away names the key and
// the fix; from a scene file, also the file and the radius key's line.
TEST(BadParticles, SampleRadiusThatErodesCellsAway) {
  SampleSettings s;
  s.cells_x = s.cells_y = 3;
  s.cell_size = 0.01;
  s.radius = 0.006;
  try {
    (void)voronoi_sample(s);
    ADD_FAILURE() << "no SceneError";
  } catch (const SceneError& e) {
    const std::string m = e.what();
    EXPECT_TRUE(contains(m, "[sample] radius = 0.006 erodes Voronoi cell")) << m;
    EXPECT_TRUE(contains(m, "use a smaller radius")) << m;
  }
  expect_scene_error("[contact]\nlaw = \"spheropolygon\"\n\n[sample]\ncells_x = 3\ncells_y = 3\nradius = 0.006\n", 7,
                     {"[sample] radius = 0.006 erodes Voronoi cell", "use a smaller radius"});
}

// --- scene-file rejections not covered by test_scene.cpp --------------------

TEST(BadScenes, WrongTypesNameTheTypeFound) {
  expect_scene_error("[contact]\nk_n = 1979-05-27\n", 2, {"contact.k_n: expected a number, got date"});
  expect_scene_error("[contact]\nk_n = 07:32:00\n", 2, {"contact.k_n: expected a number, got time"});
  expect_scene_error("[contact]\nk_n = 1979-05-27T07:32:00Z\n", 2, {"contact.k_n: expected a number, got date-time"});
  expect_scene_error("[contact]\nk_n = [1]\n", 2, {"contact.k_n: expected a number, got array"});
  expect_scene_error("[contact]\nk_n = {a = 1}\n", 2, {"contact.k_n: expected a number, got table"});
  expect_scene_error("[contact]\nmu = true\n", 2, {"contact.mu: expected a number, got boolean"});
  expect_scene_error("[[contact]]\nmu = 1\n", 1, {"contact: expected a table ([contact]), got array of tables"});
  expect_scene_error("[contact]\nlaw = 2\n", 2,
                     {"contact.law: expected a string (one of \"overlap_area\", \"spheropolygon\"), got integer"});
  expect_scene_error("[sample]\nseed = 1.5\n", 2, {"sample.seed: expected an integer, got float"});
}

TEST(BadScenes, ParticleArrays) {
  expect_scene_error("particle = []\n", 1, {"particle: must contain at least one entry"});
  expect_scene_error("particle = [1]\n", 1, {"particle[0]: expected a table, got integer"});
  expect_scene_error("[[particle]]\nvertices = 3\n", 2,
                     {"particle[0].vertices: expected an array of [x, y] pairs, got integer"});
  expect_scene_error("[[particle]]\nvertices = [[0, 0]]\nvelocity = [1, 2, 3]\n", 3,
                     {"particle[0].velocity: expected an array of 2 numbers [x, y], got an array of 3 element(s)"});
  expect_scene_error("[[particle]]\nvertices = [[0, 0]]\nangular_velocity = -inf\n", 3,
                     {"particle[0].angular_velocity: must be finite, got -inf"});
  expect_scene_error("[[particle]]\nvertices = [[0, 0]]\n\n[[particle]]\nvertices = [[1, 1]]\nspin = 2\n", 6,
                     {"unknown key 'particle[1].spin'", "expected one of: vertices, radius, velocity, angular_velocity"});
}

TEST(BadScenes, WallPositions) {
  expect_scene_error("[walls]\nposition = \"box\"\n", 2,
                     {"walls.position: expected an array of 4 numbers [left, right, bottom, top], got string"});
  expect_scene_error("[walls]\nposition = [0, 1, \"a\", 2]\n", 2, {"walls.position[2]: expected a number, got string"});
  expect_scene_error("[walls]\nposition = [0, nan, 0, 1]\n", 2, {"walls.position[1]: must be finite, got nan"});
  expect_scene_error("[walls]\nmass_factor = 0\n", 2, {"walls.mass_factor: must be > 0, got 0"});
}

TEST(BadScenes, CompareModels) {
  expect_scene_error("[compare]\nmodels = []\n", 2,
                     {"compare.models: expected a non-empty array of \"law/tangential\" strings"});
  expect_scene_error("[compare]\nmodels = \"overlap_area/none\"\n", 2,
                     {"compare.models: expected a non-empty array of \"law/tangential\" strings"});
  expect_scene_error("[compare]\nmodels = [\"overlap_area/none\", 3]\n", 2,
                     {"compare.models[1]: expected a string \"law/tangential\", got integer"});
  for (const char* bad : {"overlap_area", "hertz/none", "spheropolygon/sticky", "/none", "overlap_area/none/x"})
    expect_scene_error(std::string("[compare]\nmodels = [\"") + bad + "\"]\n", 2,
                       {"compare.models[0]: \"" + std::string(bad) + "\" is not \"law/tangential\"",
                        "law one of \"overlap_area\", \"spheropolygon\"",
                        "tangential one of \"cundall_strack\", \"anchored\", \"none\""});
  expect_scene_error("[compare]\nradius = 0\n", 2, {"compare.radius: must be > 0, got 0"});
}

TEST(BadScenes, ContactSprings) {
  const std::string two = "[[particle]]\nvertices = [[0, 0], [0.01, 0], [0, 0.01]]\n"
                          "[[particle]]\nvertices = [[0.02, 0], [0.03, 0], [0.02, 0.01]]\n";
  expect_scene_error(two + "[[contact_spring]]\nj = 1\n", 5, {"contact_spring[0]: missing required key 'i'"});
  expect_scene_error(two + "[[contact_spring]]\ni = 0\n", 5, {"contact_spring[0]: missing required key 'j'"});
  expect_scene_error(two + "[[contact_spring]]\ni = -1\nj = 1\n", 6, {"contact_spring[0].i: must be ≥ 0, got -1"});
  expect_scene_error(two + "[[contact_spring]]\ni = 0.0\nj = 1\n", 6,
                     {"contact_spring[0].i: expected an integer, got float"});
  expect_scene_error(two + "[[contact_spring]]\ni = 2147483648\nj = -1\n", 6,
                     {"contact_spring[0].i: must be ≤ 2147483647, got 2147483648"});
  expect_scene_error(two + "[[contact_spring]]\ni = 2\nj = -1\n", 6,
                     {"contact_spring[0].i: no particle 2 (the scene has 2 particle(s), numbered from 0)"});
  expect_scene_error(two + "[[contact_spring]]\ni = 1\nj = 0\n", 7,
                     {"contact_spring[0].j: must be > i (= 1) for a particle, or in [-4, -1] for a wall"});
  expect_scene_error(two + "[[contact_spring]]\ni = 0\nj = 1\nfeature = -2\n", 8,
                     {"contact_spring[0].feature: must be ≥ 0, got -2"});
  expect_scene_error(two + "[[contact_spring]]\ni = 0\nj = 1\nanchor_i = [0]\n", 8,
                     {"contact_spring[0].anchor_i: expected an array of 2 numbers [x, y], got an array of 1 element(s)"});
  expect_scene_error(two + "[[contact_spring]]\ni = 0\nj = 1\nanchor_j = [0, inf]\n", 8,
                     {"contact_spring[0].anchor_j[1]: must be finite, got inf"});
  expect_scene_error(two + "[[contact_spring]]\ni = 0\nj = 1\nxi = \"0\"\n", 8,
                     {"contact_spring[0].xi: expected a number, got string"});
  expect_scene_error(two + "[[contact_spring]]\ni = 0\nj = 1\nk = 2\n", 8,
                     {"unknown key 'contact_spring[0].k'", "expected one of: i, j, feature, xi, anchor_i, anchor_j"});
}

TEST(BadScenes, OtherRanges) {
  expect_scene_error("[contact]\nlc_factor = 0\n", 2, {"contact.lc_factor: must be > 0, got 0"});
  expect_scene_error("[contact]\ngamma_t = -1e-9\n", 2, {"contact.gamma_t: must be ≥ 0, got -1e-09"});
  expect_scene_error("[integrator]\ndt_factor = 0\n", 2, {"integrator.dt_factor: must be > 0, got 0"});
  expect_scene_error("[material]\ndensity = -1000\n", 2, {"material.density: must be > 0, got -1000"});
  expect_scene_error("[sample]\ncell_size = 0\n", 2, {"sample.cell_size: must be > 0, got 0"});
  expect_scene_error("[sample]\nradius = -0.001\n", 2, {"sample.radius: must be ≥ 0, got -0.001"});
  expect_scene_error("[preparation]\nramp_time = 0\n", 2, {"preparation.ramp_time: must be > 0, got 0"});
  expect_scene_error("[loading]\np0 = -1\n", 2, {"loading.p0: must be > 0, got -1"});
  expect_scene_error("[loading]\nmode = \"decrease\"\namplitude = 1.01\n", 3,
                     {"loading.amplitude: must be ≤ 1 when loading.mode = \"decrease\"", "got 1.01"});
}

// TOML syntax errors name FILE:LINE:COL, including bytes that are not UTF-8.
TEST(BadScenes, SyntaxErrorsNameLineAndColumn) {
  for (const auto& [text, line] : std::vector<std::pair<std::string, int>>{
           {"[contact]\nlaw = \"overlap_area\n", 2},
           {"[contact]\n\nmu = 0.1\nmu = \xff\n", 4},
           {"[contact\n", 1},
           {"[contact]\nk_n = 1e400\n", 2},
           {"[sample]\nseed = 99999999999999999999\n", 2},
           {std::string("[contact]\nmu = 0.1\0\n", 20), 2},
       }) {
    const std::string msg = scene_error(text);
    const std::string where = "bad.toml:" + std::to_string(line) + ":";
    ASSERT_EQ(msg.rfind(where, 0), 0u) << msg;
    // Then the column and a description.
    const std::size_t col_end = msg.find(':', where.size());
    ASSERT_NE(col_end, std::string::npos) << msg;
    EXPECT_GT(col_end, where.size()) << msg;
    EXPECT_GT(msg.size(), col_end + 2) << msg;
  }
}
