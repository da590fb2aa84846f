// Particle transport on a pore network (thesis §3.3.3, eq. 3.14-3.16).
//
// A particle of radius r in pore i feels a drag F ~ r ‖∇p‖ R² through the
// constriction of radius R towards a neighbour (eq. 3.14), with
// ‖∇p_ik‖ = |p_i - p_k| / l_ik (l_ik: distance between the two node
// positions). Rule (eq. 3.15), default "accessible": it moves to the
// neighbour k that maximises ‖∇p_ik‖ R_ik² among those with R_ik > r and
// p_k < p_i (never against the pressure drop); "literal": k must maximise
// ‖∇p_ij‖ R_ij² over all neighbours j (upstream ones included, as eq. 3.15
// is written), and the particle stops unless that k is downstream with
// R_ik > r. Ties go to the lower pore index, pores before exits. Because
// pressure strictly decreases along a path, paths are finite and the moves
// from every pore form a forest, so all paths of one radius cost O(P).
// A path ends where no neighbour qualifies, or when the chosen move leaves
// the network through an exit (a face to a pore outside the core, or the
// hull): "percolated", the path reached the boundary. The exit step itself
// is not counted in the distances.
//
// Distances (eq. 3.16) over the visited nodes n_0..n_k:
//   D_true  = sum ‖x_{i+1} - x_i‖,  D_short = ‖x_k - x_0‖,
//   T = D_true / D_short, and T = 1 for a path without a move (k = 0).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace lab::transport {

// The network as transport sees it (read from a porenet file or built by hand).
struct Network {
  double r_mean = 0;                          // m
  std::vector<Vec3> position;                 // node positions, m
  std::vector<Vec3> power_center;             // m (where seep pores are)
  std::vector<std::array<int64_t, 2>> pair;   // constrictions
  std::vector<double> radius;                 // constriction radii, m
  std::vector<int64_t> exit_pore;             // exits: pore inside
  std::vector<double> exit_radius;            // m
  std::vector<Vec3> exit_position, exit_power_position;  // m

  size_t pore_count() const { return position.size(); }
  size_t exit_count() const { return exit_pore.size(); }
};

// Pressure on the pores and at the exits (the pore beyond each exit), Pa.
struct PressureMap {
  std::vector<double> pore, exit;
};

// Linear pressure p(x) = -G (x . e) with e = (cos θ, 0, sin θ) in the (x, z)
// plane (θ = 0: flow along +x, 90°: along +z), G > 0 in Pa/m.
PressureMap linear_pressure(const Network& n, double theta_deg, double gradient);

// Pressures of a seep output: each pore (exit) takes the pressure of the seep
// pore whose centre is nearest to its power centre (seep places its pores at
// the power centres of the same regular triangulation, so on the same packing
// the match is exact; otherwise this is nearest-neighbour interpolation).
// `exact` receives how many of the pores matched within 1e-9 of the box size.
PressureMap seep_pressure(const Network& n, const std::vector<Vec3>& seep_center,
                          const std::vector<double>& seep_pressure, size_t* exact = nullptr);

enum class Rule { Accessible, Literal };

// Candidate moves from each pore, best first (eq. 3.15 order).
struct Moves {
  Rule rule = Rule::Accessible;
  std::vector<int64_t> offset;     // P + 1
  std::vector<int64_t> target;     // pore index, or -(e + 1) for exit e
  std::vector<double> radius;      // R_ik, m
  std::vector<double> length;      // l_ik, m (0 for exits)
  std::vector<uint8_t> downstream; // p_k < p_i
};

// Edges of zero length (coincident node positions) carry no gradient and are
// never moves.
Moves build_moves(const Network& n, const PressureMap& p, Rule rule);

// The move taken from pore i by a particle of radius r: a pore index, an
// exit as -(e + 1), or kNoMove.
constexpr int64_t kNoMove = INT64_MIN;
int64_t next_move(const Moves& m, int64_t i, double r);

// Paths from every pore for one radius.
struct Paths {
  std::vector<int64_t> end;         // last node
  std::vector<int32_t> steps;       // k, number of moves
  std::vector<int32_t> percolated;  // 1: ended by leaving through an exit
  std::vector<double> d_true, d_short, tortuosity;  // m, m, 1
};
Paths all_paths(const Network& n, const Moves& m, double r);

// The visited nodes n_0..n_k of one path (and whether it left through an exit).
std::vector<int64_t> path_from(const Moves& m, int64_t start, double r, bool* percolated = nullptr);

// `count` start pores spread evenly over the network, for drawing paths
// (Fig. 3.16): farthest-point sampling of the node positions with the faces
// of their bounding box counted as chosen: each start is the pore farthest
// from the earlier starts and from those faces (the first the deepest inside;
// lowest index on ties). Deterministic; all pores when count >= P.
std::vector<int64_t> spread_starts(const Network& n, size_t count);

struct PathMeans {
  double d_true = 0, d_short = 0, tortuosity = 0, percolation = 0, steps = 0, moving = 0;
};
PathMeans means(const Paths& p);

}  // namespace lab::transport
