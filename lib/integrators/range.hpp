#pragma once
// Part of a block of degrees of freedom, for the fixed-step schemes' predict
// and correct (integrators/integrator.hpp).
#include <algorithm>
#include <cstddef>

namespace sprat {

// Entries [first, end) of a block: the threads share out a step's particles.
// The default is the whole block; end is clamped to the block's size.
struct Range {
  std::size_t first = 0, end = static_cast<std::size_t>(-1);
  std::size_t end_within(std::size_t size) const { return std::min(end, size); }
};

}  // namespace sprat
