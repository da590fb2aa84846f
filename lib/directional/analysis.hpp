// A directional analysis of one state (sec. 4.2.2, 4.4): the envelope of the
// probes and, given elastic probes (friction 90 deg) of the same state, the
// elastic/plastic split with the fitted model of eq. 4.10-4.18, its analytic
// envelope (eq. 4.23-4.24) and conditions (eq. 4.25-4.26).
#pragma once
#include <optional>
#include <vector>

#include "directional/elastoplastic.hpp"
#include "directional/envelope.hpp"

namespace lab {

struct ModelFit {
  ElasticParams elastic;
  PlasticParams plastic;
  FitResult elastic_fit, plastic_fit;
  std::vector<Rendulic> elastic_strain, plastic_strain;  // per envelope direction
  W2Coefficients coefficients;                           // at the mean probe magnitude
  Tilt tilt;
  PoissonBounds poisson;
  // Analytic envelope on a 0.5 degree grid.
  std::vector<double> theta_deg, w2, w2_normalized;
  std::vector<Rendulic> strain;
  std::vector<Cone> cones;
};

struct DirectionalAnalysis {
  Envelope envelope;
  double magnitude = 0;  // mean requested |d sigma|, Pa
  Tensor3 initial_stress{};
  MohrCoulombRange mohr_coulomb;
  std::vector<Rendulic> stress_rendulic, strain_rendulic;  // per direction
  std::optional<ModelFit> model;
};

// Probes must share their first equilibrium (initial stresses equal within
// 1e-6 relative); elastic probes (may be empty) too. Elastic strains are taken
// from the elastic probe of the same direction, else from the fitted
// elasticity. Throws lab::InputError on inconsistent inputs.
DirectionalAnalysis analyze_directions(const std::vector<ProbeResult>& probes, const std::vector<ProbeResult>& elastic);

}  // namespace lab
