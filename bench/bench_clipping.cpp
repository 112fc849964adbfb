// Law A's kernel, intersect_convex, on the candidate pairs of a packing: by
// default `sprat bench speed`'s dense 400-grain packing (law A, after 200
// steps; prepared once and cached as `sprat bench speed` caches it,
// $TMPDIR/sprat-throughput), or the pairs of any scene given with --scene
// (e.g. a prepared Table-1 sample, whose grains sit up to 20 sizes from the
// origin: thin overlaps there need the refined area). The fast sign-matrix
// path as World::step calls it, and the exact chase it falls back to, on the
// same pairs; the counters say how many pairs touch.
//
//   build/bench/bench_clipping [--scene FILE] [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <array>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "bench/speed.hpp"
#include "geometry/clipping.hpp"
#include "io/scene.hpp"

namespace {

using Poly = std::vector<sprat::Vec2>;

std::string g_scene;  // --scene, or empty: the speed packing

const std::vector<std::pair<Poly, Poly>>& packing_pairs() {
  static const std::vector<std::pair<Poly, Poly>> pairs = [] {
    sprat::World w = [] {
      if (!g_scene.empty()) return sprat::World::from_scene(sprat::load_scene(g_scene));
      sprat::SpeedSettings s;
      const char* tmp = std::getenv("TMPDIR");
      s.cache_dir = std::string(tmp && *tmp ? tmp : "/tmp") + "/sprat-throughput";
      return sprat::World::from_scene(sprat::speed_packing(s, "overlap_area", 400));
    }();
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

void count_touching(benchmark::State& state) {
  int touching = 0;
  for (const auto& [P, Q] : packing_pairs()) touching += sprat::intersect_convex(P, Q).area > 0;
  state.counters["pairs"] = static_cast<double>(packing_pairs().size());
  state.counters["touching"] = touching;
}

// intersect_convex over `pairs`, once per iteration, with each polygon's
// coordinate lanes made beforehand, as World::step makes them once per grain
// and step (made per call they were ≈ 9 % of a touching pair).
void time_pairs(benchmark::State& state, const std::vector<std::pair<Poly, Poly>>& pairs) {
  std::vector<double> coordinates;
  for (const auto& [P, Q] : pairs)
    coordinates.resize(coordinates.size() + 2 * (sprat::lane_count(P.size()) + sprat::lane_count(Q.size())));
  std::vector<std::pair<sprat::VertexLanes, sprat::VertexLanes>> lanes;
  double* next = coordinates.data();
  const auto make = [&](const Poly& V) {
    const std::size_t count = sprat::lane_count(V.size());
    sprat::VertexLanes made = sprat::make_vertex_lanes(V, next, next + count);
    next += 2 * count;
    return made;
  };
  for (const auto& [P, Q] : pairs) {
    const sprat::VertexLanes p = make(P);
    lanes.emplace_back(p, make(Q));
  }
  for (auto _ : state)
    for (std::size_t k = 0; k < pairs.size(); ++k)
      benchmark::DoNotOptimize(
          sprat::intersect_convex(pairs[k].first, pairs[k].second, lanes[k].first, lanes[k].second).area);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(pairs.size()));
}

void BM_IntersectConvex(benchmark::State& state) {
  time_pairs(state, packing_pairs());
  count_touching(state);
}
BENCHMARK(BM_IntersectConvex);

// The same on the touching pairs only, and on the others only.
const std::vector<std::pair<Poly, Poly>>& pairs_where(bool touching) {
  static const auto split = [] {
    std::array<std::vector<std::pair<Poly, Poly>>, 2> out;
    for (const auto& pq : packing_pairs()) out[sprat::intersect_convex(pq.first, pq.second).area > 0].push_back(pq);
    return out;
  }();
  return split[touching];
}
void BM_IntersectConvexTouching(benchmark::State& state) { time_pairs(state, pairs_where(true)); }
BENCHMARK(BM_IntersectConvexTouching);
void BM_IntersectConvexApart(benchmark::State& state) { time_pairs(state, pairs_where(false)); }
BENCHMARK(BM_IntersectConvexApart);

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

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "--scene") == 0 && k + 1 < argc) {
      g_scene = argv[++k];
    } else if (std::strncmp(argv[k], "--scene=", 8) == 0) {
      g_scene = argv[k] + 8;
    } else {
      std::fprintf(stderr, "bench_clipping: unknown argument '%s' (--scene FILE, or Google Benchmark's --benchmark_*)\n",
                   argv[k]);
      return 2;
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
