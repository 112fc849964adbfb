#include "neighbours/verlet_list.hpp"

#include <algorithm>
#include <cmath>

namespace sprat {

bool VerletList::needs_rebuild(const Particles& p, bool moved) {
  ++checks_;
  if (reference_.size() != p.size()) return true;
  if (moved) moved_ = true;
  return moved;
}

bool VerletList::moved_too_far(const Particles& p, std::size_t first, std::size_t end) const {
  if (reference_.size() != p.size()) return false;
  if (settings_.bound_rotation) {
    // A core point at distance ≤ core reach from the centroid moves by at
    // most |Δx| + reach |Δθ| (the chord of a turn is shorter than its arc).
    // |Δx| + r |Δθ| ≤ skin/2  ⟺  |Δx|² ≤ left² with left = skin/2 − r |Δθ| ≥ 0 (no root).
    const double limit = 0.5 * skin_;
    for (std::size_t i = first; i < end; ++i) {
      const double left = limit - p.core_reach(i) * std::abs(p.angle[i] - reference_angle_[i]);
      if (!(left >= 0 && (p.position[i] - reference_[i]).squaredNorm() <= left * left)) return true;
    }
    return false;
  }
  const double limit2 = 0.25 * skin_ * skin_;
  for (std::size_t i = first; i < end; ++i)
    if ((p.position[i] - reference_[i]).squaredNorm() > limit2) return true;
  return false;
}

// After `checks_` evaluations some point had moved half the skin: the
// fastest moves about skin / (2 checks_) per step, and a list meant to last
// target_steps needs skin_factor × target_steps / checks_. Half way there
// (geometric mean) so one burst does not swing the skin.
void VerletList::adapt_skin() {
  if (!settings_.adapt || !moved_ || checks_ == 0) return;
  const double wanted = factor_ * settings_.target_steps / static_cast<double>(checks_);
  factor_ = std::clamp(std::sqrt(factor_ * wanted), settings_.min_skin_factor, settings_.skin_factor);
}

// Which backend `automatic` takes (measured with bench/bench_broad_phase,
// session 28, one build ≈ 1 µs to 40 ms):
// - up to kAllPairsUpTo particles every pair: 0.46 µs against 0.69 µs for
//   the cell list at 32 grains, even at 48 (1.01 / 1.03 µs), 1.78 against
//   1.38 at 64 (the cell list's bounds, grid and buckets cost more than the
//   n(n − 1)/2 tests below that);
// - above it the tree when the cell list would make more than
//   kTreeTestsPerLevel tests a particle per log2 n. Packings of like grains
//   make 0.3–0.5 (the cell list 4.4–6.6× faster than the tree, 400–25,600
//   grains), two sizes a factor 3 apart 1.0–1.5 (3.2–3.6×); a factor 10,
//   half the area each, 9.6–11.3 (the tree 1.04–1.68× faster), a factor 30
//   23–73 (the tree 3.0–7.2× faster). A cell-list test costs ≈ 1.3 ns and a
//   tree level 10–17 ns a particle, so the break-even lies at 5.5 (400
//   grains) to 11 (6,400).
constexpr std::size_t kAllPairsUpTo = 40;
constexpr double kTreeTestsPerLevel = 8;

void VerletList::build(const Particles& p, std::vector<ParticlePair>& pairs) {
  const std::size_t n = p.size();
  pairs.clear();
  adapt_skin();
  checks_ = 0;
  moved_ = false;
  skin_ = factor_ * p.max_bounding_radius();
  reference_.assign(p.position.begin(), p.position.end());
  if (settings_.bound_rotation) reference_angle_.assign(p.angle.begin(), p.angle.end());
  ++builds_;
  if (n < 2) return;

  BroadPhase use = settings_.broad_phase;
  if (use == BroadPhase::automatic && n <= kAllPairsUpTo) use = BroadPhase::all_pairs;
  if (use == BroadPhase::automatic || use == BroadPhase::cell_list) {
    const auto tests = static_cast<double>(bucket(p));
    if (use == BroadPhase::automatic)
      use = tests > kTreeTestsPerLevel * static_cast<double>(n) * std::log2(static_cast<double>(n))
                ? BroadPhase::aabb_tree
                : BroadPhase::cell_list;
  }
  last_backend_ = use;
  switch (use) {
    case BroadPhase::all_pairs:
      for (std::uint32_t a = 0; a + 1 < n; ++a)
        for (std::uint32_t b = a + 1; b < n; ++b)
          if (within_skin(p, a, b, skin_)) pairs.push_back({a, b});
      return;  // already in order
    case BroadPhase::aabb_tree: tree_.find_pairs(p, skin_, pairs); break;
    default: cell_list_pairs(p, pairs); break;
  }
  std::sort(pairs.begin(), pairs.end());
}

// Cell list: square cells of side ≥ 2 R_max + skin, so every candidate of a
// particle lies in its own or one of the 8 neighbouring cells. Particles are
// bucketed by counting sort (cell_start_ is a prefix sum), then each cell is
// paired with itself and with 4 of its neighbours so each pair is seen once.
static constexpr int kForward[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};

std::uint64_t VerletList::bucket(const Particles& p) {
  const std::size_t n = p.size();
  Vec2 lo = p.position[0], hi = p.position[0];
  bool all_finite = true;  // the extent alone can miss a NaN coordinate (min and max pass it by)
  for (const Vec2& x : p.position) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x), all_finite = all_finite && x.allFinite();
  // At most ~12 cells per particle (a packing needs about one): one particle
  // flung far away, or NaN positions after a blow-up, made a 4096 × 4096 grid
  // to sweep at every rebuild (found by fuzzing). Larger cells stay correct,
  // and the sorted pair list does not depend on the grid.
  const double ex = hi.x() - lo.x(), ey = hi.y() - lo.y();
  const double budget = 4.0 * static_cast<double>(n) + 16;
  const double cell =
      std::max({2 * p.max_bounding_radius() + skin_, std::sqrt(ex * ey / budget), ex / budget, ey / budget});
  const bool finite = std::isfinite(ex) && std::isfinite(ey) && std::isfinite(cell) && cell > 0;
  nx_ = finite ? static_cast<std::int64_t>(std::floor(ex / cell) + 1) : std::int64_t{1};
  ny_ = finite ? static_cast<std::int64_t>(std::floor(ey / cell) + 1) : std::int64_t{1};
  const std::int64_t nx = nx_, ny = ny_;
  // Clamped before the conversion: a double beyond the int64 range (positions
  // 1e19 cells apart, or NaN after a blow-up) is undefined behaviour to convert.
  auto index = [&](double offset, std::int64_t count) {
    const double k = offset / cell;
    return k >= 0 ? static_cast<std::int64_t>(std::min(k, static_cast<double>(count - 1))) : std::int64_t{0};
  };
  auto cell_of = [&](const Vec2& x) { return index(x.y() - lo.y(), ny) * nx + index(x.x() - lo.x(), nx); };
  const auto cells = static_cast<std::size_t>(nx * ny + 1);
  // Headroom for a grid that grows a little: no allocation once warm.
  if (cell_start_.capacity() < cells) cell_start_.reserve(cells + cells / 4), fill_.reserve(cells + cells / 4);
  cell_start_.assign(cells, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start_[static_cast<std::size_t>(cell_of(p.position[i]) + 1)];
  // The tests the pair sweep below would make, from the counts alone.
  std::uint64_t tests = 0;
  auto count = [&](std::int64_t x, std::int64_t y) {
    return std::uint64_t{cell_start_[static_cast<std::size_t>(y * nx + x + 1)]};
  };
  for (std::int64_t cy = 0; cy < ny; ++cy)
    for (std::int64_t cx = 0; cx < nx; ++cx) {
      const std::uint64_t here = count(cx, cy);
      if (here == 0) continue;
      tests += here * (here - 1) / 2;
      for (const auto& d : kForward) {
        const std::int64_t ox = cx + d[0], oy = cy + d[1];
        if (ox >= 0 && ox < nx && oy < ny) tests += here * count(ox, oy);
      }
    }
  // Not finite (NaN or infinite positions after a blow-up): keep the cell
  // list, which copes; FCL's tree is not made for NaN boxes.
  if (!finite || !all_finite) tests = 0;
  cell_tests_ = tests;
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  cell_items_.resize(n);
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);  // a member: no allocation once warm
  for (std::size_t i = 0; i < n; ++i) cell_items_[fill_[static_cast<std::size_t>(cell_of(p.position[i]))]++] = static_cast<std::uint32_t>(i);
  return tests;
}

void VerletList::cell_list_pairs(const Particles& p, std::vector<ParticlePair>& pairs) const {
  auto try_pair = [&](std::uint32_t a, std::uint32_t b) {
    if (within_skin(p, a, b, skin_)) pairs.push_back(a < b ? ParticlePair{a, b} : ParticlePair{b, a});
  };
  const std::int64_t nx = nx_, ny = ny_;
  for (std::int64_t cy = 0; cy < ny; ++cy)
    for (std::int64_t cx = 0; cx < nx; ++cx) {
      const auto c = static_cast<std::size_t>(cy * nx + cx);
      for (std::uint32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s)
        for (std::uint32_t t = s + 1; t < cell_start_[c + 1]; ++t) try_pair(cell_items_[s], cell_items_[t]);
      for (const auto& d : kForward) {
        const std::int64_t ox = cx + d[0], oy = cy + d[1];
        if (ox < 0 || ox >= nx || oy >= ny) continue;
        const auto o = static_cast<std::size_t>(oy * nx + ox);
        for (std::uint32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s)
          for (std::uint32_t t = cell_start_[o]; t < cell_start_[o + 1]; ++t) try_pair(cell_items_[s], cell_items_[t]);
      }
    }
}

}  // namespace sprat
