#pragma once
// `sprat bench speed` (issue 7): particle-steps per second of World::step()
// on dense packings, per contact law, size and thread count, with the phase
// split of World::phase_times() and the memory per particle.
//
// Packings: those of `sprat bench throughput` (lib/bench/throughput.hpp: the
// LAMMPS peer's shapes and model, no friction, viscous damping, walls held,
// prepared once and cached), law B as there, law A with the same cores bare
// and scaled to the swept area. Larger N are tiles of the `tile`-particle
// packing: N = tile · k² is k × k copies side by side in one box (the
// wall layers between copies are looser seams: contacts per particle drop a
// little, and are reported), so that 25,600 particles cost one preparation
// of 1,600. Other N are prepared as they are (slow for large N, cached).
//
// One case: the packing built into a World, `warmup` untimed steps (the
// contact table and the neighbour list warm), then `steps` timed steps with
// OpenMP limited to `threads` (World evaluates pairs in parallel only from
// 1024 pairs on, and only while that measures faster than one thread: see
// World::pair_forces). Memory:
// the growth of the heap in use (glibc mallinfo2) from before the World was
// built to after the warm-up, per particle — everything the World holds —
// and the contact table's own share.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "world/world.hpp"

namespace sprat {

struct SpeedSettings {
  std::vector<std::size_t> sizes = {400, 1600, 6400, 25600};
  std::vector<std::string> laws = {"overlap_area", "spheropolygon"};
  std::vector<int> threads = {1, 2};
  int steps = 0;   // timed steps per case; 0: 2·10⁶ / N (at least 50)
  int warmup = 0;  // untimed steps; 0: steps / 10 (at least 20)
  std::string scheme = "verlet";
  std::size_t tile = 1600;  // larger N = tile · k² are tiled from this packing
  std::string cache_dir;    // prepared packings ("" = prepare every time)
};

struct SpeedCase {
  std::string law, scheme;
  std::size_t n = 0;
  int threads = 0;           // asked for (OpenMP)
  int steps = 0, warmup = 0;
  double seconds = 0, cpu_seconds = 0;
  double particle_steps_per_second = 0;
  double contacts_per_particle = 0;  // 2 × touching pairs / N (walls not counted)
  double candidates_per_particle = 0;
  std::uint64_t neighbour_builds = 0;  // during the timed steps
  PhaseTimes phases;                   // of the timed steps
  double bytes_per_particle = 0;       // heap held by the World / N
  double table_bytes_per_particle = 0; // contact table (pairs and wall entries) / N
  bool tiled = false;
};

// The packing of `law` with n particles as a scene (cached; tiled when n = tile · k²).
Scene speed_packing(const SpeedSettings& s, const std::string& law, std::size_t n);

// Runs every case (law × size × threads, in that nesting); `report` is
// called after each.
std::vector<SpeedCase> run_speed(const SpeedSettings& s, const std::function<void(const SpeedCase&)>& report = {});

// speed.csv: one row per case.
std::string speed_csv(const std::vector<SpeedCase>& cases);

}  // namespace sprat
