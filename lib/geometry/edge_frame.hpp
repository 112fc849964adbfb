#pragma once
// World-frame edge data of a convex core, cached once per step per particle
// (Particles::update_world_vertices) so that contact law B's vertex–edge
// tests read them instead of recomputing them for every pair and direction.
// Kept as two arrays (EdgeFrames): the tangents turn with the body every
// step, the lengths never change, so a step rewrites 16 B an edge, not 32
// (Eigen pads a Vec2 and a double to 32 B).
//
// Edge k runs from vertex k to vertex k + 1 (mod n) of a core with n ≥ 3
// vertices; a 2-vertex core (stadium) has the one edge 0 → 1; a disk has
// none (edge_count). For a counter-clockwise core the outward normal of an
// edge is the tangent turned by −90°: outward(f) = (t_y, −t_x).
#include <cmath>
#include <cstddef>
#include <span>

#include "geometry/vec.hpp"

namespace sprat {

struct EdgeFrame {
  Vec2 tangent = Vec2::Zero();  // unit, along the edge (zero for a zero-length edge)
  double length = 0;            // |edge|
};

// A core's edge frames: edge e is (tangent[e], length[e]); null arrays for
// a core without them.
struct EdgeFrames {
  const Vec2* tangent = nullptr;
  const double* length = nullptr;
  EdgeFrame operator[](std::size_t e) const { return {tangent[e], length[e]}; }
};

// Number of edges of a core with n vertices (the convention above).
inline constexpr std::size_t edge_count(std::size_t n) { return n >= 3 ? n : (n == 2 ? 1 : 0); }

// Outward unit normal of the edge (CCW core).
inline Vec2 outward(const EdgeFrame& f) { return {f.tangent.y(), -f.tangent.x()}; }

// Fills tangent[0 .. edge_count(v.size())) and length[…] from the vertices
// v; each must hold that many. One root and one division per edge.
inline void edge_frames(std::span<const Vec2> v, Vec2* tangent, double* length) {
  const std::size_t n = v.size(), edges = edge_count(n);
  for (std::size_t e = 0; e < edges; ++e) {
    const Vec2 d = v[e + 1 == n ? 0 : e + 1] - v[e];
    length[e] = d.norm();
    tangent[e] = length[e] > 0 ? Vec2(d / length[e]) : Vec2::Zero();
  }
}

}  // namespace sprat
