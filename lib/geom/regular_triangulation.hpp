// Regular (weighted Delaunay) triangulation of sphere centres with weights r²,
// the common geometry of the pore network (porenet, thesis §3.3.1) and of the
// pore-scale finite-volume flow (seep, §2.4.2): one cell per tetrahedron, one
// facet per triangle. CGAL's Regular_triangulation_3 with the Epick kernel
// does the work (exact, filtered predicates with symbolic perturbation, so
// lattices, cospherical points and equal radii are handled); this header
// exposes only plain arrays so that users do not see CGAL types.
//
// Conventions
// - Vertices are particle indices (indices into the positions/radii given).
// - Cells are the finite tetrahedra, numbered 0..C-1 in a deterministic order
//   (CGAL's, which depends only on the input). Cell vertices are ordered so
//   that the tetrahedron is positively oriented:
//   dot(x1 - x0, cross(x2 - x0, x3 - x0)) > 0.
// - neighbor[c][k] is the cell across the facet opposite vertex k of cell c,
//   or -1 when that facet is on the convex hull (CGAL's infinite cell).
// - facet_of[c][k] is the index in `facets` of that same facet.
// - facets: every triangle once. Internal facets (two finite cells) come
//   first, [0, internal_facet_count), then hull facets (cell_b == -1).
//   Facet vertices are the three vertices of cell_a other than the one
//   opposite (vertex index_in_a of cell_a), in cell order.
// - Hidden particles (whose weighted point does not appear in the regular
//   triangulation; impossible for non-overlapping spheres, whose centres lie
//   in their own power cells) are listed in `hidden` and belong to no cell.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace lab::geom {

struct Facet {
  int cell_a = -1;                // finite cell
  int cell_b = -1;                // cell on the other side, -1 on the convex hull
  int index_in_a = -1;            // facet is opposite vertex index_in_a of cell_a
  int index_in_b = -1;            // ... and opposite vertex index_in_b of cell_b (-1 on the hull)
  std::array<int, 3> vertices{};  // particle indices
};

struct RegularTriangulation {
  // Cells (finite tetrahedra).
  std::vector<std::array<int, 4>> cell_vertices;  // particle indices, positive orientation
  std::vector<Vec3> power_center;                 // orthocentre: equal power w.r.t. the 4 spheres, m
  std::vector<double> cell_volume;                // tetrahedron volume, m^3 (> 0)
  std::vector<std::array<int, 4>> neighbor;       // cell opposite vertex k, -1 on the hull
  std::vector<std::array<int, 4>> facet_of;       // facet index opposite vertex k

  // Facets: internal first, then hull.
  std::vector<Facet> facets;
  std::size_t internal_facet_count = 0;

  // Vertices.
  std::vector<int> vertices;  // particle indices present in the triangulation, sorted
  std::vector<int> hidden;    // particle indices given but absent (hidden by their weight), sorted

  std::size_t cell_count() const { return cell_vertices.size(); }
  std::size_t facet_count() const { return facets.size(); }
  std::size_t hull_facet_count() const { return facets.size() - internal_facet_count; }
  bool is_hull_cell(std::size_t c) const {
    for (int n : neighbor[c]) if (n < 0) return true;
    return false;
  }
};

// Triangulation of all spheres. Throws InputError when fewer than 4 spheres are
// given, when sizes differ, when a value is not finite, or when the centres are
// coplanar (no tetrahedron).
RegularTriangulation build_regular_triangulation(const std::vector<Vec3>& position,
                                                 const std::vector<double>& radius);

// Same on a subset of particle indices (each in [0, N), duplicates are an
// error); vertices and cells still refer to the full particle numbering.
RegularTriangulation build_regular_triangulation(const std::vector<Vec3>& position,
                                                 const std::vector<double>& radius,
                                                 const std::vector<int>& subset);

// Power centre (orthocentre) of four weighted points: the point with equal
// power |x - c_i|² - r_i² to the four spheres. Throws InputError for a flat tetrahedron.
Vec3 power_center(const std::array<Vec3, 4>& c, const std::array<double, 4>& r);

// Signed volume of the tetrahedron (a, b, c, d), m^3.
inline double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return dot(b - a, cross(c - a, d - a)) / 6.0;
}

}  // namespace lab::geom
