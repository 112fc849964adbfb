// Scene files: defaults (Table 1), every error class with file:line, and the
// write → parse round trip.
#include "io/scene.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <unistd.h>

namespace sprat {
namespace {

// The message of the SceneError thrown by parse_scene(text, "scene.toml").
std::string error_of(const std::string& text) {
  try {
    parse_scene(text, "scene.toml");
  } catch (const SceneError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no SceneError for:\n" << text;
  return "";
}

// Expects an error at `line` whose message contains every one of `parts`.
void expect_error(const std::string& text, int line, std::initializer_list<std::string> parts) {
  const std::string msg = error_of(text);
  const std::string where = "scene.toml:" + std::to_string(line) + ":";
  EXPECT_EQ(msg.rfind(where, 0), 0u) << "expected prefix '" << where << "' in: " << msg;
  for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
}

TEST(Scene, DefaultsAreTable1) {
  const Scene s = parse_scene("", "empty.toml");
  EXPECT_EQ(s.source, "empty.toml");
  EXPECT_EQ(s.contact.law, "overlap_area");
  EXPECT_EQ(s.contact.tangential, "cundall_strack");
  EXPECT_EQ(s.contact.k_n, 1.6e8);
  EXPECT_EQ(s.contact.k_t, 0.528e8);
  EXPECT_EQ(s.contact.mu, 0.25);
  EXPECT_EQ(s.contact.gamma_n, 4e3);
  EXPECT_EQ(s.contact.gamma_t, 8e2);
  EXPECT_EQ(s.walls.gamma_b, 40.0);
  EXPECT_EQ(s.integrator.scheme, "gear5");
  EXPECT_EQ(s.integrator.dt, 2.5e-6);
  EXPECT_FALSE(s.integrator.dt_factor.has_value());
  EXPECT_EQ(s.material.density, 1000.0);
  ASSERT_TRUE(s.sample.has_value());  // no [sample], no [[particle]]: the default sample
  EXPECT_EQ(s.sample->cell_size, 0.01);
  EXPECT_EQ(s.sample->cells_x, 20);
  EXPECT_EQ(s.sample->cells_y, 20);
  EXPECT_EQ(s.sample->seed, 1u);
  EXPECT_TRUE(s.particles.empty());
  EXPECT_EQ(s.loading.p0, 1.6e5);
  EXPECT_EQ(s.loading.period, 0.1);
  EXPECT_EQ(s.loading.amplitude, 0.424);
  EXPECT_EQ(s.loading.cycles, 20);
  EXPECT_EQ(s.loading.mode, "decrease");
  EXPECT_TRUE(s.gravity.enabled);
  EXPECT_EQ(s.gravity.g, Vec2(0.0, -9.81));
  EXPECT_FALSE(s.walls.position.has_value());
  EXPECT_EQ(s.output.dir, "out/run");
  EXPECT_EQ(s.output.every, 1000);
  EXPECT_FALSE(s.output.micro);  // a scene never pays for micromechanics it does not ask for
  EXPECT_EQ(s.output.micro_every, 1);
  EXPECT_EQ(s.output.micro_tracked, 8);
  EXPECT_FALSE(s.output.vtk);
  EXPECT_EQ(s.output.checkpoint_every, 10);
  EXPECT_EQ(s.output.checkpoint_keep, 2);
  EXPECT_TRUE(s.contacts.empty());
}

TEST(Scene, ReadsKeysAndAcceptsIntegersForFloats) {
  const Scene s = parse_scene(R"(
[contact]
k_n = 160000000
tangential = "none"
[integrator]
scheme = "gear4"
dt_factor = 0.05
[sample]
cells_x = 3
seed = 42
jitter = 0
[gravity]
enabled = false
g = [1, -2.5]
[walls]
position = [-1, 1, 0, 2.5]
[loading]
mode = "increase"
amplitude = 2
[output]
dir = "out/x"
every = 1
micro = true
micro_every = 5
micro_tracked = 0
vtk = true
)",
                              "s.toml");
  EXPECT_EQ(s.contact.k_n, 1.6e8);
  EXPECT_EQ(s.contact.tangential, "none");
  EXPECT_EQ(s.integrator.scheme, "gear4");
  EXPECT_EQ(s.integrator.dt_factor, 0.05);
  ASSERT_TRUE(s.sample);
  EXPECT_EQ(s.sample->cells_x, 3);
  EXPECT_EQ(s.sample->cells_y, 20);
  EXPECT_EQ(s.sample->seed, 42u);
  EXPECT_EQ(s.sample->jitter, 0.0);
  EXPECT_FALSE(s.gravity.enabled);
  EXPECT_EQ(s.gravity.g, Vec2(1.0, -2.5));
  ASSERT_TRUE(s.walls.position);
  EXPECT_EQ(*s.walls.position, (std::array<double, 4>{-1, 1, 0, 2.5}));
  EXPECT_EQ(s.loading.mode, "increase");
  EXPECT_EQ(s.loading.amplitude, 2.0);  // fine when increasing
  EXPECT_EQ(s.output.dir, "out/x");
  EXPECT_EQ(s.output.every, 1);
  EXPECT_TRUE(s.output.micro);
  EXPECT_EQ(s.output.micro_every, 5);
  EXPECT_EQ(s.output.micro_tracked, 0);
  EXPECT_TRUE(s.output.vtk);
}

TEST(Scene, ReadsParticlesAndSprings) {
  const Scene s = parse_scene(R"(
[[particle]]
vertices = [[0.0, 0.0], [0.01, 0.0], [0.01, 0.01], [0.0, 0.01]]
velocity = [1, 2]
angular_velocity = -3

[[particle]]
vertices = [[0.5, 0.5]]
radius = 0.002

[[contact_spring]]
i = 0
j = 1
xi = -1.5e-6
[[contact_spring]]
i = 1
j = -3
)",
                              "p.toml");
  EXPECT_FALSE(s.sample.has_value());
  ASSERT_EQ(s.particles.size(), 2u);
  EXPECT_EQ(s.particles[0].vertices.size(), 4u);
  EXPECT_EQ(s.particles[0].vertices[2], Vec2(0.01, 0.01));
  EXPECT_EQ(s.particles[0].velocity, Vec2(1, 2));
  EXPECT_EQ(s.particles[0].angular_velocity, -3.0);
  EXPECT_EQ(s.particles[0].line, 2);
  EXPECT_EQ(s.particles[1].vertices.size(), 1u);  // a disk
  EXPECT_EQ(s.particles[1].radius, 0.002);
  EXPECT_EQ(s.particles[1].line, 7);
  ASSERT_EQ(s.contacts.size(), 2u);
  EXPECT_EQ(s.contacts[0].i, 0);
  EXPECT_EQ(s.contacts[0].j, 1);
  EXPECT_EQ(s.contacts[0].xi, -1.5e-6);
  EXPECT_EQ(s.contacts[1].j, -3);
  EXPECT_EQ(s.contacts[1].xi, 0.0);
}

// --- one test per error class ----------------------------------------------

TEST(SceneErrors, UnknownKey) {
  expect_error("[contact]\nk_n = 1\nfoo = 2\n", 3,
               {"unknown key 'contact.foo'", "expected one of: law, tangential, k_n, k_t, mu"});
  expect_error("[[particle]]\nvertices = [[0, 0]]\nradious = 1\n", 3, {"unknown key 'particle[0].radious'"});
  expect_error("top = 1\n", 1, {"unknown key 'top'", "[contact]", "[[particle]]"});
}

TEST(SceneErrors, UnknownTable) {
  expect_error("[contact]\nmu = 0.1\n\n[contakt]\nmu = 0.2\n", 4,
               {"unknown table 'contakt'", "expected one of: [contact], [integrator]", "[[contact_spring]]"});
  expect_error("[contact.extra]\nx = 1\n", 1, {"unknown table 'contact.extra'"});
  expect_error("[material]\n[[particles]]\n", 2, {"unknown table 'particles'"});
}

TEST(SceneErrors, WrongType) {
  expect_error("[contact]\nk_n = \"big\"\n", 2, {"contact.k_n: expected a number, got string"});
  expect_error("[sample]\n\ncells_x = 2.0\n", 3, {"sample.cells_x: expected an integer, got float"});
  expect_error("[gravity]\nenabled = 1\n", 2, {"gravity.enabled: expected a boolean, got integer"});
  expect_error("[output]\ndir = 3\n", 2, {"output.dir: expected a string, got integer"});
  expect_error("[gravity]\ng = 9.81\n", 2, {"gravity.g: expected an array of 2 numbers"});
  expect_error("contact = 3\n", 1, {"contact: expected a table"});
  expect_error("[particle]\nvertices = [[0, 0]]\n", 1, {"particle: expected an array of tables"});
  expect_error("[walls]\nposition = [0, 1, 2]\n", 2, {"walls.position: expected an array of 4 numbers"});
}

TEST(SceneErrors, OutOfRange) {
  expect_error("[contact]\nmu = -1\n", 2, {"contact.mu: must be ≥ 0, got -1"});
  expect_error("[contact]\nk_n = 0\n", 2, {"contact.k_n: must be > 0, got 0"});
  expect_error("[integrator]\ndt = -2.5e-6\n", 2, {"integrator.dt: must be > 0"});
  expect_error("[sample]\njitter = 1.5\n", 2, {"sample.jitter: must be in [0, 1], got 1.5"});
  expect_error("[sample]\nspacing = 0.9\n", 2, {"sample.spacing: must be ≥ 1, got 0.9"});
  expect_error("[sample]\ncells_y = 0\n", 2, {"sample.cells_y: must be ≥ 1, got 0"});
  expect_error("[sample]\nseed = -1\n", 2, {"sample.seed: must be ≥ 0, got -1"});
  expect_error("[sample]\ncells_x = 3000000000\n", 2, {"sample.cells_x: must be ≤ 2147483647"});
  expect_error("[walls]\nposition = [1, 0, 0, 1]\n", 2, {"walls.position: must have left < right"});
  expect_error("[walls]\nposition = [0, 1, 1, 1]\n", 2, {"walls.position: must have bottom < top"});
  expect_error("[preparation]\nkinetic_threshold = 0\n", 2, {"preparation.kinetic_threshold: must be > 0"});
  expect_error("[loading]\ncycles = -1\n", 2, {"loading.cycles: must be ≥ 0"});
  expect_error("[loading]\namplitude = 1.5\n", 2, {"loading.amplitude: must be ≤ 1", "decrease", "got 1.5"});
  expect_error("[output]\nevery = 0\n", 2, {"output.every: must be ≥ 1, got 0"});
  expect_error("[output]\nmicro_every = 0\n", 2, {"output.micro_every: must be ≥ 1, got 0"});
  expect_error("[output]\nmicro_tracked = -1\n", 2, {"output.micro_tracked: must be ≥ 0, got -1"});
  expect_error("[output]\nmicro_tracked = 10001\n", 2, {"output.micro_tracked: must be ≤ 10000, got 10001"});
  expect_error("[output]\n\nmicro = 1\n", 3, {"output.micro: expected a boolean, got integer"});
  expect_error("[output]\nvtk = \"yes\"\n", 2, {"output.vtk: expected a boolean, got string"});
  expect_error("[output]\ncheckpoint_every = -1\n", 2, {"output.checkpoint_every: must be ≥ 0, got -1"});
  expect_error("[output]\ncheckpoint_keep = 0\n", 2, {"output.checkpoint_keep: must be ≥ 1, got 0"});
  expect_error("[output]\ndir = \"\"\n", 2, {"output.dir: must not be empty"});
  expect_error("[[particle]]\nvertices = [[0, 0]]\nradius = -0.1\n", 3, {"particle[0].radius: must be ≥ 0"});
  expect_error("[[particle]]\nvertices = [[0, 0], [1, 0], [0, 1]]\n[[contact_spring]]\ni = 0\nj = 0\n", 5,
               {"contact_spring[0].j: must be > i"});
  expect_error("[[particle]]\nvertices = [[0, 0]]\n[[contact_spring]]\ni = 0\nj = -5\n", 5,
               {"contact_spring[0].j: must be > i", "[-4, -1]"});
  expect_error("[[particle]]\nvertices = [[0, 0]]\n[[contact_spring]]\ni = 0\nj = 1\n", 5,
               {"contact_spring[0].j: no particle 1"});
}

TEST(SceneErrors, NonFinite) {
  expect_error("[contact]\nk_n = inf\n", 2, {"contact.k_n: must be finite, got inf"});
  expect_error("[contact]\nk_t = nan\n", 2, {"contact.k_t: must be finite"});
  expect_error("[gravity]\ng = [0, -inf]\n", 2, {"gravity.g[1]: must be finite"});
  expect_error("[[particle]]\nvertices = [[0, nan]]\n", 2, {"particle[0].vertices[0][1]: must be finite"});
  expect_error("[[contact_spring]]\ni = 0\nj = 1\nxi = nan\n", 4, {"contact_spring[0].xi: must be finite"});
}

TEST(SceneErrors, BadEnum) {
  expect_error("[integrator]\nscheme = \"rk4\"\n", 2,
               {"integrator.scheme: unknown value \"rk4\"", "expected one of: \"gear5\", \"gear4\""});
  expect_error("[contact]\nlaw = \"hertz\"\n", 2, {"contact.law", "\"overlap_area\""});
  expect_error("[contact]\ntangential = \"sticky\"\n", 2,
               {"contact.tangential", "\"cundall_strack\", \"anchored\", \"none\""});
  expect_error("[loading]\nmode = \"up\"\n", 2, {"loading.mode", "\"decrease\", \"increase\""});
  expect_error("[loading]\nmode = 1\n", 2, {"loading.mode: expected a string"});
}

TEST(SceneErrors, EventRestart) {
  expect_error("[integrator]\nevent_restart = 1\n", 2, {"integrator.event_restart: expected a boolean, got integer"});
  expect_error("[contact]\nlaw = \"spheropolygon\"\n[integrator]\nscheme = \"verlet\"\nevent_restart = true\n", 5,
               {"integrator.event_restart: needs scheme \"gear4\" or \"gear5\"", "got scheme \"verlet\""});
  expect_error("[integrator]\nevent_restart = true\n", 2, {"contact.law = \"spheropolygon\"", "law \"overlap_area\""});
  const Scene s = parse_scene("[contact]\nlaw = \"spheropolygon\"\n[integrator]\nscheme = \"gear4\"\nevent_restart = true\n",
                              "scene.toml");
  EXPECT_TRUE(s.integrator.event_restart);
  EXPECT_EQ(s.integrator.event_restart_line, 5);
  EXPECT_NE(write_scene(s).find("\nevent_restart = true\n"), std::string::npos);
  EXPECT_TRUE(parse_scene(write_scene(s), "w.toml").integrator.event_restart);
  EXPECT_EQ(write_scene(parse_scene("", "e.toml")).find("event_restart"), std::string::npos);  // off: not written
}

TEST(SceneErrors, SyntaxError) {
  const std::string msg = error_of("[contact]\nk_n = 1.0\nmu = \n");
  EXPECT_EQ(msg.rfind("scene.toml:3:", 0), 0u) << msg;
  // FILE:LINE:COL: description
  EXPECT_NE(msg.find_first_of("0123456789", std::string("scene.toml:3:").size()), std::string::npos) << msg;
  EXPECT_GT(msg.size(), std::string("scene.toml:3:5: ").size()) << msg;
  const std::string dup = error_of("[contact]\nmu = 1\nmu = 2\n");
  EXPECT_EQ(dup.rfind("scene.toml:3:", 0), 0u) << dup;
}

TEST(SceneErrors, BothSampleAndParticles) {
  expect_error("[sample]\ncells_x = 2\n\n[[particle]]\nvertices = [[0, 0]]\n", 4,
               {"both [sample] (line 1) and [[particle]] (line 4)"});
}

TEST(SceneErrors, MalformedVertex) {
  expect_error("[[particle]]\nvertices = [\n  [0, 0],\n  [1],\n  [1, 1],\n]\n", 4,
               {"particle[0].vertices[1]: expected an array of 2 numbers [x, y], got an array of 1 element(s)"});
  expect_error("[[particle]]\nvertices = [[0, 0], [1, \"a\"]]\n", 2,
               {"particle[0].vertices[1][1]: expected a number, got string"});
  expect_error("[[particle]]\nvertices = [0, 0]\n", 2, {"particle[0].vertices[0]: expected an array of 2 numbers"});
  expect_error("[[particle]]\nvertices = []\n", 2, {"particle[0].vertices: must have at least 1 vertex"});
  expect_error("[[particle]]\nvertices = [[0, 0]]\n[[particle]]\nradius = 1\n", 3,
               {"particle[1]: missing required key 'vertices'"});
}

TEST(SceneFiles, LoadSetsSourceAndReportsMissingFile) {
  EXPECT_THROW(
      {
        try {
          load_scene("/nonexistent/dir/x.toml");
        } catch (const SceneError& e) {
          EXPECT_STREQ(e.what(), "/nonexistent/dir/x.toml: cannot open file");
          throw;
        }
      },
      SceneError);
  const auto path = std::filesystem::temp_directory_path() / ("sprat_test_scene_" + std::to_string(::getpid()) + ".toml");
  {
    std::ofstream(path) << "[contact]\nmu = 0.5\nbad = 1\n";
  }
  try {
    load_scene(path.string());
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path.string() + ":3:", 0), 0u) << e.what();
  }
  {
    std::ofstream(path) << "[contact]\nmu = 0.5\n";
  }
  const Scene s = load_scene(path.string());
  EXPECT_EQ(s.source, path.string());
  EXPECT_EQ(s.contact.mu, 0.5);
  std::filesystem::remove(path);
}

// --- writing ----------------------------------------------------------------

void expect_same(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.contact.law, b.contact.law);
  EXPECT_EQ(a.contact.tangential, b.contact.tangential);
  EXPECT_EQ(a.contact.k_n, b.contact.k_n);
  EXPECT_EQ(a.contact.k_t, b.contact.k_t);
  EXPECT_EQ(a.contact.mu, b.contact.mu);
  EXPECT_EQ(a.contact.gamma_n, b.contact.gamma_n);
  EXPECT_EQ(a.contact.gamma_t, b.contact.gamma_t);
  EXPECT_EQ(a.contact.lc_factor, b.contact.lc_factor);
  EXPECT_EQ(a.integrator.scheme, b.integrator.scheme);
  EXPECT_EQ(a.integrator.dt, b.integrator.dt);
  EXPECT_EQ(a.integrator.dt_factor, b.integrator.dt_factor);
  EXPECT_EQ(a.integrator.rtol, b.integrator.rtol);
  EXPECT_EQ(a.integrator.event_restart, b.integrator.event_restart);
  EXPECT_EQ(a.integrator.atol, b.integrator.atol);
  EXPECT_EQ(a.material.density, b.material.density);
  ASSERT_EQ(a.sample.has_value(), b.sample.has_value());
  if (a.sample) {
    EXPECT_EQ(a.sample->cells_x, b.sample->cells_x);
    EXPECT_EQ(a.sample->cells_y, b.sample->cells_y);
    EXPECT_EQ(a.sample->cell_size, b.sample->cell_size);
    EXPECT_EQ(a.sample->seed, b.sample->seed);
    EXPECT_EQ(a.sample->radius, b.sample->radius);
    EXPECT_EQ(a.sample->jitter, b.sample->jitter);
    EXPECT_EQ(a.sample->spacing, b.sample->spacing);
  }
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (std::size_t k = 0; k < a.particles.size(); ++k) {
    EXPECT_EQ(a.particles[k].vertices, b.particles[k].vertices) << "particle " << k;
    EXPECT_EQ(a.particles[k].radius, b.particles[k].radius);
    EXPECT_EQ(a.particles[k].velocity, b.particles[k].velocity);
    EXPECT_EQ(a.particles[k].angular_velocity, b.particles[k].angular_velocity);
  }
  EXPECT_EQ(a.gravity.enabled, b.gravity.enabled);
  EXPECT_EQ(a.gravity.g, b.gravity.g);
  EXPECT_EQ(a.walls.enabled, b.walls.enabled);
  EXPECT_EQ(a.walls.gamma_b, b.walls.gamma_b);
  EXPECT_EQ(a.walls.mass_factor, b.walls.mass_factor);
  EXPECT_EQ(a.walls.position, b.walls.position);
  EXPECT_EQ(a.preparation.deposition_time, b.preparation.deposition_time);
  EXPECT_EQ(a.preparation.ramp_time, b.preparation.ramp_time);
  EXPECT_EQ(a.preparation.max_time, b.preparation.max_time);
  EXPECT_EQ(a.preparation.kinetic_threshold, b.preparation.kinetic_threshold);
  EXPECT_EQ(a.loading.p0, b.loading.p0);
  EXPECT_EQ(a.loading.amplitude, b.loading.amplitude);
  EXPECT_EQ(a.loading.period, b.loading.period);
  EXPECT_EQ(a.loading.cycles, b.loading.cycles);
  EXPECT_EQ(a.loading.mode, b.loading.mode);
  EXPECT_EQ(a.output.dir, b.output.dir);
  EXPECT_EQ(a.output.every, b.output.every);
  EXPECT_EQ(a.output.micro, b.output.micro);
  EXPECT_EQ(a.output.micro_every, b.output.micro_every);
  EXPECT_EQ(a.output.micro_tracked, b.output.micro_tracked);
  EXPECT_EQ(a.output.vtk, b.output.vtk);
  EXPECT_EQ(a.output.checkpoint_every, b.output.checkpoint_every);
  EXPECT_EQ(a.output.checkpoint_keep, b.output.checkpoint_keep);
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (std::size_t k = 0; k < a.contacts.size(); ++k) {
    EXPECT_EQ(a.contacts[k].i, b.contacts[k].i);
    EXPECT_EQ(a.contacts[k].j, b.contacts[k].j);
    EXPECT_EQ(a.contacts[k].xi, b.contacts[k].xi);
  }
}

// Random doubles with random mantissas over many decades (and exact edge
// values), so that any precision loss in writing shows up.
struct Rng {
  std::mt19937_64 gen{12345};
  double unit() { return std::uniform_real_distribution<double>(0.0, 1.0)(gen); }
  bool coin() { return gen() & 1; }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(gen); }
  double positive() {
    switch (integer(0, 5)) {
      case 0: return 1.0;
      case 1: return std::nextafter(1.0, 2.0);
      case 2: return std::numeric_limits<double>::min();
      case 3: return std::numeric_limits<double>::max();
      default: return (1.0 + unit()) * std::pow(10.0, integer(-300, 300));
    }
  }
  double non_negative() { return integer(0, 9) == 0 ? 0.0 : positive(); }
  double any() {
    if (integer(0, 4) == 0) return coin() ? -0.0 : 0.0;
    // Arbitrary finite bit patterns, subnormals excluded.
    for (;;) {
      const double v = std::bit_cast<double>(gen());
      if (std::isnormal(v)) return v;
    }
  }
  double at_least_one() { return 1.0 + non_negative() * (coin() ? 1e-300 : 1.0); }
  std::string pick(std::initializer_list<const char*> v) { return *(v.begin() + integer(0, int(v.size()) - 1)); }
};

Scene random_scene(Rng& r) {
  Scene s;
  s.contact.law = "overlap_area";
  s.contact.tangential = r.pick({"cundall_strack", "anchored", "none"});
  s.contact.k_n = r.positive();
  s.contact.k_t = r.non_negative();
  s.contact.mu = r.non_negative();
  s.contact.gamma_n = r.non_negative();
  s.contact.gamma_t = r.non_negative();
  s.contact.lc_factor = r.positive();
  s.integrator.scheme = r.pick({"gear5", "gear4", "verlet"});
  s.integrator.dt = r.positive();
  if (r.coin()) s.integrator.dt_factor = r.positive();
  s.integrator.rtol = r.positive();
  s.integrator.atol = r.positive();
  s.material.density = r.positive();
  if (r.coin()) {
    SampleSettings& p = s.sample.emplace();
    p.cells_x = r.integer(1, std::numeric_limits<int>::max());
    p.cells_y = r.integer(1, 1000);
    p.cell_size = r.positive();
    p.seed = r.gen() >> 1;  // TOML integers are signed 64-bit
    p.radius = r.non_negative();
    p.jitter = r.coin() ? r.unit() : double(r.coin());
    p.spacing = r.at_least_one();
  } else {
    const int n = r.integer(1, 6);
    for (int k = 0; k < n; ++k) {
      ParticleSpec& q = s.particles.emplace_back();
      const int nv = r.integer(1, 7);
      for (int v = 0; v < nv; ++v) q.vertices.emplace_back(r.any(), r.any());
      q.radius = r.non_negative();
      q.velocity = {r.any(), r.any()};
      q.angular_velocity = r.any();
    }
    const int nc = r.integer(0, 5);
    for (int k = 0; k < nc; ++k) {
      ContactSpec& c = s.contacts.emplace_back();
      c.i = r.integer(0, n - 1);
      c.j = (c.i + 1 < n && r.coin()) ? r.integer(c.i + 1, n - 1) : r.integer(-4, -1);
      c.xi = r.any();
    }
  }
  s.gravity.enabled = r.coin();
  s.gravity.g = {r.any(), r.any()};
  s.walls.enabled = r.coin();
  s.walls.gamma_b = r.non_negative();
  s.walls.mass_factor = r.positive();
  if (r.coin()) {
    const double left = -r.positive(), bottom = std::min(r.any(), 1e300);
    const double top = r.coin() ? std::nextafter(bottom, 1e308) : bottom + std::abs(bottom) + r.unit() + 1e-300;
    s.walls.position = std::array<double, 4>{left, std::nextafter(left, 1e300), bottom, top};
  }
  s.preparation.deposition_time = r.positive();
  s.preparation.ramp_time = r.positive();
  s.preparation.max_time = r.positive();
  s.preparation.kinetic_threshold = r.positive();
  s.loading.p0 = r.positive();
  s.loading.mode = r.pick({"decrease", "increase"});
  s.loading.amplitude = s.loading.mode == "decrease" ? (r.coin() ? r.unit() : 1.0) : r.non_negative();
  s.loading.period = r.positive();
  s.loading.cycles = r.integer(0, std::numeric_limits<int>::max());
  s.output.dir = r.pick({"out/run", "a \"quoted\" dir", "back\\slash\ttab", "ünïcødé/σ₂", "x\x01y"});
  s.output.every = r.integer(1, 100000);
  s.output.micro = r.coin();
  s.output.micro_every = r.integer(1, std::numeric_limits<int>::max());
  s.output.micro_tracked = r.integer(0, 10000);
  s.output.vtk = r.coin();
  s.output.checkpoint_every = r.integer(0, 1000);
  s.output.checkpoint_keep = r.integer(1, 10);
  return s;
}

TEST(SceneWrite, RoundTripsRandomScenes) {
  Rng rng;
  for (int iter = 0; iter < 300; ++iter) {
    const Scene s = random_scene(rng);
    const std::string text = write_scene(s);
    Scene back;
    try {
      back = parse_scene(text, "written.toml");
    } catch (const SceneError& e) {
      FAIL() << e.what() << "\n" << text;
    }
    SCOPED_TRACE(text);
    expect_same(s, back);
    EXPECT_EQ(write_scene(back), text.substr(0, text.find("# source:")) + "# source: written.toml" +
                                     text.substr(text.find('\n', text.find("# source:"))));
    if (HasFailure()) break;
  }
}

TEST(SceneWrite, WritesEveryKeyWithHeader) {
  Scene s;  // no sample, no particles: the default sample is written
  const std::string text = write_scene(s);
  EXPECT_EQ(text.rfind("# sprat scene (resolved)\n", 0), 0u);
  for (const char* key : {"[contact]", "law = \"overlap_area\"", "k_n = 160000000.0", "lc_factor = 1.0",
                          "[integrator]", "dt = 2.5e-06", "[sample]", "cells_x = 20", "seed = 1", "spacing = 1.05",
                          "[gravity]", "g = [0.0, -9.81]", "[walls]", "gamma_b = 40.0", "[preparation]",
                          "kinetic_threshold = 1e-10", "[loading]", "amplitude = 0.424", "mode = \"decrease\"",
                          "[output]", "every = 1000", "micro = false", "micro_every = 1", "micro_tracked = 8",
                          "vtk = false"})
    EXPECT_NE(text.find(key), std::string::npos) << key << " not in:\n" << text;
  EXPECT_EQ(text.find("\ndt_factor ="), std::string::npos);
  EXPECT_EQ(text.find("\nposition ="), std::string::npos);
  const Scene back = parse_scene(text, "w.toml");
  expect_same(parse_scene("", "empty.toml"), back);

  const std::string commented = write_scene(s, "prepared by sprat-prepare\nseed 7");
  EXPECT_EQ(commented.rfind("# sprat scene (resolved)\n# prepared by sprat-prepare\n# seed 7\n", 0), 0u)
      << commented;
  expect_same(back, parse_scene(commented, "c.toml"));
}

TEST(SceneWrite, ParticlesWinOverSample) {
  Scene s;
  s.sample = SampleSettings{};
  s.sample->seed = 99;
  s.particles.push_back({{Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)}, 0.0, Vec2::Zero(), 0.0, 0});
  const std::string text = write_scene(s);
  EXPECT_NE(text.find("# seed = 99"), std::string::npos) << text;
  const Scene back = parse_scene(text, "w.toml");
  EXPECT_FALSE(back.sample.has_value());
  ASSERT_EQ(back.particles.size(), 1u);
  EXPECT_EQ(back.particles[0].vertices, s.particles[0].vertices);
}

}  // namespace
}  // namespace sprat
