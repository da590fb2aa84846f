// A directional analysis: the probes of one state gathered by direction, the
// normalized second-order work envelope (Fig. 4.3) and its instability cones.
#pragma once
#include <string>
#include <vector>

#include "directional/second_order_work.hpp"

namespace lab {

// One probe between two equilibria (what probe writes as root attributes).
struct ProbeResult {
  std::string source;       // file it came from
  double theta_deg = 0;     // direction in the Rendulic plane
  double magnitude = 0;     // requested |d sigma|, Pa
  double friction_deg = 0;  // interparticle friction during the probe (90: elastic probe)
  Tensor3 initial_stress{}; // Pa, stress of the first equilibrium
  Tensor3 dsigma{}, dstrain{};  // measured between the equilibria
  bool converged = false;   // second equilibrium reached
};

// Theta ranges (degrees in [0, 360)) where W2 < 0, from the zero crossings
// of the sampled envelope, linearly interpolated between neighbouring
// directions. end < start for a cone that wraps through 0.
struct Cone {
  double start_deg = 0, end_deg = 0;
  double width() const { return end_deg >= start_deg ? end_deg - start_deg : end_deg + 360 - start_deg; }
};

struct Envelope {
  std::vector<ProbeResult> probes;  // sorted by direction
  std::vector<double> theta_deg, w2, w2_normalized;
  std::vector<Cone> cones;
  double w2n_min = 0, theta_min_deg = 0;
  bool unstable() const { return !cones.empty(); }
};

// Sorts the probes by direction (two probes of the same direction are an
// error) and evaluates W2, W2n and the cones. W2 = 0 exactly counts as stable.
Envelope build_envelope(std::vector<ProbeResult> probes);

// Cones of a sampled circular function (ascending directions in [0, 360)).
std::vector<Cone> negative_ranges(const std::vector<double>& theta_deg, const std::vector<double>& value);

}  // namespace lab
