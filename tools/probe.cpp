// probe: one stress probe of direction theta in the Rendulic plane from an
// equilibrium state, to the next equilibrium (sec. 4.2.2-4.2.4, 4.4.1).
#include <cmath>
#include <cstdio>

#include "cli/cli.hpp"
#include "core/error.hpp"
#include "dem/engine.hpp"
#include "directional/stress_probe.hpp"
#include "io/h5.hpp"
#include "io/state_file.hpp"
#include "state/progress.hpp"

int main(int argc, char** argv) {
  using namespace lab;
  cli::Common c{ToolId::probe};
  CLI::App app{c.about(
      "stress probe from an equilibrium state (normally the output of stabilize).\n"
      "The six walls are stress-controlled to follow\n"
      "  sigma_xx = sigma_yy = sigma_xx0 + f(t) |ds| cos(theta) / sqrt(2),  sigma_zz = sigma_zz0 + f(t) |ds| sin(theta)\n"
      "with f ramping linearly from 0 to 1 at --rate (|ds| per second), then held until F_unb < --funb\n"
      "and every stress is within 1 % of |ds| of its target. Compression and contraction are positive;\n"
      "theta = 90 deg is axial loading, 0 deg lateral loading. The output is a state file whose root\n"
      "attributes hold theta, magnitude, dsigma, dstrain (between the two equilibria), w2 = dsigma:dstrain,\n"
      "w2_normalized (eq. 4.5) and converged (data-schema/probe-v1.schema); /history holds the transient.\n"
      "--friction 90 gives the elastic response (sec. 4.4.1; the output keeps that friction in /material).\n"
      "--stiffness-scale r first changes k_n (and k_t) gradually to r k_n, re-stabilizing after each\n"
      "change of at most --stiffness-step (sec. 4.2.4)."),
               c.name()};
  ProbeSpec spec;
  std::string input, prefix;
  bool force = false;
  app.add_option("input", input, "input state file (at equilibrium)")->required()->check(cli::existing_file());
  app.add_option("--theta", spec.theta_deg, "probe direction in the Rendulic plane, degrees")->required()
      ->check(cli::range(-360.0, 720.0));
  app.add_option("--magnitude", spec.magnitude, "|d sigma|, Pa")->check(cli::positive())->capture_default_str();
  app.add_option("--rate", spec.rate, "stress rate |d sigma| per second, Pa/s")->check(cli::positive())
      ->capture_default_str();
  app.add_option("--friction", spec.friction_deg, "interparticle friction angle during the probe, degrees")
      ->check(cli::range(0.0, 90.0));
  app.add_option("--stiffness-scale", spec.stiffness_scale, "k_n^new / k_n applied before the probe")
      ->check(cli::range(0.1, 10.0))->capture_default_str();
  app.add_option("--stiffness-step", spec.stiffness_step, "largest change of k_n^new / k_n per stage")
      ->check(cli::range(1e-4, 1.0))->capture_default_str();
  app.add_option("--funb", spec.funb, "F_unb tolerance of both equilibria")->check(cli::positive())
      ->capture_default_str();
  app.add_option("--save-every", spec.save_every, "write an intermediate state every K steps (0: none)")
      ->check(cli::non_negative());
  app.add_flag("--save-ramp-start", spec.save_ramp_start,
               "also write the state when the ramp starts (after the stiffness stages) as PREFIX_ramp.h5");
  app.add_option("--box", spec.box, "control box xmin,xmax,ymin,ymax,zmin,zmax, m: /history adds the kinetic "
                 "energy (box_kinetic_energy) and count (box_particles) of the particles centred in it")
      ->delimiter(',')->expected(6);
  app.add_option("--save-prefix", prefix, "path prefix of intermediate states (default: output name without .h5)");
  app.add_flag("--force", force, "accept an input that is not at equilibrium (F_unb > 10 x --funb)");
  cli::add_common(app, c);

  return cli::run_tool(app, c, argc, argv, [&]() {
    c.state_file = input;  // prefixes the messages of a StateError
    for (int ax = 0; ax < 3 && !spec.box.empty(); ++ax)
      if (!(spec.box[2 * ax] < spec.box[2 * ax + 1]))
        throw UsageError("--box: each minimum must be below its maximum (xmin,xmax,ymin,ymax,zmin,zmax)");
    prefix = cli::save_prefix(prefix, c.out);
    c.outputs.states(prefix, probe_save_labels(spec));
    c.outputs.check();
    const cli::DynamicRun run(c, {input});
    State s = run.start(input);
    if (!RunProgress(s).resumed()) {
      const auto sigma = wall_stress(s.walls);
      if (!(sigma[0] > 0 && sigma[4] > 0 && sigma[8] > 0))
        throw InputError(input + ": /walls/force: the input is not under compression");
      // F_unb of the geometry as it is (the stored forces could be stale).
      State copy = s;
      Engine check(copy);
      check.refresh_forces();
      const double funb = check.unbalanced_force();
      if (funb > 10 * spec.funb && !force) {
        char msg[200];
        std::snprintf(msg, sizeof msg, ": not at equilibrium (F_unb = %.3g > 10 x --funb = %.3g); stabilize it or give --force",
                      funb, 10 * spec.funb);
        throw InputError(input + msg);
      }
    }
    ProbeRecord record;
    const bool ok = run_probe(s, spec, run.options, run.save, record);
    run.finish(s, ok, [&](H5Writer& w) { write_probe_attributes(w, record); });
    const ProbeResult& r = record.result;
    std::printf("%s: theta %.2f deg, |ds| %.4g Pa, W2 %.4g Pa, W2n %.4f, |de| %.3e, equilibrium %s\n", c.out.c_str(),
                r.theta_deg, frobenius(r.dsigma), second_order_work(r.dsigma, r.dstrain),
                normalized_second_order_work(r.dsigma, r.dstrain), frobenius(r.dstrain),
                ok ? "reached" : "not reached (step budget)");
    return 0;
  });
}
