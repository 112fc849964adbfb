#pragma once
// Broad phase, second backend: FCL's dynamic AABB tree over the particles'
// bounding circles (issue 7: the cell list's alternative for very
// polydisperse samples, where a cell sized for the largest grain holds
// hundreds of small ones and the cell list tests every pair of them).
//
// Each particle is an FCL sphere of radius R_i + skin/2 (a hair more, so
// that FCL's rounded boxes never miss a pair the exact test keeps) at
// (x_i, y_i, 0); the tree's self-collision reports the pairs whose boxes
// overlap, and the same test as the cell list's, |x_i − x_j| < R_i + R_j +
// skin, keeps the candidates: both backends give the same pairs, so the
// choice never changes a bit. The tree is built once per particle count and
// refitted (FCL's update) at later builds. FCL hides behind this class: only
// aabb_tree.cpp includes it.
#include <memory>
#include <vector>

#include "neighbours/particle_pair.hpp"
#include "system/particles.hpp"

namespace sprat {

class AabbTree {
 public:
  AabbTree();
  ~AabbTree();
  // A copy starts without a tree (it is rebuilt at its first use).
  AabbTree(const AabbTree&);
  AabbTree& operator=(const AabbTree&);
  AabbTree(AabbTree&&) noexcept;
  AabbTree& operator=(AabbTree&&) noexcept;

  // Appends every pair i < j with |x_i − x_j| < R_i + R_j + skin, in no
  // particular order.
  void find_pairs(const Particles& p, double skin, std::vector<ParticlePair>& pairs);

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace sprat
