#include "directional/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "dem/measures.hpp"

namespace lab {

namespace {

void check_same_state(const ProbeResult& ref, const ProbeResult& p) {
  const double scale = frobenius(ref.initial_stress);
  for (int k = 0; k < 9; ++k)
    if (std::abs(p.initial_stress[k] - ref.initial_stress[k]) > 1e-6 * scale)
      throw InputError(p.source + ": /@initial_stress: differs from that of " + ref.source +
                       " (probes of different states cannot share an envelope)");
}

}  // namespace

DirectionalAnalysis analyze_directions(const std::vector<ProbeResult>& probes, const std::vector<ProbeResult>& elastic,
                                       const AnalysisOptions& opt) {
  if (probes.empty()) throw InputError("no probe files");
  if (opt.reference && !elastic.empty())
    throw InputError("a refit against a reference model takes the reference's elasticity: no elastic probes with it");
  for (const auto& p : probes) check_same_state(probes.front(), p);
  for (const auto& p : elastic) check_same_state(probes.front(), p);
  DirectionalAnalysis a;
  a.envelope = build_envelope(probes);  // refuses a direction given twice
  if (a.envelope.probes.size() < 2) {
    char msg[200];
    std::snprintf(msg, sizeof msg, ": /@theta: one probe direction only (%g deg): an envelope and its cones need "
                  "probes of at least two directions", probes.front().theta_deg);
    throw InputError(probes.front().source + msg);
  }
  for (const auto& p : probes) {
    a.unconverged_count += p.converged ? 0 : 1;
    if (std::abs(p.magnitude - probes.front().magnitude) > 1e-9 * probes.front().magnitude) a.mixed_magnitudes = true;
  }
  a.initial_stress = probes.front().initial_stress;
  for (const auto& p : a.envelope.probes) {
    a.magnitude += p.magnitude / static_cast<double>(probes.size());
    a.stress_rendulic.push_back(rendulic(p.dsigma));
    a.strain_rendulic.push_back(rendulic(p.dstrain));
  }
  a.stress_ratio = invariants(a.initial_stress).eta;
  a.mohr_coulomb = mohr_coulomb_range(0.5 * (a.initial_stress[0] + a.initial_stress[4]), a.initial_stress[8]);
  if (a.stress_ratio >= 0 && a.stress_ratio < 1) a.mohr_coulomb_printed = mohr_coulomb_range_as_printed(a.stress_ratio);
  if (elastic.empty() && !opt.reference) return a;

  ModelFit m;
  if (opt.reference) {
    m.reference = opt.reference;
    m.elastic = opt.reference->elastic;
  } else {
    std::vector<Rendulic> eds, ede;
    for (const auto& p : elastic) eds.push_back(rendulic(p.dsigma)), ede.push_back(rendulic(p.dstrain));
    m.elastic = fit_elastic(eds, ede, &m.elastic_fit);
  }
  std::vector<double> theta;
  for (size_t k = 0; k < a.envelope.probes.size(); ++k) {
    const ProbeResult& p = a.envelope.probes[k];
    Rendulic el = elastic_strain(m.elastic, a.stress_rendulic[k]);
    for (const auto& e : elastic)
      if (std::abs(wrap_degrees(e.theta_deg) - p.theta_deg) < 1e-9) el = rendulic(e.dstrain);
    m.elastic_strain.push_back(el);
    m.plastic_strain.push_back({a.strain_rendulic[k].h - el.h, a.strain_rendulic[k].v - el.v});
    theta.push_back(deg_to_rad(p.theta_deg));
  }
  if (opt.reference) {
    const PlasticParams& ref = opt.reference->plastic;
    m.plastic = fit_plastic_with_normal(theta, m.plastic_strain, ref.phi + ref.dphi, &m.plastic_fit);
    m.fixed_flow = fit_plastic_intensity(theta, m.plastic_strain, ref, &m.fixed_flow_fit);
  } else if (theta.size() >= 3) {
    m.plastic = fit_plastic(theta, m.plastic_strain, &m.plastic_fit);
  }
  m.coefficients = w2_coefficients(m.elastic, m.plastic, a.magnitude);
  m.tilt = ellipse_tilt(m.elastic);
  m.poisson = admissible_poisson(m.elastic.E_v / m.elastic.E_h);
  m.half_plane = plastic_half_plane(m.plastic);
  const double S = a.magnitude;
  for (int k = 0; k < 720; ++k) {
    const double t = 0.5 * k, r = deg_to_rad(t);
    m.theta_deg.push_back(t);
    m.w2.push_back(model_w2(m.elastic, m.plastic, r, S));
    m.w2_normalized.push_back(model_w2_normalized(m.elastic, m.plastic, r, S));
    m.strain.push_back(model_strain(m.elastic, m.plastic, r, S));
    m.model_elastic.push_back(elastic_strain(m.elastic, {S * std::cos(r), S * std::sin(r)}));
    m.model_plastic.push_back(plastic_strain(m.plastic, r));
    if (m.reference) m.fixed_flow_w2_normalized.push_back(model_w2_normalized(m.elastic, m.fixed_flow, r, S));
  }
  m.cones = negative_ranges(m.theta_deg, m.w2);
  for (double f : opt.eps_p_factors) {
    IntensityScan scan;
    scan.factor = f;
    PlasticParams p = m.plastic;
    p.eps_p *= f;
    std::vector<double> w2;
    for (double t : m.theta_deg) {
      w2.push_back(model_w2(m.elastic, p, deg_to_rad(t), S));
      scan.w2_normalized.push_back(model_w2_normalized(m.elastic, p, deg_to_rad(t), S));
    }
    for (const Cone& c : negative_ranges(m.theta_deg, w2)) scan.cone_width_deg += c.width();
    scan.cone_possible = cone_possible(w2_coefficients(m.elastic, p, S));
    m.scans.push_back(std::move(scan));
  }
  a.model = std::move(m);
  return a;
}

}  // namespace lab
