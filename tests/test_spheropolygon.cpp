// Spheropolygons and contact law B (DESIGN §1.1, §1.3): mass properties of
// the swept shape against closed forms and a fine-polygon approximation;
// forces and torques of the vertex–edge potential against finite differences
// of the potential; disks head-on; a vertex facing a corner; spring
// continuation; law-B scenes (errors, energy conservation); Minkowski
// (eroded Voronoi) samples.
#include "shapes.hpp"
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "contact_models/composed_law.hpp"
#include "contact_models/damping/viscous.hpp"
#include "contact_models/spheropolygon/spheropolygon.hpp"
#include "contact_models/tangential/cundall_strack.hpp"
#include "geometry/spheropolygon.hpp"
#include "packing/sample.hpp"
#include "world/world.hpp"

using namespace sprat;

namespace {

constexpr double kPi = std::numbers::pi;

// Random convex CCW core: sorted angles on a circle (at least 0.2 rad apart),
// then a random stretch and shear with positive determinant.
std::vector<Vec2> random_core(std::mt19937_64& rng, int n, double size) {
  std::uniform_real_distribution<double> u(0, 1);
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
  Mat2 m;
  m << 0.6 + 0.8 * u(rng), 0.4 * (u(rng) - 0.5), 0.4 * (u(rng) - 0.5), 0.6 + 0.8 * u(rng);
  std::vector<Vec2> v;
  for (double t : a) v.push_back(size * (m * Vec2(std::cos(t), std::sin(t))));
  return v;
}

// Fine polygon approximating P ⊕ D_r: the offset edges joined by arcs of
// `per_arc` segments (core vertices CCW; 1 or 2 vertices handled too).
std::vector<Vec2> swept_outline(const std::vector<Vec2>& core, double r, int per_arc) {
  const std::size_t n = core.size();
  std::vector<Vec2> out;
  auto arc = [&](const Vec2& c, double a0, double a1) {
    for (int s = 0; s <= per_arc; ++s) {
      const double a = a0 + (a1 - a0) * s / per_arc;
      out.push_back(c + r * Vec2(std::cos(a), std::sin(a)));
    }
  };
  if (n == 1) {
    for (int s = 0; s < 4 * per_arc; ++s) {
      const double a = 2 * kPi * s / (4 * per_arc);
      out.push_back(core[0] + r * Vec2(std::cos(a), std::sin(a)));
    }
    return out;
  }
  // For a stadium walk p → q → p (two edges).
  std::vector<Vec2> loop = core;
  auto normal_angle = [&](std::size_t k) {
    const Vec2 e = loop[(k + 1) % loop.size()] - loop[k];
    return std::atan2(-e.x(), e.y());  // angle of (e.y, −e.x)
  };
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const std::size_t prev = (k + loop.size() - 1) % loop.size();
    double a0 = normal_angle(prev), a1 = normal_angle(k);
    while (a1 < a0) a1 += 2 * kPi;
    if (n == 2) a1 = a0 + kPi;
    arc(loop[k], a0, a1);
  }
  return out;
}

// A body placed at (x, θ) with body-frame vertices `local`.
struct Placed {
  std::vector<Vec2> local, world;
  Vec2 x = Vec2::Zero();
  double angle = 0, radius = 0, mass = 1;
  Body body() {
    world.clear();
    const double c = std::cos(angle), s = std::sin(angle);
    for (const Vec2& v : local) world.push_back(x + rotate(v, c, s));
    return Body{world, x, Vec2(std::cos(angle), std::sin(angle)), Vec2::Zero(), 0.0, mass, 1.0, radius};
  }
};

Placed placed(const Spheropolygon& s) {
  Placed p;
  p.local.assign(s.vertices().begin(), s.vertices().end());
  p.radius = s.radius();
  return p;
}

using FrictionlessB = ComposedLaw<SpheropolygonNormal, NoTangential, NoDamping>;

struct PairResult {
  double energy = 0;
  Vec2 force_j = Vec2::Zero();
  double torque_i = 0, torque_j = 0;
  int points = 0;
};

PairResult evaluate(const FrictionlessB& law, Placed& a, Placed& b) {
  PairResult r;
  ContactState state;
  EnergyFlows flows;
  const Body bi = a.body(), bj = b.body();
  law.interact(bi, bj, state, 0.0, flows, [&](const Vec2& p, const Vec2& f) {
    r.force_j += f;
    r.torque_j += cross(Vec2(p - bj.position), f);
    r.torque_i -= cross(Vec2(p - bi.position), f);
  });
  r.energy = flows.normal_energy;
  r.points = state.points;
  return r;
}

double pair_energy(const FrictionlessB& law, Placed a, Placed b) { return evaluate(law, a, b).energy; }

}  // namespace

// ---------------------------------------------------------------------------
// Mass properties.

TEST(Spheropolygon, DiskClosedForm) {
  const double r = 0.3;
  const std::vector<Vec2> v = {{1.5, -2.0}};
  const Spheropolygon s = Spheropolygon::from_world(v, r);
  EXPECT_NEAR(s.area(), kPi * r * r, 1e-15);
  EXPECT_NEAR((s.origin() - v[0]).norm(), 0, 1e-15);
  EXPECT_NEAR(s.polar_moment(), kPi * r * r * r * r / 2, 1e-16);
  EXPECT_NEAR(s.bounding_radius(), r, 1e-15);
  EXPECT_NEAR(s.vertices()[0].norm(), 0, 1e-15);
  EXPECT_EQ(s.radius(), r);
}

TEST(Spheropolygon, StadiumClosedForm) {
  const double r = 0.2, l = 1.3, phi = 0.7;
  const Vec2 c(0.4, 0.9), u(std::cos(phi), std::sin(phi));
  const std::vector<Vec2> v = {c - 0.5 * l * u, c + 0.5 * l * u};
  const Spheropolygon s = Spheropolygon::from_world(v, r);
  EXPECT_NEAR(s.area(), 2 * r * l + kPi * r * r, 1e-14);
  EXPECT_NEAR((s.origin() - c).norm(), 0, 1e-14);
  // Rectangle l × 2r plus two half disks with centres ±l/2 from the middle.
  const double half = kPi * r * r * r * r / 4 + kPi * r * r * l * l / 8 + 2 * r * r * r * l / 3;
  EXPECT_NEAR(s.polar_moment(), 2 * r * l * (l * l + 4 * r * r) / 12 + 2 * half, 1e-14);
  EXPECT_NEAR(s.bounding_radius(), l / 2 + r, 1e-14);
  EXPECT_NEAR(s.core_perimeter(), 2 * l, 1e-14);
}

TEST(Spheropolygon, RoundedSquareClosedForm) {
  const double a = 1.0, r = 0.25;
  const std::vector<Vec2> v = {{2, 3}, {2 + a, 3}, {2 + a, 3 + a}, {2, 3 + a}};
  const Spheropolygon s = Spheropolygon::from_world(v, r);
  EXPECT_NEAR(s.area(), a * a + 4 * a * r + kPi * r * r, 1e-14);
  EXPECT_NEAR((s.origin() - Vec2(2 + a / 2, 3 + a / 2)).norm(), 0, 1e-14);
  const double square = a * a * a * a / 6;
  const double band = a * r * (a * a + r * r) / 12 + a * r * (a / 2 + r / 2) * (a / 2 + r / 2);
  const double quarter = kPi * r * r * r * r / 8 + kPi * r * r / 4 * a * a / 2 + 2 * a * r * r * r / 3;
  EXPECT_NEAR(s.polar_moment(), square + 4 * band + 4 * quarter, 1e-13);
  EXPECT_NEAR(s.bounding_radius(), a / std::sqrt(2.0) + r, 1e-14);
}

TEST(Spheropolygon, ZeroRadiusIsThePolygon) {
  const std::vector<Vec2> v = {{0, 0}, {3, 0}, {1, 2}};
  const Spheropolygon s = Spheropolygon::from_world(v, 0.0);
  const ConvexPolygon p = ConvexPolygon::from_world(v);
  EXPECT_NEAR(s.area(), p.area(), 1e-14);
  EXPECT_NEAR((s.origin() - p.origin()).norm(), 0, 1e-14);
  EXPECT_NEAR(s.polar_moment(), p.polar_moment(), 1e-13);
  EXPECT_NEAR(s.bounding_radius(), p.bounding_radius(), 1e-14);
}

// Random cores of 1–9 vertices against the fine outline polygon (inscribed:
// its relative error is O(1 / per_arc²), ~1e-9 here).
TEST(Spheropolygon, RandomCoresMatchFineOutline) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 1 + trial % 9;
    std::vector<Vec2> core;
    if (n == 1) core = {Vec2(u(rng), u(rng))};
    else if (n == 2) core = {Vec2(u(rng), u(rng)), Vec2(1 + u(rng), u(rng))};
    else core = random_core(rng, n, 1.0);
    const Vec2 shift(3 * u(rng) - 1.5, 3 * u(rng) - 1.5);
    for (Vec2& v : core) v += shift;
    const double r = 0.05 + 0.6 * u(rng);
    const Spheropolygon s = Spheropolygon::from_world(core, r);
    const std::vector<Vec2> outline = swept_outline(core, r, 20000);
    const double area = signed_area(outline);
    const Vec2 c = area_centroid(outline);
    std::vector<Vec2> centred;
    for (const Vec2& p : outline) centred.push_back(p - c);
    const double j = polar_moment(centred);
    EXPECT_NEAR(s.area(), area, 1e-8 * area) << "trial " << trial;
    EXPECT_NEAR((s.origin() - c).norm(), 0, 1e-8 * std::sqrt(area)) << "trial " << trial;
    EXPECT_NEAR(s.polar_moment(), j, 1e-8 * j) << "trial " << trial;
    // Swept area A + r L + π r².
    EXPECT_NEAR(s.area(), s.core_area() + r * s.core_perimeter() + kPi * r * r, 1e-12 * area);
    double reach = 0;
    for (const Vec2& p : outline) reach = std::max(reach, (p - s.origin()).norm());
    EXPECT_GE(s.bounding_radius(), reach - 1e-12);
    EXPECT_LE(s.bounding_radius(), reach + 1e-6);
  }
}

TEST(Spheropolygon, SweptCentroidDiffersFromCoreCentroid) {
  // A thin right triangle: the swept band weights the boundary, not the area.
  const std::vector<Vec2> v = {{0, 0}, {4, 0}, {0, 1}};
  const Spheropolygon s = Spheropolygon::from_world(v, 0.5);
  const Vec2 core_c = area_centroid(v);
  EXPECT_GT((s.origin() - core_c).norm(), 1e-3);
}

TEST(Spheropolygon, RejectsMalformedInput) {
  auto error_of = [](std::vector<Vec2> v, double r) -> std::string {
    try {
      (void)Spheropolygon::from_world(v, r);
    } catch (const GeometryError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of({{0, 0}}, 0.0).find("needs a sweep radius > 0"), std::string::npos);
  EXPECT_NE(error_of({{0, 0}, {1, 0}}, 0.0).find("needs a sweep radius > 0"), std::string::npos);
  EXPECT_NE(error_of({{0, 0}, {0, 0}}, 0.1).find("coincide"), std::string::npos);
  EXPECT_NE(error_of({}, 0.1).find("at least 1 vertex"), std::string::npos);
  EXPECT_NE(error_of({{0, 0}, {0, 1}, {1, 0}}, 0.1).find("clockwise"), std::string::npos);
  EXPECT_NE(error_of({{0, 0}, {1, 0}, {0, 1}}, -0.1).find("≥ 0"), std::string::npos);
  EXPECT_EQ(error_of({{0, 0}, {1, 0}, {0, 1}}, 0.0), "");
}

// ---------------------------------------------------------------------------
// Forces are the gradient of the potential.

namespace {

struct Gradient {
  Vec2 force_j;  // −∂U/∂x_j
  double torque_i, torque_j;
};

Gradient finite_differences(const FrictionlessB& law, const Placed& a, const Placed& b, double h) {
  auto shifted = [](Placed p, Vec2 dx, double da) {
    p.x += dx;
    p.angle += da;
    return p;
  };
  Gradient g;
  const double ex = pair_energy(law, a, shifted(b, {h, 0}, 0)) - pair_energy(law, a, shifted(b, {-h, 0}, 0));
  const double ey = pair_energy(law, a, shifted(b, {0, h}, 0)) - pair_energy(law, a, shifted(b, {0, -h}, 0));
  g.force_j = -Vec2(ex, ey) / (2 * h);
  g.torque_j = -(pair_energy(law, a, shifted(b, {0, 0}, h)) - pair_energy(law, a, shifted(b, {0, 0}, -h))) / (2 * h);
  g.torque_i = -(pair_energy(law, shifted(a, {0, 0}, h), b) - pair_energy(law, shifted(a, {0, 0}, -h), b)) / (2 * h);
  return g;
}

Spheropolygon random_spheropolygon(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec2> core;
  if (n == 1) core = {Vec2::Zero()};
  else if (n == 2) core = {Vec2(-0.5 - 0.5 * u(rng), 0), Vec2(0.5 + 0.5 * u(rng), 0.3 * u(rng))};
  else core = random_core(rng, n, 0.6 + 0.6 * u(rng));
  return Spheropolygon::from_world(core, 0.1 + 0.3 * u(rng));
}

}  // namespace

TEST(SpheropolygonLaw, ForcesAndTorquesAreExactGradients) {
  const FrictionlessB law(SpheropolygonNormal({1.0}), NoTangential{}, NoDamping{});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  int tested = 0, multi = 0;
  double worst = 0;
  for (int trial = 0; tested < 300 && trial < 100000; ++trial) {
    const int ni = 1 + static_cast<int>(u(rng) * 8), nj = 1 + static_cast<int>(u(rng) * 8);
    Placed a = placed(random_spheropolygon(rng, ni)), b = placed(random_spheropolygon(rng, nj));
    a.angle = 2 * kPi * u(rng);
    b.angle = 2 * kPi * u(rng);
    a.x = Vec2(u(rng), u(rng));
    const double reach = Spheropolygon::from_world(a.local, a.radius).bounding_radius() +
                         Spheropolygon::from_world(b.local, b.radius).bounding_radius();
    const double phi = 2 * kPi * u(rng);
    b.x = a.x + (0.3 + 0.7 * u(rng)) * reach * Vec2(std::cos(phi), std::sin(phi));
    const PairResult r = evaluate(law, a, b);
    if (r.points == 0) continue;
    ++tested;
    multi += r.points > 1;
    const Gradient g = finite_differences(law, a, b, 1e-6);
    const double L = reach;  // torque scale: force × size
    const double scale = std::max({r.force_j.norm(), std::abs(r.torque_i) / L, std::abs(r.torque_j) / L});
    ASSERT_GT(scale, 0);
    const double err = std::max({(r.force_j - g.force_j).norm(), std::abs(r.torque_i - g.torque_i) / L,
                                 std::abs(r.torque_j - g.torque_j) / L}) / scale;
    worst = std::max(worst, err);
    EXPECT_LE(err, 1e-6) << "trial " << trial << ": " << r.points << " points";
  }
  RecordProperty("worst_relative_error", fmt::format("{:.3e}", worst));
  EXPECT_EQ(tested, 300);
  EXPECT_GT(multi, 50);  // many configurations have several vertex–edge pairs
}

TEST(SpheropolygonLaw, WallForcesAreExactGradients) {
  using Law = ComposedLaw<SpheropolygonNormal, NoTangential, NoDamping>;
  const Law law(SpheropolygonNormal({1.0}), NoTangential{}, NoDamping{});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  auto run = [&](Placed p, const WallBody& w, Vec2& force_i, double& torque_i) {
    ContactState state;
    EnergyFlows flows;
    const Body b = p.body();
    force_i = Vec2::Zero();
    torque_i = 0;
    law.interact(b, w, state, 0.0, flows, [&](const Vec2& pt, const Vec2& f) {
      force_i -= f;
      torque_i -= cross(Vec2(pt - b.position), f);
    });
    return flows.normal_energy;
  };
  int tested = 0;
  for (int trial = 0; tested < 100 && trial < 10000; ++trial) {
    Placed p = placed(random_spheropolygon(rng, 1 + static_cast<int>(u(rng) * 8)));
    p.angle = 2 * kPi * u(rng);
    const double phi = 2 * kPi * u(rng);
    const WallBody w{Vec2(std::cos(phi), std::sin(phi)), 0.2, Vec2::Zero(), Vec2::Zero(), 1.0};
    const double br = Spheropolygon::from_world(p.local, p.radius).bounding_radius();
    p.x = (0.2 + br * (0.2 + 0.8 * u(rng))) * w.inward;
    Vec2 f, df;
    double t, dt;
    if (!(run(p, w, f, t) > 0)) continue;
    ++tested;
    const double h = 1e-6;
    auto energy = [&](Vec2 dx, double da) {
      Placed q = p;
      q.x += dx;
      q.angle += da;
      return run(q, w, df, dt);
    };
    const Vec2 fd(-(energy({h, 0}, 0) - energy({-h, 0}, 0)) / (2 * h), -(energy({0, h}, 0) - energy({0, -h}, 0)) / (2 * h));
    const double td = -(energy({0, 0}, h) - energy({0, 0}, -h)) / (2 * h);
    const double scale = std::max(f.norm(), std::abs(t) / br);
    EXPECT_LE((f - fd).norm() / scale, 1e-6) << "trial " << trial;
    EXPECT_LE(std::abs(t - td) / br / scale, 1e-6) << "trial " << trial;
    EXPECT_GT(f.dot(w.inward), 0);  // pushed back into the box
  }
  EXPECT_EQ(tested, 100);
}

// ---------------------------------------------------------------------------
// Closed-form cases.

TEST(SpheropolygonLaw, DisksHeadOn) {
  const double kn = 2.5e6, ri = 0.01, rj = 0.02, d = 0.027;
  const SpheropolygonNormal normal({kn});
  Placed a = placed(Spheropolygon::from_world(std::vector<Vec2>{{0, 0}}, ri));
  Placed b = placed(Spheropolygon::from_world(std::vector<Vec2>{{0, 0}}, rj));
  b.x = Vec2(d, 0);
  int n = 0;
  normal.points(a.body(), b.body(), [&](const ContactPoint& g) {
    ++n;
    EXPECT_NEAR(g.fn, kn * (ri + rj - d), 1e-9 * kn * ri);
    EXPECT_NEAR(g.overlap, ri + rj - d, 1e-15);
    EXPECT_NEAR((g.normal - Vec2(1, 0)).norm(), 0, 1e-15);
    // Midpoint of the overlap: between the surfaces at x = d − r_j and x = r_i.
    EXPECT_NEAR((g.point - Vec2(0.5 * (d - rj + ri), 0)).norm(), 0, 1e-15);
    EXPECT_NEAR(g.energy, 0.5 * kn * (ri + rj - d) * (ri + rj - d), 1e-12);
  });
  EXPECT_EQ(n, 1);
  b.x = Vec2(ri + rj + 1e-9, 0);
  normal.points(a.body(), b.body(), [&](const ContactPoint&) { ++n; });
  EXPECT_EQ(n, 1);  // apart: no point
}

TEST(SpheropolygonLaw, DiskAgainstStadiumAndPolygonEdgeCountsOnce) {
  const double kn = 1.0, r = 0.1;
  const SpheropolygonNormal normal({kn});
  Placed disk = placed(Spheropolygon::from_world(std::vector<Vec2>{{0, 0}}, r));
  Placed stadium = placed(Spheropolygon::from_world(std::vector<Vec2>{{-1, 0}, {1, 0}}, r));
  Placed square = placed(Spheropolygon::from_world(std::vector<Vec2>{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, r));
  for (Placed* other : {&stadium, &square}) {
    const double top = other == &stadium ? 0.0 : 1.0;
    for (bool disk_first : {true, false}) {
      disk.x = Vec2(0.2, top + 0.15);
      Vec2 force_on_disk = Vec2::Zero();
      int n = 0;
      const Body bd = disk.body(), bo = other->body();
      auto emit = [&](const ContactPoint& g) {
        ++n;
        force_on_disk += (disk_first ? -1.0 : 1.0) * g.fn * g.normal;
      };
      if (disk_first) normal.points(bd, bo, emit);
      else normal.points(bo, bd, emit);
      EXPECT_EQ(n, 1);
      EXPECT_NEAR((force_on_disk - Vec2(0, kn * (2 * r - 0.15))).norm(), 0, 1e-14);
    }
  }
}

TEST(SpheropolygonLaw, VertexFacingACornerIsSeenByBothEdges) {
  const double kn = 1.0, r = 0.1;
  const SpheropolygonNormal normal({kn});
  Placed square = placed(Spheropolygon::from_world(std::vector<Vec2>{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, r));
  Placed disk = placed(Spheropolygon::from_world(std::vector<Vec2>{{0, 0}}, r));
  const Vec2 bisector = Vec2(1, 1).normalized();
  const double d = 0.15;
  disk.x = Vec2(1, 1) + d * bisector;
  std::vector<ContactPoint> pts;
  normal.points(square.body(), disk.body(), [&](const ContactPoint& g) { pts.push_back(g); });
  ASSERT_EQ(pts.size(), 2u);  // the two edges of the corner; the disk has no edge
  Vec2 f = Vec2::Zero();
  for (const ContactPoint& g : pts) {
    EXPECT_NEAR(g.overlap, 2 * r - d, 1e-14);
    EXPECT_NEAR((g.normal - bisector).norm(), 0, 1e-14);
    f += g.fn * g.normal;
  }
  EXPECT_NEAR((f - 2 * kn * (2 * r - d) * bisector).norm(), 0, 1e-14);
  // Same vertex (of j), neighbouring edges 0 → 1 and 1 → 2: they continue
  // into each other.
  EXPECT_NE(pts[0].feature, pts[1].feature);
  EXPECT_TRUE(SpheropolygonNormal::continues(pts[0].feature, pts[1].feature));

  // A polygon's vertex against the corner: 2 pairs (its vertex vs the two
  // edges) + 2 pairs (the corner vs its two edges at that vertex) = 4.
  Placed diamond = placed(Spheropolygon::from_world(std::vector<Vec2>{{0, -1}, {1, 0}, {0, 1}, {-1, 0}}, r));
  diamond.x = Vec2(1, 1) + (1 + d) * bisector;
  diamond.angle = kPi / 4;  // vertex {-1, 0} rotated to point along −bisector
  std::vector<ContactPoint> q;
  normal.points(square.body(), diamond.body(), [&](const ContactPoint& g) { q.push_back(g); });
  EXPECT_EQ(q.size(), 4u);
  for (const ContactPoint& g : q) EXPECT_NEAR(g.overlap, 2 * r - d, 1e-12);
}

TEST(SpheropolygonLaw, FeatureKeysAndContinuation) {
  const auto f = [](bool j, int v, int e, int n) { return SpheropolygonNormal::feature(j, v, e, n); };
  EXPECT_TRUE(SpheropolygonNormal::continues(f(false, 2, 0, 5), f(false, 2, 4, 5)));   // wraps
  EXPECT_TRUE(SpheropolygonNormal::continues(f(true, 3, 1, 4), f(true, 3, 2, 4)));
  EXPECT_FALSE(SpheropolygonNormal::continues(f(false, 2, 0, 5), f(false, 2, 2, 5)));  // not neighbours
  EXPECT_FALSE(SpheropolygonNormal::continues(f(false, 2, 0, 5), f(false, 3, 1, 5)));  // other vertex
  EXPECT_FALSE(SpheropolygonNormal::continues(f(false, 2, 0, 5), f(true, 2, 1, 5)));   // other owner
  EXPECT_FALSE(SpheropolygonNormal::continues(f(false, 2, 0, 5), f(false, 2, 0, 5)));  // itself
  EXPECT_FALSE(SpheropolygonNormal::continues(f(false, 0, 0, 1), f(false, 0, 0, 1)));  // stadium/wall
  EXPECT_LT(f(true, 31, 31, 32), 1u << 31);  // fits the int of a stored ContactSpec
}

// The spring follows its vertex to the neighbouring edge when the old pair
// is gone; a pair still present keeps its own spring.
TEST(SpheropolygonLaw, SpringFollowsVertexToNeighbouringEdge) {
  using Law = ComposedLaw<SpheropolygonNormal, CundallStrack, NoDamping>;
  const Law law(SpheropolygonNormal({1.0}), CundallStrack({1.0, 10.0}), NoDamping{});
  const double r = 0.1;
  Placed square = placed(Spheropolygon::from_world(std::vector<Vec2>{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, r));
  Placed disk = placed(Spheropolygon::from_world(std::vector<Vec2>{{0, 0}}, r));
  // Square is body i (edges 0: bottom, 1: right, 2: top, 3: left); disk j.
  const std::uint32_t top = SpheropolygonNormal::feature(true, 0, 2, 4);
  const std::uint32_t right = SpheropolygonNormal::feature(true, 0, 1, 4);
  auto run = [&](ContactState& s) {
    EnergyFlows flows;
    law.interact(square.body(), disk.body(), s, 1e-3, flows, [](const Vec2&, const Vec2&) {});
  };
  // Only the right edge in reach; the state remembers a spring on the top edge.
  disk.x = Vec2(1.15, 0.5);
  ContactState s;
  s.springs = 1;
  s.spring[0].feature = top;
  s.spring[0].xi = 0.01;
  run(s);
  ASSERT_EQ(s.springs, 1);
  EXPECT_EQ(s.spring[0].feature, right);
  EXPECT_EQ(s.spring[0].xi, 0.01);  // continued (at rest: v_t = 0), not restarted
  // At the corner both pairs are in reach: the top pair keeps its spring, the
  // right pair starts its own.
  disk.x = Vec2(1, 1) + 0.15 * Vec2(1, 1).normalized();
  s = ContactState{};
  s.springs = 1;
  s.spring[0].feature = top;
  s.spring[0].xi = 0.01;
  run(s);
  ASSERT_EQ(s.springs, 2);
  ASSERT_NE(s.find(top), nullptr);
  ASSERT_NE(s.find(right), nullptr);
  EXPECT_EQ(s.find(top)->xi, 0.01);
  EXPECT_EQ(s.find(right)->xi, 0.0);
}

// ---------------------------------------------------------------------------
// Scenes with law B.

namespace {


Scene law_b_scene() {
  Scene s;
  s.contact.law = "spheropolygon";
  s.contact.tangential = "none";
  s.contact.gamma_n = s.contact.gamma_t = 0;
  s.walls.enabled = false;
  s.gravity.enabled = false;
  s.integrator.dt = 1e-6;
  ParticleSpec a, b, c;
  a.vertices = test::regular_polygon(5, 0.005, {0.0, 0.0}, 0.1);
  a.radius = 0.001;
  a.velocity = {1.0, 0.1};
  a.angular_velocity = 20;
  b.vertices = {{0.012, 0.001}};
  b.radius = 0.004;
  b.velocity = {-0.5, 0.0};
  c.vertices = {{0.006, -0.009}, {0.014, -0.006}};
  c.radius = 0.002;
  c.velocity = {0.0, 0.3};
  c.angular_velocity = -15;
  s.particles = {a, b, c};
  return s;
}

std::string scene_error(const Scene& s) {
  try {
    (void)World::from_scene(s);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SpheropolygonScene, RadiusMustMatchTheLaw) {
  Scene s = law_b_scene();
  EXPECT_EQ(scene_error(s), "");
  s.particles[1].radius = 0;
  s.particles[1].line = 17;
  const std::string e = scene_error(s);
  EXPECT_NE(e.find(":17: particle 1"), std::string::npos) << e;
  EXPECT_NE(e.find("needs radius > 0"), std::string::npos) << e;

  Scene a = law_b_scene();
  a.contact.law = "overlap_area";
  a.particles = {a.particles[0]};
  a.particles[0].line = 9;
  const std::string ea = scene_error(a);
  EXPECT_NE(ea.find(":9: particle 0"), std::string::npos) << ea;
  EXPECT_NE(ea.find("needs contact.law = \"spheropolygon\""), std::string::npos) << ea;
}

TEST(SpheropolygonScene, SpheropolygonParticlesCarryTheSweptShape) {
  World w = World::from_scene(law_b_scene());
  const Particles& p = w.particles();
  ASSERT_EQ(p.size(), 3u);
  const Spheropolygon disk = Spheropolygon::from_world(std::vector<Vec2>{{0.012, 0.001}}, 0.004);
  EXPECT_NEAR(p.mass(1), 1000.0 * disk.area(), 1e-15);
  EXPECT_NEAR(p.inertia(1), 1000.0 * disk.polar_moment(), 1e-18);
  EXPECT_EQ(p.sweep_radius(1), 0.004);
  EXPECT_NEAR(p.bounding_radius(1), 0.004, 1e-15);
  EXPECT_NEAR(p.bounding_radius(2), 0.5 * std::hypot(0.008, 0.003) + 0.002, 1e-12);
}

// Undamped, frictionless law B conserves E_kin + U up to the integrator's
// error, through a three-body collision of a polygon, a disk and a stadium:
// the worst drift is small and shrinks quickly with Δt (observed ≈ 6.6e-4 at
// Δt = 1e-6 s ≈ 0.06 t_s, 5.6e-5 at Δt/4). Law A has no such limit.
TEST(SpheropolygonScene, FrictionlessCollisionConservesEnergy) {
  auto drift = [](double dt) {
    Scene scene = law_b_scene();
    scene.integrator.dt = dt;
    World w = World::from_scene(scene);
    w.initialise();
    const double e0 = w.particles().kinetic_energy() + w.energy().last.normal_energy;
    double worst = 0, peak_u = 0;
    for (int k = 0; k < static_cast<int>(std::lround(0.02 / dt)); ++k) {
      w.step();
      const double u = w.energy().last.normal_energy;
      peak_u = std::max(peak_u, u);
      worst = std::max(worst, std::abs(w.particles().kinetic_energy() + u - e0));
    }
    EXPECT_GT(peak_u, 0.3 * e0);  // a real collision: most energy stored at the peak
    return worst / e0;
  };
  const double coarse = drift(1e-6), fine = drift(2.5e-7);
  EXPECT_LT(coarse, 2e-3);
  EXPECT_LT(fine, coarse / 5) << "coarse " << coarse << " fine " << fine;
}

// ---------------------------------------------------------------------------
// Minkowski samples: eroded Voronoi cells swept by r.

TEST(SpheropolygonSample, ErodedCellsSweptReproduceTheCells) {
  SampleSettings s;
  s.cells_x = s.cells_y = 8;
  s.cell_size = 0.01;
  s.seed = 3;
  const std::vector<ParticleSpec> cells = voronoi_sample(s);
  const double r = 0.0006;
  s.radius = r;
  const std::vector<ParticleSpec> cores = voronoi_sample(s);
  ASSERT_EQ(cells.size(), cores.size());
  int exact = 0;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const std::vector<Vec2>& cell = cells[k].vertices;
    EXPECT_EQ(cores[k].radius, r);
    const Spheropolygon sp = Spheropolygon::from_world(cores[k].vertices, r);
    const double cell_area = signed_area(cell);
    EXPECT_LE(sp.area(), cell_area * (1 + 1e-12)) << "cell " << k;
    // The core keeps distance ≥ r from every edge of its cell: core ⊕ r ⊆ cell.
    for (std::size_t e = 0; e < cell.size(); ++e) {
      const Vec2 d = cell[(e + 1) % cell.size()] - cell[e];
      const Vec2 out = Vec2(d.y(), -d.x()).normalized();
      for (const Vec2& v : cores[k].vertices) EXPECT_LE(out.dot(v - cell[e]), -r + 1e-12) << "cell " << k;
    }
    // No edge vanished: the swept core is the cell with rounded corners, the
    // difference r² Σ (tan(θ/2) − θ/2) over the exterior angles θ (4 − π for
    // the four right angles of a square).
    if (cores[k].vertices.size() == cell.size()) {
      double missing = 0;
      for (std::size_t e = 0; e < cell.size(); ++e) {
        const Vec2 d0 = cell[e] - cell[(e + cell.size() - 1) % cell.size()];
        const Vec2 d1 = cell[(e + 1) % cell.size()] - cell[e];
        const double theta = std::atan2(cross(d0, d1), d0.dot(d1));
        missing += r * r * (std::tan(theta / 2) - theta / 2);
      }
      EXPECT_NEAR(cell_area - sp.area(), missing, 1e-9 * cell_area) << "cell " << k;
      ++exact;
    } else {
      EXPECT_LT(cores[k].vertices.size(), cell.size());
    }
  }
  EXPECT_GT(exact, static_cast<int>(cells.size()) / 2);
  // Too large a radius erodes cells away.
  s.radius = 0.01;
  EXPECT_THROW((void)voronoi_sample(s), SceneError);
}

TEST(SpheropolygonSample, LawBSceneFromSample) {
  Scene scene;
  scene.contact.law = "spheropolygon";
  SampleSettings s;
  s.cells_x = s.cells_y = 4;
  s.radius = 0.0005;
  scene.sample = s;
  World w = World::from_scene(scene);
  ASSERT_EQ(w.particles().size(), 16u);
  for (std::size_t i = 0; i < 16; ++i) EXPECT_EQ(w.particles().sweep_radius(i), 0.0005);
  for (int k = 0; k < 10; ++k) w.step();
  scene.contact.law = "overlap_area";
  EXPECT_THROW((void)World::from_scene(scene), SceneError);
}

TEST(SpheropolygonScene, RoundedSquareMinkowskiIdentity) {
  // The square's closed form: the corners lose (4 − π) r².
  const double a = 1.0, r = 0.1;
  const std::vector<Vec2> core = {{r, r}, {a - r, r}, {a - r, a - r}, {r, a - r}};
  EXPECT_NEAR(a * a - Spheropolygon::from_world(core, r).area(), (4 - kPi) * r * r, 1e-14);
}
