#include "flow/seep.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "dem/loading.hpp"
#include "flow/coupled_run.hpp"
#include "flow/seep_flow.hpp"
#include "state/progress.hpp"

namespace lab {

using seep_detail::CoupledRun;
using seep_detail::Flow;
using seep_detail::now;
using pfv::FlowSettings;

double upstream_pressure(const State& s, const SeepSpec& spec) {
  return spec.gradient * spec.fluid_density * spec.gravity * s.walls.length(spec.axis);  // eq. 3.17
}

std::vector<std::string> seep_save_labels(const SeepSpec& spec) {
  std::vector<std::string> labels;
  if (spec.coupled)
    for (double t : spec.save_times) labels.push_back(seep_detail::save_time_label(t));
  return labels;
}

namespace {

// The run's results in the state's /run record (state/progress.hpp), for
// the output and for a checkpoint written after the run.
void record_results(State& s, const SeepResult& r) {
  SeepProgress progress(s);
  progress.permeability = r.permeability;
  progress.flux_in = r.flux_in;
  progress.flux_out = r.flux_out;
  progress.upstream_pressure = r.upstream_pressure;
  progress.eroded_mass = r.eroded_mass;
  progress.triangulations = r.triangulations;
  progress.solves = r.solves;
}

}  // namespace

SeepResult run_seep(State& s, const SeepSpec& spec, const RunOptions& options, const SaveState& save,
                    SeepCarry* carry) {
  const double start = now();
  // The spec's own bounds, in its terms: the tool checks its flags before.
  if (!(spec.gradient >= 0) || !std::isfinite(spec.gradient))
    throw InputError("seep: the hydraulic gradient must be finite and >= 0");
  if (spec.axis < 0 || spec.axis > 2) throw InputError("seep: the flow axis must be 0, 1 or 2 (x, y or z)");
  if (!(spec.viscosity > 0)) throw InputError("seep: the fluid viscosity must be > 0");
  if (s.particles.size() < 4) throw InputError("seep: needs at least 4 particles");
  SeepResult res;
  // Coupled: p0 is that of the box at the start of the run, kept when the
  // run is resumed (the box has moved since).
  SeepProgress progress(s);
  const double p0 = spec.coupled && progress.resumed() && progress.seep_upstream_pressure.has()
                        ? progress.seep_upstream_pressure.get()
                        : upstream_pressure(s, spec);
  res.upstream_pressure = p0;
  FlowSettings fs;
  fs.axis = spec.axis;
  fs.reverse = spec.reverse;
  fs.upstream_pressure = p0;
  fs.viscosity = spec.viscosity;
  fs.walls = spec.walls;

  if (!spec.coupled) {
    Flow flow;
    seep_detail::build_flow(flow, s, fs, res);
    seep_detail::fill_field(flow, s, spec, p0, res, flow.steady_force, flow.steady_wall);
    res.force_stats = seep_detail::force_statistics(flow.steady_force, spec.histogram_bins);
    res.track_id = s.particles.id;
    res.track_radius = s.particles.radius;
    res.d_true.assign(s.particles.size(), 0.0);
    res.d_short.assign(s.particles.size(), 0.0);
    res.extracted.assign(s.particles.size(), 0);
    res.target_reached = true;
    res.time_total = now() - start;
    record_results(s, res);
    return res;
  }

  if (!(spec.duration > 0)) throw InputError("seep: a coupled run needs a duration > 0");
  if (!(spec.burst_every >= 0) || !(spec.burst_tail >= 0) || !(spec.burst_energy >= 0))
    throw InputError("seep: the dense-saving interval, tail and energy threshold must be >= 0");
  const bool fresh = !progress.resumed();
  if (!fresh && !(carry && carry->valid))
    throw InputError("seep: resumed coupled run without its flow state (/seep_resume missing from the checkpoint)");
  if (fresh) {
    // Fig. 3.18 / 5.2: downstream wall fixed, the others keep the effective
    // stress of the input state, each its own: an input that is itself at
    // rest under a flow has different stresses on its up- and downstream
    // walls, and continuing it must not load it again.
    const int down = fs.downstream_wall();
    std::array<double, 3> held{};  // the largest target per axis, for the speed cap
    for (int w = 0; w < 6; ++w) {
      if (w == down) {
        s.walls.mode[w] = WallMode::Fixed;
        continue;
      }
      const double target = s.walls.force[w] / s.walls.area(Walls::axis(w));
      if (!(target > 0))
        throw InputError("seep: the input is not under compression along " + std::string(1, "xyz"[Walls::axis(w)]) +
                         " (coupled mode keeps the effective stress of the input)");
      s.walls.mode[w] = WallMode::Stress;
      s.walls.target[w] = target;
      held[Walls::axis(w)] = std::max(held[Walls::axis(w)], target);
    }
    s.walls.servo_max_speed = servo_speed_cap(s, held);
    s.reference_length = {s.walls.length(0), s.walls.length(1), s.walls.length(2)};  // incremental strain (Fig. 5.3)
    progress.seep_start_time = s.time;
    progress.seep_upstream_pressure = p0;
  }
  SeepCarry own;  // the caller keeps no checkpoints
  CoupledRun run(s, spec, options, save, fs, carry ? *carry : own, start);
  run.run(res);
  record_results(s, res);
  return res;
}

}  // namespace lab
