#include "system/particles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/separation.hpp"
#include "geometry/sincos.hpp"
#include "io/checkpoint.hpp"

namespace sprat {

// Both shapes give their mass properties about their own centroid, which
// becomes the particle's position.
template <class Shape>
std::size_t Particles::add_shape(const Shape& shape, double density, double sweep_radius) {
  const double m = density * shape.area();
  const double inertia = density * shape.polar_moment();
  position.push_back(shape.origin());
  velocity.emplace_back(Vec2::Zero());
  force.emplace_back(Vec2::Zero());
  angle.push_back(0.0);
  angular_velocity.push_back(0.0);
  torque.push_back(0.0);
  mass_.push_back(m);
  inverse_mass_.push_back(1.0 / m);
  inertia_.push_back(inertia);
  inverse_inertia_.push_back(1.0 / inertia);
  area_.push_back(shape.area());
  equal_area_radius_.push_back(shape.equal_area_radius());
  bounding_radius_.push_back(shape.bounding_radius());
  sweep_radius_.push_back(sweep_radius);
  max_bounding_radius_ = std::max(max_bounding_radius_, shape.bounding_radius());
  double reach = 0;
  for (const Vec2& v : shape.vertices()) {
    body_vertices_.push_back(v);
    reach = std::max(reach, v.norm());
  }
  core_reach_.push_back(reach);
  travel_.push_back(sweep_radius > 0 ? std::numeric_limits<double>::infinity() : 0.0);
  offset_.push_back(body_vertices_.size());
  world_vertices_.resize(body_vertices_.size(), Vec2::Zero());  // Eigen leaves a Vec2 unset; the travel reads them
  lane_offset_.push_back(lane_offset_.back() + (sweep_radius > 0 ? 0 : lane_count(shape.vertices().size())));
  lane_x_.resize(lane_offset_.back()), lane_y_.resize(lane_offset_.back());
  box_.emplace_back();
  orientation_.emplace_back(1.0, 0.0);
  world_tangents_.resize(body_vertices_.size(), Vec2::Zero());
  body_tangents_.resize(body_vertices_.size(), Vec2::Zero());
  edge_lengths_.resize(body_vertices_.size());
  const std::size_t first = offset_[size() - 1];
  edge_frames(body_vertices(size() - 1), body_tangents_.data() + first, edge_lengths_.data() + first);
  return size() - 1;
}

std::size_t Particles::add(const ConvexPolygon& shape, double density) { return add_shape(shape, density, 0.0); }

std::size_t Particles::add(const Spheropolygon& shape, double density) {
  return add_shape(shape, density, shape.radius());
}

// The rotations' cosines and sines come four particles at a time
// (sincos_group: the same bits however [first, end) is cut).
void Particles::update_world_vertices(std::size_t first, std::size_t end) {
  double cosines[sincos_width], sines[sincos_width];
  for (std::size_t i = first; i < end; ++i) {
    const std::size_t lane = (i - first) % sincos_width;
    if (lane == 0) sincos_group(angle.data() + i, std::min(sincos_width, end - i), cosines, sines);
    const double c = cosines[lane], s = sines[lane];
    orientation_[i] = {c, s};
    const Vec2 x = position[i];
    // Through local pointers and bounds: a store through a vector's element
    // could alias the vectors' own members, so GCC reloaded five of them
    // for every vertex. The rotation is spelt out (rotate_fused): with the
    // loop then open to the vectoriser, its bits must not depend on which
    // code GCC picks. (Taken per particle on purpose: hoisted above the
    // particle loop, law B at 6,400 grains ran 1.3–1.8 % slower, session 26.)
    const std::size_t first_vertex = offset_[i], end_vertex = offset_[i + 1];
    const Vec2* body = body_vertices_.data();
    Vec2* world = world_vertices_.data();
    if (sweep_radius_[i] > 0) {  // law B: the edge tangents turned too (no root, no division)
      const Vec2* body_tangent = body_tangents_.data();
      Vec2* world_tangent = world_tangents_.data();
      for (std::size_t k = first_vertex; k < end_vertex; ++k) {
        world[k] = x + rotate_fused(body[k], c, s);
        world_tangent[k] = rotate_fused(body_tangent[k], c, s);
      }
    } else {  // law A: the coordinate arrays and box of intersect_convex, the travel too
      // The largest |Δx| plus the largest |Δy| of the vertices (≥ each
      // one's distance moved; the distance itself needed a root per
      // particle: 3 % of a Table-1 step; both maxima in one vector max).
      Vec2 most = Vec2::Zero();
      for (std::size_t k = first_vertex; k < end_vertex; ++k) {
        const Vec2 w = x + rotate_fused(body[k], c, s);
        most = most.cwiseMax((w - world[k]).cwiseAbs());
        world[k] = w;
      }
      const double moved = most.x() + most.y();
      // 1 + 2⁻⁴⁰ covers the rounding of the differences and their sum; a
      // vertex that is not finite (max drops NaN) has moved without bound.
      const bool finite = std::isfinite(x.x()) && std::isfinite(x.y()) && std::isfinite(c) && std::isfinite(s);
      travel_[i] = finite ? add_rounded_up(travel_[i], moved * (1 + 0x1p-40)) : std::numeric_limits<double>::infinity();
      const VertexLanes lanes =
          make_vertex_lanes(world_vertices(i), lane_x_.data() + lane_offset_[i], lane_y_.data() + lane_offset_[i]);
      box_[i] = {lanes.lo, lanes.hi};
    }
  }
}

double Particles::kinetic_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < size(); ++i)
    e += 0.5 * (mass_[i] * velocity[i].squaredNorm() + inertia_[i] * angular_velocity[i] * angular_velocity[i]);
  return e;
}

double Particles::total_area() const {
  double a = 0;
  for (double x : area_) a += x;
  return a;
}

double Particles::min_mass() const {
  return mass_.empty() ? 0.0 : *std::min_element(mass_.begin(), mass_.end());
}

double Particles::mean_mass() const {
  double m = 0;
  for (double x : mass_) m += x;
  return mass_.empty() ? 0.0 : m / static_cast<double>(mass_.size());
}

void Particles::save(CheckpointWriter& out) const {
  out.section("PART");
  out.put<std::uint64_t>(shape_fingerprint());
  out.put(position), out.put(velocity), out.put(force);
  out.put(angle), out.put(angular_velocity), out.put(torque);
}

void Particles::restore(CheckpointReader& in) {
  in.section("PART");
  if (in.get<std::uint64_t>() != shape_fingerprint())
    in.fail("its particles' shapes or masses differ from those of the run's scene");
  in.get_exact(std::span(position), "particles"), in.get_exact(std::span(velocity), "particles");
  in.get_exact(std::span(force), "particles");
  in.get_exact(std::span(angle), "particles"), in.get_exact(std::span(angular_velocity), "particles");
  in.get_exact(std::span(torque), "particles");
  update_world_vertices();
}

std::uint64_t Particles::shape_fingerprint() const {
  auto bytes = [](const auto& v) {
    return std::span(reinterpret_cast<const unsigned char*>(v.data()), v.size() * sizeof(v[0]));
  };
  std::uint64_t h = fnv1a(bytes(mass_));
  h = fnv1a(bytes(inertia_), h);
  h = fnv1a(bytes(sweep_radius_), h);
  return fnv1a(bytes(body_vertices_), h);
}

}  // namespace sprat
