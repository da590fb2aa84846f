// Everything `chains` computes on one state: particle stresses (eq. 2.3),
// chained particles and force chains (Peters et al. 2005), and the contact
// statistics of contact_stats.hpp, globally and in a control box.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "micro/contact_stats.hpp"
#include "micro/force_chains.hpp"
#include "micro/particle_stress.hpp"
#include "state/state.hpp"

namespace lab::micro {

struct SnapshotOptions {
  ChainParams chains;
  ControlBox box;
  double fine_radius = 0;  // m, alpha's fine/coarse threshold; 0: the mean radius
  int radius_bins = 20;    // bins of the radius densities (Fig. 3.7)
  int sliding_bins = 20;   // bins of the I_p density on [0, 1] (Fig. 4.8)
  bool walls = true;       // include sphere-wall contacts in stresses and Z_c
};

// Counts restricted to a region (the whole sample or the control box).
struct RegionStats {
  int64_t particles = 0, chained = 0, rattlers = 0, contacts = 0, sliding_0_9 = 0;
  ContactPopulations populations;
  double chained_fraction = 0, rattler_fraction = 0, sliding_fraction_0_9 = 0;
  double mean_coordination = 0, mean_coordination_chained = 0;  // Z_c incl. walls
  double mean_kinetic_energy = 0;                               // J per particle
};

struct Snapshot {
  double time = 0;                     // s, state time
  std::array<double, 3> strain{};      // wall strain eps_xx, eps_yy, eps_zz (contraction positive)
  ParticleStress stress;
  ChainResult chains;
  std::vector<int64_t> coordination;   // Z_c per particle
  std::vector<double> kinetic_energy;  // J per particle
  std::vector<double> sliding_index;   // per contact (eq. 4.6)
  std::vector<double> particle_sliding_index;  // max I_p over the particle's contacts (0: none)
  std::vector<uint8_t> contact_class;  // ContactClass per contact
  RegionStats all, box;
  int64_t chain_count = 0;
  double mean_chain_length = 0;        // particles
  StressReduction alpha;
  double fine_radius = 0;              // m, as used
  double radius_lo = 0, radius_hi = 0; // m, range of the radius densities
  std::vector<double> radius_pdf_chained, radius_pdf_all;  // 1/m
  std::vector<double> sliding_pdf;     // on [0, 1]
};

Snapshot analyze_snapshot(const State& s, const SnapshotOptions& options);

// Counts of `snap` restricted to `box` (all particles when inactive).
RegionStats region_stats(const State& s, const Snapshot& snap, const ControlBox& box);

}  // namespace lab::micro
