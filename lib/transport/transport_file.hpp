// The transport file (data-schema/transport-v1.schema, documented in
// data-schema/README.md): pressures, per-path results for every particle
// radius, their means (Fig. 3.17), densities of the travel distances in
// r_mean, and the optional directional sweep (Fig. 5.25).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "io/state_file.hpp"
#include "transport/propagation.hpp"

namespace lab::transport {

struct TransportFile {
  double r_mean = 0;                      // m
  bool seep = false;                      // pressure from a seep file (else the linear map)
  double theta = 0, gradient = 0;         // linear map: deg, Pa/m
  int64_t seep_exact_matches = 0;         // seep map
  std::string rule, nodes;                // as given on the command line
  size_t pore_count = 0, exit_count = 0;
  PressureMap pressure;
  std::vector<double> radius, radius_over_rmean;  // R particle radii: m, r_mean
  std::vector<Paths> paths;               // R, one per radius
  int bins = 40;                          // of the travel-distance densities
  // Drawn paths (add_drawn_paths; none without): the visited nodes of each
  // path at the smallest radius, node positions and distance travelled.
  size_t drawn_radius = 0;                // index into radius
  std::vector<int64_t> drawn_start, drawn_offset;  // N; N + 1 into the nodes
  std::vector<Vec3> drawn_position;       // Q, m
  std::vector<double> drawn_distance;     // Q, m: along the path from its start
  // Directional sweep (empty without --sweep): S directions, S x R means.
  std::vector<double> sweep_theta, sweep_d_true, sweep_d_short, sweep_tortuosity, sweep_percolation;
};

// The directional sweep of a linear pressure map: `directions` angles
// theta = 360 k / directions (deg) and the path means for every radius.
void add_sweep(TransportFile& f, const Network& net, int directions, Rule rule);

// Stores `count` paths of the smallest radius of f.radius, from the start
// pores of spread_starts (the polylines of Fig. 3.16).
void add_drawn_paths(TransportFile& f, const Network& net, const Moves& m, size_t count);

// Writes `f` atomically, with an XDMF file beside it showing the drawn paths
// as polylines when there are any; the means and the travel-distance densities (bins on
// [0, ceil(max D_true / r_mean)], at least [0, 1]) are computed from f.paths.
void write_transport(const std::string& path, const TransportFile& f, const Provenance& provenance);

}  // namespace lab::transport
