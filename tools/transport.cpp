// transport: particle propagation on a pore network (thesis §3.3.3, eq.
// 3.14-3.16; directional analysis §5.2.4). Output: data-schema/transport-v1.schema.
#include <chrono>
#include <cmath>
#include <cstdio>

#include "cli/cli.hpp"
#include "core/error.hpp"
#include "io/state_file.hpp"
#include "transport/network_file.hpp"
#include "transport/propagation.hpp"
#include "transport/transport_file.hpp"
#include "transport/transport_run.hpp"

int main(int argc, char** argv) {
  using namespace lab;
  using namespace lab::transport;
  cli::Common c{ToolId::transport};
  CLI::App app{c.about(
      "paths of particles of radius r on a pore network (porenet output), thesis sec. 3.3.3.\n"
      "From pore i a particle moves to the neighbour k with constriction radius R_ik > r and lower\n"
      "pressure that maximises |grad p_ik| R_ik^2 (eq. 3.14-3.15, |grad p_ik| = |p_i - p_k| / l_ik);\n"
      "a path ends where no neighbour qualifies, or at the boundary (a move out of the network).\n"
      "For every start pore and radius: D_true, D_short, tortuosity (eq. 3.16), percolation; means\n"
      "per radius (Fig. 3.17), densities of D / r_mean, and with --sweep a directional analysis\n"
      "(Fig. 5.25). Pressure: linear along theta in the (x, z) plane (0 = x, 90 = z), or a seep file.\n"
      "With --paths N (default 60, as thesis Fig. 3.16) the file also holds N paths of the smallest\n"
      "radius as polylines (/path_lines), from start pores spread evenly over the network (farthest-point\n"
      "sampling from the pore nearest the centroid), and OUT.xmf beside it shows them in ParaView.\n"
      "SI units (m, Pa). --pressure-gradient was --gradient, which is refused: seep's --gradient is the\n"
      "dimensionless hydraulic gradient I."),
               c.name()};
  std::string input, seep_file, radii_text = "0,0.05,0.1,0.15,0.2,0.25,0.3,0.35,0.4,0.45,0.5,0.55,0.6,0.65,0.7,0.75,0.8,0.85,0.9,0.95";
  std::string rule_text = "accessible", nodes_text = "power";
  double theta = 0, gradient = 1.0;
  int sweep = 0, bins = 40, drawn = 60;
  app.add_option("input", input, "porenet file")->required()->check(cli::existing_file());
  auto* th = app.add_option("--theta", theta, "flow direction of the linear pressure map, deg (0: +x, 90: +z)")
                 ->capture_default_str();
  auto* gr = app.add_option("--pressure-gradient", gradient,
                            "pressure gradient of the linear map, Pa/m (paths do not depend on it)")
                 ->check(cli::positive())->capture_default_str();
  cli::add_renamed(app, "--gradient", "--pressure-gradient",
                   "Pa/m; seep's --gradient is the dimensionless hydraulic gradient I");
  auto* pr = app.add_option("--pressure", seep_file,
                            "seep output: pore pressures /flow/pore_pressure at /flow/pore_center; each pore takes "
                            "the nearest seep pore to its power centre")
                 ->check(cli::existing_file());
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
                 ->check(cli::range(1, 3600));
  sw->excludes(pr);
  app.add_option("--paths", drawn,
                 "paths of the smallest radius stored as polylines (/path_lines, shown by OUT.xmf), start pores "
                 "spread evenly by farthest-point sampling; 0: none")
      ->check(cli::range(0, 1000000))->capture_default_str();
  app.add_option("--bins", bins, "bins of the travel-distance densities")->check(cli::range(1, 100000))->capture_default_str();
  cli::add_common(app, c);

  return cli::run_tool(app, c, argc, argv, [&]() {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    const std::vector<double> radii_rel = cli::parse_list(radii_text, "--radii");
    if (radii_rel.empty()) throw UsageError("--radii: no radius given");
    for (double v : radii_rel)
      if (!(v >= 0) || !std::isfinite(v)) throw UsageError("--radii: radii must be finite and >= 0");
    if (!std::isfinite(theta)) throw UsageError("--theta: not a finite angle");
    const Rule rule = rule_text == "literal" ? Rule::Literal : Rule::Accessible;
    std::vector<std::string> inputs{input};
    if (!seep_file.empty()) inputs.push_back(seep_file);

    TransportSpec spec;
    spec.radius_over_rmean = radii_rel;
    spec.rule = rule;
    spec.rule_name = rule_text;
    spec.nodes_name = nodes_text;
    spec.bins = bins;
    spec.theta = theta;
    spec.gradient = gradient;
    spec.sweep = sweep;
    spec.drawn = static_cast<size_t>(drawn);
    const Network net = read_network(input, nodes_text == "power" ? NodePosition::Power : NodePosition::Center);
    if (net.pore_count() == 0) throw InputError(input + ": /pores: the network has no pores");
    SeepPressureField seep;
    if (!seep_file.empty()) {
      read_seep_pressure(seep_file, seep.center, seep.pressure);
      check_same_state(input, seep_file);
    }
    const auto t1 = clock::now();
    TransportTimes times;
    const TransportFile f = run_transport(net, spec, seep_file.empty() ? nullptr : &seep, &times);
    const auto t3 = clock::now();
    write_transport(c.out, f, c.provenance(inputs));
    const auto t4 = clock::now();

    const PathMeans m0 = means(f.paths[0]);
    auto sec = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    std::printf("%s: %zu pores, %zu radii; r = %g r_mean: mean D_true %.2f r_mean, D_short %.2f r_mean, T %.3f, "
                "percolation %.3f; time: read %.3f s, paths %.3f s, sweep %.3f s, write %.3f s, total %.3f s\n",
                c.out.c_str(), f.pore_count, f.radius.size(), radii_rel[0], m0.d_true / net.r_mean, m0.d_short / net.r_mean, m0.tortuosity, m0.percolation,
                sec(t0, t1), times.paths, times.sweep, sec(t3, t4), sec(t0, t4));
    return 0;
  });
}
