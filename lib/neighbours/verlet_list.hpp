#pragma once
// Broad phase: a Verlet list of particle pairs whose bounding circles come
// within a skin of each other, built with a cell list and rebuilt only when
// some particle has moved more than half the skin since the last build.
// Bounding circles are centred on the centroid, so rotation never invalidates
// the list.
#include <cstdint>
#include <vector>

#include "system/particles.hpp"

namespace sprat {

struct ParticlePair {
  std::uint32_t i, j;  // i < j
  friend bool operator<(const ParticlePair& a, const ParticlePair& b) {
    return a.i != b.i ? a.i < b.i : a.j < b.j;
  }
  friend bool operator==(const ParticlePair&, const ParticlePair&) = default;
};

struct VerletSettings {
  double skin_factor = 0.25;  // skin = skin_factor × largest bounding radius
};

class VerletList {
 public:
  explicit VerletList(VerletSettings s = {}) : settings_(s) {}

  // True when the list must be rebuilt before the next force evaluation.
  bool needs_rebuild(const Particles& p) const;
  // Candidate pairs, sorted by (i, j): |x_i − x_j| < R_i + R_j + skin.
  void build(const Particles& p, std::vector<ParticlePair>& pairs);
  double skin() const { return skin_; }
  std::uint64_t builds() const { return builds_; }
  // Cells of the last build's grid (at most ~12 per particle).
  std::size_t cells() const { return cell_start_.empty() ? 0 : cell_start_.size() - 1; }

 private:
  VerletSettings settings_;
  double skin_ = 0;
  std::vector<Vec2> reference_;
  std::vector<std::uint32_t> cell_start_, cell_items_, fill_;  // fill_: the bucket cursors of a build
  std::uint64_t builds_ = 0;
};

}  // namespace sprat
