#pragma once
// Anchored tangential spring (after McNamara, García-Rojo & Herrmann, Phys.
// Rev. E 77, 031304, 2008; DESIGN §1.4). The incremental Cundall–Strack
// spring integrates v_t Δt, so its stored energy depends on the path taken
// (a closed loop of relative motion can leave it charged: ratcheting without
// sliding). Here the spring is instead the separation of two material points,
// one fixed in each body, that were together when the contact started:
//
//   start:  A_i = R(−θ_i)(p − x_i),  A_j = R(−θ_j)(p − x_j)   (wall: p − D_w)
//   step:   a_i = x_i + R(θ_i) A_i,  a_j = x_j + R(θ_j) A_j    (wall: A + D_w)
//           ξ = (a_j − a_i)·t,  force on j along t: −k_t ξ
//   Coulomb: if k_t|ξ| > μ f_n, slip = ξ − sign(ξ) μ f_n / k_t;
//           a_i += ½ slip t, a_j −= ½ slip t (written back in body frames),
//           so that |k_t ξ| = μ f_n exactly; dissipation μ f_n |slip|.
//
// While the contact sticks, ξ (hence ½ k_t ξ²) is a function of the current
// configuration only. The anchors move symmetrically on slip: the midpoint
// of the two material points stays put (near the contact point), and the
// result does not depend on which body the pair lists first (i < j by index).
// Limits: only the part of a_j − a_i along t is a spring; the normal part is
// left free (it follows the overlap). The force −k_t ξ t is not the exact
// gradient of ½ k_t ξ² (t turns with the configuration), so the energy
// stored is path independent but its work over a loop need not vanish.
//
// Continuous form (adaptive integrators): ξ is a function of the
// configuration, so no ODE state; the force is capped, and the anchors move
// at the end of the event interval (TangentialRate).
#include <algorithm>
#include <cmath>

#include "contact_models/contact.hpp"

namespace sprat {

class AnchoredSpring {
 public:
  static constexpr bool kHasHistory = true;
  static constexpr bool kSpringInState = false;  // ξ follows from the anchors
  explicit AnchoredSpring(SpringSettings s) : s_(s) {}

  template <class Other>
  void start(Spring& s, const Body& i, const Other& j, const Vec2& point) const {
    s.anchor_i = Frame(i).to_body(point);
    s.anchor_j = Frame(j).to_body(point);
    s.xi = 0;
  }

  template <class Other>
  TangentialOutput force(Spring& s, const Body& i, const Other& j, const TangentialInput& in) const {
    TangentialOutput out;
    const Frame fi(i), fj(j);
    // A spring restored without anchors (a sample prepared with another
    // tangential model stores only ξ; a real anchor never sits at both
    // centroids): anchor it about the point so that it keeps its ξ.
    if (s.anchor_i.isZero(0) && s.anchor_j.isZero(0)) {
      s.anchor_i = fi.to_body(in.point - 0.5 * s.xi * in.tangent);
      s.anchor_j = fj.to_body(in.point + 0.5 * s.xi * in.tangent);
    }
    const Vec2 ai = fi.to_world(s.anchor_i), aj = fj.to_world(s.anchor_j);
    double xi = (aj - ai).dot(in.tangent);
    const double cap = s_.mu * in.fn / s_.k_t;
    if (std::abs(xi) > cap) {
      const double slip = xi - std::copysign(cap, xi);
      const Vec2 half = 0.5 * slip * in.tangent;
      s.anchor_i += fi.to_body_direction(half);
      s.anchor_j -= fj.to_body_direction(half);
      out.sliding = true;
      out.slip_dissipation = s_.mu * in.fn * std::abs(slip);
      xi = std::copysign(cap, xi);
    }
    s.xi = xi;  // kept for measurements and output
    out.force = -s_.k_t * xi;
    return out;
  }
  template <class Other>
  TangentialRate rate(const Spring& s, double, const Body& i, const Other& j, const TangentialInput& in) const {
    const Frame fi(i), fj(j);
    Vec2 anchor_i = s.anchor_i, anchor_j = s.anchor_j;
    if (anchor_i.isZero(0) && anchor_j.isZero(0)) {  // restored without anchors (see force)
      anchor_i = fi.to_body(in.point - 0.5 * s.xi * in.tangent);
      anchor_j = fj.to_body(in.point + 0.5 * s.xi * in.tangent);
    }
    const double xi = (fj.to_world(anchor_j) - fi.to_world(anchor_i)).dot(in.tangent);
    const double cap = s_.mu * in.fn / s_.k_t;
    return {-s_.k_t * std::clamp(xi, -cap, cap), 0.0};
  }
  double energy(const Spring& s) const { return 0.5 * s_.k_t * s.xi * s.xi; }

 private:
  // A body's rigid placement: world = origin + R(c, s)·body. A wall only
  // translates, so its frame is its displacement since t = 0.
  struct Frame {
    Vec2 origin;
    double c, s;
    explicit Frame(const Body& b) : origin(b.position), c(b.orientation.x()), s(b.orientation.y()) {}
    explicit Frame(const WallBody& w) : origin(w.displacement), c(1.0), s(0.0) {}
    Vec2 to_world(const Vec2& a) const { return origin + rotate(a, c, s); }
    Vec2 to_body(const Vec2& p) const { return rotate(Vec2(p - origin), c, -s); }
    Vec2 to_body_direction(const Vec2& d) const { return rotate(d, c, -s); }
  };

  SpringSettings s_;
};

}  // namespace sprat
