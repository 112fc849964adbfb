#include "packing/voronoi.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Periodic_2_Delaunay_triangulation_2.h>
#include <CGAL/Periodic_2_Delaunay_triangulation_traits_2.h>
#include <CGAL/Periodic_2_triangulation_face_base_2.h>
#include <CGAL/Periodic_2_triangulation_vertex_base_2.h>
#include <CGAL/Triangulation_data_structure_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>
#include <numeric>
#include <utility>
#include <random>
#include <stdexcept>
#include <string>

#include "geometry/polygon.hpp"

namespace sprat {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Gt = CGAL::Periodic_2_Delaunay_triangulation_traits_2<K>;
// Vertex info: index of the generator (lattice order, replicas after the
// originals). Face info: index of the face's circumcentre.
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, Gt, CGAL::Periodic_2_triangulation_vertex_base_2<Gt>>;
using Fb = CGAL::Triangulation_face_base_with_info_2<int, Gt, CGAL::Periodic_2_triangulation_face_base_2<Gt>>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Pdt = CGAL::Periodic_2_Delaunay_triangulation_2<Gt, Tds>;

// [0, 1) from the top 53 bits: the same on every platform, unlike
// std::uniform_real_distribution.
double unit_uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Circumcentre of a, b, c, computed relative to a to keep the cancellation
// at the scale of the triangle rather than of the box.
Vec2 circumcentre(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 u = b - a, w = c - a;
  const double d = 2.0 * cross(u, w);
  const double uu = u.squaredNorm(), ww = w.squaredNorm();
  return a + Vec2{(w.y() * uu - u.y() * ww) / d, (u.x() * ww - w.x() * uu) / d};
}

void check_settings(const VoronoiSettings& s) {
  if (s.cells_x < 1 || s.cells_y < 1)
    throw std::invalid_argument("periodic_voronoi: cells_x and cells_y must be >= 1");
  if (!(s.cell_size > 0) || !std::isfinite(s.cell_size))
    throw std::invalid_argument("periodic_voronoi: cell_size must be positive and finite");
  // jitter > 1 would let generators leave their lattice cell and void the
  // bound on Delaunay edge lengths that the 1-sheeted covering relies on.
  if (!(s.jitter >= 0 && s.jitter <= 1))
    throw std::invalid_argument("periodic_voronoi: jitter must be in [0, 1]");
}

}  // namespace

// Algorithm:
//  1. Draw one generator per lattice cell (row-major, u then v per cell).
//  2. CGAL's periodic triangulation needs a square domain whose side is large
//     enough for its 1-sheeted covering (no Delaunay edge longer than
//     √0.166 ≈ 0.407 side). With one generator per cell every empty circle
//     has radius ≤ √2 ℓ (a larger one would contain a whole lattice cell),
//     so edges are ≤ 2√2 ℓ and a side of ≥ 8 ℓ always suffices. The domain
//     is therefore the smallest multiple of lcm(cells_x, cells_y) that is
//     ≥ 8 cells, tiled with periodic replicas of the generators; for the
//     usual ≥ 8×8 square lattice this is the box itself, with no replica.
//  3. Insert as a range (spatially sorted, starting from CGAL's dummy
//     points), return to the 1-sheeted covering if removing the dummies left
//     it 9-sheeted, and require it. Compute each face's circumcentre once, in
//     the face's own periodic frame (vertex point + offset × side).
//  4. Each original generator's cell: circulate its incident faces (CCW) and
//     translate each circumcentre by (generator − the generator's copy in
//     that face), so the cell is contiguous around the generator. Where no
//     translation is needed the vertex is bit-identical to the neighbour's.
//  5. Drop consecutive vertices closer than 1e-12 ℓ (cocircular generators
//     give several Delaunay faces with one circumcentre).
std::vector<VoronoiCell> periodic_voronoi(const VoronoiSettings& s) {
  check_settings(s);
  const int cx = s.cells_x, cy = s.cells_y;
  const double ell = s.cell_size;
  const int n = cx * cy;

  std::mt19937_64 rng(s.seed);
  const double lo = 0.5 - 0.5 * s.jitter;
  std::vector<Vec2> offsets(static_cast<std::size_t>(n));  // (u, v) in cell units
  for (auto& o : offsets) {
    const double u = lo + s.jitter * unit_uniform(rng);
    const double v = lo + s.jitter * unit_uniform(rng);
    o = {u, v};
  }

  constexpr int min_side_cells = 8;
  const long long l0 = std::lcm(static_cast<long long>(cx), static_cast<long long>(cy));
  const long long side_cells = l0 * ((min_side_cells + l0 - 1) / l0);
  const long long rx = side_cells / cx, ry = side_cells / cy;
  if (rx * ry > 64)
    throw std::invalid_argument("periodic_voronoi: a " + std::to_string(cx) + "x" + std::to_string(cy) +
                                " lattice needs a " + std::to_string(side_cells) + "x" +
                                std::to_string(side_cells) +
                                " square periodic domain (CGAL's periodic triangulation is square); "
                                "choose cells_x, cells_y with a small least common multiple");
  const double side = static_cast<double>(side_cells) * ell;

  // Generators (originals first, in lattice order) and their replicas.
  const auto total = static_cast<std::size_t>(n * rx * ry);
  std::vector<Vec2> pts;
  pts.reserve(total);
  for (long long j = 0; j < ry; ++j)
    for (long long i = 0; i < rx; ++i)
      for (int b = 0; b < cy; ++b)
        for (int a = 0; a < cx; ++a) {
          const Vec2& o = offsets[static_cast<std::size_t>(b) * cx + a];
          pts.emplace_back((static_cast<double>(a + i * cx) + o.x()) * ell,
                           (static_cast<double>(b + j * cy) + o.y()) * ell);
        }

  std::vector<Vec2> inserted(total);  // the point as CGAL holds it, inside [0, side)²
  std::vector<std::pair<Gt::Point_2, int>> input;
  input.reserve(total);
  for (std::size_t k = 0; k < total; ++k) {
    // (a + u) ℓ may round up onto the domain's open upper edge.
    Vec2 p = pts[k];
    for (int d = 0; d < 2; ++d)
      if (p[d] >= side) p[d] -= side;
    inserted[k] = p;
    input.emplace_back(Gt::Point_2(p.x(), p.y()), static_cast<int>(k));
  }
  // The range insertion starts from CGAL's dummy points (already a 1-cover)
  // and spatially sorts; point-by-point insertion in lattice order stays
  // 9-sheeted until the end (measured 30x slower at 300x300).
  Pdt pdt(Gt::Iso_rectangle_2(0, 0, side, side));
  pdt.insert(input.begin(), input.end(), /*is_large_point_set=*/true);
  // Removing the dummy points can push CGAL back to the 9-sheeted covering
  // (it then never tries to return); the final triangulation fits one sheet
  // by the bound above, so convert explicitly.
  if (!pdt.is_1_cover() && pdt.is_triangulation_in_1_sheet()) pdt.convert_to_1_sheeted_covering();
  if (!pdt.is_1_cover())
    throw std::runtime_error("periodic_voronoi: the periodic Delaunay triangulation is not in its 1-sheeted "
                             "covering (a Delaunay edge is longer than 0.407 x domain side); the one-"
                             "generator-per-cell bound should prevent this");
  if (pdt.number_of_vertices() != total)
    throw std::runtime_error("periodic_voronoi: coincident generator points");

  std::vector<Pdt::Vertex_handle> vertex_of(total);
  for (auto v = pdt.vertices_begin(); v != pdt.vertices_end(); ++v) {
    const auto k = static_cast<std::size_t>(v->info());
    if (k >= total || vertex_of[k] != Pdt::Vertex_handle())
      throw std::logic_error("periodic_voronoi: triangulation vertices do not match the generators");
    vertex_of[k] = v;
  }

  // Face circumcentres in the frame of the face's offsets.
  std::vector<Vec2> cc;
  cc.reserve(pdt.number_of_faces());
  for (auto f = pdt.faces_begin(); f != pdt.faces_end(); ++f) {
    Vec2 q[3];
    for (int i = 0; i < 3; ++i) {
      const auto off = pdt.get_offset(f, i);
      const Vec2 p = inserted[static_cast<std::size_t>(f->vertex(i)->info())];
      q[i] = p + side * Vec2{static_cast<double>(off.x()), static_cast<double>(off.y())};
    }
    f->info() = static_cast<int>(cc.size());
    cc.push_back(circumcentre(q[0], q[1], q[2]));
  }

  const double tol2 = (1e-12 * ell) * (1e-12 * ell);
  std::vector<VoronoiCell> cells(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    VoronoiCell& cell = cells[uk];
    cell.generator = pts[uk];
    const auto v = vertex_of[uk];
    auto fc = pdt.incident_faces(v), done = fc;
    do {
      const auto off = pdt.get_offset(fc, fc->index(v));
      const Vec2 here = inserted[uk] + side * Vec2{static_cast<double>(off.x()), static_cast<double>(off.y())};
      // Translation is exactly zero for the common case (no wrap, no offset).
      const Vec2 shift = pts[uk] - here;
      const Vec2 p = cc[static_cast<std::size_t>(fc->info())] + shift;
      if (cell.vertices.empty() || (p - cell.vertices.back()).squaredNorm() > tol2) cell.vertices.push_back(p);
    } while (++fc != done);
    while (cell.vertices.size() > 1 && (cell.vertices.back() - cell.vertices.front()).squaredNorm() <= tol2)
      cell.vertices.pop_back();
    if (cell.vertices.size() < 3 || signed_area(cell.vertices) <= 0)
      throw std::logic_error("periodic_voronoi: degenerate or clockwise cell " + std::to_string(k));
  }
  return cells;
}

VoronoiStats voronoi_stats(const std::vector<VoronoiCell>& cells, double cell_size) {
  VoronoiStats st;
  if (cells.empty()) return st;
  const double n = static_cast<double>(cells.size());
  const double a0 = cell_size * cell_size;
  std::vector<double> area(cells.size());
  double edges = 0, in_range = 0, sum = 0;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const auto e = cells[k].vertices.size();
    edges += static_cast<double>(e);
    if (e >= 4 && e <= 8) in_range += 1;
    area[k] = signed_area(cells[k].vertices) / a0;
    sum += area[k];
  }
  st.mean_edges = edges / n;
  st.fraction_4_to_8 = in_range / n;
  st.area_mean = sum / n;
  // Two passes: the areas are all ≈ 1, so Σa² − n ā² would cancel badly.
  double ss = 0;
  for (double a : area) ss += (a - st.area_mean) * (a - st.area_mean);
  st.area_variance = ss / n;
  return st;
}

}  // namespace sprat
