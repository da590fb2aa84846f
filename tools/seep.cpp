// seep: pore-scale finite volume flow (PFV) through the packing, one-way
// (pressure map) or coupled with the DEM (thesis sec. 2.4.2, 3.4, 5.1-5.2).
#include <algorithm>
#include <cstdio>

#include "cli/cli.hpp"
#include "core/error.hpp"
#include "dem/engine.hpp"
#include "flow/seep.hpp"
#include "flow/seep_file.hpp"
#include "io/h5.hpp"
#include "io/state_file.hpp"
#include "state/progress.hpp"


int main(int argc, char** argv) {
  using namespace lab;
  cli::Common c{ToolId::seep};
  CLI::App app{c.about(
      "DEM-PFV flow through the packing (Chareyre et al. 2012; thesis sec. 2.4.2, 3.4, 5.1-5.2).\n"
      "Pressure p0 = I rho_f g l (eq. 3.17, rho_f = 1000 kg/m^3, g = 9.81 m/s^2, l the box length along\n"
      "the flow) on the upstream face (the min face of --direction; '-x' puts it on the max face), 0 on\n"
      "the downstream face, no flux through the four others. Conductance g = A R_h^2 / (2 mu) (eq. 2.31-\n"
      "2.33 with R_h squared), fluid forces eq. 2.35, 2.37, 2.38.\n"
      "  one-way: pressure field on the input geometry (for transport --pressure).\n"
      "  coupled: DEM + flow for --duration; downstream wall fixed, the other walls keep the effective\n"
      "           stress of the input (compression positive). Mesh rebuilt every --retriangulate-every\n"
      "           steps (skipped while nothing moved more than --retriangulate-displacement radii) or\n"
      "           when the volumetric strain since the last mesh exceeds --retriangulate-strain;\n"
      "           every --fluid-every steps the transient (dV/dt) pressure is solved if sum|dV/dt|\n"
      "           exceeds --solve-tolerance times the through flux (1 and 0: every step, as YADE).\n"
      "Output: the final state plus /flow (pore_center m, pore_pressure Pa, ...), root attributes\n"
      "permeability (m^2), flux_in, flux_out (m^3/s); coupled: /history (strains, transportable and\n"
      "clogged counts, core pressure, eroded_mass kg), /tracking (D_true, D_short of eq. 3.18); states at\n"
      "--save-times and, with --burst-every, densely inside the bursts of kinetic energy (Fig. 5.9-5.16)."),
               c.name()};
  SeepSpec spec;
  std::string input, direction, mode = "one-way", save_times, save_prefix, slip;
  app.add_option("input", input, "input state file")->required()->check(cli::existing_file());
  app.add_option("--gradient", spec.gradient, "hydraulic gradient I (eq. 3.17), 1")->required()
      ->check(cli::non_negative());
  app.add_option("--direction", direction, "flow direction: x, y, z (upstream on the min face) or -x, -y, -z")
      ->required()->check(CLI::IsMember({"x", "y", "z", "-x", "-y", "-z"}));
  app.add_option("--mode", mode, "one-way or coupled")->check(CLI::IsMember({"one-way", "coupled"}))
      ->capture_default_str();
  app.add_option("--duration", spec.duration, "coupled run length, s")->check(cli::positive());
  app.add_flag("--extract", spec.extract,
               "coupled: remove particles reaching the downstream wall (prediction/correction of sec. 5.2.3)");
  app.add_option("--predict-every", spec.predict_every, "extraction check interval K1, steps")
      ->check(cli::positive())->capture_default_str();
  app.add_option("--delete-every", spec.delete_every, "extraction deletion interval K2, steps")
      ->check(cli::positive())->capture_default_str();
  app.add_option("--viscosity", spec.viscosity, "fluid dynamic viscosity, Pa s")->check(cli::positive())
      ->capture_default_str();
  app.add_flag("--slip-walls{yade}", slip,
               "walls frictionless for the fluid: their area is not wetted surface in R_h and takes no viscous "
               "force; 'yade' (the bare flag): as YADE's default slipBoundary, which also scales R_h of wall facets "
               "by 2^-1/4 (one wall vertex) or 4^-1/4 (two); '--slip-walls=symmetry': walls as mirror planes, "
               "without that factor. Default: no-slip walls")
      ->check(CLI::IsMember({"yade", "symmetry"}));
  app.add_option("--retriangulate-every", spec.retriangulate_every, "rebuild the mesh every K steps; doubling, up to 8 K, while each rebuild finds the cells of the "
                 "last mesh (a packing at rest)")
      ->check(cli::positive())->capture_default_str();
  app.add_option("--retriangulate-strain", spec.retriangulate_strain,
                 "rebuild the mesh when the volumetric strain since the last one exceeds this, 1")
      ->check(cli::positive())->capture_default_str();
  app.add_option("--retriangulate-displacement", spec.retriangulate_displacement,
                 "skip the K-step rebuild while no particle moved more than this fraction of its radius "
                 "(walls: of the mean radius) since the last mesh; 0: always rebuild, 1")
      ->check(cli::non_negative())->capture_default_str();
  app.add_option("--fluid-every", spec.fluid_every,
                 "coupled: steps M between transient pressure updates (from the displacements since the last one); "
                 "doubling, up to 10 M, while the flow stays steady")
      ->check(cli::positive())->capture_default_str();
  app.add_option("--solve-tolerance", spec.solve_tolerance,
                 "solve the transient pressure when sum|dV/dt| may exceed this times the through flux, 1")
      ->check(cli::non_negative())->capture_default_str();
  app.add_option("--history-rows", spec.history_rows, "about this many history rows")
      ->check(cli::size(256, "row"))->capture_default_str();  // about 30 columns of float64
  app.add_option("--profile-bins", spec.profile_bins, "slabs of the pressure profile")
      ->check(cli::size(64, "bin"))->capture_default_str();  // position, mean, stddev, linear, count (+ series)
  app.add_option("--save-times", save_times, "coupled: save states at these run times, s (list)");
  app.add_option("--save-prefix", save_prefix, "path prefix of saved states (default: OUT without .h5)");
  auto* burst_every = app.add_option(
      "--burst-every", spec.burst_every,
      "coupled: dense saving around the bursts of kinetic energy: a state PREFIX_t<time>.h5 at every multiple of "
      "this run time, s, while the mean kinetic energy per particle exceeds --burst-energy or did within "
      "--burst-tail (not at the last step, the output); at least the time step; 0: none");
  burst_every->check(cli::non_negative())->capture_default_str();
  app.add_option("--burst-energy", spec.burst_energy,
                 "coupled: burst threshold on the mean kinetic energy per particle, J (default E_c* of thesis "
                 "sec. 4.3.1)")
      ->check(cli::non_negative())->capture_default_str();
  auto* burst_tail = app.add_option("--burst-tail", spec.burst_tail,
                                    "coupled: the window stays open this long after the energy falls back below "
                                    "--burst-energy, s (default 10 x --burst-every)")
                         ->check(cli::non_negative());
  cli::add_common(app, c);

  return cli::run_tool(app, c, argc, argv, [&]() {
    c.state_file = input;  // prefixes the messages of a StateError
    spec.reverse = direction[0] == '-';
    spec.axis = direction.back() - 'x';
    spec.coupled = mode == "coupled";
    spec.walls = slip == "yade" ? pfv::WallSlip::Yade : slip == "symmetry" ? pfv::WallSlip::Symmetry : pfv::WallSlip::None;
    if (spec.coupled && !(spec.duration > 0)) throw UsageError("--mode coupled needs --duration S");
    if (!spec.coupled && spec.extract) throw UsageError("--extract needs --mode coupled");
    if (burst_tail->count() == 0) spec.burst_tail = 10 * spec.burst_every;
    if (!spec.coupled && spec.burst_every > 0) throw UsageError("--burst-every needs --mode coupled");
    if (!save_times.empty()) spec.save_times = cli::parse_list(save_times, "--save-times");
    std::sort(spec.save_times.begin(), spec.save_times.end());
    spec.save_times.erase(std::unique(spec.save_times.begin(), spec.save_times.end()), spec.save_times.end());
    save_prefix = cli::save_prefix(save_prefix, c.out);
    c.outputs.states(save_prefix, seep_save_labels(spec));
    c.outputs.check();
    cli::DynamicRun run(c, {input});
    State s = run.start(input);
    if (const double dt = run_timestep(s); spec.burst_every > 0 && spec.burst_every < dt) {
      char msg[160];
      std::snprintf(msg, sizeof msg, "--burst-every: %g s is shorter than the time step %g s", spec.burst_every, dt);
      throw UsageError(msg);
    }
    // A resumed coupled run continues from the driver state of its checkpoint,
    // and each checkpoint carries it.
    SeepCarry carry;
    if (spec.coupled && SeepProgress(s).resumed()) carry = read_seep_carry(cli::checkpoint_path(c.out));
    run.checkpoint_extra = [&](H5Writer& w) { write_seep_carry(w, carry); };
    const SeepResult r = run_seep(s, spec, run.options, run.save, spec.coupled ? &carry : nullptr);
    run.finish(s, r.target_reached, [&](H5Writer& w) { write_seep_output(w, spec, r); });
    std::printf("%s: p0 %.4g Pa, permeability %.4e m^2, flux in %.4e out %.4e m^3/s", c.out.c_str(),
                r.upstream_pressure, r.permeability, r.flux_in, r.flux_out);
    if (spec.coupled)
      std::printf(", %lld steps, %lld triangulations, %lld solves, eroded %.3e kg%s", (long long)r.steps,
                  (long long)r.triangulations, (long long)r.solves, r.eroded_mass,
                  r.target_reached ? "" : " (step budget: not finished)");
    std::printf("\n");
    return 0;
  });
}
