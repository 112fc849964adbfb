#include "system/contact_table.hpp"

namespace sprat {

void ContactTable::rebuild(const std::vector<ParticlePair>& candidates) {
  scratch_.clear();
  // Headroom: the two buffers swap at every rebuild, and a table whose size
  // wobbles must not reallocate each time (no allocation once warm).
  if (scratch_.capacity() < candidates.size()) scratch_.reserve(candidates.size() + candidates.size() / 4);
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

}  // namespace sprat
