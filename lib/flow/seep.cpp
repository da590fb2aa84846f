#include "flow/seep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include "core/error.hpp"
#include "dem/engine.hpp"
#include "dem/measures.hpp"
#include "edit/erode.hpp"
#include "flow/pfv_mesh.hpp"

namespace lab {

namespace {

using pfv::CellKind;
using pfv::FlowNetwork;
using pfv::FlowSettings;
using pfv::Mesh;

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// The mesh, the network and the steady solution with its forces.
struct Flow {
  Mesh mesh;
  FlowNetwork net;
  std::vector<Vec3> steady_force;
  std::array<Vec3, 6> steady_wall{};
  double through_flux = 0;
};

void build_flow(Flow& f, const State& s, const FlowSettings& fs, SeepResult& res) {
  const double t0 = now();
  f.mesh = pfv::build_mesh(s);
  const double t1 = now();
  f.net.build(f.mesh, s.particles.position, s.particles.radius, s.walls, fs);
  f.net.solve();
  const double t2 = now();
  f.net.forces(f.steady_force, f.steady_wall);
  f.through_flux = 0.5 * (f.net.flux_in() + f.net.flux_out());
  res.time_triangulate += t1 - t0;
  res.time_geometry += f.net.timings().geometry;
  res.time_assemble += f.net.timings().assemble;
  res.time_factorize += f.net.timings().factorize;
  res.time_forces += now() - t2;
  ++res.triangulations;
  ++res.factorizations;
  ++res.solves;
}

PressureProfile pressure_profile(const FlowNetwork& net, const State& s, const SeepSpec& spec, double p0) {
  PressureProfile pr;
  const int ax = spec.axis, bins = std::max(1, spec.profile_bins);
  const double lo = s.walls.position[2 * ax], L = s.walls.length(ax);
  std::vector<double> sum(bins, 0.0), sum2(bins, 0.0), cnt(bins, 0.0);
  for (size_t c = 0; c < net.cell_count(); ++c) {
    const double xi = (net.centre()[c][ax] - lo) / L;
    const int b = std::clamp(static_cast<int>(xi * bins), 0, bins - 1);
    const double p = net.pressure()[c];
    sum[b] += p;
    sum2[b] += p * p;
    cnt[b] += 1;
  }
  for (int b = 0; b < bins; ++b) {
    const double xi = (b + 0.5) / bins;
    pr.position.push_back(lo + xi * L);
    const double m = cnt[b] > 0 ? sum[b] / cnt[b] : 0.0;
    pr.mean.push_back(m);
    pr.stddev.push_back(cnt[b] > 1 ? std::sqrt(std::max(0.0, sum2[b] / cnt[b] - m * m)) : 0.0);
    // p_macro = p0 (1 - x / l) from the upstream face (Fig. 3.23).
    pr.linear.push_back(p0 * (spec.reverse ? xi : 1.0 - xi));
    pr.count.push_back(cnt[b]);
  }
  return pr;
}

ForceStatistics force_statistics(const std::vector<Vec3>& f, int bins) {
  ForceStatistics st;
  const size_t n = f.size();
  if (n == 0) return st;
  double lo = 0, hi = 0;
  for (int c = 0; c < 3; ++c) {
    double s1 = 0, s2 = 0;
    for (const Vec3& v : f) {
      s1 += v[c];
      s2 += v[c] * v[c];
      lo = std::min(lo, v[c]);
      hi = std::max(hi, v[c]);
    }
    st.mean[c] = s1 / n;
    st.stddev[c] = std::sqrt(std::max(0.0, s2 / n - st.mean[c] * st.mean[c]));
  }
  if (!(hi > lo)) hi = lo + 1.0;
  bins = std::max(1, bins);
  const double w = (hi - lo) / bins;
  for (int b = 0; b <= bins; ++b) st.edges.push_back(lo + b * w);
  st.density.assign(static_cast<size_t>(bins) * 3, 0.0);
  for (const Vec3& v : f)
    for (int c = 0; c < 3; ++c) {
      const int b = std::clamp(static_cast<int>((v[c] - lo) / w), 0, bins - 1);
      st.density[static_cast<size_t>(b) * 3 + c] += 1.0 / (n * w);
    }
  return st;
}

void fill_field(const Flow& f, const State& s, const SeepSpec& spec, double p0, SeepResult& res,
                const std::vector<Vec3>& force, const std::array<Vec3, 6>& wall) {
  const FlowNetwork& net = f.net;
  res.pore_centre = net.centre();
  res.pore_pressure = net.pressure();
  res.pore_volume = net.fluid_volume();
  res.pore_kind.resize(net.cell_count());
  for (size_t c = 0; c < net.cell_count(); ++c) res.pore_kind[c] = static_cast<int32_t>(net.kind()[c]);
  res.particle_force = force;
  res.wall_force = wall;
  res.flux_in = net.flux_in();
  res.flux_out = net.flux_out();
  const int ax = spec.axis;
  // Darcy: Q = k A dp / (mu l).
  res.permeability = p0 > 0 ? 0.5 * (res.flux_in + res.flux_out) * spec.viscosity * s.walls.length(ax) /
                                  (s.walls.area(ax) * p0)
                            : 0.0;
  res.profile = pressure_profile(net, s, spec, p0);
}

double core_pressure(const FlowNetwork& net, const State& s) {
  double sum = 0;
  int64_t n = 0;
  for (size_t c = 0; c < net.cell_count(); ++c) {
    bool inside = true;
    for (int ax = 0; ax < 3; ++ax) {
      const double xi = (net.centre()[c][ax] - s.walls.position[2 * ax]) / s.walls.length(ax);
      inside = inside && xi >= 0.45 && xi <= 0.55;  // core box of Fig. 5.10
    }
    if (inside) { sum += net.pressure()[c]; ++n; }
  }
  return n ? sum / n : 0.0;
}

double volumetric_strain(const Walls& w, const Vec3& ref) {
  const auto e = wall_strain(w, ref);
  return e[0] + e[4] + e[8];
}

}  // namespace

double upstream_pressure(const State& s, const SeepSpec& spec) {
  return spec.gradient * spec.fluid_density * spec.gravity * s.walls.length(spec.axis);  // eq. 3.17
}

SeepResult run_seep(State& s, const SeepSpec& spec, const RunOptions& options, const SaveState& save) {
  const double start = now();
  if (!(spec.gradient >= 0) || !std::isfinite(spec.gradient)) throw InputError("--gradient must be >= 0");
  if (spec.axis < 0 || spec.axis > 2) throw InputError("--direction must be x, y or z");
  if (!(spec.viscosity > 0)) throw InputError("--viscosity must be > 0");
  if (s.particles.size() < 4) throw InputError("seep: needs at least 4 particles");
  SeepResult res;
  const double p0 = upstream_pressure(s, spec);
  res.upstream_pressure = p0;
  FlowSettings fs;
  fs.axis = spec.axis;
  fs.reverse = spec.reverse;
  fs.upstream_pressure = p0;
  fs.viscosity = spec.viscosity;
  fs.slip_walls = spec.slip_walls;
  Flow flow;

  const size_t n0 = s.particles.size();
  res.track_id = s.particles.id;
  res.track_radius = s.particles.radius;
  res.d_true.assign(n0, 0.0);
  res.d_short.assign(n0, 0.0);
  res.extracted.assign(n0, 0);

  if (!spec.coupled) {
    build_flow(flow, s, fs, res);
    fill_field(flow, s, spec, p0, res, flow.steady_force, flow.steady_wall);
    res.force_stats = force_statistics(flow.steady_force, spec.histogram_bins);
    res.target_reached = true;
    res.time_total = now() - start;
    return res;
  }

  if (!(spec.duration > 0)) throw InputError("--duration must be > 0 in coupled mode");
  const int down = fs.downstream_wall();
  const bool fresh = !s.run_values.count("run_steps");
  if (fresh) {
    // Fig. 3.18 / 5.2: downstream wall fixed, the others keep the effective
    // stress of the input state.
    const auto sigma = wall_stress(s.walls);
    for (int w = 0; w < 6; ++w) {
      if (w == down) {
        s.walls.mode[w] = WallMode::Fixed;
        continue;
      }
      const double target = sigma[4 * Walls::axis(w)];
      if (!(target > 0))
        throw InputError("seep: the input is not under compression along " + std::string(1, "xyz"[Walls::axis(w)]) +
                         " (coupled mode keeps the effective stress of the input)");
      s.walls.mode[w] = WallMode::Stress;
      s.walls.target[w] = target;
    }
    const double lmin = std::min({s.walls.length(0), s.walls.length(1), s.walls.length(2)});
    s.walls.servo_max_speed = 0.5 * 0.1 * lmin;  // strain rate cap 0.1 /s, as stabilize
    s.reference_length = {s.walls.length(0), s.walls.length(1), s.walls.length(2)};  // incremental strain (Fig. 5.3)
    s.run_values["seep_start_time"] = s.time;
  }
  Engine engine(s);
  Runner runner(s, engine, options);
  const double dt = engine.timestep();
  const int64_t total_steps = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(spec.duration / dt - 1e-9)));
  const int64_t history_every = std::max<int64_t>(1, total_steps / std::max(1, spec.history_rows));
  const double t_start = s.run_values["seep_start_time"];

  build_flow(flow, s, fs, res);
  std::vector<Vec3> fext = flow.steady_force;
  std::array<Vec3, 6> fwall = flow.steady_wall;
  engine.set_external_force(&fext);
  res.force_stats = force_statistics(fext, spec.histogram_bins);
  bool transient = false;
  double ev_mesh = volumetric_strain(s.walls, s.reference_length);
  int64_t since_mesh = 0;

  // Tracking: current index -> row of the tracking arrays.
  std::vector<size_t> row(n0);
  for (size_t p = 0; p < n0; ++p) row[p] = p;
  std::vector<Vec3> x_start = s.particles.position, x_last = s.particles.position;
  auto track = [&]() {
    for (size_t p = 0; p < s.particles.size(); ++p) {
      const Vec3& x = s.particles.position[p];
      res.d_true[row[p]] += norm(x - x_last[row[p]]);  // eq. 3.18
      x_last[row[p]] = x;
      res.d_short[row[p]] = norm(x - x_start[row[p]]);
    }
  };

  double transient_ratio = 0;
  History& h = s.history;
  auto record = [&]() {
    record_history(s, engine);
    const auto z = engine.contacts_per_particle();
    double transportable = 0, clogged = 0;
    for (int32_t zc : z) {
      transportable += zc < 3 ? 1 : 0;
      clogged += zc == 3 ? 1 : 0;
    }
    auto put = [&](const char* name, const char* unit, const char* desc, double v) {
      // A new column is created padded to the current row count (this row included).
      auto& col = h.columns[h.define(name, unit, desc)].values;
      if (col.size() < h.rows()) col.push_back(v);
      else col.back() = v;
    };
    put("transportable", "1", "particles with Z_c < 3 (Fig. 3.20)", transportable);
    put("clogged", "1", "particles with Z_c = 3 (Fig. 3.20)", clogged);
    put("core_pressure", "Pa", "mean pore pressure in the central box [0.45, 0.55]^3 (Fig. 5.10)",
        core_pressure(flow.net, s));
    put("flux_in", "m^3/s", "flux entering through the upstream face", flow.net.flux_in());
    put("flux_out", "m^3/s", "flux leaving through the downstream face", flow.net.flux_out());
    put("eroded_mass", "kg", "mass of the particles extracted so far (Fig. 5.24)", res.eroded_mass);
    put("transient_ratio", "1", "sum |dV/dt| / through flux at the last fluid update", transient_ratio);
    Vec3 tot{};
    for (const Vec3& f : fext) tot += f;
    put("fluid_force_x", "N", "sum of the fluid forces on the particles, x", tot.x);
    put("fluid_force_y", "N", "sum of the fluid forces on the particles, y", tot.y);
    put("fluid_force_z", "N", "sum of the fluid forces on the particles, z", tot.z);
  };
  if (fresh) record();

  // Extraction bookkeeping by particle id.
  std::vector<int64_t> candidates;
  std::unordered_set<int64_t> marked;
  const Vec3 nd = pfv::Frame::outward(down);
  size_t next_save = 0;
  while (next_save < spec.save_times.size() && spec.save_times[next_save] <= s.time - t_start) ++next_save;

  std::array<double, 6> wall_velocity{}, wall_fluid = s.walls.position;
  std::vector<double> rate;
  std::vector<Vec3> x_fluid = s.particles.position, mean_velocity(s.particles.size());
  while (runner.run_steps() < total_steps) {
    const double t0 = now();
    if (!runner.step()) break;
    res.time_dem += now() - t0;
    ++res.steps;
    ++since_mesh;
    const int64_t k = runner.run_steps();
    bool remesh = false;

    if (spec.extract && k % spec.predict_every == 0) {
      const auto z = engine.contacts_per_particle();
      std::unordered_map<int64_t, size_t> index;
      for (size_t p = 0; p < s.particles.size(); ++p) index[s.particles.id[p]] = p;
      // Correction: candidates that bounced back on the downstream wall.
      for (int64_t id : candidates) {
        auto it = index.find(id);
        if (it != index.end() && dot(s.particles.velocity[it->second], nd) < 0) marked.insert(id);
      }
      candidates.clear();
      // Prediction: rattlers that would cross the downstream wall within K1 steps.
      const double horizon = spec.predict_every * dt;
      for (size_t p = 0; p < s.particles.size(); ++p) {
        if (z[p] != 0 || marked.count(s.particles.id[p])) continue;
        const Vec3& x = s.particles.position[p];
        const double hgap = Walls::is_max(down) ? s.walls.position[down] - x[spec.axis] : x[spec.axis] - s.walls.position[down];
        if (hgap - dot(s.particles.velocity[p], nd) * horizon < s.particles.radius[p]) candidates.push_back(s.particles.id[p]);
      }
    }
    if (spec.extract && k % spec.delete_every == 0 && !marked.empty()) {
      std::vector<size_t> idx;
      for (size_t p = 0; p < s.particles.size(); ++p)
        if (marked.count(s.particles.id[p])) idx.push_back(p);
      track();
      for (size_t p : idx) {
        res.extracted[row[p]] = 1;
        const double r = s.particles.radius[p];
        res.eroded_mass += s.material.density * 4.0 / 3.0 * M_PI * r * r * r;
      }
      engine.export_contacts();
      std::vector<size_t> keep_row;
      {
        std::vector<char> gone(s.particles.size(), 0);
        for (size_t p : idx) gone[p] = 1;
        for (size_t p = 0; p < s.particles.size(); ++p)
          if (!gone[p]) keep_row.push_back(row[p]);
      }
      remove_particles(s, idx);
      row = keep_row;
      engine.reset();
      marked.clear();
      remesh = true;
    }

    const double ev = volumetric_strain(s.walls, s.reference_length);
    if (remesh || since_mesh >= spec.retriangulate_every || std::abs(ev - ev_mesh) > spec.retriangulate_strain) {
      build_flow(flow, s, fs, res);
      fext = flow.steady_force;
      fwall = flow.steady_wall;
      engine.set_external_force(&fext);
      transient = false;
      since_mesh = 0;
      ev_mesh = ev;
      x_fluid = s.particles.position;
      wall_fluid = s.walls.position;
      mean_velocity.resize(s.particles.size());
    } else {
      if (since_mesh % spec.fluid_every == 0) {
        // Mean velocities over the last fluid interval (positions since the
        // previous update), then the rates with the frozen gradients.
        const double span = static_cast<double>(spec.fluid_every) * dt;
        const size_t n = s.particles.size();
        for (size_t p = 0; p < n; ++p) mean_velocity[p] = (1.0 / span) * (s.particles.position[p] - x_fluid[p]);
        for (int w = 0; w < 6; ++w) wall_velocity[w] = (s.walls.position[w] - wall_fluid[w]) / span;
        x_fluid = s.particles.position;
        wall_fluid = s.walls.position;
        const double t1 = now();
        flow.net.volume_rate(mean_velocity, wall_velocity, rate);
        double total = 0;
        for (double r : rate) total += std::abs(r);
        transient_ratio = flow.through_flux > 0 ? total / flow.through_flux : 0.0;
        if (total > spec.solve_tolerance * flow.through_flux) {
          flow.net.solve(rate);
          const double t2 = now();
          flow.net.forces(fext, fwall);
          res.time_solve += t2 - t1;
          res.time_forces += now() - t2;
          ++res.solves;
          transient = true;
        } else if (transient) {
          flow.net.solve();
          ++res.solves;
          fext = flow.steady_force;
          fwall = flow.steady_wall;
          transient = false;
          res.time_solve += now() - t1;
        } else {
          res.time_solve += now() - t1;
        }
      }
    }

    if (k % history_every == 0 || k == total_steps) {
      track();
      record();
      if (runner.check_due()) runner.report(engine.unbalanced_force(), double(k) / double(total_steps));
    }
    while (next_save < spec.save_times.size() && s.time - t_start >= spec.save_times[next_save] - 0.5 * dt) {
      engine.export_contacts();
      runner.sync();
      char label[64];
      std::snprintf(label, sizeof label, "t%g", spec.save_times[next_save]);
      if (save) save(label, s);
      ++next_save;
    }
    runner.end_of_step();
  }
  track();
  runner.sync();
  engine.export_contacts();
  res.target_reached = runner.run_steps() >= total_steps;
  s.run_values["target_reached"] = res.target_reached ? 1.0 : 0.0;
  s.run_values["funb"] = engine.unbalanced_force();
  fill_field(flow, s, spec, p0, res, fext, fwall);
  res.factorizations = res.triangulations;
  res.time_total = now() - start;
  return res;
}

}  // namespace lab
