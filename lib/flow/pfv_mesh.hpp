// The PFV mesh: the regular triangulation (lib/geom) of the spheres plus six
// wall vertices, restricted to the cells that make up the fluid domain.
//
// Each wall w enters the triangulation as a sphere of radius R = 1000 L
// (L the largest box edge) whose surface is the wall plane, centre outside
// the box at distance R from the plane (YADE's FlowEngine does the same with
// its "boundary spheres"): a sphere touching the wall then shares a facet
// with it, and the cells that contain a wall vertex fill the space between
// the outer spheres and the walls. Their geometry is computed from the wall
// plane, not from the huge sphere (flow/pfv_geometry.hpp). Over a face of
// the box the huge sphere departs from the plane by L / 8000 at most, so the
// combinatorics matches the flat wall. Cells left out of the fluid domain:
// cells with no particle (corners of the octahedron of wall centres) and the
// rare cells that touch two opposite walls; their facets with fluid cells
// are no-flux faces.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "state/state.hpp"

namespace lab::pfv {

struct MeshFacet {
  int32_t a = -1, b = -1;              // fluid cells, a < b
  int8_t opposite_in_a = -1;           // facet is opposite this vertex slot of cell a
  std::array<int32_t, 3> vertex{};     // mesh vertex indices
};

struct Mesh {
  int32_t sphere_count = 0;                 // vertex v < sphere_count: particle v; else wall v - sphere_count
  std::vector<std::array<int32_t, 4>> cell;        // fluid cells: vertex indices
  std::vector<std::array<int32_t, 4>> neighbor;    // fluid cell across the facet opposite slot k, or -1
  std::vector<MeshFacet> facets;                   // internal facets between two fluid cells
  int64_t excluded_cells = 0;               // finite cells left out of the fluid domain
  int64_t hidden_particles = 0;             // particles absent from the triangulation
  bool has_wall(size_t c, int w) const {
    for (int32_t v : cell[c]) if (v == sphere_count + w) return true;
    return false;
  }
};

// Triangulates the particles of the state with the six walls.
Mesh build_mesh(const State& s);

}  // namespace lab::pfv
