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
// rebuilt with the contact table (on threads: see begin); no allocation once
// warm.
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
    begin(pairs.size(), 1);
    build_part(0, law, pairs, 0, pairs.size(), body, margin);
    join();
  }

  // The same in parts, each on its own thread (the near_features calls are
  // most of a law-B rebuild, which the other thread otherwise waits for):
  // begin (one thread), then build_part for disjoint ranges of pairs that
  // cover the table (any thread each, concurrently), then join (one thread,
  // after every part). The lists, and so the bits, are those of build.
  void begin(std::size_t pair_count, int parts) {
    start_.resize(pair_count + 1);
    if (parts_.size() < static_cast<std::size_t>(parts)) parts_.resize(static_cast<std::size_t>(parts));
    used_parts_ = parts;
    for (int k = 0; k < parts; ++k) parts_[static_cast<std::size_t>(k)].first = parts_[static_cast<std::size_t>(k)].end = 0;
  }
  // Pairs [first, end) into part `part`; start_[p + 1] holds p's end within
  // the part until join.
  template <class Normal, class BodyOf>
  void build_part(int part, const Normal& law, std::span<const PairContact> pairs, std::size_t first, std::size_t end,
                  BodyOf&& body, double margin) {
    Part& out = parts_[static_cast<std::size_t>(part)];
    out.first = first, out.end = end;
    out.items.clear();
    for (std::size_t p = first; p < end; ++p) {
      law.near_features(body(pairs[p].i), body(pairs[p].j), margin, [&](Item f) { out.items.push_back(f); });
      start_[p + 1] = static_cast<std::uint32_t>(out.items.size());
    }
    reserve_headroom(out.items, out.items.size());
  }
  // The parts, in table order, into one array.
  void join();

  std::span<const Item> of(std::size_t pair) const {
    return std::span(items_).subspan(start_[pair], start_[pair + 1] - start_[pair]);
  }
  std::size_t pairs() const { return start_.empty() ? 0 : start_.size() - 1; }
  std::size_t items() const { return items_.size(); }

 private:
  struct Part {
    std::size_t first = 0, end = 0;  // its pairs
    std::vector<Item> items;
  };
  // Headroom for lists that grow a little (a larger skin, more contacts): no
  // allocation once warm.
  static void reserve_headroom(std::vector<Item>& v, std::size_t size) {
    if (v.capacity() < size + size / 8) v.reserve(size + size / 4);
  }

  std::vector<std::uint32_t> start_;
  std::vector<Item> items_;
  std::vector<Part> parts_;
  int used_parts_ = 0;
};

}  // namespace sprat
