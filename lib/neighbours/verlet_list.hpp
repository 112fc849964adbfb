#pragma once
// Broad phase: a Verlet list of particle pairs whose bounding circles come
// within a skin of each other, rebuilt only when some particle has moved
// more than half the skin since the last build. A build finds the pairs with
// a cell list, FCL's AABB tree (very polydisperse samples) or every pair
// (tiny scenes), chosen from the cell list's own test count (BroadPhase).
// Bounding circles are centred on the centroid, so rotation never invalidates
// the list; feature lists (feature_lists.hpp) need every vertex within half
// the skin, which `bound_rotation` adds to the rebuild test.
#include <cstdint>
#include <vector>

#include "neighbours/aabb_tree.hpp"
#include "neighbours/particle_pair.hpp"
#include "system/particles.hpp"

namespace sprat {

// How a build finds the pairs. Every backend returns the same sorted list,
// so the choice changes no result, only the time.
enum class BroadPhase {
  automatic,  // all_pairs for tiny scenes, else cell_list or aabb_tree by the cell list's own test count
  cell_list,  // cells of side 2 R_max + skin: ~n tests for a packing of like sizes
  aabb_tree,  // FCL's dynamic AABB tree (aabb_tree.hpp): ~n log n however the sizes spread
  all_pairs,  // every pair tested: n(n − 1)/2, no set-up
};

struct VerletSettings {
  double skin_factor = 0.25;  // skin = skin_factor × largest bounding radius (with adapt: the largest)
  // Rebuild when |Δx| + core reach × |Δθ| (a bound on the motion of every
  // core point) exceeds half the skin, not only |Δx|.
  bool bound_rotation = false;
  // Adapt the skin to the motion (World: every law; a thin skin means short
  // candidate and feature lists): after a rebuild that motion made due, the next skin is
  // the one that would have lasted target_steps steps, geometric mean with
  // the last one, between min_skin_factor and skin_factor. It starts at
  // min_skin_factor: a fast scene then pays a few early rebuilds while the
  // skin grows, a slow one (a packing under load) has its thin lists at once.
  // Defaults measured (session 23, `sprat bench throughput`, law B): a
  // thinner, shorter-lived skin pays at large N — the pair loop's cost per
  // step falls with the lists more than the extra rebuilds cost (25,600:
  // +14 % against 0.02 and 100 steps; 1,600: no change).
  bool adapt = false;
  double min_skin_factor = 0.015;
  double target_steps = 50;
  BroadPhase broad_phase = BroadPhase::automatic;
};

class VerletList {
 public:
  explicit VerletList(VerletSettings s = {}) { set_settings(s); }

  // New settings; the next needs_rebuild() is true.
  void set_settings(const VerletSettings& s) {
    settings_ = s;
    factor_ = s.adapt ? s.min_skin_factor : s.skin_factor;
    reference_.clear();
  }
  // True when the list must be rebuilt before the next force evaluation;
  // called once per force evaluation (it counts them for adapt). `moved`:
  // moved_too_far over all particles, found by the caller (threads check
  // their own blocks).
  bool needs_rebuild(const Particles& p, bool moved);
  // needs_rebuild(p, false) for a list built for p: only counted.
  bool built_for(const Particles& p) const { return reference_.size() == p.size(); }
  void count_check() { ++checks_; }
  // Whether some particle of [first, end) moved past the limit since the last
  // build (false before the first build: needs_rebuild knows that case).
  bool moved_too_far(const Particles& p, std::size_t first, std::size_t end) const;
  // Candidate pairs, sorted by (i, j): |x_i − x_j| < R_i + R_j + skin.
  void build(const Particles& p, std::vector<ParticlePair>& pairs);
  double skin() const { return skin_; }
  double skin_factor() const { return factor_; }  // of the next build
  std::uint64_t builds() const { return builds_; }
  // Cells of the last build's grid (at most ~12 per particle; 0 when the
  // build did not bucket).
  std::size_t cells() const { return cell_start_.empty() ? 0 : cell_start_.size() - 1; }
  // The backend the last build used (never automatic).
  BroadPhase last_backend() const { return last_backend_; }
  // The pair tests the cell list makes (or would have made) on the last
  // bucketed build; 0 when its positions were not finite.
  std::uint64_t cell_tests() const { return cell_tests_; }

 private:
  void adapt_skin();
  // Buckets the particles into cells (cell_start_, cell_items_); returns the
  // number of pair tests the cell list would make.
  std::uint64_t bucket(const Particles& p);
  void cell_list_pairs(const Particles& p, std::vector<ParticlePair>& pairs) const;

  VerletSettings settings_;
  double factor_ = 0;  // the skin of the next build, in largest bounding radii
  double skin_ = 0;
  std::uint64_t checks_ = 0;  // needs_rebuild() calls since the last build
  bool moved_ = false;        // the last needs_rebuild() was true because of motion
  std::vector<Vec2> reference_;
  std::vector<double> reference_angle_;  // with bound_rotation
  std::vector<std::uint32_t> cell_start_, cell_items_, fill_;  // fill_: the bucket cursors of a build
  std::int64_t nx_ = 0, ny_ = 0;                               // the grid of the last bucketing
  std::uint64_t cell_tests_ = 0;
  AabbTree tree_;
  BroadPhase last_backend_ = BroadPhase::cell_list;
  std::uint64_t builds_ = 0;
};

}  // namespace sprat
