#pragma once
// The persistent contact table: one entry per candidate pair of the broad
// phase and one per (particle, wall), each holding the tangential spring and
// what the last force evaluation found (for measurements). Entries are flat
// and sorted by (i, j); a rebuild merges the old table into the new candidate
// list so springs survive neighbour-list rebuilds.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "neighbours/verlet_list.hpp"

namespace sprat {

class CheckpointWriter;
class CheckpointReader;

// The tangential history of one contact point of a pair. A law with one
// point per pair (law A) uses feature 0; a law with several (law B: one per
// vertex–edge pair) names each point by a feature key of its own.
struct Spring {
  std::uint32_t feature = 0;
  double xi = 0;  // elongation along the current tangent t (m)
  // Anchored springs: the material points, in each body's frame, that were
  // together when the contact started (moved on sliding).
  Vec2 anchor_i = Vec2::Zero(), anchor_j = Vec2::Zero();
};

struct ContactState {
  static constexpr int kMaxSprings = 8;  // a face-to-face law-B contact with corners has 8 points
  // Summed over the pair's contact points at the last force evaluation (for
  // measurements): elastic normal force, tangential spring force, overlap
  // (area for law A, depth for law B), points touching, points sliding.
  // First, next to PairContact's i and j: the force loop writes these for
  // every pair, and reads the springs only with friction.
  double fn = 0, ft = 0, overlap = 0;
  Vec2 normal = Vec2::Zero();  // of the last contact point, from i to j
  int points = 0;
  bool touching = false;
  bool sliding = false;  // some point capped by Coulomb this step
  int springs = 0;
  std::array<Spring, kMaxSprings> spring{};
  void release() { *this = ContactState{}; }
  // The spring of `feature`, or nullptr.
  Spring* find(std::uint32_t feature) {
    for (int k = 0; k < springs; ++k)
      if (spring[k].feature == feature) return &spring[k];
    return nullptr;
  }
};

struct PairContact {
  std::uint32_t i = 0, j = 0;
  ContactState state;
};

class ContactTable {
 public:
  // New candidate list (sorted); springs of pairs present before are kept.
  void rebuild(const std::vector<ParticlePair>& candidates, std::size_t particles);
  void resize_walls(std::size_t particles, int walls) {
    wall_.assign(particles * static_cast<std::size_t>(walls), {});
    walls_ = walls;
  }

  // Checkpoints: every entry with its springs, byte for byte. restore()
  // refuses a table that cannot belong to `particles` particles (indices,
  // order, spring counts), so even a forged file cannot index out of range.
  void save(CheckpointWriter& out) const;
  void restore(CheckpointReader& in, std::size_t particles);

  std::span<PairContact> pairs() { return pairs_; }
  std::span<const PairContact> pairs() const { return pairs_; }
  // Per entry: the pair cannot touch while travel(i) + travel(j) <
  // clearance (Particles::travel; written by the force loop of a law that
  // certifies separations, see World::pair_forces). 0 for a new entry: no
  // certificate.
  std::span<double> clearance() { return clearance_; }
  std::span<const double> clearance() const { return clearance_; }
  ContactState& wall(std::size_t particle, int w) { return wall_[particle * static_cast<std::size_t>(walls_) + static_cast<std::size_t>(w)]; }
  const ContactState& wall(std::size_t particle, int w) const {
    return wall_[particle * static_cast<std::size_t>(walls_) + static_cast<std::size_t>(w)];
  }
  std::span<const ContactState> walls() const { return wall_; }
  std::span<ContactState> walls() { return wall_; }

  // The entries of particle x in table order: first those where x is j
  // (pairs (a, x), a < x, sort before every (x, b)), then those where x is
  // i, one contiguous range. A sum over x's entries in this order adds the
  // same terms in the same order as one loop over the whole table does for
  // x, so per-particle sums can run on threads and keep the serial bits.
  std::span<const std::uint32_t> entries_as_j(std::size_t x) const {
    return std::span(as_j_).subspan(as_j_start_[x], as_j_start_[x + 1] - as_j_start_[x]);
  }
  std::uint32_t first_as_i(std::size_t x) const { return as_i_start_[x]; }
  std::uint32_t end_as_i(std::size_t x) const { return as_i_start_[x + 1]; }

 private:
  void index_particles(std::size_t particles);

  std::vector<PairContact> pairs_, scratch_;
  std::vector<double> clearance_, clearance_scratch_;  // by entry, as pairs_ and scratch_
  std::vector<std::uint32_t> as_j_start_, as_j_, as_i_start_, fill_;  // index_particles()
  std::vector<ContactState> wall_;
  int walls_ = 0;
};

}  // namespace sprat
