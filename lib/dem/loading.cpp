#include "dem/loading.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dem/engine.hpp"
#include "dem/measures.hpp"

namespace lab {

namespace {

enum TriaxialPhase { kIsotropic = 1, kAxial = 2, kTriaxialDone = 3 };

double run_value(const State& s, const char* key, double dflt) {
  auto it = s.run_values.find(key);
  return it == s.run_values.end() ? dflt : it->second;
}

bool stresses_reached(const State& s, const std::array<double, 3>& target, double tol) {
  const auto sigma = wall_stress(s.walls);
  for (int ax = 0; ax < 3; ++ax)
    if (std::abs(sigma[4 * ax] - target[ax]) > tol * std::abs(target[ax])) return false;
  return true;
}

std::string label(const char* what, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s%g", what, v);
  return buf;
}

}  // namespace

void servo_walls(State& s, const std::array<double, 3>& stress, double max_strain_rate) {
  double lmin = std::min({s.walls.length(0), s.walls.length(1), s.walls.length(2)});
  s.walls.servo_max_speed = 0.5 * max_strain_rate * lmin;
  for (int w = 0; w < 6; ++w) {
    s.walls.mode[w] = WallMode::Stress;
    s.walls.target[w] = stress[Walls::axis(w)];
  }
}

bool run_triaxial(State& s, const TriaxialSpec& spec, const RunOptions& options, const SaveState& save) {
  Engine engine(s);
  Runner runner(s, engine, options);
  int phase = static_cast<int>(run_value(s, "phase", kIsotropic));
  const std::array<double, 3> iso{spec.confining, spec.confining, spec.confining};
  // Wall settings are part of the state: configure them on a fresh start
  // only, so that a resumed run keeps exactly the same servo.
  const bool fresh = !s.run_values.count("run_steps");
  if (fresh) servo_walls(s, iso, 0.1);
  size_t next_eta = static_cast<size_t>(run_value(s, "next_eta", 0));
  size_t next_strain = static_cast<size_t>(run_value(s, "next_strain", 0));
  const double shear_steps = spec.axial_strain / spec.strain_rate / engine.timestep();
  const int64_t history_every = std::max<int64_t>(1, static_cast<int64_t>(shear_steps / spec.history_rows));
  double eta_prev = invariants(wall_stress(s.walls)).eta;

  auto start_axial = [&]() {
    // Strain is measured from the end of the isotropic stage (sec. 4.1.2).
    s.reference_length = {s.walls.length(0), s.walls.length(1), s.walls.length(2)};
    s.run_values["axial_start_time"] = s.time;
    // Lateral servo may have to follow dilatancy at several times the axial rate.
    servo_walls(s, iso, std::max(10.0 * spec.strain_rate, 0.1));
    for (int w = 4; w < 6; ++w) {
      s.walls.mode[w] = WallMode::Velocity;
      s.walls.target[w] = 0.5 * spec.strain_rate * s.reference_length.z;  // d eps_zz/dt = 2 v / L0
    }
    eta_prev = invariants(wall_stress(s.walls)).eta;
    record_history(s, engine);
  };

  while (phase != kTriaxialDone && runner.step()) {
    if (phase == kAxial) {
      const double eps_zz = wall_strain(s.walls, s.reference_length)[8];
      const double eta = invariants(wall_stress(s.walls)).eta;
      bool saved = false;
      while (next_eta < spec.save_eta.size() && eta_prev < spec.save_eta[next_eta] && eta >= spec.save_eta[next_eta]) {
        engine.export_contacts();
        runner.sync();
        if (save) save(label("eta", spec.save_eta[next_eta]), s);
        ++next_eta;
        saved = true;
      }
      while (next_strain < spec.save_strain.size() && eps_zz >= spec.save_strain[next_strain]) {
        engine.export_contacts();
        runner.sync();
        if (save) save(label("strain", spec.save_strain[next_strain]), s);
        ++next_strain;
        saved = true;
      }
      if (saved) {
        s.run_values["next_eta"] = static_cast<double>(next_eta);
        s.run_values["next_strain"] = static_cast<double>(next_strain);
      }
      eta_prev = eta;
      if (runner.run_steps() % history_every == 0) record_history(s, engine);
      if (eps_zz >= spec.axial_strain) {
        record_history(s, engine);
        phase = kTriaxialDone;
      }
      if (runner.check_due()) runner.report(engine.unbalanced_force(), eps_zz / spec.axial_strain);
    } else if (runner.check_due()) {
      const double funb = engine.unbalanced_force();
      record_history(s, engine);
      runner.report(funb, -1.0);
      if (stresses_reached(s, iso, spec.stress_tolerance) && funb < spec.funb) {
        phase = kAxial;
        start_axial();
      }
    }
    s.run_values["phase"] = phase;
    runner.end_of_step();
  }
  s.run_values["phase"] = phase;
  runner.sync();
  engine.export_contacts();
  s.run_values["funb"] = engine.unbalanced_force();
  s.run_values["target_reached"] = phase == kTriaxialDone ? 1.0 : 0.0;
  s.run_values["saved_eta_count"] = static_cast<double>(next_eta);
  s.run_values["saved_strain_count"] = static_cast<double>(next_strain);
  if (const auto* eta = s.history.find("eta"); eta && !eta->empty())
    s.run_values["peak_eta"] = *std::max_element(eta->begin(), eta->end());
  return phase == kTriaxialDone;
}

bool run_stabilize(State& s, const StabilizeSpec& spec, const RunOptions& options) {
  Engine engine(s);
  Runner runner(s, engine, options);
  if (!s.run_values.count("start_length_x")) {
    s.run_values["start_length_x"] = s.walls.length(0);
    s.run_values["start_length_y"] = s.walls.length(1);
    s.run_values["start_length_z"] = s.walls.length(2);
  }
  if (!s.run_values.count("run_steps")) servo_walls(s, spec.stress, spec.max_strain_rate);  // fresh start
  bool done = false;
  double funb = engine.unbalanced_force();
  while (!done && runner.step()) {
    if (runner.check_due()) {
      funb = engine.unbalanced_force();
      record_history(s, engine);
      runner.report(funb, -1.0);
      done = stresses_reached(s, spec.stress, spec.stress_tolerance) && funb < spec.funb;
    }
    runner.end_of_step();
  }
  runner.sync();
  engine.export_contacts();
  const Vec3 start{s.run_values["start_length_x"], s.run_values["start_length_y"], s.run_values["start_length_z"]};
  const auto delayed = wall_strain(s.walls, start);
  s.run_values["delayed_strain_xx"] = delayed[0];
  s.run_values["delayed_strain_yy"] = delayed[4];
  s.run_values["delayed_strain_zz"] = delayed[8];
  s.run_values["delayed_strain_v"] = delayed[0] + delayed[4] + delayed[8];
  s.run_values["funb"] = engine.unbalanced_force();
  s.run_values["target_reached"] = done ? 1.0 : 0.0;
  return done;
}

}  // namespace lab
