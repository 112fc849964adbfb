// Micromechanics (lib/measure/micromechanics.hpp) and its files
// (lib/io/micro_output.hpp): hand-built contact sets against analytic values,
// and a small cyclic run whose files must agree with each other and with the
// Coulomb law.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "io/micro_output.hpp"
#include "io/scene.hpp"
#include "loading/protocol.hpp"
#include "measure/micromechanics.hpp"

namespace fs = std::filesystem;
using namespace sprat;

namespace {

constexpr double kPi = std::numbers::pi;
const fs::path kData = SPRAT_TEST_DATA_DIR;

Vec2 unit(double phi) { return {std::cos(phi), std::sin(phi)}; }

// A CSV file as rows of named cells.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::size_t col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error("no column " + name);
    return static_cast<std::size_t>(it - header.begin());
  }
  double num(std::size_t row, const std::string& name) const { return std::stod(rows[row][col(name)]); }
  const std::string& text(std::size_t row, const std::string& name) const { return rows[row][col(name)]; }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

Csv read_csv(const fs::path& p) {
  std::ifstream f(p);
  if (!f) throw std::runtime_error(p.string() + ": missing");
  Csv c;
  std::string line;
  std::getline(f, line);
  c.header = split(line);
  while (std::getline(f, line)) c.rows.push_back(split(line));
  return c;
}

World two_particle_world(const std::string& particles, const std::string& law = "overlap_area") {
  return World::from_scene(parse_scene("[contact]\nlaw = \"" + law +
                                           "\"\n[walls]\nenabled = false\n[gravity]\nenabled = false\n" + particles,
                                       "two.toml"));
}

}  // namespace

TEST(Fabric, HandBuiltNormalsGiveTheAnalyticTensor) {
  // n at 0°, 90° and 45° (the last one not normalised): F = (1/3)[[1.5, 0.5], [0.5, 1.5]].
  const std::vector<Vec2> normals{{1, 0}, {0, -1}, {2, 2}};
  const Mat2 F = fabric_tensor(normals);
  EXPECT_NEAR(F(0, 0), 0.5, 1e-15);
  EXPECT_NEAR(F(1, 1), 0.5, 1e-15);
  EXPECT_NEAR(F(0, 1), 1.0 / 6, 1e-15);
  EXPECT_NEAR(F(1, 0), 1.0 / 6, 1e-15);
  // Isotropic: k equally spaced directions give I/2.
  std::vector<Vec2> ring;
  for (int k = 0; k < 12; ++k) ring.push_back(unit(2 * kPi * k / 12 + 0.1));
  const Mat2 I2 = fabric_tensor(ring);
  EXPECT_NEAR(I2(0, 0), 0.5, 1e-14);
  EXPECT_NEAR(I2(1, 1), 0.5, 1e-14);
  EXPECT_NEAR(I2(0, 1), 0.0, 1e-14);
  EXPECT_EQ(fabric_tensor(std::vector<Vec2>{}), Mat2::Zero());
}

TEST(Histogram, CountsSumToValuesAndEndsAreClamped) {
  const std::vector<double> v{0.0, 0.1, 0.25, 0.2500000001, 0.5, -1.0, 0.99, 1.0};
  const Histogram h = histogram(v, 4, 0.0, 1.0);
  ASSERT_EQ(h.counts.size(), 4u);
  EXPECT_EQ(h.total(), v.size());
  EXPECT_EQ(h.counts[0], 3u);  // 0, 0.1, −1 (clamped)
  EXPECT_EQ(h.counts[1], 2u);  // 0.25, 0.2500000001
  EXPECT_EQ(h.counts[2], 1u);  // 0.5
  EXPECT_EQ(h.counts[3], 2u);  // 0.99, 1.0 (the upper edge belongs to the last bin)
  EXPECT_DOUBLE_EQ(h.bin_width(), 0.25);
}

TEST(Distributions, UseParticlePairsOnlyWithHundredBins) {
  std::vector<ContactRecord> c(5);
  for (int k = 0; k < 5; ++k) {
    c[k].i = k;
    c[k].j = k + 1;
    c[k].fn = 10.0 * (k + 1);
    c[k].tan_eta = 0.05 * k + 0.001;  // 0.001 … 0.201, clear of bin edges
  }
  c[4].j = -2;      // a wall contact: left out
  c[4].fn = 1000;   // would move the f_n range
  const ForceDistributions d = force_distributions(c, 0.25);
  ASSERT_EQ(d.fn.counts.size(), 100u);
  ASSERT_EQ(d.tan_eta.counts.size(), 100u);
  EXPECT_EQ(d.fn.total(), 4u);
  EXPECT_EQ(d.tan_eta.total(), 4u);
  EXPECT_EQ(d.fn.hi, 40.0);
  EXPECT_EQ(d.fn.counts[99], 1u);   // the largest force sits in the last bin
  EXPECT_NEAR(d.tan_eta.hi, 0.25, 1e-12);  // tan η's range ends at μ
  EXPECT_EQ(d.tan_eta.counts[0], 1u);
  EXPECT_EQ(d.tan_eta.counts[60], 1u);  // 0.151 / 0.25 · 100 = 60.4
}

TEST(Orientation, CountsEachContactFromBothGrainsAndIntegratesToCoordination) {
  const std::vector<Vec2> normals{unit(0.05), unit(1.0), unit(2.0), unit(4.0), unit(5.5)};
  const std::size_t particles = 7;
  const OrientationHistogram h = orientation_histogram(normals, 36, particles);
  std::size_t total = 0;
  double integral = 0;
  for (std::size_t k = 0; k < 36; ++k) {
    total += h.counts[k];
    integral += h.omega[k] * h.bin_width();
    EXPECT_EQ(h.counts[k], h.counts[(k + 18) % 36]) << k;  // φ and φ + π
  }
  EXPECT_EQ(total, 2 * normals.size());
  EXPECT_NEAR(integral, 2.0 * normals.size() / particles, 1e-12);
  EXPECT_EQ(h.counts[0], 1u);  // 0.05 rad is in [0, 10°)
}

TEST(Eq7, RecoversTheCoefficientOfAnExactProfile) {
  for (const HalfCycle phase : {HalfCycle::loading, HalfCycle::unloading}) {
    OrientationHistogram h;
    h.counts.assign(36, 0);
    const double a = 0.37, coordination = 4.4;
    for (std::size_t k = 0; k < 36; ++k) {
      const double phi = h.bin_centre(k);
      h.omega.push_back(a * (phase == HalfCycle::loading ? 1 - std::cos(2 * phi) : 1 - std::sin(2 * phi)));
    }
    const Eq7Fit f = fit_eq7(h, phase, coordination);
    EXPECT_NEAR(f.coefficient, a, 1e-14);
    EXPECT_NEAR(f.n_s, 2 * kPi * a / coordination, 1e-14);
    EXPECT_NEAR(f.r2, 1.0, 1e-12);
    EXPECT_NEAR(f.c0, a, 1e-12);
    EXPECT_NEAR(f.c_cos, phase == HalfCycle::loading ? -a : 0.0, 1e-12);
    EXPECT_NEAR(f.c_sin, phase == HalfCycle::loading ? 0.0 : -a, 1e-12);
    // φ measured from the vertical: that profile is the one turned by 90°,
    // and this one no longer fits.
    EXPECT_LT(fit_eq7(h, phase, coordination, kPi / 2).r2, 0.5);
    OrientationHistogram turned = h;
    for (std::size_t k = 0; k < 36; ++k) {
      const double phi = h.bin_centre(k) - kPi / 2;
      turned.omega[k] = a * (phase == HalfCycle::loading ? 1 - std::cos(2 * phi) : 1 - std::sin(2 * phi));
    }
    const Eq7Fit v = fit_eq7(turned, phase, coordination, kPi / 2);
    EXPECT_NEAR(v.coefficient, a, 1e-14);
    EXPECT_NEAR(v.r2, 1.0, 1e-12);
    EXPECT_NEAR(v.c_cos, phase == HalfCycle::loading ? a : 0.0, 1e-12);  // 1 − cos(2φ − π) = 1 + cos 2φ
    EXPECT_NEAR(v.c_sin, phase == HalfCycle::loading ? 0.0 : a, 1e-12);
    // The other phase's shape fits worse.
    const Eq7Fit wrong = fit_eq7(h, phase == HalfCycle::loading ? HalfCycle::unloading : HalfCycle::loading, coordination);
    EXPECT_LT(wrong.r2, 0.5);
  }
}

TEST(Vorticity, RigidRotationAndPureShear) {
  // A 4 × 4 lattice, each point joined to its right and upper neighbours.
  std::vector<Vec2> X;
  std::vector<std::pair<int, int>> pairs;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      X.emplace_back(0.01 * x + 0.001 * y, 0.01 * y);
      const int k = 4 * y + x;
      if (x < 3) pairs.emplace_back(k, k + 1);
      if (y < 3) pairs.emplace_back(k, k + 4);
    }
  pairs.emplace_back(0, -1);  // wall pairs are ignored
  const double theta = 1e-4;  // counter-clockwise: u = θ ẑ × X
  std::vector<Vec2> rotation, shear;
  for (const Vec2& x : X) {
    rotation.push_back(cross(theta, x) + Vec2(3e-5, -2e-5));
    shear.emplace_back(2e-4 * x.y(), 2e-4 * x.x());  // symmetric gradient
  }
  const ParticleVorticity r = particle_vorticity(X, rotation, pairs);
  const ParticleVorticity s = particle_vorticity(X, shear, pairs);
  for (std::size_t k = 0; k < X.size(); ++k) {
    ASSERT_TRUE(r.fitted[k]) << k;
    EXPECT_NEAR(r.omega[k], -theta, 1e-12) << k;  // ω = (F_xy − F_yx)/2: clockwise positive
    EXPECT_NEAR(s.omega[k], 0.0, 1e-12) << k;
  }
  EXPECT_EQ(r.neighbours[0], 2);
  EXPECT_EQ(r.neighbours[5], 4);
  // One neighbour (or neighbours on a line) gives no fit.
  const std::vector<std::pair<int, int>> one{{0, 1}};
  const ParticleVorticity lone = particle_vorticity(X, rotation, one);
  EXPECT_FALSE(lone.fitted[0]);
  EXPECT_EQ(lone.omega[0], 0.0);
}

TEST(Tracking, MostFrequentBreaksTiesByPair) {
  const std::map<std::pair<int, int>, int> counts{{{0, 1}, 3}, {{0, 2}, 5}, {{1, 2}, 3}, {{2, 3}, 1}};
  const auto top = most_frequent(counts, 3);
  ASSERT_EQ(top.size(), 3u);
  EXPECT_EQ(top[0], (std::pair{0, 2}));
  EXPECT_EQ(top[1], (std::pair{0, 1}));
  EXPECT_EQ(top[2], (std::pair{1, 2}));
  EXPECT_EQ(most_frequent(counts, 10).size(), 4u);
}

// Two squares side by side; j moves up (along t = perp(n), n = +x) by Δ.
// Elastic: f_t follows −k_t Δ, so no plastic slip. Sliding: f_t stays at
// the cap, so the whole Δ is slip, ξ = Δ/ℓ.
TEST(Slip, ElasticMotionLeavesNoSlipAndCappedMotionIsAllSlip) {
  const std::string squares =
      "[[particle]]\nvertices = [[0.0, 0.0], [0.01, 0.0], [0.01, 0.01], [0.0, 0.01]]\n"
      "[[particle]]\nvertices = [[0.0099, 0.0], [0.0199, 0.0], [0.0199, 0.01], [0.0099, 0.01]]\n";
  const double k_t = 5e7, ell = 0.01, delta = 1e-7;
  for (const bool sliding : {false, true}) {
    World w = two_particle_world(squares);
    SlipTracker slip(k_t, ell);
    ContactRecord c;
    c.i = 0, c.j = 1, c.normal = Vec2(1, 0), c.fn = 100, c.ft = -20, c.points = 1;
    c.point = contact_point(w, 0, 1);
    slip.update(w, std::vector{c});
    EXPECT_EQ(slip.slip(0, 1), 0.0);
    w.particles().position[1] += Vec2(0, delta);
    if (!sliding) c.ft -= k_t * delta;
    slip.update(w, std::vector{c});
    EXPECT_NEAR(slip.slip(0, 1), sliding ? delta / ell : 0.0, 1e-9 * delta / ell) << sliding;
    // Rotating i about the contact point moves nothing there.
    const Vec2 arm = c.point - w.particles().position[0];
    w.particles().angle[0] += 1e-5;
    w.particles().position[0] += arm - rotate(arm, std::cos(1e-5), std::sin(1e-5));
    const double before = slip.slip(0, 1);
    slip.update(w, std::vector{c});
    EXPECT_NEAR(slip.slip(0, 1), before, 1e-12);
  }
}

TEST(ContactPoint, OverlapCentroidForPolygonsLensForSweptGrains) {
  // Law A: [0, 1]² ∩ [0.9, 1.9] × [0, 1] (cm) = [0.9, 1] × [0, 1]: centroid (0.95, 0.5).
  const World a = two_particle_world(
      "[[particle]]\nvertices = [[0.0, 0.0], [0.01, 0.0], [0.01, 0.01], [0.0, 0.01]]\n"
      "[[particle]]\nvertices = [[0.009, 0.0], [0.019, 0.0], [0.019, 0.01], [0.009, 0.01]]\n");
  const Vec2 pa = contact_point(a, 0, 1);
  EXPECT_NEAR(pa.x(), 0.0095, 1e-15);
  EXPECT_NEAR(pa.y(), 0.005, 1e-15);
  // Law B: core faces at x = 10 and 10.5 mm, radii 0.4 and 0.2 mm: the
  // swept boundaries overlap on x ∈ [10.3, 10.4] mm, whose middle is
  // 10 mm + (0.5 + 0.4 − 0.2)/2 mm = 10.35 mm.
  const World b = two_particle_world(
      "[[particle]]\nvertices = [[0.0, 0.0], [0.01, 0.0], [0.01, 0.01], [0.0, 0.01]]\nradius = 0.0004\n"
      "[[particle]]\nvertices = [[0.0105, 0.002], [0.02, 0.002], [0.02, 0.008], [0.0105, 0.008]]\nradius = 0.0002\n",
      "spheropolygon");
  const Vec2 pb = contact_point(b, 0, 1);
  EXPECT_NEAR(pb.x(), 0.01 + 0.5 * (0.0005 + 0.0004 - 0.0002), 1e-12);
  EXPECT_GE(pb.y(), 0.002 - 1e-12);  // on the faces' common stretch
  EXPECT_LE(pb.y(), 0.008 + 1e-12);
}

// A small run (tests/data/small.toml, 49 grains, 2 cycles) with micro output:
// the files must be there, agree with each other, and obey Coulomb.
TEST(MicroOutput, SmallRunWritesConsistentFiles) {
  Scene scene = load_scene((kData / "small.toml").string());
  const fs::path dir = fs::temp_directory_path() / ("sprat_test_micro_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  scene.output.dir = dir.string();
  scene.output.micro = true;
  scene.output.micro_tracked = 3;
  const int cycles = scene.loading.cycles;
  ASSERT_EQ(cycles, 2);
  World world = World::from_scene(scene);
  prepare_sample(world, scene);
  MicroOutput micro(world, scene, dir);
  run_cycles(world, scene, micro);
  const double mu = scene.contact.mu;
  const std::size_t n = world.particles().size();
  const fs::path m = dir / "micro";

  // The live measurement at the end: tan η ≤ μ everywhere, = μ when sliding (law A: one point per pair).
  std::size_t sliding_now = 0;
  for (const ContactRecord& c : touching_contacts(world)) {
    EXPECT_LE(c.tan_eta, mu * (1 + 1e-9)) << c.i << "," << c.j;
    if (c.sliding) {
      ++sliding_now;
      EXPECT_NEAR(c.tan_eta, mu, 1e-9 * mu) << c.i << "," << c.j;
    }
  }
  EXPECT_GT(sliding_now, 0u);  // otherwise the line above tests nothing

  const Csv dist = read_csv(m / "distributions.csv");
  for (int N = 0; N <= cycles; ++N) {
    SCOPED_TRACE("cycle " + std::to_string(N));
    const Csv contacts = read_csv(m / ("cycle_" + std::to_string(N) + "_contacts.csv"));
    std::size_t pairs = 0, sliding = 0;
    for (std::size_t r = 0; r < contacts.rows.size(); ++r) {
      const double tan_eta = contacts.num(r, "tan_eta");
      EXPECT_NEAR(tan_eta, std::abs(contacts.num(r, "ft")) / contacts.num(r, "fn"), 1e-12 * (tan_eta + 1e-300));
      EXPECT_LE(tan_eta, mu * (1 + 1e-9));
      if (contacts.num(r, "sliding") == 1) {
        ++sliding;
        EXPECT_NEAR(tan_eta, mu, 1e-9 * mu);
      }
      if (contacts.num(r, "j") >= 0) ++pairs;
      const Vec2 nrm(contacts.num(r, "nx"), contacts.num(r, "ny"));
      EXPECT_NEAR(nrm.norm(), 1.0, 1e-12);
    }
    EXPECT_GT(pairs, n);  // a loaded packing: coordination > 2
    std::map<std::string, double> counted;
    for (std::size_t r = 0; r < dist.rows.size(); ++r)
      if (dist.num(r, "cycle") == N) counted[dist.text(r, "kind")] += dist.num(r, "count");
    EXPECT_EQ(counted["fn"], double(pairs));
    EXPECT_EQ(counted["tan_eta"], double(pairs));

    const Csv particles = read_csv(m / ("particles_cycle_" + std::to_string(N) + ".csv"));
    ASSERT_EQ(particles.rows.size(), n);
  }
  // Displacements per cycle add up to the displacement since the start.
  const Csv p1 = read_csv(m / "particles_cycle_1.csv"), p2 = read_csv(m / "particles_cycle_2.csv");
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(p1.num(i, "ux") + p2.num(i, "ux"), p2.num(i, "ux_total"), 1e-15);
    EXPECT_NEAR(p1.num(i, "rotation") + p2.num(i, "rotation"), p2.num(i, "rotation_total"), 1e-15);
    EXPECT_EQ(p2.num(i, "x"), world.particles().position[i].x());
  }

  // One fabric row per half-cycle; Ω^s counts = 2 × the sliding contacts of that half.
  const Csv fabric = read_csv(m / "fabric.csv"), orient = read_csv(m / "sliding_orientation.csv");
  ASSERT_EQ(fabric.rows.size(), std::size_t(2 * cycles));
  ASSERT_EQ(orient.rows.size(), std::size_t(2 * cycles * 36));
  for (std::size_t r = 0; r < fabric.rows.size(); ++r) {
    EXPECT_EQ(fabric.text(r, "phase"), r % 2 == 0 ? "loading" : "unloading");
    EXPECT_EQ(fabric.num(r, "cycle"), double(r / 2 + 1));
    EXPECT_NEAR(fabric.num(r, "F_xx") + fabric.num(r, "F_yy"), 1.0, 1e-12);
    EXPECT_NEAR(fabric.num(r, "Fs_xx") + fabric.num(r, "Fs_yy"), 1.0, 1e-12);
    EXPECT_GT(fabric.num(r, "sliding"), 0);
    double counts = 0, integral = 0;
    for (std::size_t k = 0; k < 36; ++k) {
      const std::size_t o = 36 * r + k;
      EXPECT_EQ(orient.text(o, "phase"), fabric.text(r, "phase"));
      counts += orient.num(o, "count");
      integral += orient.num(o, "omega") * (orient.num(o, "phi_hi") - orient.num(o, "phi_lo"));
    }
    EXPECT_EQ(counts, 2 * fabric.num(r, "sliding"));
    EXPECT_NEAR(integral, 2 * fabric.num(r, "sliding") / double(n), 1e-12);
  }

  // Tracked contacts: 3 pairs, each with a row at every sample from cycle 2 on.
  const Csv tracks = read_csv(m / "tracked_contacts.csv");
  std::map<std::pair<int, int>, int> rows_in_cycle2;
  std::set<std::pair<int, int>> pairs;
  for (std::size_t r = 0; r < tracks.rows.size(); ++r) {
    const std::pair<int, int> p{int(tracks.num(r, "i")), int(tracks.num(r, "j"))};
    pairs.insert(p);
    if (tracks.num(r, "cycle") == 2) ++rows_in_cycle2[p];
    EXPECT_LE(tracks.num(r, "tan_eta"), mu * (1 + 1e-9));
  }
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(micro.tracked().size(), 3u);
  const auto per_cycle = static_cast<int>(std::llround(2 * scene.loading.period / world.dt())) / scene.output.every;
  for (const auto& [p, count] : rows_in_cycle2) EXPECT_EQ(count, per_cycle) << p.first << "," << p.second;
  fs::remove_all(dir);
}
