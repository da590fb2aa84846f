// Reading a porenet file (data-schema/porenet-v1.schema, validated) into the
// transport network, and the pore pressures of a seep file.
#pragma once
#include <string>
#include <vector>

#include "transport/propagation.hpp"

namespace lab::transport {

// Which point stands for a pore: the power centre of its tetrahedron (the
// thesis' node position, §3.3.1: a vertex of the power diagram, whose edges
// lie in the pore space) or the centre of its pore sphere. With power
// centres a linear pressure always has a strictly downstream neighbour (the
// four power-diagram edges at a vertex span space positively), so at r = 0
// every path reaches the boundary, as the thesis observes (Fig. 3.16).
enum class NodePosition { Center, Power };

Network read_network(const std::string& path, NodePosition nodes);

// /flow/pore_center (S x 3, m) and /flow/pore_pressure (S, Pa) of a seep output.
void read_seep_pressure(const std::string& path, std::vector<Vec3>& center, std::vector<double>& pressure);

}  // namespace lab::transport
