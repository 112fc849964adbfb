#pragma once
// Sample preparation, geometric part: a Voronoi sample turned into particles
// that do not overlap, and the box that encloses them.
#include <array>
#include <vector>

#include "io/scene.hpp"

namespace sprat {

// Voronoi cells of the periodic tessellation, each kept whole, with their
// centroids scaled apart by `spacing` (> 1). Any two Voronoi cells lie on
// opposite sides of their generators' bisector, and scaling the centroids
// moves each pair apart along a direction with a positive component across
// that line — so the cells no longer touch, whatever their shapes.
// With s.radius = r > 0 (law B) each cell is eroded by r (every edge moved
// inward by r, edges that vanish dropped) and the particle is that core
// swept by r: core ⊕ D_r is the cell with its corners rounded (the
// morphological opening, contained in the cell), so the same cell shapes
// exist for both laws. A cell that erodes away is a SceneError.
std::vector<ParticleSpec> voronoi_sample(const SampleSettings& s);
// The scene's particles: its [[particle]] entries, else its [sample]'s, a
// SceneError then naming the scene file and the line of the radius key.
std::vector<ParticleSpec> scene_particles(const Scene& scene);

// {left, right, bottom, top} of a box around all vertices with a margin of
// `margin` × the mean equal-area diameter.
std::array<double, 4> enclosing_walls(const std::vector<ParticleSpec>& particles, double margin = 0.01);

}  // namespace sprat
