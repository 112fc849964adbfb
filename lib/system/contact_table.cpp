#include "system/contact_table.hpp"

#include "io/checkpoint.hpp"

namespace sprat {

void ContactTable::rebuild(const std::vector<ParticlePair>& candidates, std::size_t particles) {
  scratch_.clear();
  clearance_scratch_.clear();
  // Headroom: the two buffers swap at every rebuild, and a table whose size
  // wobbles must not reallocate each time (no allocation once warm).
  if (scratch_.capacity() < candidates.size()) scratch_.reserve(candidates.size() + candidates.size() / 4);
  if (clearance_scratch_.capacity() < candidates.size())  // apart: a restore sizes clearance_ alone
    clearance_scratch_.reserve(candidates.size() + candidates.size() / 4);
  // Both lists are sorted by (i, j): one merge pass carries the history over.
  std::size_t old = 0;
  // Each entry is built in place, copied whole or zeroed once (a pair's
  // entry is 464 B: built aside and copied in, it was written twice).
  for (const ParticlePair& c : candidates) {
    while (old < pairs_.size() && (pairs_[old].i < c.i || (pairs_[old].i == c.i && pairs_[old].j < c.j))) ++old;
    if (old < pairs_.size() && pairs_[old].i == c.i && pairs_[old].j == c.j) {
      scratch_.push_back(pairs_[old]);
      clearance_scratch_.push_back(clearance_[old]);  // still true: the travel is never reset
    } else {
      PairContact& e = scratch_.emplace_back();
      e.i = c.i, e.j = c.j;
      clearance_scratch_.push_back(0);
    }
  }
  pairs_.swap(scratch_);
  clearance_.swap(clearance_scratch_);
  index_particles(particles);
}

// Counting sort of the entries by j (stable: table order within each j), and
// the start of each i's range (the table is sorted by i). Members: no
// allocation once warm.
void ContactTable::index_particles(std::size_t particles) {
  as_j_start_.assign(particles + 1, 0);
  as_i_start_.assign(particles + 1, 0);
  for (const PairContact& c : pairs_) ++as_j_start_[c.j + 1], ++as_i_start_[c.i + 1];
  for (std::size_t x = 0; x < particles; ++x) {
    as_j_start_[x + 1] += as_j_start_[x];
    as_i_start_[x + 1] += as_i_start_[x];
  }
  as_j_.resize(pairs_.size());
  fill_.assign(as_j_start_.begin(), as_j_start_.end() - 1);
  for (std::size_t k = 0; k < pairs_.size(); ++k) as_j_[fill_[pairs_[k].j]++] = static_cast<std::uint32_t>(k);
}

void ContactTable::save(CheckpointWriter& out) const {
  out.section("CONT");
  out.put(pairs_), out.put(wall_), out.put(walls_);
}

void ContactTable::restore(CheckpointReader& in, std::size_t particles) {
  in.section("CONT");
  const std::size_t wall_entries = wall_.size();
  const int walls = walls_;
  in.get(pairs_), in.get(wall_), in.get(walls_);
  if (wall_.size() != wall_entries || walls_ != walls) in.fail("its particle–wall contact table does not fit the run's scene");
  auto springs_ok = [](const ContactState& s) { return s.springs >= 0 && s.springs <= ContactState::kMaxSprings; };
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const PairContact& c = pairs_[k];
    const bool ordered = k == 0 || pairs_[k - 1].i < c.i || (pairs_[k - 1].i == c.i && pairs_[k - 1].j < c.j);
    if (!(c.i < c.j && c.j < particles && ordered && springs_ok(c.state)))
      in.fail("its contact table is inconsistent (pair indices, order or spring counts)");
  }
  for (const ContactState& s : wall_)
    if (!springs_ok(s)) in.fail("its particle–wall contact table has an impossible spring count");
  clearance_.assign(pairs_.size(), 0);  // the travel it was certified against is gone
  index_particles(particles);
}

}  // namespace sprat
