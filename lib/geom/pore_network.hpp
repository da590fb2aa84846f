// Pore network of a sphere packing (thesis §3.3.1-3.3.2, Reboul et al. 2008
// level 0): one pore per tetrahedron of the regular triangulation, one
// constriction per internal face, restricted to a core sub-volume.
//
// Pore: the largest sphere centred in the tetrahedron that overlaps no sphere
// (lib/geom/tangent_spheres.hpp): first for the four vertex spheres (the
// Apollonius sphere tangent to the four when its centre is inside, else the
// best face or edge candidate); if another triangulated sphere still reaches
// into it ("a fifth sphere"), that sphere joins the set and the max-min
// problem is solved again, until none does (up to 6 extra spheres, then the
// radius is reduced with the centre kept). Constriction: the same in the
// face plane, centred in the face, for the three face spheres and then the
// sections of any other sphere entering the disk. Radii below 0 (overlapping
// spheres leaving no void) are set to 0.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"
#include "geom/regular_triangulation.hpp"

namespace lab::geom {

// How a pore or constriction radius was set (stored as /pores/clip and
// /constrictions/clip).
enum class ClipCode : int32_t {
  Tangent = 0,      // tangent to all 4 (3) spheres, centre inside the tetrahedron (triangle)
  Face = 1,         // pore only: centre on a face of the tetrahedron (3 tangencies)
  Edge = 2,         // centre on an edge, midway between two sphere surfaces
  FifthSphere = 3,  // then reduced by a sphere that is not a vertex
};

// Pore and constriction geometry of every cell and facet of a triangulation.
struct PoreGeometry {
  std::vector<Vec3> pore_center;           // per cell, m
  std::vector<double> pore_radius;         // per cell, m (>= 0)
  std::vector<int32_t> pore_clip;          // ClipCode
  std::vector<Vec3> constriction_center;   // per facet, m
  std::vector<double> constriction_radius; // per facet, m (>= 0)
  std::vector<int32_t> constriction_clip;  // ClipCode
};

// `x`, `r`: all particles; the triangulation refers to them by index; the
// fifth-sphere check uses the triangulated particles (t.vertices).
PoreGeometry pore_geometry(const RegularTriangulation& t, const std::vector<Vec3>& x, const std::vector<double>& r);

// The network inside a box: pores whose centre lies in it, constrictions
// between two such pores, and "exits": the faces through which a kept pore
// touches a pore outside the box or the convex hull.
struct PoreNetwork {
  // Pores (nodes), P.
  std::vector<int64_t> cell;                  // cell index in the triangulation
  std::vector<std::array<int64_t, 4>> vertices;  // particle indices
  std::vector<Vec3> center, power_center;     // m
  std::vector<double> radius, volume;         // m, m^3
  std::vector<int32_t> clip;                  // ClipCode
  std::vector<int32_t> exits;                 // number of exit faces of the pore
  // Constrictions (edges), C; pair[0] < pair[1].
  std::vector<std::array<int64_t, 2>> pair;
  std::vector<std::array<int64_t, 3>> face;   // particle indices of the face
  std::vector<double> c_radius;               // m
  std::vector<double> length;                 // |center_a - center_b|, m
  std::vector<double> power_length;           // |power_center_a - power_center_b|, m
  std::vector<Vec3> c_center;                 // centre of the constriction circle, m
  std::vector<int32_t> c_clip;                // ClipCode
  // Exits, E: pore, constriction radius of the face, and the position of the
  // pore beyond it (its centre and power centre; the circle centre for a hull face).
  std::vector<int64_t> exit_pore;
  std::vector<double> exit_radius;
  std::vector<Vec3> exit_position, exit_power_position;
  std::vector<int32_t> exit_hull;             // 1 when the face is on the convex hull

  size_t pore_count() const { return radius.size(); }
  size_t constriction_count() const { return c_radius.size(); }
};

// box = {xmin, xmax, ymin, ymax, zmin, zmax}.
PoreNetwork select_network(const RegularTriangulation& t, const PoreGeometry& g, const std::array<double, 6>& box);

// The centred sub-box whose edges are `fraction` times those of `walls`
// ({xmin, xmax, ...}); fraction 0.8 gives the 0.8^3 core of §3.3.1.
std::array<double, 6> core_box(const std::array<double, 6>& walls, double fraction);

// Probability density of values on the given bin edges: count / (n width),
// so that it integrates to the fraction of values inside the edges. Values
// outside are not counted (but still in n).
std::vector<double> probability_density(const std::vector<double>& values, const std::vector<double>& edges);

// Connected components of the pores joined by constrictions of radius >
// threshold (Fig. 3.13). label[p] = component (0..count-1, numbered by first
// pore), -1 for a pore with no such constriction; largest = pores in the
// largest component.
struct Components {
  std::vector<int64_t> label;
  int64_t count = 0, largest = 0;
};
Components components_above(const PoreNetwork& n, double threshold);

}  // namespace lab::geom
