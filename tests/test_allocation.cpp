// No heap allocation inside the step loop once the contact table is warm
// (issue 7): every global operator new of this executable is counted while a
// flag is set, and World::step() must leave the count at zero — for law A and
// law B, with gear5 and velocity Verlet, through neighbour-list rebuilds.
//
// The scene: a dense Voronoi sample in its walls, stirred (so particles
// move, contacts start and end and the neighbour list is rebuilt), with
// Table 1's friction, damping and gravity (springs are started, continued
// and dropped). The run is deterministic, so a count of zero is not luck of the
// moment: the same steps allocate nothing every time.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cmath>
#include <new>
#include <numbers>
#include <ostream>
#include <random>
#include <string>

#include "neighbours/verlet_list.hpp"
#include "world/world.hpp"

namespace {

std::atomic<bool> counting{false};
std::atomic<long> allocations{0};

void* allocate(std::size_t size, std::size_t align) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  if (size == 0) size = 1;
  void* p = align > alignof(std::max_align_t) ? std::aligned_alloc(align, (size + align - 1) / align * align)
                                               : std::malloc(size);
  if (!p) throw std::bad_alloc();
  return p;
}

}  // namespace

void* operator new(std::size_t size) { return allocate(size, 0); }
void* operator new[](std::size_t size) { return allocate(size, 0); }
void* operator new(std::size_t size, std::align_val_t a) { return allocate(size, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t size, std::align_val_t a) { return allocate(size, static_cast<std::size_t>(a)); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return allocate(size, 0);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return allocate(size, 0);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

using namespace sprat;

namespace {

struct Case {
  std::string law, scheme;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.law << " + " << c.scheme; }

class NoAllocation : public ::testing::TestWithParam<Case> {};

// A 12 × 12 sample packed a little closer than touching (spacing 0.999,
// law B's rounded grains 0.99: contacts from the first step), stirred by random velocities of 0.5 m/s so
// that particles travel beyond half the neighbour skin (rebuilds) and
// contacts start and end; law and scheme as asked; Δt = 0.05 √(m_min/k_n),
// inside every scheme's stability limit.
World stirred_sample(const Case& c) {
  Scene s;
  SampleSettings sample;
  sample.cells_x = sample.cells_y = 12;
  sample.spacing = 0.999;
  if (c.law == "spheropolygon") {  // rounded corners leave room: closer still
    sample.radius = 0.05 * sample.cell_size;
    sample.spacing = 0.99;
  }
  s.sample = sample;
  s.contact.law = c.law;
  s.integrator.scheme = c.scheme;
  s.integrator.dt_factor = 0.05;
  World w = World::from_scene(s);
  w.walls().hold_all(true);  // a box of fixed size (unloaded walls would give way)
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(0.0, 2 * std::numbers::pi);
  for (Vec2& v : w.particles().velocity) {
    const double a = angle(rng);
    v = 0.5 * Vec2(std::cos(a), std::sin(a));
  }
  w.initialise();
  return w;
}

TEST_P(NoAllocation, StepAllocatesNothingOnceWarm) {
  World w = stirred_sample(GetParam());
  // Warm: the contact table, the neighbour list and the per-pair slots
  // reach their size while the sample falls and first touches.
  for (int k = 0; k < 3000; ++k) w.step();
  const std::uint64_t builds = w.neighbour_builds();
  allocations = 0;
  int touching_most = 0;  // the most touching pairs seen in the window
  for (int k = 0; k < 3000; ++k) {
    counting = true;
    w.step();
    counting = false;
    if (k % 100 == 0) {
      int touching = 0;
      for (const PairContact& p : w.contacts().pairs()) touching += p.state.touching;
      touching_most = std::max(touching_most, touching);
    }
  }
  EXPECT_EQ(allocations.load(), 0) << "heap allocations in 3000 warm steps";
  // The window must have exercised what can allocate: rebuilds and contacts.
  EXPECT_GT(w.neighbour_builds(), builds) << "no neighbour rebuild in the counted steps";
  EXPECT_GT(touching_most, 20);
}

INSTANTIATE_TEST_SUITE_P(LawsAndSchemes, NoAllocation,
                         ::testing::Values(Case{"overlap_area", "gear5"}, Case{"overlap_area", "verlet"},
                                           Case{"spheropolygon", "gear5"}, Case{"spheropolygon", "verlet"}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return (i.param.law == "overlap_area" ? std::string("LawA_") : std::string("LawB_")) +
                                  i.param.scheme;
                         });

// The counter itself works (otherwise zero would prove nothing).
TEST(NoAllocation, CounterSeesAllocations) {
  allocations = 0;
  counting = true;
  auto* v = new std::vector<int>(100);
  counting = false;
  EXPECT_GE(allocations.load(), 2);
  delete v;
}

}  // namespace

// The broad phase's other backends once warm: FCL's tree refitted and
// rebalanced as the particles move (its incremental balance reuses its
// nodes), and every pair tested. A mixture of grains a factor 20 apart, as
// the tree is chosen for.
TEST(NoAllocation, TreeAndEveryPairRebuildsAllocateNothingOnceWarm) {
  for (const BroadPhase backend : {BroadPhase::aabb_tree, BroadPhase::all_pairs}) {
    Particles p;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    for (int k = 0; k < 1000; ++k) {
      const double r = k % 100 == 0 ? 0.5 : 0.025, a = 2 * std::numbers::pi * u(rng);
      const Vec2 c(6 * u(rng), 6 * u(rng));
      const std::vector<Vec2> v{c + r * Vec2(std::cos(a), std::sin(a)),
                                c + r * Vec2(std::cos(a + 2.1), std::sin(a + 2.1)),
                                c + r * Vec2(std::cos(a + 4.2), std::sin(a + 4.2))};
      (void)p.add(ConvexPolygon::from_world(v), 1000.0);
    }
    VerletSettings s;
    s.broad_phase = backend;
    VerletList list(s);
    std::vector<ParticlePair> pairs;
    std::normal_distribution<double> step(0, 0.01);
    auto stir = [&] {
      for (Vec2& x : p.position) x += Vec2(step(rng), step(rng));
    };
    for (int k = 0; k < 20; ++k) list.build(p, pairs), stir();
    pairs.reserve(2 * pairs.size());  // room for the list to grow as the grains wander
    allocations = 0;
    for (int k = 0; k < 50; ++k) {
      stir();
      counting = true;
      list.build(p, pairs);
      counting = false;
    }
    EXPECT_EQ(list.last_backend(), backend);
    EXPECT_EQ(allocations.load(), 0) << "heap allocations in 50 warm builds, backend " << static_cast<int>(backend);
  }
}
