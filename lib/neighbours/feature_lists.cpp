#include "neighbours/feature_lists.hpp"

#include <algorithm>
#include <stdexcept>

namespace sprat {

// Walks the table from pair 0, each step taking the part that starts where
// the last one ended (a few parts: no sort, no allocation), and shifts its
// offsets by the items before it.
void FeatureLists::join() {
  const std::size_t pair_count = start_.size() - 1;
  std::size_t total = 0;
  for (int k = 0; k < used_parts_; ++k) total += parts_[static_cast<std::size_t>(k)].items.size();
  reserve_headroom(items_, total);
  items_.resize(total);
  start_[0] = 0;
  std::size_t pos = 0, base = 0;
  while (pos < pair_count) {
    const Part* next = nullptr;
    for (int k = 0; k < used_parts_ && next == nullptr; ++k) {
      const Part& part = parts_[static_cast<std::size_t>(k)];
      if (part.first == pos && part.end > pos) next = &part;
    }
    if (next == nullptr) throw std::logic_error("FeatureLists::join: the parts do not cover the table");
    std::copy(next->items.begin(), next->items.end(), items_.begin() + static_cast<std::ptrdiff_t>(base));
    for (std::size_t p = next->first; p < next->end; ++p) start_[p + 1] += static_cast<std::uint32_t>(base);
    base += next->items.size();
    pos = next->end;
  }
}

}  // namespace sprat
