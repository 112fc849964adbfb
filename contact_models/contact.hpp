#pragma once
// Vocabulary shared by every contact law: what a law sees of a body, what the
// normal part of a law finds at each contact point, and the energy flows it
// reports to the ledger.
#include <cstdint>
#include <span>

#include "geometry/clipping.hpp"
#include "geometry/edge_frame.hpp"
#include "geometry/vec.hpp"
#include "system/contact_table.hpp"

namespace sprat {

// A particle as the contact laws see it (world frame).
struct Body {
  std::span<const Vec2> vertices;
  Vec2 position;
  Vec2 orientation;  // (cos θ, sin θ) of the body's angle θ
  Vec2 velocity;
  double angular_velocity;
  double mass;
  double equal_area_radius;
  double radius;  // sweep radius (spheropolygons; 0 for law A)
  // Cached per step by Particles (law B): the world-frame edge frames and the
  // largest vertex distance from the position. A body built without them
  // (null arrays, negative reach) has them computed per pair.
  EdgeFrames edges = {};
  double core_reach = -1;
  // Cached per step by Particles (law A): the vertices as intersect_convex's
  // coordinate arrays and box; null arrays: made per pair.
  VertexLanes lanes = {};
  // From Particles: the radius of a circle about the position that holds
  // the body (the pair loop's first test reads it here, beside the
  // position, instead of from an array of its own: one memory stream fewer
  // per pair, law B 2–3 % faster at 25,600 grains).
  double bounding_radius = 0;
};

// A wall: its material is the half-plane {x : inward·x ≤ offset}; it moves
// along its normal.
struct WallBody {
  Vec2 inward;    // unit normal pointing from the wall into the box
  double offset;
  Vec2 velocity;
  Vec2 displacement;  // of the wall since t = 0 (its "body frame" for anchors)
  double mass;        // +inf for a fixed wall
};

// One contact point found by a law's normal part.
struct ContactPoint {
  std::uint32_t feature = 0;   // names the point within its pair (its spring's key)
  Vec2 point = Vec2::Zero();   // point of application
  Vec2 normal = Vec2::Zero();  // unit, from body i (first) to body j (second)
  double overlap = 0;          // overlap measure (area for law A, depth for law B)
  double fn = 0;               // elastic normal force magnitude, ≥ 0
  double energy = 0;           // elastic potential of the point (laws with a potential)
  // Which smooth piece of its force law the point is on (law B: the foot of
  // the perpendicular inside the edge, or beyond either end); a change is a
  // contact event for World's event restarts.
  std::uint8_t branch = 0;
};

// Energy flows of one force evaluation, summed over contacts (J per step).
struct EnergyFlows {
  double normal_work = 0;    // work of the elastic normal forces on the relative motion (law A's stored energy)
  double damping = 0;        // dissipated by viscous damping (≥ 0)
  double sliding = 0;        // dissipated by Coulomb sliding (≥ 0)
  double normal_energy = 0;  // elastic potential of the points at this evaluation (laws with a potential)
  double tangential_energy = 0;  // ½ k_t ξ² of the springs at this evaluation
};

// Stiffness and friction of a tangential spring (every tangential part).
struct SpringSettings {
  double k_t = 0.528e8;  // N/m
  double mu = 0.25;
};

// What a tangential part needs to know of one contact point this step.
struct TangentialInput {
  Vec2 point, tangent;
  double v_t;  // tangential velocity of j relative to i at the point
  double fn;   // elastic normal force
  double dt;
};

struct TangentialOutput {
  double force = 0;  // spring force on j along t
  bool sliding = false;
  double slip_dissipation = 0;  // J this step
};

// The continuous-time form of a tangential part, for adaptive integrators
// (CVODE), which evaluate the forces at trial states and must not change the
// contact table. Within an event interval the force is capped at μ f_n but
// nothing slides: the elongation runs on, and the world applies the Coulomb
// rule (and books its dissipation) at the interval's end, as a fixed step
// does at the step's end. That keeps the right-hand side continuous (a
// switch to dξ/dt = 0 at the cap chatters along the moving cap and stalls
// the solver).
struct TangentialRate {
  double force = 0;   // spring force on j along t
  double dxi_dt = 0;  // rate of the elongation (parts whose ξ is an ODE state)
};

inline double effective_mass(double mi, double mj) { return 1.0 / (1.0 / mi + 1.0 / mj); }

}  // namespace sprat
