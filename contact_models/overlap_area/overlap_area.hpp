#pragma once
// Contact law A, normal part (the paper's, after Tillemans & Herrmann 1995):
// elastic normal force f_n = k_n A / L_c from the overlap area A, applied at
// the overlap centroid, along the normal of the contact line.
//
// The paper writes "L_c = 1/2(1/R_i + 1/R_j)", which has units of 1/length.
// sprat reads it as 1/L_c = ½ (1/R_i + 1/R_j), i.e. L_c = 2 R_i R_j/(R_i+R_j),
// R the radius of the disk of equal area, so f_n is a force; `lc_factor`
// scales L_c for those who read it otherwise. Against a wall R_j = ∞ and
// L_c = 2 R_i.
#include "contact_models/contact.hpp"

namespace sprat {

struct OverlapAreaSettings {
  double k_n = 1.6e8;  // N/m
  double lc_factor = 1.0;
};

class OverlapAreaNormal {
 public:
  // f_n has no potential: the ledger integrates its work instead.
  static constexpr bool kNeedsWork = true;
  explicit OverlapAreaNormal(OverlapAreaSettings s) : s_(s) {}

  // One contact point per touching pair (feature 0).
  template <class Other, class Emit>
  void points(const Body& i, const Other& j, Emit&& emit) const {
    ContactPoint g;
    if (geometry(i, j, g)) emit(g);
  }
  bool geometry(const Body& i, const Body& j, ContactPoint& g) const;
  bool geometry(const Body& i, const WallBody& w, ContactPoint& g) const;
  // A lower bound on the distance between the two polygons (0 when they may
  // touch): see geometry/separation.hpp.
  double separation_bound(const Body& i, const Body& j) const;
  double characteristic_length(double ri, double rj) const { return s_.lc_factor * 2 * ri * rj / (ri + rj); }
  double k_n() const { return s_.k_n; }

 private:
  OverlapAreaSettings s_;
};

}  // namespace sprat
