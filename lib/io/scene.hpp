#pragma once
// The scene: every input of a run, with Table 1 of the paper as defaults.
// One TOML format serves as input, as the resolved copy written next to the
// results, and as the prepared-sample file (particles + walls + springs).
#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/vec.hpp"

namespace sprat {

// A bad input: "file:line: key: what was expected". Apps exit with code 2.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ContactSettings {
  std::string law = "overlap_area";         // "overlap_area" (law A), "spheropolygon" (law B)
  std::string tangential = "cundall_strack";  // "cundall_strack", "anchored", "none"
  double k_n = 1.6e8;      // N/m
  double k_t = 0.528e8;    // N/m
  double mu = 0.25;
  double gamma_n = 4.0e3;  // 1/s
  double gamma_t = 8.0e2;  // 1/s
  // L_c = lc_factor · 2 R_i R_j / (R_i + R_j), R = equal-area radius (DESIGN §1.2).
  double lc_factor = 1.0;
};

struct IntegratorSettings {
  std::string scheme = "gear5";  // "gear5" (6 values), "gear4" (5 values), "verlet", "cvode_adams", "cvode_bdf"
  double dt = 2.5e-6;            // s; used when dt_factor is absent
  std::optional<double> dt_factor;  // Δt = dt_factor · √(m_min / k_n) when set
  double rtol = 1e-8;            // CVODE: relative tolerance
  double atol = 1e-12;           // CVODE: absolute tolerance, every component in SI units (m, rad, m/s, rad/s)
  // Gear schemes, law B: step across contact events with an accurate one-step
  // method and restart the history after them (world/event_restart.cpp).
  bool event_restart = false;
  int event_restart_line = 0;  // source line of the key (else of the table), for messages
};

struct MaterialSettings {
  double density = 1000.0;  // kg/m³ × unit thickness = kg/m² in 2D
};

struct SampleSettings {
  int cells_x = 20;
  int cells_y = 20;
  double cell_size = 0.01;  // ℓ, m
  std::uint64_t seed = 1;
  double radius = 0.0;      // sweep radius (spheropolygons, law B; cells eroded by it)
  double jitter = 1.0;      // generator spread inside its lattice cell, 0..1
  double spacing = 1.05;    // cell centroids scaled apart by this factor (> 1: no overlap)
  int line = 0;             // source line of the radius key (else of the table), for messages
};

struct ParticleSpec {
  std::vector<Vec2> vertices;  // world frame, CCW
  double radius = 0.0;
  Vec2 velocity = Vec2::Zero();
  double angular_velocity = 0.0;
  int line = 0;  // source line, for error messages
};

struct GravitySettings {
  bool enabled = true;
  Vec2 g{0.0, -9.81};  // m/s², during deposition and compression only
};

struct WallSettings {
  bool enabled = true;
  double gamma_b = 40.0;     // 1/s
  double mass_factor = 1.0;  // wall mass = mass_factor × mean particle mass × particles per side
  double mu = 0.0;           // particle–wall friction (0: frictionless walls, as in a biaxial cell)
  // Initial positions {left, right, bottom, top}; default: around the sample.
  std::optional<std::array<double, 4>> position;
};

struct PreparationSettings {
  double deposition_time = 0.05;   // s, longest gravity deposition (walls fixed)
  double ramp_time = 0.02;         // s, wall stress ramped from 0 to p0
  double max_time = 1.0;           // s, give up relaxing after this
  // "Kinetic energy has vanished": E_kin < kinetic_threshold · N · p0 · Ā (Ā: mean particle area).
  double kinetic_threshold = 1e-10;
};

struct LoadingSettings {
  double p0 = 1.6e5;        // N/m (2D stress)
  double amplitude = 0.424; // Δσ / p0
  double period = 0.1;      // t0, s; one cycle lasts 2 t0
  int cycles = 20;
  // σ2(t) = p0 ∓ (Δσ/2)(1 − cos(π t / t0)): "decrease" (−, default) or "increase" (+).
  std::string mode = "decrease";
  // Round-off sensitivity: at the start of cycling every particle is moved by
  // perturbation · ℓ · (u, v), u, v uniform in [−1, 1] from perturbation_seed.
  double perturbation = 0.0;
  std::uint64_t perturbation_seed = 1;
};

struct OutputSettings {
  std::string dir = "out/run";
  int every = 1000;  // steps between time-series rows
  // Micromechanics (lib/measure/micromechanics.hpp, written by lib/io/micro_output.hpp):
  bool micro = false;    // micro/*.csv: contacts, distributions, fabric, sliding orientation, particles
  int micro_every = 1;   // cycles between snapshots (contacts, distributions, particles, VTK)
  int micro_tracked = 8; // contacts whose trajectories are followed (micro/tracked_contacts.csv)
  bool vtk = false;      // vtk/*.vtp + *.pvd for ParaView
  int checkpoint_every = 10;  // cycles between checkpoints (0: none at all)
  int checkpoint_keep = 2;    // newest checkpoints kept
};

// `sprat compare`: the model configurations run on the same sample.
struct CompareSettings {
  // "law/tangential" pairs, e.g. "spheropolygon/anchored".
  std::vector<std::string> models{"overlap_area/cundall_strack", "spheropolygon/cundall_strack",
                                  "spheropolygon/anchored"};
  // Sweep radius of the law-B (spheropolygon) grains, as a fraction of the
  // cell size ℓ: the Voronoi cells are eroded by r and swept by r.
  double radius = 0.05;
};

struct ContactSpec {  // a stored tangential spring (prepared samples)
  int i = 0, j = 0;   // particle indices, i < j; j = -1 - w for wall w
  int feature = 0;    // contact point within the pair (law-defined key; 0 for law A)
  double xi = 0.0;
  Vec2 anchor_i = Vec2::Zero(), anchor_j = Vec2::Zero();  // anchored springs, body frames
};

struct Scene {
  std::string source = "<defaults>";  // file the scene came from
  ContactSettings contact;
  IntegratorSettings integrator;
  MaterialSettings material;
  // A generated Voronoi sample (the default when no [[particle]] is given) ...
  std::optional<SampleSettings> sample;
  std::vector<ParticleSpec> particles;  // ... or explicit particles
  GravitySettings gravity;
  WallSettings walls;
  PreparationSettings preparation;
  LoadingSettings loading;
  OutputSettings output;
  CompareSettings compare;
  std::vector<ContactSpec> contacts;
};

// Parses and validates; throws SceneError naming file:line and the key.
Scene load_scene(const std::string& path);
Scene parse_scene(const std::string& text, const std::string& source_name);
// Writes every key, defaults included, so the file reloads to the same Scene
// (doubles written with round-trip precision). Explicit particles win over
// [sample]: when both are set, the sample settings are written as comments.
std::string write_scene(const Scene& s);
// Same, with extra_comment (may span lines) as "# " lines after the header.
std::string write_scene(const Scene& s, const std::string& extra_comment);

}  // namespace sprat
