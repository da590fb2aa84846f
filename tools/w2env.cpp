// w2env: gathers the probes of one state into a directional analysis
// (sec. 2.2.4, 4.2.2, 4.4): normalized W2 envelope, instability cones, strain
// response envelope and, with elastic probes, the elasto-plastic fit.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "cli/cli.hpp"
#include "core/constants.hpp"
#include "core/error.hpp"
#include "directional/analysis_file.hpp"
#include "directional/cone_search_file.hpp"
#include "directional/envelope_plot.hpp"
#include "directional/probe_file.hpp"

int main(int argc, char** argv) {
  using namespace lab;
  cli::Common c{ToolId::w2env};
  CLI::App app{c.about(
      "directional analysis of the probes of one state (probe outputs of different\n"
      "directions). Writes per direction theta, d sigma, d eps, W2 = d sigma : d eps and the\n"
      "normalized W2 (eq. 4.5), the instability cones (theta ranges with W2 < 0, interpolated),\n"
      "the strain response envelope (sqrt(2) d eps_xx, d eps_zz), and with --elastic probes\n"
      "(probe --friction 90, same directions) the elastic/plastic split, the fit of E_h, E_v, nu\n"
      "(eq. 4.10) and phi, dphi, eps_p (eq. 4.18), the analytic envelope (eq. 4.23-4.24) and\n"
      "the conditions 4.25-4.26 (data-schema/w2env-v1.schema). Compression positive.\n"
      "--eps-p-factors adds the model envelopes with eps_p scaled (Fig. 4.26). --reference\n"
      "refits the probes of a changed microstructure (rattlers removed or added, sec. 4.6.3)\n"
      "against the model of another w2env file: its elasticity and loading normal phi + dphi\n"
      "are kept, phi and eps_p refitted (Table 4.2), and eps_p alone with its phi, dphi.\n"
      "--plot draws the envelope and the strain response as SVG (pipelines/plots/plot_w2env.py\n"
      "overlays several w2env files). /cones also holds each edge's bracket (the probed directions\n"
      "either side of it) and its W2n-interpolated zero. --next-directions FILE writes the\n"
      "directions a cone search probes next, one a line (%g; empty when the search is done):\n"
      "new ones only where W2n changes sign between neighbours (until each edge's bracket is\n"
      "within --edge-tolerance) or has a local minimum below --margin (lib/README.md, \"Cone\n"
      "search\"; pipelines/cones.mk runs the rounds)."),
               c.name()};
  std::vector<std::string> inputs, elastic_inputs;
  std::string plot, factors, reference;
  app.add_option("probes", inputs, "probe output files of one state")->required()->check(cli::existing_file());
  auto* el = app.add_option("--elastic", elastic_inputs, "elastic probes (friction 90 deg) of the same state")
      ->check(cli::existing_file());
  app.add_option("--eps-p-factors", factors,
                 "comma-separated factors on the fitted eps_p: model envelopes with the other parameters kept");
  app.add_option("--reference", reference, "w2env file with a fitted model to refit against (no --elastic then)")
      ->check(cli::existing_file())->excludes(el);
  auto* plot_opt = app.add_option("--plot", plot, "also write the figure (an .svg file): the output and it, or neither");
  std::string next_file;
  ConeSearchOptions search;
  int64_t search_round = -1;
  auto* nd = app.add_option("--next-directions", next_file,
                            "write the cone search's next directions to FILE (one a line, %g; empty: done)");
  app.add_option("--edge-tolerance", search.edge_tolerance_deg, "cone search: bracket width of a found edge, deg (default 1)")
      ->check(cli::range(0.1, 90))->needs(nd);
  app.add_option("--margin", search.margin, "cone search: W2n below which a local minimum is searched (default 0.05)")
      ->check(cli::range(0, 2))->needs(nd);
  app.add_option("--search-round", search_round, "cone search: the round of the newest probes, recorded in the file")
      ->check(CLI::NonNegativeNumber)->needs(nd);
  cli::add_common(app, c);
  c.xdmf = false;  // the w2env file has no .xmf

  return cli::run_tool(app, c, argc, argv, [&]() {
    if (plot_opt->count() > 0) {
      c.outputs.file(plot, "--plot");
      if (std::filesystem::path(plot).extension() != ".svg")
        throw UsageError("--plot " + plot + ": the figure is written as SVG: name it .svg");
    }
    if (!next_file.empty()) c.outputs.file(next_file, "--next-directions");
    c.outputs.check();
    AnalysisOptions options;
    options.eps_p_factors = cli::parse_list(factors, "--eps-p-factors");
    for (double f : options.eps_p_factors)
      if (f < 0) throw UsageError("--eps-p-factors: factors must be >= 0");
    if (!options.eps_p_factors.empty() && elastic_inputs.empty() && reference.empty())
      throw UsageError("--eps-p-factors: needs a fitted model (--elastic or --reference)");
    if (!reference.empty()) options.reference = read_reference_model(reference);
    std::vector<ProbeResult> probes, elastic;
    for (const auto& f : inputs) probes.push_back(read_probe_record(f).result);
    for (const auto& f : elastic_inputs) {
      elastic.push_back(read_probe_record(f).result);
      if (elastic.back().friction_deg != 90.0)
        throw InputError(f + ": /material/friction_angle: an elastic probe needs friction 90 deg (probe --friction 90)");
    }
    const DirectionalAnalysis a = analyze_directions(probes, elastic, options);
    const Envelope& env = a.envelope;
    const std::vector<BracketedCone> brackets = bracketed_cones(env.theta_deg, env.w2_normalized);
    ConeSearchRecord rec;
    rec.options = search;
    if (!next_file.empty()) {
      try {
        rec.next = next_directions(env.theta_deg, env.w2_normalized, search);
      } catch (const std::invalid_argument& x) {
        throw InputError(std::string("--next-directions: ") + x.what());
      }
      rec.resolved = edges_resolved(brackets, search.edge_tolerance_deg);
      if (search_round >= 0) rec.round = search_round;
    }
    // An envelope of doubtful probes is said to be so, here and in the file.
    if (a.unconverged_count > 0) {
      std::string names;
      for (size_t k = 0; k < probes.size(); ++k)
        if (!probes[k].converged) names += (names.empty() ? "" : ", ") + inputs[k];
      std::fprintf(stderr, "warning: %lld of %zu probes not converged (stopped by their step budget; W2 is not at "
                   "equilibrium): %s (/@unconverged_count)\n", static_cast<long long>(a.unconverged_count),
                   probes.size(), names.c_str());
    }
    if (a.mixed_magnitudes) {
      double lo = probes.front().magnitude, hi = lo;
      for (const auto& p : probes) lo = std::min(lo, p.magnitude), hi = std::max(hi, p.magnitude);
      std::fprintf(stderr, "warning: probes of mixed magnitudes (%g to %g Pa): the envelope compares directions at "
                   "one magnitude (/@mixed_magnitudes)\n", lo, hi);
    }
    std::vector<std::string> all = inputs;
    all.insert(all.end(), elastic_inputs.begin(), elastic_inputs.end());
    if (!reference.empty()) all.push_back(reference);
    std::vector<SideFile> side;
    if (plot_opt->count() > 0) side.push_back({plot, envelope_svg(a, std::filesystem::path(c.out).filename().string())});
    if (!next_file.empty()) side.push_back({next_file, direction_lines(rec.next)});
    const Provenance prov = c.provenance(all);
    write_directional_analysis(c.out, a, prov,
                               [&](SchemaWriter& o) {
                                 put_cone_brackets(o, brackets);
                                 if (!next_file.empty()) put_cone_search(o, rec);
                               },
                               side);
    const Envelope& e = a.envelope;
    std::printf("%s: %zu directions, W2n min %.4f at %.1f deg, %s", c.out.c_str(), e.theta_deg.size(), e.w2n_min,
                e.theta_min_deg, e.unstable() ? "unstable, cones" : "stable");
    for (const auto& k : e.cones) std::printf(" [%.1f, %.1f]", k.start_deg, k.end_deg);
    if (a.model)
      std::printf("; E_h %.4g Pa, E_v %.4g Pa, nu %.3f, phi %.1f deg, dphi %.1f deg, eps_p %.3g", a.model->elastic.E_h,
                  a.model->elastic.E_v, a.model->elastic.nu, rad_to_deg(a.model->plastic.phi),
                  rad_to_deg(a.model->plastic.dphi), a.model->plastic.eps_p);
    if (a.model && a.model->reference) std::printf(" (refit; eps_p %.3g with the reference's phi, dphi)", a.model->fixed_flow.eps_p);
    if (!next_file.empty())
      std::printf("; cone search: %zu next directions%s", rec.next.size(), rec.next.empty() ? " (done)" : "");
    if (a.unconverged_count > 0 || a.mixed_magnitudes) std::printf(" (doubtful: see the warnings)");
    std::printf("\n");
    return 0;
  });
}
