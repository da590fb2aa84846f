// Per-snapshot statistics around the chained particles: coordination and
// rattlers, contact populations N_cc / N_nc / N_nn (sec. 4.3.4, Fig. 4.18),
// sliding index I_p (eq. 4.6, Fig. 4.8-4.9), kinetic energy per particle
// (Fig. 4.13), probability densities by radius (Fig. 3.7) and the stress
// reduction factor alpha (eq. 2.4-2.5). A control box restricts the counts.
#pragma once
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"
#include "micro/particle_stress.hpp"
#include "state/state.hpp"

namespace lab::micro {

// Axis-aligned sub-volume; particles count when their centre is inside,
// contacts when their contact point is.
struct ControlBox {
  bool active = false;
  Vec3 lo, hi;  // m
  bool contains(const Vec3& x) const {
    return !active || (x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z);
  }
};

// Contacts per particle, particle-particle and particle-wall (Z_c).
std::vector<int64_t> coordination(const State& s);

// Translational + rotational kinetic energy of each particle (J),
// m = rho 4/3 pi r^3, I = 2/5 m r^2.
std::vector<double> kinetic_energy(const State& s);

// Sliding index of every contact (eq. 4.6).
std::vector<double> contact_sliding_index(const State& s);

enum ContactClass : uint8_t { kNonNon = 0, kNonChained = 1, kChainedChained = 2 };

struct ContactPopulations {
  int64_t cc = 0, nc = 0, nn = 0;
};
// Classes of the interparticle contacts from the chained flags.
std::vector<uint8_t> contact_classes(const State& s, const std::vector<uint8_t>& chained);
ContactPopulations count_populations(const State& s, const std::vector<uint8_t>& classes, const ControlBox& box);

// Probability density (integral 1) of `values` on `bins` equal bins of
// [lo, hi]; values outside are put in the end bins. Empty input: zeros.
std::vector<double> density(const std::vector<double>& values, double lo, double hi, int bins);

struct StressReduction {
  double p_all = 0;   // Pa, p' of eq. 2.5
  double p_fine = 0;  // Pa, p'_fine of eq. 2.5
  double alpha = 0;   // p'_fine / p' (eq. 2.4); 0 when p' = 0 or no fine particle
  double porosity = 0;
  int64_t fine_count = 0;
};
// Fine particles: radius < fine_radius. V is the box volume of the walls.
StressReduction stress_reduction(const State& s, const ParticleStress& ps, double fine_radius);

}  // namespace lab::micro
