#pragma once
// The world and its step. One step reads top to bottom as the data flows:
//   predict → world-frame vertices → neighbours (rebuild if needed)
//     → contact forces (law chosen once, compiled per combination)
//     → walls and gravity → accelerations → correct
// Each phase is timed. Measurements happen outside the step, at sample times.
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>

#include "contact_models/registry.hpp"
#include "integrators/extrapolation.hpp"
#include "integrators/integrator.hpp"
#include "io/scene.hpp"
#include "neighbours/feature_lists.hpp"
#include "neighbours/verlet_list.hpp"
#include "system/contact_table.hpp"
#include "system/particles.hpp"
#include "system/walls.hpp"
#include "world/block_balance.hpp"
#include "world/spin_barrier.hpp"
#include "world/thread_choice.hpp"

namespace sprat {

// A run that went numerically unstable (World::step detected it): the
// message names the step, the particle and an estimated stable Δt. Apps
// exit with code 3, keeping the results written so far.
class InstabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Energy flows accumulated since t = 0 (J), the input of the energy ledger.
struct EnergyAccumulators {
  double normal_work = 0;   // work of the elastic normal forces on the bodies (law A: −stored energy)
  double damping = 0;       // dissipated by contact damping
  double sliding = 0;       // dissipated by Coulomb sliding
  double wall_damping = 0;  // dissipated by the walls' γ_b
  double wall_work = 0;     // work of the applied wall loads
  EnergyFlows last;         // the potentials at the last force evaluation
};

// What the event restarts did since the start (world/event_restart.cpp).
struct EventCounts {
  std::uint64_t bridged_steps = 0;  // steps taken by the one-step method instead of Gear
  std::uint64_t events = 0;         // contact events located inside them
  std::uint64_t restarts = 0;       // Gear histories rebuilt from sampled derivatives
};

struct PhaseTimes {  // wall-clock seconds spent in each phase since the start
  double predict = 0, neighbours = 0, forces = 0, correct = 0;
  double total() const { return predict + neighbours + forces + correct; }
};

class World {
 public:
  // wall_mu: friction coefficient of particle–wall contacts.
  World(Particles particles, std::optional<Walls> walls, const ContactSettings& contact, double wall_mu,
        Integrator integrator);
  // Builds particles (explicit [[particle]] entries, or the Voronoi sample),
  // walls, springs and integrator from a scene. Bad particles → SceneError.
  static World from_scene(const Scene& scene);

  // Evaluates the forces at the initial state without advancing time or the
  // springs (Δt = 0 for the history), and starts the integrator's history
  // from those accelerations. step() calls it first if nobody did.
  void initialise();
  void step();
  // Before step k of an advance (k = 0, 1, …): that step's load on the
  // walls. It may set the walls' applied stresses and nothing else: it runs
  // on the calling thread while the other threads go on with the particles.
  using WallLoading = std::function<void(std::uint64_t k)>;
  // `steps` steps, the same bits as as many calls of step() with `loading`
  // called before each; a fixed-step scheme keeps the threads in one
  // parallel region for up to kChunk steps (see fixed_steps). After an
  // InstabilityError the world is not at a step's end.
  void advance(std::uint64_t steps, const WallLoading& loading = {});
  static constexpr std::uint64_t kChunk = 16;

  // Event restarts ([integrator] event_restart; world/event_restart.cpp):
  // Gear steps that contain a contact event are replaced by an accurate
  // one-step integration broken at the event, and the Gear history is
  // rebuilt after it, so the scheme keeps its order through impacts. Needs
  // a Gear scheme and law B (std::invalid_argument otherwise); takes effect
  // at the next initialise() (from_scene's, or the next step's). Off by
  // default: the plain step is unchanged.
  void enable_event_restart();

  // Feature-level neighbour lists (neighbours/feature_lists.hpp): on by
  // default for a law that has them (law B). Off, the law scans every
  // vertex against every edge: the same points and bits, slower (for tests
  // and benchmarks).
  void set_feature_lists(bool on);
  bool feature_lists() const { return feature_lists_; }
  // Separation certificates (law A; geometry/separation.hpp): a pair found
  // apart is not evaluated again until its particles have travelled the gap.
  // On by default; off, every pair is evaluated every step: the same bits,
  // slower (for tests and benchmarks).
  void set_separations(bool on);
  bool separations() const { return separations_; }
  // The broad phase's backend (neighbours/verlet_list.hpp; automatic by
  // default). Every backend finds the same pairs: the same bits, another
  // speed (for tests and benchmarks). Restarts the adaptive skin.
  void set_broad_phase(BroadPhase backend);
  BroadPhase broad_phase_used() const { return verlet_.last_backend(); }  // by the last build
  // The narrow-phase kernels alone, for benchmarks (issue 7: the whole step
  // within 1.5× of them): the contact points of every pair and wall contact
  // the step evaluates (after the same bounding-circle, certificate and
  // wall-reach tests), found by the law's normal part on the bodies of the
  // last force evaluation and counted — no force, spring, damping, sum or
  // integration. Returns the number of points.
  std::size_t narrow_phase_only() const;
  bool event_restart() const { return events_.enabled; }
  const EventCounts& event_counts() const { return events_.counts; }

  // Checkpoints (world/world_checkpoint.cpp). prepare_checkpoint() brings the
  // world, between two steps, to the state a restart reproduces exactly —
  // neighbour list rebuilt from the current positions, an adaptive solver
  // due to restart — so the run that writes a checkpoint and the run resumed
  // from it take the same steps, bit for bit. save() writes what no scene
  // holds: kinematics, integrator histories, contact table with every
  // spring, energy accumulators, time. restore() reads it into a world built
  // from the same scene and leaves it as prepare_checkpoint() would;
  // CheckpointError if the checkpoint does not fit the scene.
  void prepare_checkpoint();
  void save(CheckpointWriter& out) const;
  void restore(CheckpointReader& in);

  double time() const { return time_; }
  std::uint64_t steps() const { return steps_; }
  double dt() const { return integrator_.dt(); }
  const Integrator& integrator() const { return integrator_; }

  Particles& particles() { return particles_; }
  const Particles& particles() const { return particles_; }
  bool has_walls() const { return walls_.has_value(); }
  Walls& walls() { return *walls_; }
  const Walls& walls() const { return *walls_; }
  const ContactTable& contacts() const { return contacts_; }
  ContactTable& contacts() { return contacts_; }

  void set_gravity(const Vec2& g) { gravity_ = g; }
  const Vec2& gravity() const { return gravity_; }
  const PhaseTimes& phase_times() const { return times_; }
  std::uint64_t neighbour_builds() const { return verlet_.builds(); }
  const EnergyAccumulators& energy() const { return ledger_; }
  // Whether the pair law's normal force derives from a potential (law B) or
  // its stored energy must be integrated from its work (law A).
  bool normal_has_potential() const {
    return std::visit([](const auto& law) { return !std::decay_t<decltype(law.normal())>::kNeedsWork; }, law_);
  }

 private:
  // Up to `most` steps of a fixed-step scheme (returns how many), in one
  // parallel region when threaded; `loading` is called for steps
  // first_step, … of the advance.
  std::uint64_t fixed_steps(std::uint64_t most, const WallLoading& loading, std::uint64_t first_step);
  bool table_stale() const;
  void count_step();  // one more step done: steps_ and time_
  template <class Loops>
  std::uint64_t on_threads(const Loops& loops, std::uint64_t most);
  // Returns whether some particle moved past the neighbour list's limit.
  bool predict();
  void predict_walls();
  bool predict_block(std::ptrdiff_t b);  // block b of particles (kBlock in world.cpp); moved too far?
  void update_neighbours() { update_neighbours(verlet_.moved_too_far(particles_, 0, particles_.size())); }
  void update_neighbours(bool moved);
  void refresh_neighbours(bool moved);  // update_neighbours untimed
  void rebuild_neighbours();
  // The parts of a rebuild: the candidate pairs, the contact table and the
  // walls in reach (refresh_table: if due; true when rebuilt), then law B's
  // feature lists, all on this thread or of the table's pairs [first, end)
  // as part `part` (FeatureLists::begin, build_part, join).
  bool refresh_table(bool moved);
  void rebuild_table();
  void build_all_features();
  void build_features(int part, std::size_t first, std::size_t end);
  // The stability scan: each block's worst particle, then the verdict (throws
  // InstabilityError).
  void find_worst();
  void find_worst_in(std::ptrdiff_t b);
  void judge_stability() const;
  bool walls_finite() const;
  // Per block of particles: the first with a non-finite state, else the one
  // that moved most (beyond the alarm), with its speed then; none: particle = N.
  struct Worst {
    std::size_t particle = 0;
    double ratio2 = 0;
    bool finite = true;
    double speed = 0;
  };
  std::vector<Worst> worst_;
  // Adaptive schemes (world/adaptive_step.cpp): one event interval.
  void advance_adaptive(CvodeIntegrator& solver);
  void pack_state(std::vector<double>& y, std::vector<double>& scale) const;
  void unpack_state(std::span<const double> y);
  void right_hand_side(std::span<const double> y, std::span<double> ydot);
  template <class Law>
  void pair_rates(const Law& law, const double* xi, double* dxi, EnergyFlows& power);
  template <class Law>
  void wall_rates(const Law& law, const double* xi, double* dxi, EnergyFlows& power);
  void layout_springs();
  bool state_changed_outside() const;
  bool springs_in_state() const;
  void compute_forces(double history_dt);
  void size_force_arrays();
  void contact_loops(double history_dt);
  void finish_forces(double history_dt);
  // Event restarts (world/event_restart.cpp).
  struct StructureKey {  // one contact point: pair (j = ~w for wall w), feature, branch
    std::uint32_t i, j, feature, branch;
    friend bool operator==(const StructureKey&, const StructureKey&) = default;
  };
  void contact_structure(std::vector<StructureKey>& out) const;
  void structure_at(std::span<const double> y, std::vector<StructureKey>& out);
  void step_with_events();
  void bridge_step();
  void integrate_across_events(std::vector<double>& y, double span);
  bool restart_history();
  void correct();
  void correct_block(std::ptrdiff_t b);
  void correct_walls();
  template <class Law>
  void pair_forces(const Law& law, double dt);
  template <class Normal>
  double certify(const Normal& normal, const Body& bi, const Body& bj, std::uint32_t i, std::uint32_t j) const;
  template <class Law>
  void wall_forces(const Law& law, double dt);
  template <class Law>
  std::size_t narrow_phase_points(const Law& law) const;
  // The culls every contact loop shares: bounding circles apart (no narrow
  // phase), a particle's bounding circle beyond a wall, and a pair certified
  // apart that the step leaves as it is (released, no spring; see pair_forces).
  bool circles_apart(const PairContact& c) const {
    const double reach = particles_.bounding_radius(c.i) + particles_.bounding_radius(c.j);
    return (particles_.position[c.j] - particles_.position[c.i]).squaredNorm() >= reach * reach;
  }
  bool beyond_wall(std::size_t k, const WallBody& w) const {
    return w.inward.dot(particles_.position[k]) - particles_.bounding_radius(k) >= w.offset;
  }
  static bool certified_apart(const ContactState& s, double travelled, double clearance) {
    return !s.touching && s.springs == 0 && travelled < clearance;
  }
  void sum_forces();
  Body body(std::size_t i) const;
  // body(i) for every particle, built once per force evaluation: the pair
  // loop then reads one record per body (a body gathered from the particle
  // arrays twice per pair cost ≈ 14 % of a law-B step).
  void gather_block(std::ptrdiff_t b);
  // gather_block's fields that change with the motion (position, frame,
  // velocities, law A's box), for bodies gathered whole earlier in the same
  // call of fixed_steps: nothing else changes between its steps.
  void gather_motion(std::ptrdiff_t b);
  std::vector<Body> bodies_;
  WallBody wall_body(int w) const;

  Particles particles_;
  std::optional<Walls> walls_;
  ContactLaw law_, wall_law_;  // the wall law differs in its friction coefficient
  Integrator integrator_;  // the scheme and its histories (blocks: translation 2N, rotation N, walls 4)
  std::vector<double> translation_acceleration_, rotation_acceleration_;
  VerletList verlet_;
  BroadPhase broad_phase_ = BroadPhase::automatic;
  std::vector<ParticlePair> candidates_;
  FeatureLists features_;  // per pair of contacts_, when feature_lists_
  bool feature_lists_ = false;
  bool separations_ = true;
  // One pair's contribution to the forces of a step (see pair_forces): zero
  // when it does not touch, so the sums add every slot without a test.
  struct PairResult {
    Vec2 force_j = Vec2::Zero();  // on j; −force_j on i
    double torque_i = 0, torque_j = 0;
  };
  std::vector<PairResult> pair_result_;  // unused on one thread (direct_sums)
  // One thread: the pair and wall loops add each result to its particles at
  // once instead of through the slots (pair_forces, sum_forces).
  bool direct_sums() const;
  void start_sums();
  std::vector<PairResult> wall_result_;  // per (particle, wall): the wall is j
  // Per block of particles (kBlock in world.cpp): the energy flows of its
  // pairs; of its wall contacts, with their forces along each wall's axis.
  struct WallBlock {
    std::array<double, 4> force{};
    EnergyFlows flows;
  };
  std::vector<EnergyFlows> pair_flows_;
  std::vector<WallBlock> wall_block_;
  // Per (particle, wall): its slot is valid this step; 0 also means its
  // contact state is empty (see wall_forces).
  std::vector<std::uint8_t> wall_active_;
  // Per particle, from the last rebuild: bit w set when wall w may come
  // within its reach before the next one (see find_near_walls); the other
  // slots are not visited. Empty (every wall visited) without walls or when
  // the flags were forgotten.
  std::vector<std::uint8_t> near_walls_;
  std::array<double, kWallCount> near_walls_offset_{};  // the walls' offsets they were found at
  void find_near_walls();
  bool walls_advanced() const;
  // Slot (k, w) out of reach: its state released, its flag cleared.
  void release_wall(std::size_t k, int w);
  void forget_wall_activity() {
    wall_active_.assign(wall_active_.size(), 1);
    near_walls_.clear();
  }
  // Whether this step's loops run on threads (see world/thread_choice.hpp),
  // and which blocks each thread takes in the pair loop.
  ThreadChoice thread_choice_;
  BlockBalance pair_balance_;
  bool threaded_ = false;  // this step's choice (the next predict follows it)
  // Inside a threaded region: waits for every thread of it (see
  // spin_barrier.hpp); otherwise nothing to wait for.
  void sync_threads();
  SpinBarrier barrier_;
  ContactTable contacts_;
  Vec2 gravity_ = Vec2::Zero();
  std::array<double, 4> held_wall_position_{};
  bool initialised_ = false;
  double time_ = 0;
  std::uint64_t steps_ = 0;
  double k_n_ = 0;  // for the stable-Δt estimate of an InstabilityError
  PhaseTimes times_;
  EnergyAccumulators ledger_;

  // The adaptive solver's view of the world (unused by fixed-step schemes).
  // State vector: [x (2N), θ (N), wall positions (W), v (2N), ω (N), wall
  // velocities (W), ξ of each spring in `springs` order (laws whose ξ is an
  // ODE state), four ledger integrals]. The spring layout is frozen
  // between restarts (a spring started, dropped or renamed forces one);
  // pair_offset / wall_offset map each contact to its first ξ slot.
  struct AdaptiveState {
    bool valid = false;  // false: restart before the next interval
    std::vector<double> y, ydot, scale;
    struct SpringKey {
      std::uint32_t i, j, feature;  // j = ~w for wall w
      friend bool operator==(const SpringKey&, const SpringKey&) = default;
    };
    std::vector<SpringKey> springs, previous_springs;
    std::vector<Spring> spring_values;  // as the last interval ended, before the sync
    // ξ the solver integrates = table ξ + offset: the Coulomb rule at an
    // interval's end moves the offset, not the solver's state, so a sliding
    // contact costs no restart (its capped force is the same either side).
    std::vector<double> xi_offset, xi_effective;
    std::vector<std::uint32_t> pair_offset, wall_offset;  // into the ξ block
    std::array<double, 4> ledger{};  // ledger integrals at the end of the last interval
    Vec2 gravity = Vec2::Zero();
    std::array<bool, 4> wall_fixed{};
  } adaptive_;
  // Ledger integrals at the end of the adaptive state vector: normal work,
  // damping, wall damping, wall work.
  static constexpr std::size_t kLedgerSize = 4;

  // Event restarts (unused unless enabled). `reference`: the contact
  // structure the Gear history belongs to (at the last predicted state, or
  // where it was rebuilt); `bridging`: the history is stale (an event was
  // too close to rebuild it), so the next step is bridged too.
  struct EventState {
    bool enabled = false, bridging = false;
    std::vector<StructureKey> reference, now, probe;
    ExtrapolatedMidpoint stepper;
    std::vector<double> y, trial, low, best, scale, ydot;
    std::array<std::vector<double>, 6> acceleration;  // at the restart samples t + kτ
    std::array<std::vector<double>, 3> derivative;    // a', a'', a''' at the restart
    std::vector<double> saved;                          // kinematics before a Gear step
    EventCounts counts;
  } events_;
};

// Δt from the scene: dt_factor · √(m_min/k_n) when dt_factor is set, else dt.
double resolve_time_step(const Scene& scene, const Particles& particles);

// The clearance of a pair found not touching: travel(i) + travel(j) now plus
// the normal part's bound on their distance, rounded down (1 − 2⁻⁵⁰ covers
// the sum's rounding and that of the test against it); 0 when the bound is
// 0. Until the two have travelled that far they cannot touch: each vertex
// has moved less than its particle's travel since, and a polygon lies in the
// hull of its vertices.
template <class Normal>
inline double World::certify(const Normal& normal, const Body& bi, const Body& bj, std::uint32_t i, std::uint32_t j) const {
  const double gap = normal.separation_bound(bi, bj);
  if (!(gap > 0)) return 0;
  const auto travel = particles_.travel();
  return (travel[i] + travel[j] + gap) * (1 - 0x1p-50);
}

}  // namespace sprat
