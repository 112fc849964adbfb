// World checkpoints in process: a world restored from a checkpoint steps on
// bit for bit like the one that wrote it, for every scheme and both laws;
// damaged or mismatched checkpoints are refused with the file and the fault.
// (The end-to-end kill-and-resume test with the binary is kill_and_resume.py.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/checkpoint.hpp"
#include "world/world.hpp"

using namespace sprat;
namespace fs = std::filesystem;

namespace {

// 8 × 8 grains packed 1 % closer than touching: many contacts, springs and
// sliding from the first step, walls around them.
Scene packed(const std::string& law, const std::string& scheme) {
  Scene s;
  SampleSettings sample;
  sample.cells_x = sample.cells_y = 8;
  sample.spacing = 0.99;
  if (law == "spheropolygon") sample.radius = 0.05 * sample.cell_size;
  s.sample = sample;
  s.contact.law = law;
  s.integrator.scheme = scheme;
  s.integrator.dt = 5e-7;
  s.walls.enabled = true;
  s.gravity.enabled = true;
  return s;
}

std::vector<double> state_of(const World& w) {
  std::vector<double> out;
  const Particles& P = w.particles();
  for (std::size_t i = 0; i < P.size(); ++i)
    out.insert(out.end(), {P.position[i].x(), P.position[i].y(), P.angle[i], P.velocity[i].x(), P.velocity[i].y(),
                           P.angular_velocity[i]});
  for (int k = 0; k < kWallCount; ++k) out.push_back(w.walls().position[k]);
  for (const PairContact& c : w.contacts().pairs())
    for (int k = 0; k < c.state.springs; ++k) out.push_back(c.state.spring[k].xi);
  out.push_back(w.energy().damping), out.push_back(w.energy().sliding), out.push_back(w.time());
  return out;
}

fs::path temp_file(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "sprat_test_checkpoint";
  fs::create_directories(d);
  return d / name;
}

void write_checkpoint(World& w, const fs::path& path) {
  w.prepare_checkpoint();
  CheckpointWriter out;
  w.save(out);
  out.commit(path);
}

using Case = std::tuple<std::string, std::string>;  // law, scheme
class Restart : public ::testing::TestWithParam<Case> {};

TEST_P(Restart, RestoredWorldStepsOnBitForBit) {
  const auto& [law, scheme] = GetParam();
  const Scene scene = packed(law, scheme);
  World original = World::from_scene(scene);
  const int steps = scheme.starts_with("cvode") ? 40 : 150;  // CVODE: ~100× the cost per step here
  for (int k = 0; k < steps; ++k) original.step();
  const fs::path path = temp_file(law + "_" + scheme + ".ckpt");
  write_checkpoint(original, path);
  int springs = 0;
  for (const PairContact& c : original.contacts().pairs()) springs += c.state.springs;
  EXPECT_GT(springs, 20) << "the test needs springs in the table";

  World restored = World::from_scene(scene);  // its own initial state, overwritten
  CheckpointReader in(path);
  restored.restore(in);
  EXPECT_EQ(state_of(restored), state_of(original));
  for (int k = 0; k < steps; ++k) original.step(), restored.step();
  EXPECT_EQ(restored.steps(), original.steps());
  const std::vector<double> a = state_of(original), b = state_of(restored);
  ASSERT_EQ(a.size(), b.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < a.size(); ++k) differ += a[k] != b[k];
  EXPECT_EQ(differ, 0u) << "of " << a.size() << " state values";
}

INSTANTIATE_TEST_SUITE_P(
    Schemes, Restart,
    ::testing::Combine(::testing::Values("overlap_area", "spheropolygon"),
                       ::testing::Values("gear5", "gear4", "verlet", "cvode_adams", "cvode_bdf")),
    [](const ::testing::TestParamInfo<Case>& p) { return std::get<0>(p.param) + "_" + std::get<1>(p.param); });

std::string refusal(const fs::path& path, const Scene& scene) {
  try {
    CheckpointReader in(path);
    World w = World::from_scene(scene);
    w.restore(in);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}

TEST(Checkpoint, DamagedOrMismatchedCheckpointsAreRefusedNamingTheFileAndTheFault) {
  const Scene scene = packed("overlap_area", "gear5");
  World w = World::from_scene(scene);
  w.step();
  const fs::path path = temp_file("good.ckpt");
  write_checkpoint(w, path);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const fs::path bad = temp_file("bad.ckpt");
  auto refused_with = [&](const std::string& data, const Scene& s) {
    std::ofstream(bad, std::ios::binary) << data;
    return refusal(bad, s);
  };
  EXPECT_EQ(refusal(path, scene), "");
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 1;
  auto has = [&](const std::string& message, const char* what) {
    return message.find(bad.string()) != std::string::npos && message.find(what) != std::string::npos;
  };
  EXPECT_PRED2(has, refused_with(flipped, scene), "bad checksum");
  EXPECT_PRED2(has, refused_with(bytes.substr(0, bytes.size() - 1), scene), "truncated");
  EXPECT_PRED2(has, refused_with(bytes.substr(0, 20), scene), "truncated");
  EXPECT_PRED2(has, refused_with("not a checkpoint at all, just some text", scene), "not a sprat checkpoint");
  // Intact, but for another run.
  std::ofstream(bad, std::ios::binary) << bytes;
  Scene other = scene;
  other.sample->seed = 7;
  EXPECT_PRED2(has, refusal(bad, other), "shapes or masses differ");
  other = scene;
  other.integrator.scheme = "verlet";
  EXPECT_PRED2(has, refusal(bad, other), "another integrator scheme or time step");
  other = scene;
  other.integrator.dt = 1e-7;
  EXPECT_PRED2(has, refusal(bad, other), "another integrator scheme or time step");
}

// A file whose checksum is right but whose contact table cannot be (a
// forged or mis-written one) is refused before anything indexes with it.
TEST(Checkpoint, InconsistentContactTableIsRefused) {
  auto refused = [](const PairContact& entry) {
    CheckpointWriter out;
    out.section("CONT");
    out.put(std::vector<PairContact>{entry});
    out.put(std::vector<ContactState>(3 * kWallCount));
    out.put(int{kWallCount});
    const fs::path path = temp_file("forged.ckpt");
    out.commit(path);
    CheckpointReader in(path);
    ContactTable table;
    table.resize_walls(3, kWallCount);
    try {
      table.restore(in, 3);
    } catch (const CheckpointError& e) {
      return std::string(e.what()).find("inconsistent") != std::string::npos;
    }
    return false;
  };
  PairContact good{0, 2, {}};
  EXPECT_FALSE(refused(good));
  PairContact c = good;
  c.j = 3;  // no particle 3
  EXPECT_TRUE(refused(c));
  c = good;
  c.i = 2;  // i = j
  EXPECT_TRUE(refused(c));
  c = good;
  c.state.springs = ContactState::kMaxSprings + 1;
  EXPECT_TRUE(refused(c));
  c.state.springs = -1;
  EXPECT_TRUE(refused(c));
}

}  // namespace
