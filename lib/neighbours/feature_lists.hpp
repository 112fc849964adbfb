#pragma once
// Feature-level neighbour lists (law B): for each candidate pair of the
// contact table, the features of the pair (vertex–edge pairs) that were
// closer than the law's reach plus the skin at the last rebuild.
//
// Why it is exact: the Verlet list with `bound_rotation` rebuilds before any
// vertex or core point has moved more than half the skin (translation plus
// core reach × rotation), so a vertex–edge distance shrinks by less than
// the skin between rebuilds, and a pair not listed cannot come within
// reach. The law then tests only the listed pairs (usually 0–4 per body
// pair) instead of every vertex against every edge both ways (≈ 70 for two
// hexagons), with the scan's own tests, so the points and their bits are the
// same (tests/test_feature_lists.cpp).
//
// Storage: one flat array of items, the pairs' ranges as offsets (CSR),
// rebuilt with the contact table; no allocation once warm.
#include <cstdint>
#include <span>
#include <vector>

#include "system/contact_table.hpp"

namespace sprat {

class FeatureLists {
 public:
  using Item = std::uint16_t;

  // Lists for every pair of `pairs` (table order): law.near_features(body(i),
  // body(j), margin, add) for each.
  template <class Normal, class BodyOf>
  void build(const Normal& law, std::span<const PairContact> pairs, BodyOf&& body, double margin) {
    items_.clear();
    start_.resize(pairs.size() + 1);
    start_[0] = 0;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      law.near_features(body(pairs[p].i), body(pairs[p].j), margin, [&](Item f) { items_.push_back(f); });
      start_[p + 1] = static_cast<std::uint32_t>(items_.size());
    }
    // Headroom for lists that grow a little (a larger skin, more contacts):
    // no allocation once warm.
    if (items_.capacity() < items_.size() + items_.size() / 8) items_.reserve(items_.size() + items_.size() / 4);
  }

  std::span<const Item> of(std::size_t pair) const {
    return std::span(items_).subspan(start_[pair], start_[pair + 1] - start_[pair]);
  }
  std::size_t pairs() const { return start_.empty() ? 0 : start_.size() - 1; }
  std::size_t items() const { return items_.size(); }

 private:
  std::vector<std::uint32_t> start_;
  std::vector<Item> items_;
};

}  // namespace sprat
