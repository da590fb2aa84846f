// transport: particle propagation on a pore network (thesis §3.3.3, eq.
// 3.14-3.16; directional analysis §5.2.4). Output: data-schema/transport-v1.schema.
#include <chrono>
#include <cmath>
#include <cstdio>

#include "cli/cli.hpp"
#include "core/error.hpp"
#include "geom/pore_network.hpp"
#include "io/h5.hpp"
#include "io/schema.hpp"
#include "io/state_io.hpp"
#include "transport/network_file.hpp"
#include "transport/propagation.hpp"

int main(int argc, char** argv) {
  using namespace lab;
  using namespace lab::transport;
  CLI::App app{
      "transport: paths of particles of radius r on a pore network (porenet output), thesis sec. 3.3.3.\n"
      "From pore i a particle moves to the neighbour k with constriction radius R_ik > r and lower\n"
      "pressure that maximises |grad p_ik| R_ik^2 (eq. 3.14-3.15, |grad p_ik| = |p_i - p_k| / l_ik);\n"
      "a path ends where no neighbour qualifies, or at the boundary (a move out of the network).\n"
      "For every start pore and radius: D_true, D_short, tortuosity (eq. 3.16), percolation; means\n"
      "per radius (Fig. 3.17), densities of D / r_mean, and with --sweep a directional analysis\n"
      "(Fig. 5.25). Pressure: linear along theta in the (x, z) plane (0 = x, 90 = z), or a seep file.\n"
      "SI units (m, Pa).",
      "transport"};
  cli::Common c;
  std::string input, seep_file, radii_text = "0,0.05,0.1,0.15,0.2,0.25,0.3,0.35,0.4,0.45,0.5,0.55,0.6,0.65,0.7,0.75,0.8,0.85,0.9,0.95";
  std::string rule_text = "accessible", nodes_text = "power";
  double theta = 0, gradient = 1.0;
  int sweep = 0, bins = 40;
  app.add_option("input", input, "porenet file")->required()->check(CLI::ExistingFile);
  auto* th = app.add_option("--theta", theta, "flow direction of the linear pressure map, deg (0: +x, 90: +z)")
                 ->capture_default_str();
  auto* gr = app.add_option("--gradient", gradient, "pressure gradient of the linear map, Pa/m (paths do not depend on it)")
                 ->check(CLI::PositiveNumber)->capture_default_str();
  auto* pr = app.add_option("--pressure", seep_file,
                            "seep output: pore pressures /flow/pore_pressure at /flow/pore_center; each pore takes "
                            "the nearest seep pore to its power centre")
                 ->check(CLI::ExistingFile);
  pr->excludes(th);
  pr->excludes(gr);
  app.add_option("--radii", radii_text, "particle radii, in r_mean (default: 0 to 0.95 by 0.05)")->capture_default_str();
  app.add_option("--rule", rule_text,
                 "accessible: best drag among accessible downstream neighbours; literal: the best drag over all "
                 "neighbours (eq. 3.15 as printed) must be accessible and downstream")
      ->check(CLI::IsMember({"accessible", "literal"}))->capture_default_str();
  app.add_option("--nodes", nodes_text,
                 "node positions: power (power centres, the vertices of the power diagram, as in sec. 3.3.1) or "
                 "center (pore sphere centres)")
      ->check(CLI::IsMember({"center", "power"}))->capture_default_str();
  auto* sw = app.add_option("--sweep", sweep, "directional analysis: N directions theta = 360 k / N (linear map)")
                 ->check(CLI::Range(1, 3600));
  sw->excludes(pr);
  app.add_option("--bins", bins, "bins of the travel-distance densities")->check(CLI::Range(1, 100000))->capture_default_str();
  cli::add_common(app, c, cli::Kind::Static, false);

  return cli::run_tool(app, c, argc, argv, [&]() {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    const std::vector<double> radii_rel = cli::parse_list(radii_text, "--radii");
    if (radii_rel.empty()) throw InputError("--radii: no radius given");
    for (double v : radii_rel)
      if (!(v >= 0) || !std::isfinite(v)) throw InputError("--radii: radii must be finite and >= 0");
    if (!std::isfinite(theta)) throw InputError("--theta: not a finite angle");
    const Rule rule = rule_text == "literal" ? Rule::Literal : Rule::Accessible;
    std::vector<std::string> inputs{input};
    if (!seep_file.empty()) inputs.push_back(seep_file);

    const Network net = read_network(input, nodes_text == "power" ? NodePosition::Power : NodePosition::Center);
    const size_t P = net.pore_count(), X = net.exit_count(), R = radii_rel.size();
    if (P == 0) throw InputError(input + ": /pores: the network has no pores");
    std::vector<double> radii(R);
    for (size_t k = 0; k < R; ++k) radii[k] = radii_rel[k] * net.r_mean;

    PressureMap p;
    size_t exact = 0;
    if (seep_file.empty()) {
      p = linear_pressure(net, theta, gradient);
    } else {
      std::vector<Vec3> sc;
      std::vector<double> sp;
      read_seep_pressure(seep_file, sc, sp);
      p = seep_pressure(net, sc, sp, &exact);
    }
    const auto t1 = clock::now();
    const Moves moves = build_moves(net, p, rule);
    std::vector<Paths> paths(R);
#pragma omp parallel for schedule(dynamic, 1)
    for (size_t k = 0; k < R; ++k) paths[k] = all_paths(net, moves, radii[k]);
    const auto t2 = clock::now();

    // Directional sweep (linear map only).
    std::vector<double> sweep_theta, sw_true, sw_short, sw_tort, sw_perc;
    if (sweep > 0) {
      sweep_theta.resize(sweep);
      sw_true.resize(static_cast<size_t>(sweep) * R);
      sw_short.resize(sw_true.size());
      sw_tort.resize(sw_true.size());
      sw_perc.resize(sw_true.size());
#pragma omp parallel for schedule(dynamic, 1)
      for (int s = 0; s < sweep; ++s) {
        sweep_theta[s] = 360.0 * s / sweep;
        const Moves m = build_moves(net, linear_pressure(net, sweep_theta[s], gradient), rule);
        for (size_t k = 0; k < R; ++k) {
          const PathMeans mm = means(all_paths(net, m, radii[k]));
          const size_t q = static_cast<size_t>(s) * R + k;
          sw_true[q] = mm.d_true;
          sw_short[q] = mm.d_short;
          sw_tort[q] = mm.tortuosity;
          sw_perc[q] = mm.percolation;
        }
      }
    }
    const auto t3 = clock::now();

    // Means and densities.
    std::vector<double> m_true(R), m_short(R), m_tort(R), m_perc(R), m_moving(R), m_steps(R);
    double dmax = 0;
    for (size_t k = 0; k < R; ++k) {
      const PathMeans mm = means(paths[k]);
      m_true[k] = mm.d_true;
      m_short[k] = mm.d_short;
      m_tort[k] = mm.tortuosity;
      m_perc[k] = mm.percolation;
      m_moving[k] = mm.moving;
      m_steps[k] = mm.steps;
      for (size_t i = 0; i < P; ++i) dmax = std::max(dmax, paths[k].d_true[i] / net.r_mean);
    }
    const double top = std::max(1.0, std::ceil(dmax));
    std::vector<double> edges(bins + 1);
    for (int b = 0; b <= bins; ++b) edges[b] = top * b / bins;
    std::vector<double> dist_true, dist_short;
    std::vector<double> pt, ps, pto;
    std::vector<int32_t> pst, ppe;
    std::vector<int64_t> pend;
    for (size_t k = 0; k < R; ++k) {
      const Paths& q = paths[k];
      std::vector<double> a(P), b(P);
      for (size_t i = 0; i < P; ++i) {
        a[i] = q.d_true[i] / net.r_mean;
        b[i] = q.d_short[i] / net.r_mean;
      }
      const auto da = geom::probability_density(a, edges), db = geom::probability_density(b, edges);
      dist_true.insert(dist_true.end(), da.begin(), da.end());
      dist_short.insert(dist_short.end(), db.begin(), db.end());
      pt.insert(pt.end(), q.d_true.begin(), q.d_true.end());
      ps.insert(ps.end(), q.d_short.begin(), q.d_short.end());
      pto.insert(pto.end(), q.tortuosity.begin(), q.tortuosity.end());
      pst.insert(pst.end(), q.steps.begin(), q.steps.end());
      ppe.insert(ppe.end(), q.percolated.begin(), q.percolated.end());
      pend.insert(pend.end(), q.end.begin(), q.end.end());
    }

    const Schema& sc = schema("transport-v1");
    H5Writer w(c.out);
    auto put = [&](const std::string& path, const auto& data, const std::vector<size_t>& dims) {
      const SchemaEntry& e = sc.at(path);
      w.write(path, data, dims, e.unit, e.description);
    };
    auto put_attr = [&](const std::string& path, const auto& value) {
      const SchemaEntry& e = sc.at(path);
      w.attr(e.object, e.attribute, value);
      if (e.unit != "-") w.attr(e.object, e.attribute + "_unit", e.unit);
    };
    put_attr("/@schema", std::string("granular-lab/transport"));
    put_attr("/@schema_version", int64_t{1});
    put_attr("/@r_mean", net.r_mean);
    put_attr("/@pressure_source", std::string(seep_file.empty() ? "linear" : "seep"));
    if (seep_file.empty()) {
      put_attr("/@theta", theta);
      put_attr("/@gradient", gradient);
    } else {
      put_attr("/@seep_exact_matches", static_cast<int64_t>(exact));
    }
    put_attr("/@rule", rule_text);
    put_attr("/@nodes", nodes_text);
    put_attr("/@pore_count", static_cast<int64_t>(P));
    put_attr("/@exit_count", static_cast<int64_t>(X));
    put("/pressure/pore", p.pore, {P});
    put("/pressure/exit", p.exit, {X});
    put("/mean/radius", radii, {R});
    put("/mean/radius_over_rmean", radii_rel, {R});
    put("/mean/d_true", m_true, {R});
    put("/mean/d_short", m_short, {R});
    put("/mean/tortuosity", m_tort, {R});
    put("/mean/percolation", m_perc, {R});
    put("/mean/moving", m_moving, {R});
    put("/mean/steps", m_steps, {R});
    put("/paths/d_true", pt, {R, P});
    put("/paths/d_short", ps, {R, P});
    put("/paths/tortuosity", pto, {R, P});
    put("/paths/steps", pst, {R, P});
    put("/paths/end", pend, {R, P});
    put("/paths/percolated", ppe, {R, P});
    const size_t B = static_cast<size_t>(bins);
    put("/distribution/bin_edges", edges, {B + 1});
    put("/distribution/d_true", dist_true, {R, B});
    put("/distribution/d_short", dist_short, {R, B});
    if (sweep > 0) {
      const size_t S = static_cast<size_t>(sweep);
      put("/sweep/theta", sweep_theta, {S});
      put("/sweep/d_true", sw_true, {S, R});
      put("/sweep/d_short", sw_short, {S, R});
      put("/sweep/tortuosity", sw_tort, {S, R});
      put("/sweep/percolation", sw_perc, {S, R});
    }
    write_provenance(w, Provenance{"transport", cli::command_line(argc, argv), inputs, cli::thread_count(), std::nullopt});
    w.commit();
    const auto t4 = clock::now();

    auto sec = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    std::printf("%s: %zu pores, %zu radii; r = %g r_mean: mean D_true %.2f r_mean, D_short %.2f r_mean, T %.3f, "
                "percolation %.3f; time: read %.3f s, paths %.3f s, sweep %.3f s, write %.3f s, total %.3f s\n",
                c.out.c_str(), P, R, radii_rel[0], m_true[0] / net.r_mean, m_short[0] / net.r_mean, m_tort[0], m_perc[0],
                sec(t0, t1), sec(t1, t2), sec(t2, t3), sec(t3, t4), sec(t0, t4));
    return 0;
  });
}
