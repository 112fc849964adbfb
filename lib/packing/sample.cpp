#include "packing/sample.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include "geometry/polygon.hpp"
#include "packing/voronoi.hpp"

namespace sprat {

namespace {

// The convex CCW polygon `cell` eroded by r: the intersection of the
// half-planes n_k·x ≤ n_k·p_k − r (each edge moved inward by r), clipped one
// half-plane at a time (Sutherland–Hodgman; O(n²), n ≤ 32, once per cell).
// Edges that vanish drop out with their vertices; near-coincident vertices
// left by the clipping are merged. Empty (or degenerate) when the cell
// erodes away.
std::vector<Vec2> erode(const std::vector<Vec2>& cell, double r) {
  const std::size_t n = cell.size();
  double scale = 0;
  for (const Vec2& p : cell) scale = std::max(scale, (p - cell[0]).norm());
  std::vector<Vec2> poly = cell, next;
  for (std::size_t k = 0; k < n && !poly.empty(); ++k) {
    const Vec2 e = cell[(k + 1) % n] - cell[k];
    const Vec2 out = Vec2(e.y(), -e.x()) / e.norm();
    const double limit = out.dot(cell[k]) - r;
    next.clear();
    for (std::size_t a = 0, m = poly.size(); a < m; ++a) {
      const Vec2& p = poly[a];
      const Vec2& q = poly[(a + 1) % m];
      const double sp = out.dot(p) - limit, sq = out.dot(q) - limit;
      if (sp <= 0) next.push_back(p);
      if ((sp < 0 && sq > 0) || (sp > 0 && sq < 0)) next.emplace_back(p + (sp / (sp - sq)) * (q - p));
    }
    poly.swap(next);
  }
  next.clear();
  for (const Vec2& p : poly)
    if (next.empty() || (p - next.back()).norm() > 1e-12 * scale) next.push_back(p);
  while (next.size() > 1 && (next.front() - next.back()).norm() <= 1e-12 * scale) next.pop_back();
  if (next.size() < 3 || !(signed_area(next) > 1e-12 * scale * scale)) next.clear();
  return next;
}

}  // namespace

std::vector<ParticleSpec> voronoi_sample(const SampleSettings& s) {
  VoronoiSettings v;
  v.cells_x = s.cells_x;
  v.cells_y = s.cells_y;
  v.cell_size = s.cell_size;
  v.seed = s.seed;
  v.jitter = s.jitter;
  std::vector<ParticleSpec> out;
  for (const VoronoiCell& cell : periodic_voronoi(v)) {
    const Vec2 c = area_centroid(cell.vertices);
    const Vec2 shift = (s.spacing - 1.0) * c;
    ParticleSpec p;
    p.radius = s.radius;
    const std::vector<Vec2> core = s.radius > 0 ? erode(cell.vertices, s.radius) : cell.vertices;
    if (core.empty())
      throw SceneError(fmt::format("[sample] radius = {} erodes Voronoi cell {} (area {}) away; use a smaller radius",
                                   s.radius, out.size(), signed_area(cell.vertices)));
    for (const Vec2& x : core) p.vertices.emplace_back(x + shift);
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<ParticleSpec> scene_particles(const Scene& scene) {
  if (!scene.particles.empty() || !scene.sample) return scene.particles;
  try {
    return voronoi_sample(*scene.sample);
  } catch (const SceneError& e) {
    throw SceneError(fmt::format("{}:{}: {}", scene.source, scene.sample->line, e.what()));
  }
}

std::array<double, 4> enclosing_walls(const std::vector<ParticleSpec>& particles, double margin) {
  double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x;
  double hi_x = -lo_x, hi_y = -lo_x;
  double area = 0;
  for (const ParticleSpec& p : particles) {
    const double r = p.radius;  // spheropolygons reach r beyond their core
    for (const Vec2& x : p.vertices) {
      lo_x = std::min(lo_x, x.x() - r), hi_x = std::max(hi_x, x.x() + r);
      lo_y = std::min(lo_y, x.y() - r), hi_y = std::max(hi_y, x.y() + r);
    }
    // Swept area A + r L + π r² (L: the closed loop, 2ℓ for a stadium).
    double perimeter = 0;
    for (std::size_t k = 0, n = p.vertices.size(); k < n && r > 0; ++k)
      perimeter += (p.vertices[(k + 1) % n] - p.vertices[k]).norm();
    area += std::abs(signed_area(p.vertices)) + r * perimeter + std::numbers::pi * r * r;
  }
  const double diameter = particles.empty() ? 0.0 : 2 * std::sqrt(area / static_cast<double>(particles.size()) / std::numbers::pi);
  const double gap = margin * diameter;
  return {lo_x - gap, hi_x + gap, lo_y - gap, hi_y + gap};
}

}  // namespace sprat
