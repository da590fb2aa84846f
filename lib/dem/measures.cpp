#include "dem/measures.hpp"

#include <cmath>

namespace lab {

Invariants invariants(const std::array<double, 9>& s) {
  Invariants inv;
  inv.p = (s[0] + s[4] + s[8]) / 3.0;
  double ss = 0.0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const double dev = s[3 * a + b] - (a == b ? inv.p : 0.0);
      ss += dev * dev;
    }
  inv.q = std::sqrt(1.5 * ss);
  inv.eta = inv.p != 0.0 ? inv.q / inv.p : 0.0;
  return inv;
}

double axial_stress_for_eta(double sigma0, double eta) { return sigma0 * (3.0 + 2.0 * eta) / (3.0 - eta); }

void record_history(State& s, const Engine& engine) {
  static const struct { const char *name, *unit, *description; } kColumns[] = {
      {"time", "s", "simulated time"},
      {"step", "1", "DEM step"},
      {"strain_xx", "1", "wall strain, contraction positive"},
      {"strain_yy", "1", "wall strain, contraction positive"},
      {"strain_zz", "1", "wall strain (axial), contraction positive"},
      {"strain_v", "1", "volumetric strain tr(eps) (eq. 4.3)"},
      {"stress_xx", "Pa", "wall stress, compression positive"},
      {"stress_yy", "Pa", "wall stress, compression positive"},
      {"stress_zz", "Pa", "wall stress (axial), compression positive"},
      {"p", "Pa", "mean stress tr(sigma)/3"},
      {"q", "Pa", "deviatoric stress sqrt(3/2 s:s)"},
      {"eta", "1", "stress ratio q/p (eq. 4.2)"},
      {"void_ratio", "1", "(V_box - V_solid) / V_solid"},
      {"coordination", "1", "2 x particle-particle contacts / particles"},
      {"rattler_fraction", "1", "fraction of particles without any contact"},
      {"funb", "1", "normalized unbalanced force (eq. 4.1)"},
      {"kinetic_energy", "J", "translational + rotational"},
  };
  if (s.history.columns.empty())
    for (const auto& c : kColumns) s.history.define(c.name, c.unit, c.description);
  const auto sigma = wall_stress(s.walls);
  const auto eps = wall_strain(s.walls, s.reference_length);
  const Invariants inv = invariants(sigma);
  const double n = static_cast<double>(s.particles.size());
  const double values[] = {s.time, static_cast<double>(s.step), eps[0], eps[4], eps[8], eps[0] + eps[4] + eps[8],
                           sigma[0], sigma[4], sigma[8], inv.p, inv.q, inv.eta, void_ratio(s),
                           n > 0 ? 2.0 * engine.contact_count() / n : 0.0,
                           n > 0 ? static_cast<double>(engine.rattler_count()) / n : 0.0, engine.unbalanced_force(),
                           engine.kinetic_energy()};
  for (size_t k = 0; k < std::size(kColumns); ++k) s.history.find(kColumns[k].name)->push_back(values[k]);
}

}  // namespace lab
