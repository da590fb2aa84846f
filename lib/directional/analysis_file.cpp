#include "directional/analysis_file.hpp"

#include <cmath>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "io/h5.hpp"
#include "io/schema.hpp"
#include "io/schema_writer.hpp"

namespace lab {

namespace {

// The radians an angle attribute was written from (rad_to_deg): dividing by
// the factor rad_to_deg multiplied by gives them back more often than
// deg_to_rad does (91 % against 71 % of angles), and a refit the bits it had
// before the helpers.
double written_radians(double deg) { return deg / rad_to_deg(1.0); }

std::vector<double> flat2(const std::vector<Rendulic>& v) {
  std::vector<double> out;
  for (const auto& r : v) out.push_back(r.h), out.push_back(r.v);
  return out;
}

}  // namespace

void write_directional_analysis(const std::string& path, const DirectionalAnalysis& a, const Provenance& prov,
                                const std::function<void(SchemaWriter&)>& extra, const std::vector<SideFile>& side) {
  H5Writer w(path);
  SchemaWriter o(w, schema(kW2envSchemaName));  // units and descriptions from the compiled-in schema
  auto put = [&](const std::string& p, const auto& data, const std::vector<size_t>& dims) { o.put(p, data, dims); };
  auto attr = [&](const std::string& name, double v) { o.put_attr("/@" + name, v); };
  auto flag = [&](const std::string& name, bool v) { o.put_attr("/@" + name, int64_t{v ? 1 : 0}); };

  const Envelope& env = a.envelope;
  const size_t P = env.theta_deg.size();
  o.put_attr("/@schema", std::string("granular-lab/w2env"));
  o.put_attr("/@schema_version", int64_t{1});
  o.put_attr("/@probe_count", static_cast<int64_t>(P));
  flag("unstable", env.unstable());
  o.put_attr("/@cone_count", static_cast<int64_t>(env.cones.size()));
  attr("w2n_min", env.w2n_min);
  attr("theta_w2n_min", env.theta_min_deg);
  attr("magnitude", a.magnitude);
  o.put_attr("/@initial_stress", std::vector<double>(a.initial_stress.begin(), a.initial_stress.end()), {3, 3});
  attr("stress_ratio", a.stress_ratio);
  attr("material_friction_deg", rad_to_deg(a.mohr_coulomb.phi_m));
  attr("plastic_range_start", wrap_degrees(rad_to_deg(a.mohr_coulomb.start)));
  attr("plastic_range_end", wrap_degrees(rad_to_deg(a.mohr_coulomb.end)));
  if (a.mohr_coulomb_printed) {
    attr("material_friction_printed_deg", rad_to_deg(a.mohr_coulomb_printed->phi_m));
    attr("plastic_range_printed_start", wrap_degrees(rad_to_deg(a.mohr_coulomb_printed->start)));
    attr("plastic_range_printed_end", wrap_degrees(rad_to_deg(a.mohr_coulomb_printed->end)));
  }
  bool all = true;
  for (const auto& p : env.probes) all = all && p.converged;
  flag("all_converged", all);
  o.put_attr("/@unconverged_count", a.unconverged_count);
  flag("mixed_magnitudes", a.mixed_magnitudes);

  std::vector<double> mag, ds, de;
  std::vector<int64_t> conv;
  for (const auto& p : env.probes) {
    mag.push_back(p.magnitude);
    ds.insert(ds.end(), p.dsigma.begin(), p.dsigma.end());
    de.insert(de.end(), p.dstrain.begin(), p.dstrain.end());
    conv.push_back(p.converged ? 1 : 0);
  }
  put("/envelope/theta", env.theta_deg, {P});
  put("/envelope/w2", env.w2, {P});
  put("/envelope/w2_normalized", env.w2_normalized, {P});
  put("/envelope/magnitude", mag, {P});
  put("/envelope/dsigma", ds, {P, 3, 3});
  put("/envelope/dstrain", de, {P, 3, 3});
  put("/envelope/stress_rendulic", flat2(a.stress_rendulic), {P, 2});
  put("/envelope/strain_rendulic", flat2(a.strain_rendulic), {P, 2});
  put("/envelope/converged", conv, {P});
  std::vector<double> cs, ce;
  for (const auto& c : env.cones) cs.push_back(c.start_deg), ce.push_back(c.end_deg);
  put("/cones/start", cs, {cs.size()});
  put("/cones/end", ce, {ce.size()});

  if (a.model) {
    const ModelFit& m = *a.model;
    attr("E_h", m.elastic.E_h);
    attr("E_v", m.elastic.E_v);
    attr("nu", m.elastic.nu);
    attr("elastic_rms", m.elastic_fit.rms);
    attr("phi_deg", rad_to_deg(m.plastic.phi));
    attr("dphi_deg", rad_to_deg(m.plastic.dphi));
    attr("eps_p", m.plastic.eps_p);
    attr("plastic_rms", m.plastic_fit.rms);
    attr("tilt_theta_deg", rad_to_deg(m.tilt.theta_major));
    attr("tilt_axis_deg", rad_to_deg(m.tilt.axis_angle));
    attr("alpha", m.coefficients.alpha);
    attr("beta", m.coefficients.beta);
    attr("gamma", m.coefficients.gamma);
    flag("cone_possible", cone_possible(m.coefficients));
    flag("elastically_admissible", elastically_admissible(m.elastic));
    attr("nu_admissible_min", m.poisson.lo);
    attr("nu_admissible_max", m.poisson.hi);
    attr("plastic_fit_range_start", wrap_degrees(rad_to_deg(m.half_plane.start)));
    attr("plastic_fit_range_end", wrap_degrees(rad_to_deg(m.half_plane.end)));
    flag("model_unstable", !m.cones.empty());
    flag("elastic_from_reference", m.reference.has_value());
    put("/split/elastic_strain_rendulic", flat2(m.elastic_strain), {P, 2});
    put("/split/plastic_strain_rendulic", flat2(m.plastic_strain), {P, 2});
    const size_t M = m.theta_deg.size();
    put("/model/theta", m.theta_deg, {M});
    put("/model/w2", m.w2, {M});
    put("/model/w2_normalized", m.w2_normalized, {M});
    put("/model/strain_rendulic", flat2(m.strain), {M, 2});
    put("/model/elastic_strain_rendulic", flat2(m.model_elastic), {M, 2});
    put("/model/plastic_strain_rendulic", flat2(m.model_plastic), {M, 2});
    // The boundary of eq. 4.26 (Fig. 4.25), E_v/E_h from 0.1 to 10 on a log grid.
    std::vector<double> ratio, lo, hi;
    for (int k = 0; k <= 200; ++k) {
      ratio.push_back(std::pow(10.0, -1.0 + 0.01 * k));
      const PoissonBounds b = admissible_poisson(ratio.back());
      lo.push_back(b.lo), hi.push_back(b.hi);
    }
    put("/admissibility/ev_over_eh", ratio, {ratio.size()});
    put("/admissibility/nu_min", lo, {lo.size()});
    put("/admissibility/nu_max", hi, {hi.size()});
    if (!m.scans.empty()) {
      const size_t S = m.scans.size();
      std::vector<double> f, w, width;
      std::vector<int64_t> possible;
      for (const auto& sc : m.scans) {
        f.push_back(sc.factor), width.push_back(sc.cone_width_deg), possible.push_back(sc.cone_possible ? 1 : 0);
        w.insert(w.end(), sc.w2_normalized.begin(), sc.w2_normalized.end());
      }
      put("/scan/eps_p_factor", f, {S});
      put("/scan/w2_normalized", w, {S, M});
      put("/scan/cone_width", width, {S});
      put("/scan/cone_possible", possible, {S});
    }
    if (m.reference) {
      attr("reference_E_h", m.reference->elastic.E_h);
      attr("reference_E_v", m.reference->elastic.E_v);
      attr("reference_nu", m.reference->elastic.nu);
      attr("reference_phi_deg", rad_to_deg(m.reference->plastic.phi));
      attr("reference_dphi_deg", rad_to_deg(m.reference->plastic.dphi));
      attr("reference_eps_p", m.reference->plastic.eps_p);
      attr("eps_p_fixed_flow", m.fixed_flow.eps_p);
      attr("plastic_rms_fixed_flow", m.fixed_flow_fit.rms);
      put("/model/w2_normalized_fixed_flow", m.fixed_flow_w2_normalized, {M});
    }
    std::vector<double> ms, me;
    for (const auto& c : m.cones) ms.push_back(c.start_deg), me.push_back(c.end_deg);
    put("/model/cone_start", ms, {ms.size()});
    put("/model/cone_end", me, {me.size()});
  }
  if (extra) extra(o);
  write_provenance(w, prov);
  commit_with(w, side);
}

ReferenceModel read_reference_model(const std::string& path) {
  H5Reader r(path);
  validate_against_schema(r, kW2envSchemaName);
  if (!r.has_attr("/", "E_h") || !r.has_attr("/", "phi_deg"))
    throw InputError(path + ": /@E_h: no fitted model (a reference is an envelope fitted to elastic probes, or a refit)");
  ReferenceModel m;
  m.elastic = {r.attr_double("/", "E_h"), r.attr_double("/", "E_v"), r.attr_double("/", "nu")};
  m.plastic = {written_radians(r.attr_double("/", "phi_deg")), written_radians(r.attr_double("/", "dphi_deg")), r.attr_double("/", "eps_p")};
  return m;
}

}  // namespace lab
