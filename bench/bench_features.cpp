// What each optional part of the contact law costs (issue 7: a scene never
// pays for a part it does not use). World::step on the 1,600-grain packing of
// `sprat bench speed` (law A and law B, one thread, walls held, verlet) with
// Cundall–Strack friction (Table 1's k_t/k_n and μ) and viscous damping,
// against the same packing with one of them off. Both are compile-time parts
// of the contact law (contact_models/registry.hpp: μ = 0 or k_t = 0,
// γ_n = γ_t = 0 select the law without them; tests/test_zero_strength.cpp
// shows that this is exact). Not here: gravity, which is not a part (one
// multiply-add per particle, the same work as a branch on it; switching it on
// in this packing changes the packing, not the cost), and walls (absent from
// the step when disabled, but a packing held by walls cannot be timed
// without them: it flies apart). Also law A without its separation
// certificates (World::set_separations(false): every candidate pair
// evaluated every step; the same bits, see tests/test_separation.cpp).
// And the narrow-phase kernels alone on the same worlds
// (World::narrow_phase_only), to set the whole step against them.
//
//   build/bench/bench_features [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdlib>
#include <string>

#include "bench/speed.hpp"

namespace {

sprat::Scene packing(const std::string& law) {
  sprat::SpeedSettings s;
  const char* tmp = std::getenv("TMPDIR");
  s.cache_dir = std::string(tmp && *tmp ? tmp : "/tmp") + "/sprat-throughput";
  return sprat::speed_packing(s, law, 1600);
}

enum class Off { nothing, friction, damping, separations };

sprat::World warm_world(const std::string& law, Off off) {
  omp_set_num_threads(1);
  static const sprat::Scene a = packing("overlap_area"), b = packing("spheropolygon");
  sprat::Scene s = law == "overlap_area" ? a : b;
  s.integrator.scheme = "verlet";
  s.contact.tangential = "cundall_strack";
  s.contact.k_t = 0.33 * s.contact.k_n;  // Table 1: 0.528e8 / 1.6e8
  s.contact.mu = 0.25;
  if (off == Off::friction) s.contact.tangential = "none";
  if (off == Off::damping) s.contact.gamma_n = s.contact.gamma_t = 0;
  sprat::World w = sprat::World::from_scene(s);
  if (off == Off::separations) w.set_separations(false);
  w.walls().hold_all(true);
  w.initialise();
  for (int k = 0; k < 50; ++k) w.step();
  return w;
}

void BM_Step(benchmark::State& state, const std::string& law, Off off) {
  sprat::World w = warm_world(law, off);
  for (auto _ : state) w.step();
  int touching = 0;
  for (const sprat::PairContact& c : w.contacts().pairs()) touching += c.state.touching;
  state.counters["touching_pairs"] = touching;
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(w.particles().size()));
}

// The narrow-phase kernels alone on the same world (World::narrow_phase_only:
// the points of the pairs and walls a step evaluates, no forces): BM_Step
// over this is the step's cost over its kernels' (issue 7: at most 1.5).
void BM_NarrowPhase(benchmark::State& state, const std::string& law) {
  sprat::World w = warm_world(law, Off::nothing);
  std::size_t points = 0;
  for (auto _ : state) benchmark::DoNotOptimize(points = w.narrow_phase_only());
  state.counters["points"] = static_cast<double>(points);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(w.particles().size()));
}

}  // namespace

BENCHMARK_CAPTURE(BM_Step, lawA_all, std::string("overlap_area"), Off::nothing);
BENCHMARK_CAPTURE(BM_Step, lawA_no_friction, std::string("overlap_area"), Off::friction);
BENCHMARK_CAPTURE(BM_Step, lawA_no_damping, std::string("overlap_area"), Off::damping);
BENCHMARK_CAPTURE(BM_Step, lawA_no_separations, std::string("overlap_area"), Off::separations);
BENCHMARK_CAPTURE(BM_Step, lawB_all, std::string("spheropolygon"), Off::nothing);
BENCHMARK_CAPTURE(BM_Step, lawB_no_friction, std::string("spheropolygon"), Off::friction);
BENCHMARK_CAPTURE(BM_Step, lawB_no_damping, std::string("spheropolygon"), Off::damping);
BENCHMARK_CAPTURE(BM_NarrowPhase, lawA_kernels_only, std::string("overlap_area"));
BENCHMARK_CAPTURE(BM_NarrowPhase, lawB_kernels_only, std::string("spheropolygon"));

BENCHMARK_MAIN();
