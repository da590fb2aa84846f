// Macroscopic measures of a state: stress invariants (eq. 4.2), void ratio,
// and the standard history row every dynamic tool records.
#pragma once
#include <array>

#include "dem/engine.hpp"
#include "state/state.hpp"

namespace lab {

// E_c* of thesis sec. 4.3.1 (Fig. 4.12; 5.8 and 5.9-5.16 under flow): the
// kinetic energy of the most energetic particles of the equilibrium state
// before a probe. The default threshold of a burst: seep --burst-energy
// compares the mean kinetic energy per particle with it.
constexpr double kBurstEnergy = 1e-8;  // J

struct Invariants {
  double p = 0, q = 0, eta = 0;  // Pa, Pa, 1
};

// p = tr(sigma)/3, q = sqrt(3/2 s:s), eta = q/p (eq. 4.2).
Invariants invariants(const std::array<double, 9>& sigma);

// Axial stress of a triaxial state with lateral stress sigma0 and stress ratio
// eta = q/p: sigma_zz = sigma0 (3 + 2 eta) / (3 - eta). Thesis eq. 4.20 and
// Fig. 5.2 print (2 eta + 1)/(1 - eta), which is the ratio for eta = q/(3p):
// it contradicts eq. 4.2 (it would put eta = 0.9 of chapter 5 at
// sigma_zz/sigma_xx = 28) and is treated as a misprint.
double axial_stress_for_eta(double sigma0, double eta);

// Appends one row of the standard history columns (time, step, strains,
// stresses, p, q, eta, void ratio, coordination, rattler fraction, F_unb,
// kinetic energy).
void record_history(State& s, const Engine& engine);

}  // namespace lab
