#include "directional/stress_probe.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/constants.hpp"
#include "dem/engine.hpp"
#include "dem/measures.hpp"
#include "state/progress.hpp"

namespace lab {

namespace {

using P = ProbeProgress;

const struct {
  const char *name, *unit, *description;
} kColumns[] = {
    {"time", "s", "simulated time"},
    {"step", "1", "DEM step"},
    {"probe_time", "s", "time since the start of the ramp (negative during stiffness stages)"},
    {"stiffness_scale", "1", "k_n^new / k_n in force"},
    {"imposed_dsigma_xx", "Pa", "imposed stress increment, compression positive"},
    {"imposed_dsigma_yy", "Pa", "imposed stress increment"},
    {"imposed_dsigma_zz", "Pa", "imposed stress increment"},
    {"dsigma_xx", "Pa", "measured wall stress increment since the first equilibrium"},
    {"dsigma_yy", "Pa", "measured wall stress increment"},
    {"dsigma_zz", "Pa", "measured wall stress increment"},
    {"dstrain_xx", "1", "strain increment since the first equilibrium, contraction positive"},
    {"dstrain_yy", "1", "strain increment"},
    {"dstrain_zz", "1", "strain increment"},
    {"w2_ext", "Pa", "external second-order work d sigma : d eps (sec. 4.2.3)"},
    {"w2n_ext", "1", "normalized external second-order work (eq. 4.5, Fig. 4.5)"},
    {"kinetic_energy", "J", "translational + rotational"},
    {"funb", "1", "normalized unbalanced force (eq. 4.1)"},
    {"coordination", "1", "2 x particle-particle contacts / particles"},
};

// What the probe is measured from: the stress and box lengths at the first
// equilibrium, the time the ramp started, and the imposed increment.
struct ProbeReference {
  Tensor3 initial{}, increment{};
  Vec3 length{};
  double start_time = 0;
};

ProbeReference reference(const ProbeProgress& progress, const ProbeSpec& spec) {
  ProbeReference f;
  const Vec3 stress = progress.probe_initial_stress.get();
  for (int ax = 0; ax < 3; ++ax) f.initial[4 * ax] = stress[ax];
  f.length = progress.probe_initial_length.get();
  f.start_time = progress.probe_start_time.get();
  f.increment = probe_increment(deg_to_rad(spec.theta_deg), spec.magnitude);
  return f;
}

Tensor3 strain_since(const State& s, const Vec3& length) {
  const auto e = wall_strain(s.walls, length);
  return {e[0], 0, 0, 0, e[4], 0, 0, 0, e[8]};
}

Tensor3 stress_since(const State& s, const Tensor3& initial) {
  const auto sigma = wall_stress(s.walls);
  Tensor3 d{};
  for (int k = 0; k < 9; ++k) d[k] = sigma[k] - initial[k];
  return d;
}

void set_targets(State& s, const Tensor3& target) {
  for (int w = 0; w < 6; ++w) s.walls.target[w] = target[4 * Walls::axis(w)];
}

bool on_target(const State& s, const Tensor3& target, double tol) {
  const auto sigma = wall_stress(s.walls);
  for (int ax = 0; ax < 3; ++ax)
    if (std::abs(sigma[4 * ax] - target[4 * ax]) > tol) return false;
  return true;
}

}  // namespace

std::vector<std::string> probe_save_labels(const ProbeSpec& spec) {
  return spec.save_ramp_start ? std::vector<std::string>{"ramp"} : std::vector<std::string>{};
}

bool run_probe(State& s, const ProbeSpec& spec, const RunOptions& options, const SaveState& save, ProbeRecord& record) {
  ProbeProgress progress(s);
  const bool fresh = !progress.resumed();
  if (fresh) {
    progress.original_friction_angle = s.material.friction_deg;
    progress.original_young_modulus = s.material.young;
    progress.original_timestep = s.timestep;
    if (spec.friction_deg >= 0) s.material.friction_deg = spec.friction_deg;
    progress.probe_phase = spec.stiffness_scale != 1.0 ? P::kStiffness : P::kRamp;
    progress.stiffness_stage = 0;
  }
  Engine engine(s);
  Runner runner(s, engine, options);
  const double young0 = progress.original_young_modulus.get(), dt0 = progress.original_timestep.get();
  const int stages = static_cast<int>(std::ceil(std::abs(spec.stiffness_scale - 1.0) / spec.stiffness_step - 1e-12));
  const double tol_stress = spec.stress_tolerance * spec.magnitude;
  const bool boxed = spec.box.size() == 6;
  const Vec3 box_lo{boxed ? spec.box[0] : 0, boxed ? spec.box[2] : 0, boxed ? spec.box[4] : 0};
  const Vec3 box_hi{boxed ? spec.box[1] : 0, boxed ? spec.box[3] : 0, boxed ? spec.box[5] : 0};
  if (s.history.columns.empty()) {
    for (const auto& c : kColumns) s.history.define(c.name, c.unit, c.description);
    if (boxed) {
      s.history.define("box_kinetic_energy", "J", "kinetic energy of the particles centred in the control box");
      s.history.define("box_particles", "1", "particles centred in the control box");
    }
  }
  auto save_ramp = [&]() {
    if (!spec.save_ramp_start || !save) return;
    engine.export_contacts();
    runner.sync();
    save("ramp", s);
  };

  // Holds the current stress during the stiffness stages; the probe reference is
  // fixed when the ramp starts.
  auto begin_stage = [&](int stage) {
    const double scale = 1.0 + (spec.stiffness_scale - 1.0) * stage / stages;
    s.material.young = young0 * scale;
    // Same safety on the critical step (eq. 2.26): dt scales as k^-1/2.
    engine.set_timestep(dt0 / std::sqrt(std::max(1.0, scale)));
    progress.stiffness_stage = stage;
  };
  auto begin_ramp = [&]() {
    const auto sigma = wall_stress(s.walls);
    progress.probe_initial_stress = Vec3{sigma[0], sigma[4], sigma[8]};
    progress.probe_initial_length = Vec3{s.walls.length(0), s.walls.length(1), s.walls.length(2)};
    progress.probe_start_time = s.time;
    progress.probe_phase = P::kRamp;
  };
  if (fresh) {
    const auto sigma = wall_stress(s.walls);
    servo_walls(s, {sigma[0], sigma[4], sigma[8]});
    progress.hold_stress = Vec3{sigma[0], sigma[4], sigma[8]};
    if (progress.probe_phase.get() == P::kStiffness) begin_stage(1);
    else {
      begin_ramp();
      save_ramp();
    }
  }

  auto add_row = [&](const ProbeReference* f, const Tensor3& imposed) {
    const Tensor3 ds = f ? stress_since(s, f->initial) : Tensor3{};
    const Tensor3 de = f ? strain_since(s, f->length) : Tensor3{};
    const double n = static_cast<double>(s.particles.size());
    const double row[] = {s.time, static_cast<double>(s.step), f ? s.time - f->start_time : -1.0,
                          s.material.young / young0, imposed[0], imposed[4], imposed[8], ds[0], ds[4], ds[8],
                          de[0], de[4], de[8], second_order_work(ds, de), normalized_second_order_work(ds, de),
                          engine.kinetic_energy(), engine.unbalanced_force(), 2.0 * engine.contact_count() / n};
    for (size_t k = 0; k < std::size(kColumns); ++k) s.history.find(kColumns[k].name)->push_back(row[k]);
    if (boxed) {
      int64_t count = 0;
      s.history.find("box_kinetic_energy")->push_back(engine.kinetic_energy_in(box_lo, box_hi, count));
      s.history.find("box_particles")->push_back(static_cast<double>(count));
    }
  };

  int phase = progress.probe_phase.get();
  ProbeReference f;
  if (phase != P::kStiffness) f = reference(progress, spec);
  const double ramp_time = spec.magnitude / spec.rate;
  while (phase != P::kDone && runner.step()) {
    const bool check = runner.check_due();
    if (phase == P::kStiffness) {
      if (check) {
        const double funb = engine.unbalanced_force();
        add_row(nullptr, Tensor3{});
        runner.report(funb, -1.0);
        const Vec3 held = progress.hold_stress.get();
        const Tensor3 hold{held.x, 0, 0, 0, held.y, 0, 0, 0, held.z};
        if (funb < spec.funb && on_target(s, hold, tol_stress)) {
          const int stage = static_cast<int>(progress.stiffness_stage.get());
          if (stage < stages) begin_stage(stage + 1);
          else {
            begin_ramp();
            f = reference(progress, spec);
            phase = P::kRamp;
            progress.probe_phase = phase;
            save_ramp();
          }
        }
      }
    } else {
      const double frac = std::min(1.0, (s.time - f.start_time) / ramp_time);
      Tensor3 imposed{}, target{};
      for (int k = 0; k < 9; ++k) imposed[k] = frac * f.increment[k], target[k] = f.initial[k] + imposed[k];
      set_targets(s, target);
      if (phase == P::kRamp && frac >= 1.0) phase = P::kHold;
      if (runner.run_steps() % spec.history_every == 0) add_row(&f, imposed);
      if (check) {
        const double funb = engine.unbalanced_force();
        runner.report(funb, std::min(1.0, frac));
        if (phase == P::kHold && funb < spec.funb && on_target(s, target, tol_stress)) {
          if (runner.run_steps() % spec.history_every != 0) add_row(&f, imposed);
          phase = P::kDone;
        }
      }
    }
    if (spec.save_every > 0 && runner.run_steps() % spec.save_every == 0 && save) {
      progress.probe_phase = phase;
      engine.export_contacts();
      runner.sync();
      char label[32];
      std::snprintf(label, sizeof label, "step%09lld", static_cast<long long>(runner.run_steps()));
      save(label, s);
    }
    progress.probe_phase = phase;
    runner.end_of_step();
  }
  runner.sync();
  engine.export_contacts();
  progress.probe_phase = phase;
  if (phase == P::kStiffness) {  // budget ended before the ramp: the reference is the current state
    begin_ramp();
    progress.probe_phase = P::kStiffness;
    f = reference(progress, spec);
  }
  ProbeResult& r = record.result;
  r.theta_deg = spec.theta_deg;
  r.magnitude = spec.magnitude;
  r.friction_deg = s.material.friction_deg;
  r.initial_stress = f.initial;
  r.dsigma = stress_since(s, f.initial);
  r.dstrain = strain_since(s, f.length);
  r.converged = phase == P::kDone;
  record.rate = spec.rate;
  record.stiffness_scale = s.material.young / young0;
  record.funb_tolerance = spec.funb;
  record.funb = engine.unbalanced_force();
  progress.funb = record.funb;
  progress.target_reached = r.converged;
  return r.converged;
}

}  // namespace lab
