// Microstructure edits of sec. 4.6: removal of rattlers (particles without
// any contact, sec. 4.6.1) or of listed particles, and addition of free
// particles in the pores (sec. 4.6.2). Particle ids stay attached to their
// particles; added particles get ids above the largest existing one.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "state/state.hpp"

namespace lab {

// Number of contacts of each particle in the state: its touching
// particle-particle pairs (state.contacts) and the walls it overlaps.
std::vector<int32_t> contact_counts(const State& s);

// Indices of the particles with no contact at all (Z_c = 0).
std::vector<size_t> find_rattlers(const State& s);

// Indices of the particles with the given ids; throws InputError naming the
// first unknown id (`what` prefixes the message).
std::vector<size_t> indices_of_ids(const State& s, const std::vector<int64_t>& ids, const std::string& what);

// Removes the particles at `indices` (any order, duplicates ignored) and every
// contact involving them; the contact pairs are renumbered. Returns the
// number removed.
size_t remove_particles(State& s, std::vector<size_t> indices);

// Reads whitespace- or comma-separated integer ids ('#' starts a comment).
std::vector<int64_t> read_id_list(const std::string& path);

// A pore of the triangulation: centre and radius of its inscribed sphere.
struct PoreSphere {
  Vec3 centre;
  double radius = 0;
};

struct AddResult {
  size_t added = 0;
  size_t shrunk = 0;  // pores whose sphere had to be shrunk to clear other particles
};

// Sec. 4.6.2: for every pore whose inscribed radius exceeds r_th, a free
// particle at its centre, shrunk until it overlaps no particle (existing or
// already added) nor a wall; added only if its final radius still exceeds
// r_th. Mass from the material density, zero velocity.
AddResult add_pore_particles(State& s, const std::vector<PoreSphere>& pores, double r_th);

}  // namespace lab
