#pragma once
// A candidate pair of particles, as every broad phase reports it, and the
// test that makes one.
#include <cstdint>

#include "system/particles.hpp"

namespace sprat {

struct ParticlePair {
  std::uint32_t i, j;  // i < j
  friend bool operator<(const ParticlePair& a, const ParticlePair& b) {
    return a.i != b.i ? a.i < b.i : a.j < b.j;
  }
  friend bool operator==(const ParticlePair&, const ParticlePair&) = default;
};

// Bounding circles within `skin` of each other: |x_a − x_b| < R_a + R_b + skin.
// Every backend keeps exactly these pairs, with this one expression.
inline bool within_skin(const Particles& p, std::uint32_t a, std::uint32_t b, double skin) {
  const double reach = p.bounding_radius(a) + p.bounding_radius(b) + skin;
  return (p.position[a] - p.position[b]).squaredNorm() < reach * reach;
}

}  // namespace sprat
