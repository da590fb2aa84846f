// triaxial: isotropic compression to sigma_0, then drained axial compression
// at constant strain rate with the lateral stress held (sec. 3.1.2, 4.1.2).
#include <cstdio>

#include "cli/cli.hpp"
#include "core/error.hpp"
#include "dem/loading.hpp"
#include "dem/measures.hpp"
#include "io/state_file.hpp"
#include "state/progress.hpp"

int main(int argc, char** argv) {
  using namespace lab;
  cli::Common c{ToolId::triaxial};
  CLI::App app{c.about(
      "drained triaxial test of a state file.\n"
      "Stage 1: all walls servo-controlled to --confining until F_unb < --funb.\n"
      "Stage 2: z walls move at the axial strain rate (compression positive), x/y walls hold\n"
      "--confining, up to --axial-strain. Strain is measured from the end of stage 1.\n"
      "States are saved when eta = q/p first crosses each --save-eta value or when eps_zz\n"
      "reaches each --save-strain value, as PREFIX_eta<v>.h5 / PREFIX_strain<v>.h5."),
               c.name()};
  TriaxialSpec spec;
  std::string input, save_eta, save_strain, prefix;
  app.add_option("input", input, "input state file")->required()->check(cli::existing_file());
  app.add_option("--confining", spec.confining, "sigma_0, Pa")->check(cli::positive())->capture_default_str();
  app.add_option("--strain-rate", spec.strain_rate, "axial strain rate, 1/s")->check(cli::positive())
      ->capture_default_str();
  app.add_option("--axial-strain", spec.axial_strain, "final axial strain")->check(cli::range(1e-9, 0.9))
      ->capture_default_str();
  auto* eta_opt = app.add_option("--save-eta", save_eta, "comma-separated stress ratios eta = q/p");
  app.add_option("--save-strain", save_strain, "comma-separated axial strains")->excludes(eta_opt);
  app.add_option("--save-prefix", prefix, "path prefix of saved states (default: output name without .h5)");
  app.add_option("--funb", spec.funb, "F_unb tolerance of the isotropic stage")->check(cli::positive())
      ->capture_default_str();
  cli::add_common(app, c);

  return cli::run_tool(app, c, argc, argv, [&]() {
    c.state_file = input;  // prefixes the messages of a StateError
    spec.save_eta = cli::parse_list(save_eta, "--save-eta");
    spec.save_strain = cli::parse_list(save_strain, "--save-strain");
    for (size_t k = 1; k < spec.save_eta.size(); ++k)
      if (spec.save_eta[k] <= spec.save_eta[k - 1]) throw UsageError("--save-eta: values must increase");
    for (size_t k = 1; k < spec.save_strain.size(); ++k)
      if (spec.save_strain[k] <= spec.save_strain[k - 1]) throw UsageError("--save-strain: values must increase");
    prefix = cli::save_prefix(prefix, c.out);
    c.outputs.states(prefix, triaxial_save_labels(spec));
    c.outputs.check();
    const cli::DynamicRun run(c, {input});
    State s = run.start(input);
    const bool ok = run_triaxial(s, spec, run.options, run.save);
    run.finish(s, ok);
    const TriaxialProgress progress(s);
    std::printf("%s: eps_zz %.4f, eta %.4f (peak %.4f), void ratio %.4f, %d states saved, target %s\n",
                c.out.c_str(), wall_strain(s.walls, s.reference_length)[8], invariants(wall_stress(s.walls)).eta,
                progress.peak_eta.get_or(0.0), void_ratio(s),
                static_cast<int>(progress.saved_eta_count.get() + progress.saved_strain_count.get()),
                ok ? "reached" : "not reached (step budget)");
    return 0;
  });
}
