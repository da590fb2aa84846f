// gen-sample: random cloud -> radius expansion -> optional densification ->
// rescaling (thesis sec. 3.1.1, 4.1.1). Thin main: parse, call, write.
#include <cstdio>

#include "cli/cli.hpp"
#include "core/error.hpp"
#include "core/memory.hpp"
#include "dem/measures.hpp"
#include "dem/sample_prep.hpp"
#include "io/state_file.hpp"
#include "state/progress.hpp"

int main(int argc, char** argv) {
  using namespace lab;
  cli::Common c{ToolId::gen_sample};
  CLI::App app{c.about(
      "a jammed packing of spheres between six frictionless walls.\n"
      "Random non-overlapping cloud, radius expansion until the mean wall stress reaches --stress\n"
      "and F_unb < --funb; with --void-ratio, friction is lowered in steps (x0.9) at constant stress\n"
      "until the void ratio reaches the target, then restored and the sample re-equilibrated.\n"
      "SI units; compressive stress positive. Output: a state file (data-schema/README.md)."),
               c.name()};
  SampleSpec spec;
  std::string psd;
  app.add_option("--count", spec.count, "number of spheres")->check(cli::at_least(2))->capture_default_str();
  app.add_option("--radius-ratio", spec.radius_ratio, "r_max / r_min, uniform by number")
      ->check(cli::range(1.0, 1000.0))->capture_default_str();
  app.add_option("--psd", psd, "mass-passing PSD table: lines 'radius_m passing_fraction' (replaces --radius-ratio)")
      ->check(cli::existing_file());
  app.add_option("--min-radius", spec.min_radius, "r_min before rescaling, m")->check(cli::positive())
      ->capture_default_str();
  app.add_option("--mean-radius", spec.mean_radius, "rescale the final sample to this mean radius, m (default: no rescaling)")
      ->check(cli::positive());
  app.add_option("--stress", spec.stress, "target mean wall stress of the expansion, Pa")->check(cli::positive())
      ->capture_default_str();
  app.add_option("--void-ratio", spec.void_ratio, "densify by friction reduction to this void ratio")
      ->check(cli::positive());
  app.add_option("--funb", spec.funb, "F_unb tolerance of the final equilibrium (eq. 4.1)")->check(cli::positive())
      ->capture_default_str();
  app.add_option("--friction", spec.material.friction_deg, "interparticle friction angle, deg")
      ->check(cli::range(0.0, 90.0))->capture_default_str();
  cli::add_common(app, c, true);
  app.get_option("--seed")->required();

  return cli::run_tool(app, c, argc, argv, [&]() {
    spec.seed = *c.seed;
    // Here, not by a cli::size validator: validators run before run_tool's
    // integer check, which names a count beyond 64 bits as such.
    const std::string memory = memory_shortfall("--count: " + std::to_string(spec.count), double(spec.count),
                                                kMinBytesPerSphere, "sphere");
    if (!memory.empty()) throw UsageError(memory);
    if (!psd.empty()) spec.psd = read_psd_table(psd);
    if (const RadiusProblem p = unrepresentable_radius(spec)) {
      const char* flag = p.parameter == "mean_radius" ? "--mean-radius" : p.parameter == "psd" ? "--psd" : "--min-radius";
      throw UsageError(flag + (": " + p.what));
    }
    const cli::DynamicRun run(c, psd.empty() ? std::vector<std::string>{} : std::vector<std::string>{psd},
                              static_cast<int64_t>(spec.seed));
    State s;
    if (!run.resume(s)) s = make_cloud(spec);
    const bool ok = prepare_sample(s, spec, run.options);
    run.finish(s, ok);
    const SampleProgress progress(s);
    if (spec.void_ratio > 0 && !progress.void_ratio_reached.get_or(true))
      std::fprintf(stderr, "warning: void ratio %g not reached: %.4f with friction down to %.2f deg\n",
                   spec.void_ratio, progress.void_ratio_at_target.get(), progress.friction_at_target.get());
    std::printf("%s: %zu spheres, void ratio %.4f, mean stress %.4g Pa, F_unb %.3g, target %s\n", c.out.c_str(),
                s.particles.size(), void_ratio(s), invariants(wall_stress(s.walls)).p, progress.funb.get(),
                ok ? "reached" : "not reached (step budget)");
    return 0;
  });
}
