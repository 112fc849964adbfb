// Law A's kernel, intersect_convex, on the candidate pairs of `sprat bench
// speed`'s dense 400-grain packing (law A, after 200 steps): the fast
// sign-matrix path as World::step calls it, and the exact chase it falls
// back to, on the same pairs. The packing is prepared once and cached as
// `sprat bench speed` caches it ($TMPDIR/sprat-throughput).
//
//   build/bench/bench_clipping [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "bench/speed.hpp"
#include "geometry/clipping.hpp"

namespace {

using Poly = std::vector<sprat::Vec2>;

const std::vector<std::pair<Poly, Poly>>& packing_pairs() {
  static const std::vector<std::pair<Poly, Poly>> pairs = [] {
    sprat::SpeedSettings s;
    const char* tmp = std::getenv("TMPDIR");
    s.cache_dir = std::string(tmp && *tmp ? tmp : "/tmp") + "/sprat-throughput";
    sprat::World w = sprat::World::from_scene(sprat::speed_packing(s, "overlap_area", 400));
    w.walls().hold_all(true);
    w.initialise();
    for (int k = 0; k < 200; ++k) w.step();
    std::vector<std::pair<Poly, Poly>> out;
    for (const sprat::PairContact& c : w.contacts().pairs()) {
      const auto a = w.particles().world_vertices(c.i), b = w.particles().world_vertices(c.j);
      out.emplace_back(Poly(a.begin(), a.end()), Poly(b.begin(), b.end()));
    }
    return out;
  }();
  return pairs;
}

void BM_IntersectConvex(benchmark::State& state) {
  const auto& pairs = packing_pairs();
  for (auto _ : state)
    for (const auto& [P, Q] : pairs) benchmark::DoNotOptimize(sprat::intersect_convex(P, Q).area);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(pairs.size()));
}
BENCHMARK(BM_IntersectConvex);

void BM_Chase(benchmark::State& state) {
  const auto& pairs = packing_pairs();
  sprat::Overlap o;
  for (auto _ : state)
    for (const auto& [P, Q] : pairs) {
      benchmark::DoNotOptimize(sprat::detail::intersect_convex_chase(P, Q, o));
      benchmark::DoNotOptimize(o.area);
    }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(pairs.size()));
}
BENCHMARK(BM_Chase);

}  // namespace

BENCHMARK_MAIN();
