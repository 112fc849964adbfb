// The experiment end to end through the `sprat` command: a small sample is
// prepared and cycled; results are finite and reproducible to the byte, and
// bad input is refused before anything is written.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

#include "io/sample_file.hpp"
#include "loading/protocol.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kSprat = SPRAT_BINARY;
const fs::path kData = SPRAT_TEST_DATA_DIR;

fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("sprat_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Runs a shell command; returns its exit code and fills `output` with stdout+stderr.
int run(const std::string& cmd, std::string* output = nullptr) {
  const fs::path log = fs::temp_directory_path() / ("sprat_test_log_" + std::to_string(::getpid()));
  const int status = std::system((cmd + " > " + log.string() + " 2>&1").c_str());
  if (output) {
    std::ifstream f(log);
    std::stringstream ss;
    ss << f.rdbuf();
    *output = ss.str();
  }
  fs::remove(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<std::vector<double>> read_csv(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(f, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// A unit square with its lower-left corner at (x, y).
sprat::ParticleSpec unit_square(double x, double y, const sprat::Vec2& v = sprat::Vec2::Zero(), double omega = 0) {
  sprat::ParticleSpec p;
  p.vertices = {{x, y}, {x + 1, y}, {x + 1, y + 1}, {x, y + 1}};
  p.velocity = v;
  p.angular_velocity = omega;
  return p;
}

// These grains in a wide box of walls (−10 … 20 both ways), no gravity.
sprat::Scene boxed(std::vector<sprat::ParticleSpec> particles) {
  sprat::Scene s;
  s.particles = std::move(particles);
  s.walls.position = std::array<double, 4>{-10, 20, -10, 20};
  s.gravity.enabled = false;
  return s;
}

}  // namespace

TEST(Experiment, SmallSampleCyclesReproducibly) {
  const fs::path a = fresh_dir("run_a"), b = fresh_dir("run_b");
  const std::string scene = (kData / "small.toml").string();
  std::string out;
  ASSERT_EQ(run(kSprat + " ratchet " + scene + " --out " + a.string(), &out), 0) << out;
  ASSERT_EQ(run(kSprat + " ratchet " + scene + " --out " + b.string(), &out), 0) << out;
  const auto cycles = read_csv(a / "cycles.csv");
  ASSERT_EQ(cycles.size(), 2u);
  for (const auto& row : cycles) {
    ASSERT_EQ(row.size(), 12u);
    for (double v : row) EXPECT_TRUE(std::isfinite(v));
    EXPECT_GT(row[3], 0.7);  // Φ of a dense polygon packing
    EXPECT_LT(row[3], 1.0);
    EXPECT_GT(row[6], 2.0);  // coordination of a packing under load
  }
  const auto series = read_csv(a / "timeseries.csv");
  ASSERT_GT(series.size(), 10u);
  for (const auto& row : series)
    for (double v : row) EXPECT_TRUE(std::isfinite(v));
  EXPECT_EQ(read(a / "cycles.csv"), read(b / "cycles.csv"));
  EXPECT_EQ(read(a / "timeseries.csv"), read(b / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(a / "timing.csv"));
  // The run names the build that made it (`sprat --version`): its bits are
  // that build's (README, Building by hand).
  std::string version;
  ASSERT_EQ(run(kSprat + " --version", &version), 0) << version;
  EXPECT_EQ(version.rfind("sprat ", 0), 0u) << version;
  EXPECT_NE(version.find("-march="), std::string::npos) << version;
  version.erase(version.find_last_not_of('\n') + 1);
  EXPECT_NE(read(a / "scene.toml").find("# written by " + version + "\n"), std::string::npos) << read(a / "scene.toml");

  // The prepared sample can be cycled again (its exact reload is checked in
  // PreparedSampleReloadsItsState).
  const fs::path c = fresh_dir("run_c");
  ASSERT_EQ(run(kSprat + " ratchet " + scene + " --sample " + (a / "prepared.toml").string() + " --out " + c.string(), &out), 0)
      << out;
  const auto reloaded = read_csv(c / "cycles.csv");
  ASSERT_EQ(reloaded.size(), 2u);
  for (const auto& row : reloaded) EXPECT_NEAR(row[3], cycles[1][3], 0.01);  // same packing: same Φ to 1 %

  // Results are not overwritten without --force.
  EXPECT_EQ(run(kSprat + " ratchet " + scene + " --out " + a.string(), &out), 2);
  EXPECT_NE(out.find("--force"), std::string::npos) << out;
  for (const auto& d : {a, b, c}) fs::remove_all(d);
}

TEST(Experiment, BadSceneIsRefusedBeforeAnythingIsWritten) {
  const fs::path d = fresh_dir("bad");
  const fs::path out = d / "out";
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {"[contact]\nk_n = 1.0\nfoo = 2\n", ":3:"},                          // unknown key
      {"[contact]\nmu = \"high\"\n", ":2:"},                                // wrong type
      {"[loading]\n\nperiod = -1.0\n", ":3:"},                              // out of range
      {"[[particle]]\nvertices = [[0.0, 0.0], [0.0, 0.01], [0.01, 0.0]]\n", "clockwise"},  // malformed polygon
  };
  for (const Case& c : cases) {
    const fs::path scene = d / "bad.toml";
    std::ofstream(scene) << c.text << "[output]\ndir = \"" << out.string() << "\"\n";
    std::string log;
    EXPECT_EQ(run(kSprat + " ratchet " + scene.string(), &log), 2) << c.text << log;
    EXPECT_NE(log.find(scene.string()), std::string::npos) << log;
    EXPECT_NE(log.find(c.expect), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(out)) << "output written for a bad scene: " << c.text;
  }
  std::string log;
  EXPECT_EQ(run(kSprat + " ratchet " + (d / "missing.toml").string(), &log), 2) << log;
  fs::remove_all(d);
}

// A prepared sample written to its file and read back is the same state: the
// same particles where they were, with the same velocities, springs and walls.
TEST(Experiment, PreparedSampleReloadsItsState) {
  using namespace sprat;
  const Scene scene = load_scene((kData / "small.toml").string());
  World prepared = World::from_scene(scene);
  prepare_sample(prepared, scene);
  const Scene file = parse_scene(write_scene(snapshot_scene(scene, prepared)), "prepared.toml");
  const World reloaded = World::from_scene(with_sample(scene, file));
  const Particles& a = prepared.particles();
  const Particles& b = reloaded.particles();
  ASSERT_EQ(a.size(), b.size());
  const double ell = scene.sample->cell_size;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LT((a.position[i] - b.position[i]).norm(), 1e-13 * ell) << "particle " << i;
    EXPECT_EQ(a.velocity[i], b.velocity[i]);
    EXPECT_EQ(a.angular_velocity[i], b.angular_velocity[i]);
    EXPECT_NEAR(a.mass(i), b.mass(i), 1e-13 * a.mass(i));
    // Same shape in the world frame (the reloaded body frame starts at angle 0).
    const double c = std::cos(a.angle[i]), s = std::sin(a.angle[i]);
    for (std::size_t k = 0; k < a.body_vertices(i).size(); ++k)
      EXPECT_LT((a.position[i] + rotate(a.body_vertices(i)[k], c, s) - b.position[i] - b.body_vertices(i)[k]).norm(),
                1e-13 * ell);
  }
  for (int w = 0; w < kWallCount; ++w) EXPECT_EQ(prepared.walls().position[w], reloaded.walls().position[w]);
  // Candidate lists differ (each was built at its own time); touching pairs and their springs do not.
  int springs = 0;
  const auto pairs = reloaded.contacts().pairs();
  for (const PairContact& x : prepared.contacts().pairs()) {
    if (!x.state.springs) continue;
    const auto y = std::find_if(pairs.begin(), pairs.end(), [&](const PairContact& p) { return p.i == x.i && p.j == x.j; });
    ASSERT_NE(y, pairs.end()) << "pair " << x.i << "-" << x.j << " lost";
    ASSERT_EQ(x.state.springs, y->state.springs);
    // Exact, except a spring at its Coulomb cap, which the reload re-caps with
    // the normal force of the rounded positions: relative 1e-9, or for a
    // grazing contact the rounding of the coordinates themselves (1e-16 of
    // a box ≈ 10 ℓ; seen: 5e-18 m on a 2.8e-9 m spring).
    for (int q = 0; q < x.state.springs; ++q)
      EXPECT_NEAR(x.state.spring[q].xi, y->state.spring[q].xi, 1e-9 * std::abs(x.state.spring[q].xi) + 1e-15 * ell);
    springs += x.state.springs;
  }
  EXPECT_GT(springs, 10) << "a prepared frictional packing holds springs";
}

// Cycling a sample reloaded from its file starts as cycling on from the
// preparation in memory: no kick from the loading's change of gravity and wall
// stress (a reloaded world's integrator history began with the scene's gravity
// and unstressed walls; carried into the first step, it left the walls and
// grains moving at 190 times the rest threshold on the Table-1 sample, with
// 2,000 times the kinetic energy of cycling on in memory).
TEST(Experiment, CyclingAReloadedSampleStartsAsInMemory) {
  using namespace sprat;
  Scene scene = load_scene((kData / "small.toml").string());
  scene.loading.amplitude = 0;  // unloaded: any motion is the start's
  scene.loading.cycles = 1;
  scene.preparation.kinetic_threshold = 1e-10;  // at rest to the usual default (small.toml's is 1e-8)
  scene.preparation.max_time = 0.3;
  World in_memory = World::from_scene(scene);
  const PreparationReport prep = prepare_sample(in_memory, scene);
  ASSERT_TRUE(prep.converged);
  World reloaded = World::from_scene(with_sample(scene, parse_scene(write_scene(snapshot_scene(scene, in_memory)), "prepared.toml")));
  struct Samples : CycleObserver {
    std::vector<Measurement> m;
    void sample(const Measurement& x) override { m.push_back(x); }
  } a, b;
  run_cycles(in_memory, scene, a);
  run_cycles(reloaded, scene, b);
  ASSERT_EQ(a.m.size(), b.m.size());
  ASSERT_GE(a.m.size(), 3u);
  // Both at rest through the cycle (below the preparation's threshold at
  // every sample; the kick was 500 times it), the same kinetic energy over
  // the cycle and the same pressure. They start from the same state up to
  // the file's rounding (1e-13 ℓ) and the body frames' angle, and their
  // vibrations part sample by sample (by up to 2.5× at the breathing's still
  // phases), not on the cycle's mean.
  const auto motion = [](const Measurement& x) { return x.kinetic_energy + x.energy.wall_kinetic; };
  double mean_a = 0, mean_b = 0;
  for (std::size_t k = 0; k < a.m.size(); ++k) {
    SCOPED_TRACE("sample " + std::to_string(k));
    ASSERT_LT(motion(a.m[k]), prep.kinetic_threshold);
    EXPECT_LT(motion(b.m[k]), prep.kinetic_threshold);
    EXPECT_NEAR(b.m[k].p, a.m[k].p, 1e-4 * scene.loading.p0);
    mean_a += motion(a.m[k]) / static_cast<double>(a.m.size());
    mean_b += motion(b.m[k]) / static_cast<double>(b.m.size());
  }
  EXPECT_NEAR(mean_b, mean_a, 0.3 * mean_a);
}

// `sprat compare` runs each model on its own grains and tabulates them.
TEST(Experiment, CompareWritesOneRowPerModel) {
  const fs::path d = fresh_dir("compare");
  const fs::path scene = d / "compare.toml";
  std::ofstream(scene) << "[sample]\ncells_x = 4\ncells_y = 4\n[integrator]\ndt = 1e-6\n"
                       << "[compare]\nmodels = [\"overlap_area/cundall_strack\", \"spheropolygon/anchored\"]\n"
                       << "[preparation]\ndeposition_time = 0.005\nramp_time = 0.002\nmax_time = 0.01\n"
                       << "[loading]\ncycles = 2\nperiod = 0.001\n[output]\ndir = \"" << (d / "out").string() << "\"\n";
  std::string log;
  ASSERT_EQ(run(kSprat + " compare " + scene.string() + " --quiet", &log), 0) << log;
  const std::string csv = read(d / "out" / "compare.csv");
  EXPECT_NE(csv.find("\noverlap_area/cundall_strack,2,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nspheropolygon/anchored,2,"), std::string::npos) << csv;
  EXPECT_TRUE(fs::exists(d / "out" / "spheropolygon-anchored" / "cycles.csv"));
  // A model that is not law/tangential is refused before anything runs.
  std::ofstream(scene) << "[compare]\nmodels = [\"overlap_area/sticky\"]\n[output]\ndir = \"" << (d / "bad").string()
                       << "\"\n";
  EXPECT_EQ(run(kSprat + " compare " + scene.string(), &log), 2);
  EXPECT_NE(log.find("compare.models[0]"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(d / "bad"));
  fs::remove_all(d);
}

// `sprat collide --json` reports a frictionless, undamped law-A impact that
// conserves momentum and, at this Δt, energy to 1e-6.
TEST(Experiment, CollideReportsEnergyAndMomentum) {
  std::string out;
  ASSERT_EQ(run(kSprat + " collide " + (kData / ".." / ".." / "validation" / "scenes" / "collide_hexagons.toml").string() +
                    " --json",
                &out),
            0)
      << out;
  for (const char* key : {"\"energy_before\"", "\"energy_after\"", "\"relative_energy_change\"", "\"restitution\"",
                          "\"contact_duration\"", "\"momentum_change\"", "\"angular_momentum_change\""})
    EXPECT_NE(out.find(key), std::string::npos) << key << " missing in " << out;
  EXPECT_NE(out.find("\"touched\": true, \"separated\": true"), std::string::npos) << out;
  const auto value = [&](const std::string& key) {
    const auto at = out.find("\"" + key + "\": ");
    return std::stod(out.substr(at + key.size() + 4));
  };
  EXPECT_LT(std::abs(value("relative_energy_change")), 1e-6);
  EXPECT_GT(value("restitution"), 0.0);
  EXPECT_GT(value("contact_duration"), 0.0);
}

// A time step above the stability limit (0.7 √(m_min/k_n) with gear5 on the
// prepared 49-grain sample; the limit is ≈ 0.5–0.6, `sprat bench stability`)
// is caught within a few dozen steps (measured: step 26), long before any
// NaN: exit code 3, a message naming the step, the particle and an estimated
// stable Δt, and the rows written until then kept, all finite.
TEST(Experiment, UnstableRunStopsWithExitCode3AndKeepsItsResults) {
  const fs::path d = fresh_dir("unstable");
  std::string log;
  ASSERT_EQ(run(kSprat + " ratchet " + (kData / "small.toml").string() + " --quiet --out " + (d / "prep").string(), &log), 0)
      << log;
  const fs::path scene = d / "unstable.toml";
  std::ofstream(scene) << "[sample]\ncells_x = 7\ncells_y = 7\nseed = 3\n[integrator]\ndt_factor = 0.7\n"
                       << "[loading]\nperiod = 0.005\ncycles = 2\n[output]\nevery = 20\n";
  ASSERT_EQ(run(kSprat + " ratchet " + scene.string() + " --quiet --sample " + (d / "prep" / "prepared.toml").string() +
                    " --out " + (d / "run").string(),
                &log),
            3)
      << log;
  for (const char* part : {"numerically unstable at step ", "particle ", "estimated stable time step", "kept"})
    EXPECT_NE(log.find(part), std::string::npos) << part << " missing in: " << log;
  const auto series = read_csv(d / "run" / "timeseries.csv");
  EXPECT_GE(series.size(), 1u) << "the rows written before the instability are gone";
  for (const auto& row : series)
    for (double v : row) EXPECT_TRUE(std::isfinite(v));
  fs::remove_all(d);
}

// [loading] perturbation: every particle moved by at most perturbation · ℓ per
// axis at the start of cycling, the same displacements for the same seed.
TEST(Experiment, PerturbationMovesEveryParticleByAtMostEpsilonEll) {
  using namespace sprat;
  Scene scene = load_scene((kData / "small.toml").string());
  scene.loading.cycles = 0;
  struct None : CycleObserver {} observer;
  auto positions = [&](double eps, std::uint64_t seed) {
    Scene s = scene;
    s.loading.perturbation = eps;
    s.loading.perturbation_seed = seed;
    World w = World::from_scene(s);
    run_cycles(w, s, observer);
    return w.particles().position;
  };
  const auto base = positions(0, 1), a = positions(1e-15, 1), b = positions(1e-15, 1), c = positions(1e-15, 2);
  const double ell = scene.sample->cell_size;
  std::size_t moved = 0;
  for (std::size_t i = 0; i < base.size(); ++i) {
    // 1e-15 ℓ = 1e-17 m is about one ulp of a coordinate ~0.05 m: bound by the
    // perturbation plus the rounding of the sum.
    const double ulp = 2 * std::numeric_limits<double>::epsilon() * base[i].cwiseAbs().maxCoeff();
    EXPECT_LE((a[i] - base[i]).cwiseAbs().maxCoeff(), 1e-15 * ell + ulp) << i;
    moved += a[i] != base[i];
    EXPECT_EQ(a[i], b[i]);
  }
  EXPECT_GT(moved, base.size() / 2);
  EXPECT_NE(a, c);
}

// A grain touching nothing keeps whatever velocity it has (no contact, no
// damping); stop_rattlers sets it to zero and leaves the others alone. Three
// unit squares: two overlapping, the third far from both and from the walls.
TEST(Experiment, StopRattlersStopsOnlyTheGrainsTouchingNothing) {
  using namespace sprat;
  World w = World::from_scene(boxed({unit_square(0, 0, {1e-3, 0}, 0.1), unit_square(0.99, 0, {-1e-3, 0}, 0.1),
                                     unit_square(5, 5, {2e-3, 1e-3}, 0.1)}));
  w.step();
  ASSERT_FALSE(w.contacts().pairs().empty());
  EXPECT_EQ(touches_nothing(w), (std::vector<bool>{false, false, true}));
  EXPECT_EQ(stop_rattlers(w), 1);
  const Particles& P = w.particles();
  EXPECT_EQ(P.velocity[2], Vec2::Zero());
  EXPECT_EQ(P.angular_velocity[2], 0.0);
  for (std::size_t i : {0, 1}) {
    EXPECT_NE(P.velocity[i], Vec2::Zero()) << i;
    EXPECT_NE(P.angular_velocity[i], 0.0) << i;
  }
}

// The strain fit follows the grains that touch something when cycling
// starts: an affine displacement of a 2 × 2 block of touching squares is
// recovered exactly, whatever a free grain beside it does.
TEST(Experiment, StrainFitLeavesOutTheGrainsTouchingNothing) {
  using namespace sprat;
  World w = World::from_scene(
      boxed({unit_square(0, 0), unit_square(0.99, 0), unit_square(0, 0.99), unit_square(0.99, 0.99), unit_square(4, 4)}));
  w.step();
  const StrainReference ref = make_strain_reference(w, 100.0);
  EXPECT_EQ(ref.rve, (std::vector<std::size_t>{0, 1, 2, 3}));
  // x stretched by 1e-3, y compressed by 1e-3: ε2 = −1e-3, ε1 = +1e-3, γ = 2e-3.
  Particles& P = w.particles();
  for (std::size_t i = 0; i < 4; ++i)
    P.position[i] = ref.position[i] + Vec2(1e-3 * ref.position[i].x(), -1e-3 * ref.position[i].y());
  P.position[4] += Vec2(0.5, -0.3);  // the free grain wanders off
  const Measurement m = measure(w, ref);
  EXPECT_NEAR(m.gamma, 2e-3, 1e-12);
  EXPECT_NEAR(m.eps_v, 0.0, 1e-12);
  EXPECT_NEAR(m.omega, 0.0, 1e-12);
  // With the free grain in the fit the same motion reads otherwise.
  StrainReference with_free = ref;
  with_free.rve.push_back(4);
  EXPECT_GT(std::abs(measure(w, with_free).gamma - 2e-3), 1e-3);
}

// After the preparation no grain touching nothing is left moving, and the
// report counts the ones it stopped (small.toml ends with one).
TEST(Experiment, PreparationEndsWithTheFreeGrainsAtRest) {
  using namespace sprat;
  const Scene scene = load_scene((kData / "small.toml").string());
  World w = World::from_scene(scene);
  const PreparationReport r = prepare_sample(w, scene);
  const Particles& P = w.particles();
  const std::vector<bool> nothing = touches_nothing(w);
  int free = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (!nothing[i]) continue;
    ++free;
    EXPECT_EQ(P.velocity[i], Vec2::Zero()) << i;
    EXPECT_EQ(P.angular_velocity[i], 0.0) << i;
  }
  EXPECT_EQ(r.rattlers_stopped, free);
  EXPECT_GE(free, 1) << "this sample ends with a free grain (so the check above is not vacuous)";
}
