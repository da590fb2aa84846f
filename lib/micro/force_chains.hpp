// Force chains by the algorithm of Peters et al. (2005), thesis sec. 2.3.2,
// 3.2.1 (Fig. 2.17, 3.3): highly stressed particles (sigma_1 >= ratio <sigma_1>)
// in contact along their major principal direction (within theta_max at both
// ends of the contact), in straight-ish groups of at least L_min particles.
#pragma once
#include <cstdint>
#include <vector>

#include "micro/particle_stress.hpp"
#include "state/state.hpp"

namespace lab::micro {

struct ChainParams {
  double stress_ratio = 1.0;    // sigma_1^min / <sigma_1>
  double theta_max_deg = 45.0;  // max angle between contact direction and major principal direction
  int64_t min_length = 3;       // L_min, particles
};

// Interparticle contacts per particle (CSR, neighbours in increasing index).
struct Adjacency {
  std::vector<int64_t> start;             // contacts of p: [start[p], start[p+1])
  std::vector<int64_t> neighbour, contact;  // partner particle, row in /contacts
  size_t degree(size_t p) const { return static_cast<size_t>(start[p + 1] - start[p]); }
};
Adjacency adjacency(const State& s);

// Alignment of the contact p-q with the major principal direction d of p:
// |cos| of the angle between the unit branch vector and d (directions, not
// orientations: sigma_1 has no sign).
double alignment(const Vec3& xp, const Vec3& xq, const Vec3& major_p);

// Contacts that are links (see find_chains), per adjacency entry k of
// particle p: side_here[k] is the side of p's major direction on which the
// partner lies (0: +d1, 1: -d1), side_there[k] the side of the partner's
// major direction on which p lies; both -1 when the contact is no link.
struct ChainLinks {
  std::vector<int8_t> side_here, side_there;
};
ChainLinks chain_links(const State& s, const Adjacency& adj, const ParticleStress& ps,
                       const std::vector<uint8_t>& candidate, double theta_max_deg);

struct ChainResult {
  double mean_sigma1 = 0;   // Pa, <sigma_1> over all particles
  double threshold = 0;     // Pa, stress_ratio * <sigma_1>
  std::vector<uint8_t> candidate;  // sigma_1 >= threshold
  // Chained particles: those on some straight path of >= L_min linked
  // particles (every particle that can belong to a chain; branching covered).
  std::vector<uint8_t> chained;
  // Individual force chains from one pass of the algorithm: chain index per
  // particle (-1 none), members of chain k in path order at
  // members[offset[k] .. offset[k+1]).
  std::vector<int64_t> chain_id;
  std::vector<int64_t> length, offset, members;
  size_t chained_count() const;
};

// The chains as segments between consecutive members (what the chains
// XDMF draws as tubes): pair holds (members[i], members[i+1]) flattened,
// chain the chain of each segment; sum over chains of (length - 1) rows.
struct ChainSegments {
  std::vector<int64_t> pair, chain;
};
ChainSegments chain_segments(const ChainResult& c);

// A "link" is a contact p-q between two candidates aligned within theta_max
// with the major direction of p and with that of q. A path of links is
// straight when, at each interior particle, the incoming and outgoing links
// lie on opposite sides of its major direction (Fig. 2.17): the chain runs
// along sigma_1 and does not fold back.
//
// Chained set: for each particle and side, the longest straight walk of
// links is found by L_min - 1 rounds of relaxation (capped at L_min - 1);
// p is chained when 1 + walk(+) + walk(-) >= L_min. (A walk could in
// principle close a loop of four or more straight links; such loops need
// major directions turning through 180 degrees along the loop and are
// ignored.)
//
// Force chains: seeds in decreasing sigma_1 (ties: index); from each seed not
// yet in a chain the chain grows on both sides, each step to the free linked
// neighbour on the far side best aligned with the current particle's major
// direction; it is kept when it has >= L_min particles. Every chain member
// is chained; a branched cluster has more chained particles than its longest
// chain.
ChainResult find_chains(const State& s, const Adjacency& adj, const ParticleStress& ps, const ChainParams& params);

}  // namespace lab::micro
