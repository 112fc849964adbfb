#include "world/world.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "packing/sample.hpp"
#include "world/phase_timer.hpp"

namespace sprat {

namespace {
ContactSettings with_friction(ContactSettings c, double mu) {
  c.mu = mu;
  return c;
}
}  // namespace

namespace {
// Feature lists need the vertices within half the skin, and their cost per
// step grows with it. Without them a pair beyond reach costs one
// bounding-circle test, but its table entry is still read and its slot
// summed: the skin follows the motion for every law (law A, Table 1 on two
// threads: 7.04–7.15 s a cycle against 7.26–7.37 with the fixed skin,
// session 23; before the thinner floor, no gain was measured).
VerletSettings neighbour_settings(bool feature_lists, BroadPhase backend) {
  VerletSettings s;
  s.bound_rotation = feature_lists;
  s.adapt = true;
  s.broad_phase = backend;
  return s;
}
}  // namespace

World::World(Particles particles, std::optional<Walls> walls, const ContactSettings& contact, double wall_mu,
             Integrator integrator)
    : particles_(std::move(particles)),
      walls_(walls),  // trivially copyable: nothing to move
      law_(make_contact_law(contact)),
      wall_law_(make_contact_law(with_friction(contact, wall_mu))),
      integrator_(std::move(integrator)) {
  const std::size_t n = particles_.size();
  integrator_.resize(Block::translation, 2 * n);
  integrator_.resize(Block::rotation, n);
  integrator_.resize(Block::walls, kWallCount);
  k_n_ = contact.k_n;
  translation_acceleration_.assign(2 * n, 0.0);
  rotation_acceleration_.assign(n, 0.0);
  contacts_.resize_walls(n, walls_ ? kWallCount : 0);
  particles_.update_world_vertices();
  set_feature_lists(true);  // when the law has them; builds the neighbour lists
}

void World::set_feature_lists(bool on) {
  const bool possible = std::visit([](const auto& law) { return std::decay_t<decltype(law)>::kFeatureLists; }, law_);
  feature_lists_ = on && possible;
  verlet_.set_settings(neighbour_settings(feature_lists_, broad_phase_));
  update_neighbours();
}

void World::set_broad_phase(BroadPhase backend) {
  broad_phase_ = backend;
  verlet_.set_settings(neighbour_settings(feature_lists_, broad_phase_));
  update_neighbours();
}

void World::set_separations(bool on) {
  separations_ = on;
  if (!on) std::ranges::fill(contacts_.clearance(), 0.0);  // a world without them holds none
}

double resolve_time_step(const Scene& scene, const Particles& particles) {
  if (scene.integrator.dt_factor) return *scene.integrator.dt_factor * std::sqrt(particles.min_mass() / scene.contact.k_n);
  return scene.integrator.dt;
}

World World::from_scene(const Scene& scene) {
  const std::vector<ParticleSpec> specs = scene_particles(scene);
  Particles particles;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const ParticleSpec& s = specs[k];
    try {
      // Law A takes bare polygons; law B needs r > 0 (its vertex–edge
      // potential reaches r_i + r_j: with r = 0 cores would pass through).
      const bool law_b = scene.contact.law == "spheropolygon";
      if (!law_b && s.radius > 0)
        throw GeometryError("radius > 0 (a spheropolygon) needs contact.law = \"spheropolygon\"; law \"" +
                            scene.contact.law + "\" takes polygons with radius = 0");
      if (law_b && !(s.radius > 0))
        throw GeometryError("contact.law = \"spheropolygon\" needs radius > 0 (the vertex–edge potential only reaches r_i + r_j)");
      const std::size_t i = law_b ? particles.add(Spheropolygon::from_world(s.vertices, s.radius), scene.material.density)
                                  : particles.add(ConvexPolygon::from_world(s.vertices), scene.material.density);
      particles.velocity[i] = s.velocity;
      particles.angular_velocity[i] = s.angular_velocity;
    } catch (const GeometryError& e) {
      throw SceneError(scene.source + ":" + std::to_string(s.line) + ": particle " + std::to_string(k) + ": " + e.what());
    }
  }
  std::optional<Walls> walls;
  if (scene.walls.enabled) {
    const std::array<double, 4> at = scene.walls.position ? *scene.walls.position : enclosing_walls(specs);
    // Wall mass: mass_factor × mean particle mass × particles along a side (√N).
    const double per_side = std::sqrt(static_cast<double>(particles.size()));
    walls.emplace(at, scene.walls.mass_factor * particles.mean_mass() * std::max(1.0, per_side), scene.walls.gamma_b);
  }
  const double dt = resolve_time_step(scene, particles);
  // The scheme is chosen here, once ([integrator] scheme; integrators/integrator.hpp).
  std::optional<Integrator> integrator;
  try {
    integrator.emplace(Integrator::from_scheme(scene.integrator.scheme, dt, scene.integrator.rtol, scene.integrator.atol));
  } catch (const std::invalid_argument& e) {
    throw SceneError(scene.source + ": integrator.scheme: " + e.what());
  }
  World world(std::move(particles), walls, scene.contact, scene.walls.mu, std::move(*integrator));
  if (scene.gravity.enabled) world.set_gravity(scene.gravity.g);
  // Stored springs (prepared samples). A spring whose pair is not a candidate
  // any more belongs to a contact that no longer exists: it is dropped.
  auto restore = [](ContactState& state, const ContactSpec& c) {
    if (state.springs == ContactState::kMaxSprings) return;
    Spring& s = state.spring[state.springs++];
    s.feature = static_cast<std::uint32_t>(c.feature);
    s.xi = c.xi;
    s.anchor_i = c.anchor_i;
    s.anchor_j = c.anchor_j;
  };
  const std::size_t n = world.particles().size();
  auto pairs = world.contacts_.pairs();
  for (const ContactSpec& c : scene.contacts) {
    if (c.i < 0 || static_cast<std::size_t>(c.i) >= n) continue;
    if (c.j < 0) {
      if (world.has_walls() && -1 - c.j < kWallCount) restore(world.contacts_.wall(static_cast<std::size_t>(c.i), -1 - c.j), c);
      continue;
    }
    const PairContact key{static_cast<std::uint32_t>(c.i), static_cast<std::uint32_t>(c.j), {}};
    auto it = std::lower_bound(pairs.begin(), pairs.end(), key,
                               [](const PairContact& a, const PairContact& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
    if (it != pairs.end() && it->i == key.i && it->j == key.j) restore(it->state, c);
  }
  if (scene.integrator.event_restart) {
    try {
      world.enable_event_restart();
    } catch (const std::invalid_argument& e) {
      throw SceneError(scene.source + ":" + std::to_string(scene.integrator.event_restart_line) +
                       ": integrator.event_restart: " + e.what());
    }
  }
  world.initialise();
  return world;
}

void World::initialise() {
  particles_.update_world_vertices();
  update_neighbours();
  compute_forces(0.0);
  integrator_.start(Block::translation, translation_acceleration_);
  integrator_.start(Block::rotation, rotation_acceleration_);
  if (walls_) integrator_.start(Block::walls, walls_->accelerations());
  adaptive_.valid = false;
  initialised_ = true;
  // Event restarts start the history from sampled derivatives instead (exact
  // to high order even where the initial jerk is not zero).
  if (events_.enabled) events_.bridging = !restart_history();
}

namespace {
// Threads from this many candidate pairs on (see pair_forces).
constexpr std::ptrdiff_t kParallelPairs = 512;
// Particles per block: the threads share out blocks of particles, with the
// pairs whose first particle is in the block (the table holds them in one
// run) and their walls. A block's energy flows and forces on the walls are
// summed by the thread that computed them, the blocks' sums in block order
// afterwards: the bits depend neither on the thread count nor on the
// candidates that do not touch (the skin), and no thread reads the other's
// fresh results. (A sum over every pair's slot on the main thread took the
// worker's cache lines each step: the worker's pairs then cost 2.4 times the
// main thread's, and two threads gained nothing for law B.)
constexpr std::size_t kBlock = 16;
std::size_t blocks_of(std::size_t count) { return (count + kBlock - 1) / kBlock; }
// Particles [first, end) of block b of n.
std::pair<std::size_t, std::size_t> block_range(std::ptrdiff_t b, std::size_t n) {
  const std::size_t first = static_cast<std::size_t>(b) * kBlock;
  return {first, std::min(n, first + kBlock)};
}
// The blocks of n particles this thread takes in every loop over particles
// or pairs: its run of the pair loop's split (BlockBalance), so that each
// particle's state is written and read on one core from phase to phase (a
// static schedule for the particle loops differed from the balanced runs of
// the pairs; measured: one Table-1 cycle ≈ 4 % faster with one split); all
// of them outside a threaded region.
std::pair<std::ptrdiff_t, std::ptrdiff_t> own_blocks(const BlockBalance& balance, bool threaded, std::size_t n) {
  if (threaded && omp_in_parallel()) return balance.range(omp_get_thread_num(), omp_get_num_threads(), blocks_of(n));
  return {0, static_cast<std::ptrdiff_t>(blocks_of(n))};
}
// Calls f(b) for every block of n particles, on the threads (own_blocks)
// when `threaded`, and returns whether any call returned true. Not threaded,
// no parallel region is opened: even a region of one thread costs libgomp
// system calls (8 per step with four regions, ≈ 10 % of a 400-grain law-B
// step).
template <class F>
bool any_block(const BlockBalance& balance, bool threaded, std::size_t n, F&& f) {
  bool any = false;
  if (!threaded) {
    const auto blocks = static_cast<std::ptrdiff_t>(blocks_of(n));
    for (std::ptrdiff_t b = 0; b < blocks; ++b) any = f(b) || any;
    return any;
  }
#pragma omp parallel reduction(|| : any)
  {
    const auto [first, end] = own_blocks(balance, threaded, n);
    for (std::ptrdiff_t b = first; b < end; ++b) any = f(b) || any;
  }
  return any;
}
void add_flows(EnergyFlows& to, const EnergyFlows& from) {
  to.normal_work += from.normal_work;
  to.damping += from.damping;
  to.sliding += from.sliding;
  to.normal_energy += from.normal_energy;
  to.tangential_energy += from.tangential_energy;
}
constexpr auto kWallSlots = static_cast<std::size_t>(kWallCount);  // per particle
}  // namespace

void World::step() { advance(1); }

void World::advance(std::uint64_t steps, const WallLoading& loading) {
  if (!initialised_) initialise();
  for (std::uint64_t k = 0; k < steps;) {
    if (!integrator_.adaptive() && !events_.enabled) {
      k += fixed_steps(std::min(kChunk, steps - k), loading, k);
      judge_stability();  // a chunk ends after its last step, or after the step found unstable
      continue;
    }
    if (loading) loading(k);
    if (CvodeIntegrator* solver = integrator_.adaptive())
      advance_adaptive(*solver);
    else
      step_with_events();  // world/event_restart.cpp
    count_step();
    find_worst();
    judge_stability();
    ++k;
  }
}

void World::count_step() {
  ++steps_;
  time_ = static_cast<double>(steps_) * integrator_.dt();  // no drift from summing Δt
}

// Whether the next step must look at the neighbour list and the table
// before its forces (besides a particle that moved too far): a list built
// for other particles, walls advanced past half the skin, force arrays not
// sized for the table (rebuilt between steps, e.g. by new neighbour
// settings).
bool World::table_stale() const {
  return !verlet_.built_for(particles_) || walls_advanced() || pair_result_.size() != contacts_.pairs().size();
}

// Up to `most` steps of a fixed-step scheme (on_threads says how many), each
// in phases: predict (the walls, then each thread its particles, their
// world-frame vertices and bodies) → neighbours (a rebuild when some particle
// moved past half the skin; one thread) → forces (pairs and walls, then the
// sums) → correct and the stability scan.
//
// Threaded, all `count` steps are one parallel region: opening and closing
// one per step cost ≈ 10 µs of a 90 µs law-A step on two threads (libgomp
// wakes the worker late and joins with a futex call; measured by timing
// each thread's phases, 400 grains). Each thread keeps its run of blocks
// (own_blocks, fixed for the region) through every phase, so two barriers a
// step remain: after predict (the pairs read every thread's predicted
// particles; the neighbour decision reads every moved flag) and after the
// pair and wall loops (the sums read the other threads' pairs; the walls'
// motion needs every block's force on them). Between the second barrier and
// the next step's first, the main thread advances the walls — their forces
// and ledger (finish_forces), correct, the next step's loading and predict —
// while the others sum and correct their particles: nothing in those phases
// reads the walls, and the main thread then does the same for its own.
// Flags written in that interval (the next step's staleness, the moved flags
// by step parity, the stability verdict) are read after the next barrier by
// every thread alike, so all take the same branches. A step whose particles
// or walls fail the stability scan ends the chunk at the next barrier, after
// the next predict: the world's state after an InstabilityError is not a
// step's end (judge_stability reports the failed step from `worst_`).
std::uint64_t World::fixed_steps(std::uint64_t most, const WallLoading& loading, std::uint64_t first_step) {
  const double dt = integrator_.dt();
  const std::size_t n = particles_.size();
  {
    PhaseTimer timer(times_.predict);
    if (loading) loading(first_step);
    predict_walls();
  }
  bodies_.resize(n);
  worst_.resize(blocks_of(n));
  bool stale = table_stale();  // for the coming step (see above)
  std::array<std::atomic<bool>, 2> moved{};  // by step parity: set before the first barrier, cleared after the second
  std::atomic<bool> unstable{false};
  bool features_due = false;  // written in a `single`, read after its barrier
  const auto steps = [&](std::uint64_t count) {
    const bool main = omp_get_thread_num() == 0;  // times the phases, advances the walls
    const auto [first_block, end_block] = own_blocks(pair_balance_, threaded_, n);
    for (std::uint64_t s = 0; s < count; ++s) {
      std::atomic<bool>& moved_now = moved[s & 1];
      {
        PhaseTimer timer(times_.predict, main);
        bool mine = false;
        for (std::ptrdiff_t b = first_block; b < end_block; ++b) {
          mine = predict_block(b) || mine;
          // Whole bodies at a call's first step, then only what moves (a
          // body is 192 B, its motion 56 B: the predict phase 1.5 ns a
          // particle-step faster, session 29).
          if (s == 0)
            gather_block(b);
          else
            gather_motion(b);
        }
        if (mine) moved_now.store(true, std::memory_order_relaxed);
      }
      {
        PhaseTimer timer(times_.neighbours, main);
        sync_threads();
        if (unstable.load(std::memory_order_relaxed)) break;  // the last step's verdict
        // Mostly nothing to rebuild: then no thread waits at a `single`'s
        // closing barrier (one Table-1 cycle on two threads 5–8 % faster
        // without it).
        const bool was_moved = moved_now.load(std::memory_order_relaxed);
        if (stale || was_moved) {
#pragma omp single
          {
            features_due = refresh_table(was_moved) && feature_lists_;  // timed with the barrier, above
            size_force_arrays();
            if (features_due) features_.begin(contacts_.pairs().size(), omp_get_num_threads());
          }
          // Law B's feature lists: each thread those of its own pairs (most
          // of a rebuild; measured: the other thread's longest wait).
          if (features_due) {
            const std::size_t first = std::min(n, static_cast<std::size_t>(first_block) * kBlock);
            const std::size_t end = std::min(n, static_cast<std::size_t>(end_block) * kBlock);
            build_features(omp_get_thread_num(), contacts_.first_as_i(first), contacts_.first_as_i(end));
            sync_threads();
#pragma omp single
            features_.join();
          }
        } else {
#pragma omp single nowait
          verlet_.count_check();  // all that refresh_neighbours(false) would do
        }
      }
      {
        PhaseTimer timer(times_.forces, main);
        contact_loops(dt);
        sync_threads();
      }
      if (main) {
        {
          PhaseTimer timer(times_.forces);
          finish_forces(dt);
        }
        PhaseTimer timer(times_.correct);
        correct_walls();
        count_step();
        if (!walls_finite()) unstable.store(true, std::memory_order_relaxed);
        if (s + 1 < count) {
          if (loading) loading(first_step + s + 1);
          predict_walls();
          stale = table_stale();
          moved[s & 1].store(false, std::memory_order_relaxed);
        }
      }
      {
        PhaseTimer timer(times_.forces, main);
        sum_forces();
      }
      PhaseTimer timer(times_.correct, main);
      bool failed = false;
      for (std::ptrdiff_t b = first_block; b < end_block; ++b) {
        correct_block(b);
        find_worst_in(b);
        failed = failed || worst_[static_cast<std::size_t>(b)].particle != n;
      }
      if (failed) unstable.store(true, std::memory_order_relaxed);
    }
  };
  return on_threads(steps, most);
}

// An unstable step blows up geometrically: long before anything is NaN, some
// particle moves a sizeable part of itself in one step, which no stable DEM
// run does (contact forces act over overlaps ≪ the size, resolved by tens of
// steps). So: every coordinate finite, and |v| Δt < 0.1 of the bounding
// radius for every particle. O(N), no allocation.
void World::find_worst_in(std::ptrdiff_t b) {
  const Particles& P = particles_;
  const std::size_t n = P.size();
  const double dt = integrator_.dt(), dt2 = dt * dt;
  const auto [first, end] = block_range(b, n);
  Worst w{n, 0.01, true};  // ratio2: (|v| Δt / R)², no root or division in the loop
  for (std::size_t i = first; i < end; ++i) {
    const double r = P.bounding_radius(i);
    const double moved2 = P.velocity[i].squaredNorm() * dt2;
    const bool ok = std::isfinite(P.position[i].x()) && std::isfinite(P.position[i].y()) &&
                    std::isfinite(P.angle[i]) && std::isfinite(P.angular_velocity[i]) && std::isfinite(moved2);
    if (!ok) {
      w = {i, 0, false};
      break;
    }
    if (moved2 > w.ratio2 * r * r) w = {i, moved2 / (r * r), true, P.velocity[i].norm()};
  }
  worst_[static_cast<std::size_t>(b)] = w;
}

void World::find_worst() {
  worst_.resize(blocks_of(particles_.size()));
  any_block(pair_balance_, threaded_, particles_.size(), [&](std::ptrdiff_t b) {
    find_worst_in(b);
    return false;
  });
}

bool World::walls_finite() const {
  if (!walls_) return true;
  for (int w = 0; w < kWallCount; ++w)
    if (!std::isfinite(walls_->position[w]) || !std::isfinite(walls_->velocity[w])) return false;
  return true;
}

void World::judge_stability() const {
  const Particles& P = particles_;
  const std::size_t n = P.size();
  const double dt = integrator_.dt();
  // The blocks in order: the first non-finite particle, else the first of
  // the fastest (as one loop over the particles finds).
  std::size_t worst = n;
  double worst_ratio2 = 0.01, worst_speed = 0;
  bool finite = true;
  for (std::size_t b = 0; b < worst_.size() && finite; ++b) {
    const Worst& w = worst_[b];
    if (w.particle == n) continue;
    if (!w.finite) {
      worst = w.particle, finite = false;
    } else if (w.ratio2 > worst_ratio2) {
      worst = w.particle, worst_ratio2 = w.ratio2, worst_speed = w.speed;
    }
  }
  const double worst_ratio = std::sqrt(worst_ratio2);
  finite = finite && walls_finite();
  if (finite && worst == P.size()) return;
  const double stable = 0.1 * std::sqrt(P.min_mass() / k_n_);
  const std::string what =
      worst == P.size() ? std::string("a wall's position or velocity is not finite")
      : !finite         ? fmt::format("particle {}'s state is not finite", worst)
                        : fmt::format("particle {} moved {:.3g} of its bounding radius in one step (|v| = {:.3g} m/s)",
                                      worst, worst_ratio, worst_speed);
  throw InstabilityError(fmt::format(
      "numerically unstable at step {} (t = {:.6g} s): {}. The time step {:.3g} s is too large for k_n = {:.3g} N/m "
      "and these masses; estimated stable time step 0.1·√(m_min/k_n) = {:.3g} s (`sprat bench stability` measures "
      "each scheme's limit)",
      steps_, time_, what, dt, k_n_, stable));
}

// The particles' part of predict and correct runs on the threads when the
// force loops do, in the same blocks (own_blocks): each thread advances the
// particles whose forces it computes, so their state stays in its core's
// cache from phase to phase.
void World::predict_walls() {
  if (!walls_) return;
  held_wall_position_ = walls_->position;
  integrator_.predict(Block::walls, walls_->positions(), walls_->velocities());
}

bool World::predict_block(std::ptrdiff_t b) {
  const auto [first, end] = block_range(b, particles_.size());
  integrator_.predict(Block::translation, particles_.translation(), particles_.translation_velocity(),
                      {2 * first, 2 * end});
  integrator_.predict(Block::rotation, particles_.rotation(), particles_.rotation_velocity(), {first, end});
  particles_.update_world_vertices(first, end);
  return verlet_.moved_too_far(particles_, first, end);
}

bool World::predict() {
  PhaseTimer timer(times_.predict);
  predict_walls();
  return any_block(pair_balance_, threaded_, particles_.size(), [&](std::ptrdiff_t b) { return predict_block(b); });
}

void World::update_neighbours(bool moved) {
  PhaseTimer timer(times_.neighbours);
  refresh_neighbours(moved);
}

void World::refresh_neighbours(bool moved) {
  if (refresh_table(moved)) build_all_features();
}

bool World::refresh_table(bool moved) {
  if (!verlet_.needs_rebuild(particles_, moved) && !walls_advanced()) return false;
  rebuild_table();
  return true;
}

void World::rebuild_neighbours() {
  rebuild_table();
  build_all_features();
}

void World::rebuild_table() {
  verlet_.build(particles_, candidates_);
  contacts_.rebuild(candidates_, particles_.size());
  find_near_walls();
}

void World::build_all_features() {
  if (!feature_lists_) return;
  // build_features reads the gathered bodies (the step's own rebuild finds
  // them gathered after its predict).
  const std::size_t n = particles_.size();
  bodies_.resize(n);
  for (std::ptrdiff_t b = 0; b < static_cast<std::ptrdiff_t>(blocks_of(n)); ++b) gather_block(b);
  features_.begin(contacts_.pairs().size(), 1);
  build_features(0, 0, contacts_.pairs().size());
  features_.join();
}

void World::build_features(int part, std::size_t first, std::size_t end) {
  std::visit(
      [&](const auto& law) {
        if constexpr (std::decay_t<decltype(law)>::kFeatureLists)
          features_.build_part(part, law.normal(), std::span<const PairContact>(contacts_.pairs()), first, end,
                               [&](std::uint32_t i) -> const Body& { return bodies_[i]; }, verlet_.skin());
      },
      law_);
}

// Until the next rebuild no particle moves more than half the skin from
// where it is now, and no wall advances more than half the skin from where it
// is now (walls_advanced forces a rebuild first). So a particle whose
// inward·x − R exceeds a wall's offset by more than a skin (with a margin far
// above rounding) cannot reach that wall before then: its bit stays clear,
// and its state there, out of reach now, is released as wall_forces would.
void World::find_near_walls() {
  near_walls_.clear();
  if (!walls_) return;
  const Particles& P = particles_;
  const std::size_t n = P.size();
  const double skin = verlet_.skin();
  near_walls_.assign(n, 0);
  // New slots start flagged (their states unknown, see wall_active_), so
  // those left out are released and cleared below: sum_forces reads every
  // flagged slot, and a slot left out is not visited before the next rebuild.
  wall_active_.resize(n * kWallSlots, 1);
  for (int w = 0; w < kWallCount; ++w) {
    const Vec2 inward = Walls::inward_normal(w);
    const double offset = walls_->offset(w);
    near_walls_offset_[static_cast<std::size_t>(w)] = offset;
    for (std::size_t k = 0; k < n; ++k) {
      const double clearance = inward.dot(P.position[k]) - P.bounding_radius(k) - offset;
      if (!(clearance > skin * (1 + 1e-9) + 1e-12 * std::abs(offset))) {
        near_walls_[k] |= static_cast<std::uint8_t>(1u << w);
        continue;
      }
      release_wall(k, w);
    }
  }
}

void World::release_wall(std::size_t k, int w) {
  std::uint8_t& active = wall_active_[k * kWallSlots + static_cast<std::size_t>(w)];
  if (!active) return;
  ContactState& s = contacts_.wall(k, w);
  if (s.touching || s.springs) s.release();
  active = 0;
}

bool World::walls_advanced() const {
  if (!walls_ || near_walls_.empty()) return false;
  const double half_skin = 0.5 * verlet_.skin();
  for (int w = 0; w < kWallCount; ++w)
    if (walls_->offset(w) - near_walls_offset_[static_cast<std::size_t>(w)] > half_skin) return true;
  return false;
}

Body World::body(std::size_t i) const {
  return {particles_.world_vertices(i), particles_.position[i], particles_.orientation(i), particles_.velocity[i],
          particles_.angular_velocity[i], particles_.mass(i), particles_.equal_area_radius(i),
          particles_.sweep_radius(i), particles_.world_edges(i), particles_.core_reach(i),
          particles_.world_lanes(i), particles_.bounding_radius(i)};
}

void World::gather_motion(std::ptrdiff_t b) {
  const auto [first, end] = block_range(b, particles_.size());
  const Particles& P = particles_;
  for (std::size_t i = first; i < end; ++i) {
    Body& body = bodies_[i];
    body.position = P.position[i];
    body.orientation = P.orientation(i);
    body.velocity = P.velocity[i];
    body.angular_velocity = P.angular_velocity[i];
    if (body.lanes.x) body.lanes = P.world_lanes(i);
  }
}

void World::gather_block(std::ptrdiff_t b) {
  const auto [first, end] = block_range(b, particles_.size());
  for (std::size_t i = first; i < end; ++i) bodies_[i] = body(i);
}

WallBody World::wall_body(int w) const {
  const Walls& W = *walls_;
  const Vec2 axis = (w == kLeft || w == kRight) ? Vec2(1, 0) : Vec2(0, 1);
  const double m = W.fixed[w] ? std::numeric_limits<double>::infinity() : W.mass();
  return {Walls::inward_normal(w), W.offset(w), W.velocity[w] * axis, W.displacement(w) * axis, m};
}

// Pairs are independent: each is evaluated into its own slot of
// `pair_result_` (the blocks shared out among the threads of compute_forces'
// parallel region in runs of equal measured cost, see BlockBalance, with a
// barrier at the end as an `omp for` has); sum_forces then
// adds the slots to the particles, and each block's energy flows go to its
// slot of `pair_flows_` (see kBlock). The order of every sum is fixed by the
// table, so the bits do not depend on the thread count. Threads only pay on tables of
// some size: a parallel region per step costs more than a few hundred pairs
// of narrow phase (measured at 100 grains, ~300 pairs: 13,300 steps/s on one
// thread, 1,600 on two with the cores shared), and on a loaded machine not at
// all (400 grains, load 9 on 2 cores: 8e4–1.3e5 particle-steps/s on two
// threads, 7.8e5–9.6e5 on one), hence the measured choice in compute_forces.
// Consecutive runs that move little: each thread keeps its pairs' contact
// states, results and feature lists in its own cache from step to step (with
// blocks handed out dynamically they moved between the cores).
//
// On one thread the slots are skipped: each pair adds its result to its two
// particles' force and torque as it is found (direct_sums), in table order —
// the order sum_forces adds the slots in, so the same bits (see there).
template <class Law>
void World::pair_forces(const Law& law, double dt) {
  const Particles& P = particles_;
  const auto pairs = contacts_.pairs();
  const std::size_t n = P.size();
  const auto [first_block, end_block] = own_blocks(pair_balance_, threaded_, n);
  const bool direct = direct_sums();
  if (direct) start_sums();
  Vec2* force = particles_.force.data();
  double* torque = particles_.torque.data();
  PairResult local;
  const bool timing = threaded_ && omp_in_parallel() && pair_balance_.timing();
  [[maybe_unused]] const bool certified = separations_;
  [[maybe_unused]] const std::span<const double> travel = P.travel();
  [[maybe_unused]] const std::span<double> clearance = contacts_.clearance();
  for (std::ptrdiff_t b = first_block; b < end_block; ++b) {
    const auto block_start = timing ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
    EnergyFlows block_flows;
    const auto [first, end] = block_range(b, n);
    for (std::size_t p = contacts_.first_as_i(first); p < contacts_.first_as_i(end); ++p) {
      PairContact& c = pairs[p];
      PairResult& r = direct ? local : pair_result_[p];
      // The pair's result to its particles, as sum_forces would add it.
      const auto add_to_particles = [&] {
        if (!direct) return;
        force[c.j] += r.force_j, torque[c.j] += r.torque_j;
        force[c.i] -= r.force_j, torque[c.i] += r.torque_i;
      };
      // Bounding circles apart: no narrow phase needed. (circles_apart's test,
      // written out on the gathered bodies: through the member, GCC compiled
      // the full scan's anchored law-B loop to other bits — test_feature_lists.)
      const Body& body_i = bodies_[c.i];
      const Body& body_j = bodies_[c.j];
      const double reach = body_i.bounding_radius + body_j.bounding_radius;
      r = PairResult{};
      if ((body_j.position - body_i.position).squaredNorm() >= reach * reach) {
        if (c.state.touching || c.state.springs) c.state.release();
        add_to_particles();
        continue;
      }
      // Certified apart (a separation found earlier that the two have not
      // travelled since): the narrow phase would find nothing, and the
      // released state it would leave is the one it has.
      if constexpr (Law::kSeparations)
        if (certified && certified_apart(c.state, travel[c.i] + travel[c.j], clearance[p])) {
          add_to_particles();
          continue;
        }
      EnergyFlows flows;
      const Vec2 xi = body_i.position, xj = body_j.position;
      auto apply = [&](const Vec2& point, const Vec2& f) {
        r.force_j += f;
        r.torque_j += cross(Vec2(point - xj), f);
        r.torque_i -= cross(Vec2(point - xi), f);
      };
      auto evaluate = [&](auto... near) {
        return law.interact(bodies_[c.i], bodies_[c.j], c.state, dt, flows, apply, near...);
      };
      bool active = false;
      if constexpr (Law::kFeatureLists)
        active = feature_lists_ ? evaluate(features_.of(p)) : evaluate();
      else
        active = evaluate();
      if (active) add_flows(block_flows, flows);
      if constexpr (Law::kSeparations)
        if (certified && !active) clearance[p] = certify(law.normal(), bodies_[c.i], bodies_[c.j], c.i, c.j);
      add_to_particles();
    }
    pair_flows_[static_cast<std::size_t>(b)] = block_flows;
    if (timing)
      pair_balance_.record(b, std::chrono::duration<double>(std::chrono::steady_clock::now() - block_start).count());
  }
}

std::size_t World::narrow_phase_only() const {
  return std::visit([&](const auto& law) { return narrow_phase_points(law); }, law_);
}

// pair_forces' and wall_forces' loops with the law's normal part alone.
template <class Law>
std::size_t World::narrow_phase_points(const Law& law) const {
  const Particles& P = particles_;
  const auto pairs = contacts_.pairs();
  [[maybe_unused]] const std::span<const double> travel = P.travel();
  [[maybe_unused]] const std::span<const double> clearance = contacts_.clearance();
  std::size_t points = 0;
  auto count = [&](const ContactPoint&) { ++points; };
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const PairContact& c = pairs[p];
    if (circles_apart(c)) continue;
    if constexpr (Law::kSeparations)
      if (separations_ && certified_apart(c.state, travel[c.i] + travel[c.j], clearance[p])) continue;
    if constexpr (Law::kFeatureLists)
      if (feature_lists_) {
        law.normal().points(bodies_[c.i], bodies_[c.j], features_.of(p), count);
        continue;
      }
    law.normal().points(bodies_[c.i], bodies_[c.j], count);
  }
  const bool masked = near_walls_.size() == P.size();
  for (int w = 0; w < (walls_ ? kWallCount : 0); ++w) {
    const WallBody wall = wall_body(w);
    for (std::size_t k = 0; k < P.size(); ++k)
      if ((!masked || (near_walls_[k] >> w & 1u)) && !beyond_wall(k, wall)) law.normal().points(bodies_[k], wall, count);
  }
  return points;
}

// Particle i against the walls, one slot per (i, w) as for pairs: the wall
// is "j" (force_j: on the wall; torque_i: on the particle). The flags are a
// separate array: most particles touch no wall, and neither their slots nor
// their contact states (448 B each, 4 per particle: at 25,600 grains, reading
// them all was 8 % of a step) are read. A flag also says whether the state may
// hold anything: 0 only after the state was released or found no point.
// Unknown states (a new table, a restored checkpoint) start at 1. Each block
// of particles sums its forces on the walls and its energy flows into its
// slot of `wall_block_`.
template <class Law>
void World::wall_forces(const Law& law, double dt) {
  const Particles& P = particles_;
  const std::array<WallBody, 4> wall = {wall_body(0), wall_body(1), wall_body(2), wall_body(3)};
  const std::size_t n = P.size();
  // Each thread its own particles' walls: sum_forces, next, reads only the
  // wall slots of the same particles, so no barrier between the two.
  const auto [first_block, end_block] = own_blocks(pair_balance_, threaded_, n);
  const bool direct = direct_sums();
  for (std::ptrdiff_t b = first_block; b < end_block; ++b) {
    WallBlock sums;
    const auto [first, end] = block_range(b, n);
    const bool masked = near_walls_.size() == n;
    for (std::size_t k = first; k < end; ++k)
      // The walls that may be in reach (see find_near_walls), in wall order.
      for (unsigned near = masked ? near_walls_[k] : (1u << kWallCount) - 1; near != 0; near &= near - 1) {
        const int w = std::countr_zero(near);
        const std::size_t slot = k * kWallSlots + static_cast<std::size_t>(w);
        if (beyond_wall(k, wall[w])) {
          release_wall(k, w);
          continue;
        }
        ContactState& s = contacts_.wall(k, w);
        PairResult& r = wall_result_[slot];  // summed by sum_forces on threads; on one thread added below
        r = PairResult{};
        EnergyFlows flows;
        const Vec2 xi = P.position[k];
        const bool active = law.interact(bodies_[k], wall[w], s, dt, flows, [&](const Vec2& point, const Vec2& f) {
          r.force_j += f;
          r.torque_i -= cross(Vec2(point - xi), f);
        });
        wall_active_[slot] = active ? 1 : 0;
        if (!active) continue;
        if (direct) particles_.force[k] -= r.force_j, particles_.torque[k] += r.torque_i;
        sums.force[w] += Walls::along_axis(w, r.force_j);
        add_flows(sums.flows, flows);
      }
    wall_block_[static_cast<std::size_t>(b)] = sums;
  }
}

bool World::direct_sums() const { return !(threaded_ && omp_in_parallel()); }

// Before pair_forces adds its slots directly (direct_sums): gravity, no
// torque, as sum_forces starts each particle.
void World::start_sums() {
  Particles& P = particles_;
  for (std::size_t k = 0; k < P.size(); ++k) {
    P.force[k] = P.mass(k) * gravity_;
    P.torque[k] = 0;
  }
}

// The slots into forces, torques and accelerations, one particle at a time
// (on threads): gravity, then x's pairs in table order (ContactTable's
// per-particle index: the order one loop over the table would add them in),
// then its walls in wall order.
void World::sum_forces() {
  Particles& P = particles_;
  const std::size_t n = P.size();
  const auto inv_m = P.inverse_mass();
  const auto inv_i = P.inverse_inertia();
  const bool walls = walls_.has_value();
  const auto [first_block, end_block] = own_blocks(pair_balance_, threaded_, n);
  const bool direct = direct_sums();  // then the loops added the slots already (pair_forces)
  for (std::ptrdiff_t b = first_block; b < end_block; ++b) {
    const auto [first, end] = block_range(b, n);
    for (std::size_t k = first; k < end; ++k) {
      if (!direct) {
        Vec2 f = P.mass(k) * gravity_;
        double t = 0;
        // Every slot, touching or not: a pair that does not touch adds +0,
        // which changes no sum but the sign of an exact zero, and a test per
        // slot is a branch the predictor cannot learn in a large packing (law
        // B, 25,600 grains: the sums took 21 ns a particle-step with it,
        // against 7.6 at 1,600, whose pattern fits the predictor).
        for (const std::uint32_t q : contacts_.entries_as_j(k)) {
          f += pair_result_[q].force_j;
          t += pair_result_[q].torque_j;
        }
        for (std::uint32_t q = contacts_.first_as_i(k); q < contacts_.end_as_i(k); ++q) {
          f -= pair_result_[q].force_j;
          t += pair_result_[q].torque_i;
        }
        if (walls)
          for (std::size_t w = 0; w < kWallSlots; ++w) {
            if (!wall_active_[k * kWallSlots + w]) continue;
            const PairResult& r = wall_result_[k * kWallSlots + w];
            f -= r.force_j;
            t += r.torque_i;
          }
        P.force[k] = f;
        P.torque[k] = t;
      }
      translation_acceleration_[2 * k] = P.force[k].x() * inv_m[k];
      translation_acceleration_[2 * k + 1] = P.force[k].y() * inv_m[k];
      rotation_acceleration_[k] = P.torque[k] * inv_i[k];
    }
  }
}

// dt: the time step the springs and the energy accumulators advance by (0 for
// the initial evaluation). Pairs, walls and the per-particle sums run on
// threads when two measure faster than one (ThreadChoice); the blocks' energy
// flows and wall forces are summed afterwards on one thread, in block order.
// (Fixed steps do the same inside their one region: fixed_steps.)
void World::compute_forces(double dt) {
  PhaseTimer timer(times_.forces);
  const std::size_t n = particles_.size();
  size_force_arrays();
  bodies_.resize(n);
  // One parallel region: the loops share out their blocks inside it, with a
  // barrier wherever a thread reads another's results.
  on_threads(
      [&](std::uint64_t) {
        const auto [first_block, end_block] = own_blocks(pair_balance_, threaded_, n);
        for (std::ptrdiff_t b = first_block; b < end_block; ++b) gather_block(b);
        sync_threads();
        contact_loops(dt);
        sync_threads();
        sum_forces();
      },
      1);
  finish_forces(dt);
}

// Runs loops(count), count ≤ `most` steps, on the threads of one parallel
// region when this call is threaded (ThreadChoice, from kParallelPairs
// candidate pairs on), else on this thread with no region at all (see
// any_block), and returns count: all `most` unless the choice is still
// measuring (ThreadChoice::steps_for). Times the call for the choice while
// both modes are possible (no clock read otherwise). The blocks' split among
// the threads is fixed for the call.
template <class Loops>
std::uint64_t World::on_threads(const Loops& loops, std::uint64_t most) {
  const bool may_thread =
      static_cast<std::ptrdiff_t>(contacts_.pairs().size()) >= kParallelPairs && omp_get_max_threads() > 1;
  threaded_ = may_thread && thread_choice_.pick();
  const std::uint64_t count = may_thread ? thread_choice_.steps_for(most) : most;
  if (threaded_) pair_balance_.split(blocks_of(particles_.size()), omp_get_max_threads());
  const auto start = may_thread ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
  if (threaded_) {
#pragma omp parallel
    loops(count);
  } else {
    loops(count);
  }
  if (may_thread)
    thread_choice_.record(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), count);
  return count;
}

void World::sync_threads() {
  if (threaded_ && omp_in_parallel()) barrier_.wait(omp_get_num_threads());
}

// The per-slot and per-block arrays of the force loops, sized for this table.
void World::size_force_arrays() {
  const std::size_t n = particles_.size();
  pair_result_.resize(contacts_.pairs().size());
  pair_flows_.resize(blocks_of(n));
  if (walls_) {
    wall_result_.resize(n * kWallSlots);
    wall_active_.resize(n * kWallSlots, 1);
    wall_block_.resize(blocks_of(n));
  }
}

// Every thread of a region (or the one thread): its pairs, then its
// particles' walls; the sums (sum_forces) follow after a barrier.
void World::contact_loops(double dt) {
  std::visit([&](const auto& law) { pair_forces(law, dt); }, law_);
  if (walls_) std::visit([&](const auto& law) { wall_forces(law, dt); }, wall_law_);
}

// On one thread after the loops: the blocks' flows and wall forces in block
// order, the walls' applied loads, the ledger.
void World::finish_forces(double dt) {
  EnergyFlows flows;
  for (const EnergyFlows& f : pair_flows_) add_flows(flows, f);
  if (walls_) {
    walls_->force.fill(0.0);
    for (const WallBlock& b : wall_block_) {
      for (int w = 0; w < kWallCount; ++w) walls_->force[w] += b.force[w];
      add_flows(flows, b.flows);
    }
    walls_->finish_forces();
    for (int w = 0; w < kWallCount; ++w) {
      if (walls_->fixed[w]) continue;
      const double v = walls_->velocity[w];
      ledger_.wall_work += walls_->applied_force(w) * v * dt;
      ledger_.wall_damping += walls_->mass() * walls_->gamma_b() * v * v * dt;
    }
  }
  ledger_.normal_work += flows.normal_work;
  ledger_.damping += flows.damping;
  ledger_.sliding += flows.sliding;
  ledger_.last = flows;
}

void World::correct_block(std::ptrdiff_t b) {
  const auto [first, end] = block_range(b, particles_.size());
  integrator_.correct(Block::translation, particles_.translation(), particles_.translation_velocity(),
                      translation_acceleration_, {2 * first, 2 * end});
  integrator_.correct(Block::rotation, particles_.rotation(), particles_.rotation_velocity(), rotation_acceleration_,
                      {first, end});
}

void World::correct_walls() {
  if (!walls_) return;
  integrator_.correct(Block::walls, walls_->positions(), walls_->velocities(), walls_->accelerations());
  // Fixed walls stay where they were, with no motion left in their history.
  for (int w = 0; w < kWallCount; ++w) {
    if (!walls_->fixed[w]) continue;
    walls_->position[w] = held_wall_position_[w];
    walls_->velocity[w] = 0;
    integrator_.clear(Block::walls, static_cast<std::size_t>(w));
  }
}

void World::correct() {
  PhaseTimer timer(times_.correct);
  any_block(pair_balance_, threaded_, particles_.size(), [&](std::ptrdiff_t b) {
    correct_block(b);
    return false;
  });
  correct_walls();
}

}  // namespace sprat
