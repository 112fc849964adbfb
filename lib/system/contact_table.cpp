#include "system/contact_table.hpp"

#include "io/checkpoint.hpp"

namespace sprat {

void ContactTable::rebuild(const std::vector<ParticlePair>& candidates) {
  scratch_.clear();
  scratch_.reserve(candidates.size());
  // Both lists are sorted by (i, j): one merge pass carries the history over.
  std::size_t old = 0;
  for (const ParticlePair& c : candidates) {
    PairContact e{c.i, c.j, {}};
    while (old < pairs_.size() && (pairs_[old].i < c.i || (pairs_[old].i == c.i && pairs_[old].j < c.j))) ++old;
    if (old < pairs_.size() && pairs_[old].i == c.i && pairs_[old].j == c.j) e.state = pairs_[old].state;
    scratch_.push_back(e);
  }
  pairs_.swap(scratch_);
}

void ContactTable::save(CheckpointWriter& out) const {
  out.section("CONT");
  out.put(pairs_), out.put(wall_), out.put(walls_);
}

void ContactTable::restore(CheckpointReader& in) {
  in.section("CONT");
  const std::size_t wall_entries = wall_.size();
  in.get(pairs_), in.get(wall_), in.get(walls_);
  if (wall_.size() != wall_entries) in.fail("its particle–wall contact table does not fit the run's scene");
}

}  // namespace sprat
