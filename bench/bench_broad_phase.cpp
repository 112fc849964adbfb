// The broad phase's backends side by side (issue 7: the cell list, FCL's
// dynamic AABB tree, every pair): one VerletList::build — the pair list of
// bounding circles within the skin, sorted — on
//   packing/N:   N hexagons of one size on a jittered square lattice (a dense
//                packing's neighbourhoods, like the paper's Voronoi samples);
//   mixQ/N:      N hexagons of two sizes a factor Q apart, each size half of
//                the area (so Q² small grains to a large one), placed at
//                random without overlaps, the large first, to an area fraction
//                of 0.5 (very polydisperse samples, where a cell sized for the
//                large grains holds ≈ Q²/5 small ones).
// The skin is the adaptive skin's floor (0.015 of the largest radius, what a
// slow packing runs with). Counters: pairs per particle, the cell list's
// tests per particle per log2 n (what `automatic` decides by), and the
// backend it picks (0 cell list, 1 tree, 2 every pair).
//
//   build/bench/bench_broad_phase [--benchmark_filter=mix]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "geometry/polygon.hpp"
#include "neighbours/verlet_list.hpp"
#include "system/particles.hpp"

namespace {

using sprat::Vec2;

sprat::ConvexPolygon hexagon(const Vec2& centre, double r, double phase) {
  std::vector<Vec2> v;
  for (int k = 0; k < 6; ++k) {
    const double a = phase + k * std::numbers::pi / 3;
    v.emplace_back(centre + r * Vec2(std::cos(a), std::sin(a)));
  }
  return sprat::ConvexPolygon::from_world(v);
}

sprat::Particles lattice(int n) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> jitter(-0.05, 0.05), turn(0, std::numbers::pi);
  const int side = static_cast<int>(std::ceil(std::sqrt(n)));
  sprat::Particles p;
  for (int k = 0; k < n; ++k)
    (void)p.add(hexagon(Vec2(k % side + jitter(rng), static_cast<double>(k / side) + jitter(rng)), 0.5, turn(rng)),
                1000.0);
  return p;
}

// Random sequential addition, largest first; overlaps found on a grid of
// cells twice the smallest radius (a large grain is entered in every cell it
// covers).
sprat::Particles bidisperse(int n, double q) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  const auto large = static_cast<std::size_t>(std::max(1.0, std::round(n / (1 + q * q))));
  std::vector<double> radius(static_cast<std::size_t>(n), 0.5 / q);
  std::fill_n(radius.begin(), large, 0.5);
  double area = 0;
  for (double r : radius) area += std::numbers::pi * r * r;
  const double side = std::sqrt(area / 0.5), cell = 2 * radius.back();
  const auto cells = static_cast<int>(std::ceil(side / cell));
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(cells) * cells);
  std::vector<Vec2> at;
  std::vector<double> placed;
  auto range = [&](double lo, double hi) {
    return std::pair{std::clamp(static_cast<int>(lo / cell), 0, cells - 1),
                     std::clamp(static_cast<int>(hi / cell), 0, cells - 1)};
  };
  sprat::Particles p;
  for (double r : radius) {
    for (int attempt = 0; attempt < 100000; ++attempt) {
      const Vec2 x(r + (side - 2 * r) * u(rng), r + (side - 2 * r) * u(rng));
      const auto [x0, x1] = range(x.x() - r, x.x() + r);
      const auto [y0, y1] = range(x.y() - r, x.y() + r);
      bool free = true;
      for (int cy = y0; cy <= y1 && free; ++cy)
        for (int cx = x0; cx <= x1 && free; ++cx)
          for (int k : grid[static_cast<std::size_t>(cy) * cells + cx])
            if ((at[k] - x).norm() < placed[k] + r) { free = false; break; }
      if (!free) continue;
      const int k = static_cast<int>(at.size());
      at.push_back(x), placed.push_back(r);
      for (int cy = y0; cy <= y1; ++cy)
        for (int cx = x0; cx <= x1; ++cx) grid[static_cast<std::size_t>(cy) * cells + cx].push_back(k);
      (void)p.add(hexagon(x, r, u(rng)), 1000.0);
      break;
    }
  }
  return p;
}

const sprat::Particles& sample(double q, int n) {
  static std::map<std::pair<double, int>, sprat::Particles> made;
  auto it = made.find({q, n});
  if (it == made.end()) it = made.emplace(std::pair{q, n}, q > 1 ? bidisperse(n, q) : lattice(n)).first;
  return it->second;
}

void BM_Build(benchmark::State& state, double q, sprat::BroadPhase backend) {
  const sprat::Particles& p = sample(q, static_cast<int>(state.range(0)));
  sprat::VerletSettings s;
  s.skin_factor = 0.015;
  s.broad_phase = backend;
  sprat::VerletList list(s);
  std::vector<sprat::ParticlePair> pairs;
  list.build(p, pairs);  // warm: the tree built, the buffers grown
  for (auto _ : state) {
    list.build(p, pairs);
    benchmark::DoNotOptimize(pairs.data());
  }
  sprat::VerletSettings a = s;
  a.broad_phase = sprat::BroadPhase::automatic;
  sprat::VerletList chooser(a);
  std::vector<sprat::ParticlePair> chosen;
  chooser.build(p, chosen);
  const auto n = static_cast<double>(p.size());
  state.counters["pairs_per_particle"] = static_cast<double>(pairs.size()) / n;
  state.counters["tests_per_particle_log2n"] = static_cast<double>(chooser.cell_tests()) / (n * std::log2(n));
  state.counters["automatic"] = static_cast<double>(chooser.last_backend() == sprat::BroadPhase::aabb_tree ? 1
                                                    : chooser.last_backend() == sprat::BroadPhase::all_pairs ? 2
                                                                                                              : 0);
  if (chosen != pairs) state.SkipWithError("automatic found other pairs");
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(p.size()));
}

void tiny(benchmark::internal::Benchmark* b) {
  for (int n : {2, 4, 8, 16, 24, 32, 48, 64}) b->Arg(n);
}
void sizes(benchmark::internal::Benchmark* b) {
  for (int n : {400, 1600, 6400, 25600}) b->Arg(n);
}

}  // namespace

using sprat::BroadPhase;
BENCHMARK_CAPTURE(BM_Build, tiny_cell_list, 1.0, BroadPhase::cell_list)->Apply(tiny);
BENCHMARK_CAPTURE(BM_Build, tiny_all_pairs, 1.0, BroadPhase::all_pairs)->Apply(tiny);
BENCHMARK_CAPTURE(BM_Build, tiny_aabb_tree, 1.0, BroadPhase::aabb_tree)->Apply(tiny);
BENCHMARK_CAPTURE(BM_Build, packing_cell_list, 1.0, BroadPhase::cell_list)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Build, packing_aabb_tree, 1.0, BroadPhase::aabb_tree)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Build, mix3_cell_list, 3.0, BroadPhase::cell_list)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Build, mix3_aabb_tree, 3.0, BroadPhase::aabb_tree)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Build, mix10_cell_list, 10.0, BroadPhase::cell_list)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Build, mix10_aabb_tree, 10.0, BroadPhase::aabb_tree)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Build, mix30_cell_list, 30.0, BroadPhase::cell_list)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Build, mix30_aabb_tree, 30.0, BroadPhase::aabb_tree)->Apply(sizes);

BENCHMARK_MAIN();
