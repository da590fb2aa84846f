// stabilize: hold a stress state until F_unb < tolerance and report the
// delayed strain (sec. 4.2.1).
#include <cstdio>

#include "cli/cli.hpp"
#include "core/error.hpp"
#include "dem/loading.hpp"
#include "dem/measures.hpp"
#include "io/state_file.hpp"
#include "state/progress.hpp"

int main(int argc, char** argv) {
  using namespace lab;
  cli::Common c{ToolId::stabilize};
  CLI::App app{c.about(
      "hold the stress state of the input (or sigma_xx = sigma_yy = --confining,\n"
      "sigma_zz = sigma_0 (3 + 2 eta)/(3 - eta) for --eta, i.e. q/p = eta) with stress servos on\n"
      "all walls until F_unb < --funb. The delayed strain (contraction positive) is written to /run."),
               c.name()};
  StabilizeSpec spec;
  std::string input;
  double eta = -1, confining = -1;
  app.add_option("input", input, "input state file")->required()->check(cli::existing_file());
  auto* e = app.add_option("--eta", eta, "stress ratio q/p to impose")->check(cli::range(0.0, 2.99));
  auto* p = app.add_option("--confining", confining, "lateral stress sigma_0, Pa")->check(cli::positive());
  e->needs(p);
  p->needs(e);
  app.add_option("--funb", spec.funb, "F_unb tolerance")->check(cli::positive())->capture_default_str();
  cli::add_common(app, c);

  return cli::run_tool(app, c, argc, argv, [&]() {
    c.state_file = input;  // prefixes the messages of a StateError
    const cli::DynamicRun run(c, {input});
    State s = run.start(input);
    if (eta >= 0) {
      spec.stress = {confining, confining, axial_stress_for_eta(confining, eta)};
    } else {
      const auto sigma = wall_stress(s.walls);
      if (!(sigma[0] > 0 && sigma[4] > 0 && sigma[8] > 0))
        throw InputError(input + ": /walls/force: input is not under compression; give --eta and --confining");
      spec.stress = {sigma[0], sigma[4], sigma[8]};
    }
    // The targets are recorded; a resumed run keeps those of the first run
    // (the held stress of the input has moved since).
    StabilizeProgress progress(s);
    if (progress.target_stress.has()) {
      const Vec3 kept = progress.target_stress.get();
      spec.stress = {kept.x, kept.y, kept.z};
    }
    progress.target_stress = Vec3{spec.stress[0], spec.stress[1], spec.stress[2]};
    const bool ok = run_stabilize(s, spec, run.options);
    run.finish(s, ok);
    std::printf("%s: delayed strain (%.3e, %.3e, %.3e), volumetric %.3e, F_unb %.3g, target %s\n", c.out.c_str(),
                progress.delayed_strain_xx.get(), progress.delayed_strain_yy.get(),
                progress.delayed_strain_zz.get(), progress.delayed_strain_v.get(), progress.funb.get(),
                ok ? "reached" : "not reached (step budget)");
    return 0;
  });
}
