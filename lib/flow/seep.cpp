#include "flow/seep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/flatten.hpp"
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

// Caps of the adaptive intervals (SeepSpec): the K-step rebuild check
// stretches to 8 K while each new mesh keeps the cells of the last, the
// fluid update to 10 M while the flow stays steady.
constexpr int64_t kMeshStretch = 8, kFluidStretch = 10;

// The mesh, the network and the steady solution with its forces.
struct Flow {
  Mesh mesh;
  FlowNetwork net;
  std::vector<Vec3> steady_force;
  std::array<Vec3, 6> steady_wall{};
  double through_flux = 0;
};

// `reuse_factor`: see FlowNetwork::build.
void build_flow(Flow& f, const State& s, const FlowSettings& fs, SeepResult& res, bool reuse_factor = false) {
  const double t0 = now();
  f.mesh = pfv::build_mesh(s);
  const double t1 = now();
  f.net.build(f.mesh, s.particles.position, s.particles.radius, s.walls, fs, true, reuse_factor);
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

SeepResult run_seep(State& s, const SeepSpec& spec, const RunOptions& options, const SaveState& save,
                    SeepCarry* carry) {
  const double start = now();
  if (!(spec.gradient >= 0) || !std::isfinite(spec.gradient)) throw InputError("--gradient must be >= 0");
  if (spec.axis < 0 || spec.axis > 2) throw InputError("--direction must be x, y or z");
  if (!(spec.viscosity > 0)) throw InputError("--viscosity must be > 0");
  if (s.particles.size() < 4) throw InputError("seep: needs at least 4 particles");
  SeepResult res;
  // Coupled: p0 is that of the box at the start of the run, kept when the
  // run is resumed (the box has moved since).
  const auto kept = s.run_values.find("seep_upstream_pressure");
  const double p0 = spec.coupled && kept != s.run_values.end() && s.run_values.count("run_steps")
                        ? kept->second
                        : upstream_pressure(s, spec);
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
  if (!fresh && !(carry && carry->valid))
    throw InputError("seep: resumed coupled run without its flow state (/seep_resume missing from the checkpoint)");
  if (fresh) {
    // Fig. 3.18 / 5.2: downstream wall fixed, the others keep the effective
    // stress of the input state, each its own: an input that is itself at
    // rest under a flow has different stresses on its up- and downstream
    // walls, and continuing it must not load it again.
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
    }
    const double lmin = std::min({s.walls.length(0), s.walls.length(1), s.walls.length(2)});
    s.walls.servo_max_speed = 0.5 * 0.1 * lmin;  // strain rate cap 0.1 /s, as stabilize
    s.reference_length = {s.walls.length(0), s.walls.length(1), s.walls.length(2)};  // incremental strain (Fig. 5.3)
    s.run_values["seep_start_time"] = s.time;
    s.run_values["seep_upstream_pressure"] = p0;
  }
  Engine engine(s);
  // Checkpoints carry the driver's state (SeepCarry), filled just before.
  std::function<void()> fill_carry;
  RunOptions ropt = options;
  if (options.checkpoint)
    ropt.checkpoint = [&fill_carry, write = options.checkpoint](const State& st) {
      if (fill_carry) fill_carry();
      write(st);
    };
  Runner runner(s, engine, ropt);
  const double dt = engine.timestep();
  const int64_t total_steps = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(spec.duration / dt - 1e-9)));
  const int64_t history_every = std::max<int64_t>(1, total_steps / std::max(1, spec.history_rows));
  const double t_start = s.run_values["seep_start_time"];

  // The mesh is a function of the positions it is built from and of the
  // order memory of the previous build: both are kept for the checkpoints.
  // The origin of the current mesh and of the factor in use (the same mesh
  // unless the factor was adopted from an earlier one).
  MeshOrigin mesh{s.particles.position, s.walls.position, {}};
  MeshOrigin factor_mesh;
  auto at_origin = [&](const MeshOrigin& o) {
    State at = s;
    at.particles.position = o.position;
    at.walls.position = o.walls;
    return at;
  };

  bool transient = false;
  double ev_mesh = volumetric_strain(s.walls, s.reference_length);
  int64_t since_mesh = 0;
  // Adaptive intervals (see SeepSpec): the K-step rebuild check and the
  // fluid update, stretched while the packing is at rest.
  int64_t mesh_interval = spec.retriangulate_every, fluid_interval = spec.fluid_every, since_fluid = 0;
  std::vector<size_t> row(n0);  // tracking: current index -> row of the tracking arrays
  for (size_t p = 0; p < n0; ++p) row[p] = p;
  std::vector<Vec3> x_start = s.particles.position, x_last = s.particles.position;
  std::vector<Vec3> fext;
  std::array<Vec3, 6> fwall{};
  std::vector<int64_t> candidates;  // extraction bookkeeping by particle id
  std::unordered_set<int64_t> marked;
  double transient_ratio = 0;
  std::array<double, 6> wall_fluid = s.walls.position;
  std::vector<Vec3> x_fluid = s.particles.position;
  // Resumed: the run's factorizations before this part minus those of the
  // rebuild of the checkpoint's mesh (CHOLMOD counts this part's, the
  // rebuild included); the wall-clock of the parts before.
  int64_t factorizations_before = 0;
  const double setup_before = fresh ? 0.0 : carry->time_setup, total_before = fresh ? 0.0 : carry->time_total;
  if (fresh) {
    build_flow(flow, s, fs, res);
    fext = flow.steady_force;
    fwall = flow.steady_wall;
    res.force_stats = force_statistics(fext, spec.histogram_bins);
  } else {
    // Resume: the same mesh and factor as the interrupted run, then its
    // transient field and bookkeeping.
    const SeepCarry& c = *carry;
    const size_t n = s.particles.size();
    if (c.mesh.position.size() != n || c.x_fluid.size() != n || c.row.size() != n || c.track_id.empty() ||
        (!c.factor.position.empty() && c.factor.position.size() != n))
      throw InputError("seep: /seep_resume does not match the checkpoint's particles");
    mesh = c.mesh;
    if (c.factor.position.empty()) {
      flow.net.restore_order_memory(mesh.order);
      build_flow(flow, at_origin(mesh), fs, res);
    } else {  // the factor's mesh first, then the current one adopting it
      factor_mesh = c.factor;
      flow.net.restore_order_memory(factor_mesh.order);
      build_flow(flow, at_origin(factor_mesh), fs, res);
      build_flow(flow, at_origin(mesh), fs, res, true);
      if (!flow.net.factor_adopted())
        throw InputError("seep: /seep_resume: the current mesh does not adopt the factor of its mesh");
      flow.net.set_stale_backsolves(c.stale_backsolves);
    }
    // Counted as the uninterrupted run counted, without the rebuild above.
    res.triangulations = c.triangulations;
    res.solves = c.solves;
    res.skipped_rebuilds = c.skipped_rebuilds;
    factorizations_before = c.factorizations - flow.net.cholesky().factorizations();
    res.time_triangulate = c.time_triangulate;
    res.time_geometry = c.time_geometry;
    res.time_assemble = c.time_assemble;
    res.time_factorize = c.time_factorize;
    res.time_solve = c.time_solve;
    res.time_forces = c.time_forces;
    res.time_dem = c.time_dem;
    fext = flow.steady_force;
    fwall = flow.steady_wall;
    transient = c.transient;
    if (transient) {
      if (c.pressure.size() != flow.net.cell_count())
        throw InputError("seep: /seep_resume pressure does not match the rebuilt mesh");
      flow.net.set_pressure(c.pressure);
      flow.net.forces(fext, fwall);
    }
    since_mesh = c.since_mesh;
    mesh_interval = c.mesh_interval > 0 ? c.mesh_interval : spec.retriangulate_every;
    fluid_interval = c.fluid_interval > 0 ? c.fluid_interval : spec.fluid_every;
    since_fluid = c.fluid_interval > 0 ? c.since_fluid : since_mesh % spec.fluid_every;
    ev_mesh = c.ev_mesh;
    transient_ratio = c.transient_ratio;
    res.eroded_mass = c.eroded_mass;
    res.track_id = c.track_id;
    res.track_radius = c.track_radius;
    res.d_true = c.d_true;
    res.d_short = c.d_short;
    res.extracted = c.extracted;
    x_start = c.x_start;
    x_last = c.x_last;
    row.assign(c.row.begin(), c.row.end());
    candidates = c.candidates;
    marked.insert(c.marked.begin(), c.marked.end());
    x_fluid = c.x_fluid;
    wall_fluid = c.wall_fluid;
    res.force_stats = c.force_stats;
  }
  engine.set_external_force(&fext);
  auto moved_since_mesh = [&]() {
    const double d = spec.retriangulate_displacement;
    if (!(d > 0)) return true;
    double mean_radius = 0;
    for (double r : s.particles.radius) mean_radius += r;
    mean_radius /= static_cast<double>(s.particles.size());
    for (int w = 0; w < 6; ++w)
      if (std::abs(s.walls.position[w] - mesh.walls[w]) > d * mean_radius) return true;
    const size_t n = s.particles.size();
    for (size_t p = 0; p < n; ++p) {
      const double r = d * s.particles.radius[p];
      if (norm2(s.particles.position[p] - mesh.position[p]) > r * r) return true;
    }
    return false;
  };
  fill_carry = [&]() {
    if (!carry) return;
    SeepCarry& c = *carry;
    c.valid = true;
    c.since_mesh = since_mesh;
    c.mesh_interval = mesh_interval;
    c.fluid_interval = fluid_interval;
    c.since_fluid = since_fluid;
    c.ev_mesh = ev_mesh;
    c.transient = transient;
    c.transient_ratio = transient_ratio;
    c.eroded_mass = res.eroded_mass;
    c.mesh = mesh;
    const bool adopted = flow.net.factor_adopted();
    c.factor = adopted ? factor_mesh : MeshOrigin{};
    c.stale_backsolves = adopted ? flow.net.stale_backsolves() : 0;
    c.pressure = flow.net.pressure();
    c.x_fluid = x_fluid;
    c.wall_fluid = wall_fluid;
    c.track_id = res.track_id;
    c.row.assign(row.begin(), row.end());
    c.track_radius = res.track_radius;
    c.d_true = res.d_true;
    c.d_short = res.d_short;
    c.x_start = x_start;
    c.x_last = x_last;
    c.extracted = res.extracted;
    c.candidates = candidates;
    c.marked.assign(marked.begin(), marked.end());
    std::sort(c.marked.begin(), c.marked.end());
    c.force_stats = res.force_stats;
    c.triangulations = res.triangulations;
    c.factorizations = factorizations_before + flow.net.cholesky().factorizations();
    c.solves = res.solves;
    c.skipped_rebuilds = res.skipped_rebuilds;
    c.time_setup = res.time_setup;
    c.time_triangulate = res.time_triangulate;
    c.time_geometry = res.time_geometry;
    c.time_assemble = res.time_assemble;
    c.time_factorize = res.time_factorize;
    c.time_solve = res.time_solve;
    c.time_forces = res.time_forces;
    c.time_dem = res.time_dem;
    c.time_total = total_before + (now() - start);
  };
  auto track = [&]() {
    for (size_t p = 0; p < s.particles.size(); ++p) {
      const Vec3& x = s.particles.position[p];
      res.d_true[row[p]] += norm(x - x_last[row[p]]);  // eq. 3.18
      x_last[row[p]] = x;
      res.d_short[row[p]] = norm(x - x_start[row[p]]);
    }
  };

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

  const Vec3 nd = pfv::Frame::outward(down);
  size_t next_save = 0;
  while (next_save < spec.save_times.size() && spec.save_times[next_save] <= s.time - t_start) ++next_save;

  std::array<double, 6> wall_velocity{};
  std::vector<double> rate;
  std::vector<Vec3> mean_velocity(s.particles.size());
  res.time_setup = setup_before + (now() - start);
  while (runner.run_steps() < total_steps) {
    const double t0 = now();
    if (!runner.step()) break;
    res.time_dem += now() - t0;
    ++since_mesh;
    ++since_fluid;
    const int64_t k = runner.run_steps();
    bool remesh = false, extracted_now = false;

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
        res.eroded_mass += s.material.density * 4.0 / 3.0 * kPi * r * r * r;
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
      remesh = extracted_now = true;
    }

    const double ev = volumetric_strain(s.walls, s.reference_length);
    // The K-step rebuild, unless nothing moved since the last mesh (checked
    // at the interval, then every K steps).
    const int64_t K = spec.retriangulate_every;
    if (!remesh && since_mesh >= mesh_interval && (since_mesh - mesh_interval) % K == 0) {
      if (moved_since_mesh()) remesh = true;
      else ++res.skipped_rebuilds;
    }
    if (remesh || std::abs(ev - ev_mesh) > spec.retriangulate_strain) {
      // Steady flow: the new mesh may adopt the factor of the last one (no
      // factorization at rest); not after an extraction (other vertices).
      if (!flow.net.factor_adopted()) factor_mesh = mesh;  // the factor is of the current mesh
      mesh = {s.particles.position, s.walls.position, flow.net.order_memory()};
      build_flow(flow, s, fs, res, !transient && !extracted_now);
      if (!flow.net.factor_adopted()) factor_mesh = mesh;
      // At rest (the new mesh has the cells of the factor's: it adopted it)
      // the next rebuild waits twice as long, up to kMeshStretch K.
      mesh_interval = flow.net.timings().reused_factor ? std::min(2 * mesh_interval, kMeshStretch * K) : K;
      since_fluid = 0;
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
      if (since_fluid >= fluid_interval) {
        // Mean velocities over the last fluid interval (positions since the
        // previous update), then the rates with the frozen gradients.
        const double span = static_cast<double>(since_fluid) * dt;
        since_fluid = 0;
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
          fluid_interval = spec.fluid_every;
        } else if (transient) {
          flow.net.solve();
          ++res.solves;
          fext = flow.steady_force;
          fwall = flow.steady_wall;
          transient = false;
          fluid_interval = spec.fluid_every;
          res.time_solve += now() - t1;
        } else {  // steady and still steady: check half as often, up to kFluidStretch M
          fluid_interval = std::min(2 * fluid_interval, kFluidStretch * spec.fluid_every);
          res.time_solve += now() - t1;
        }
      }
    }

    if (k % history_every == 0 || k == total_steps) {
      track();
      record();
    }
    if (options.progress && runner.check_due())
      runner.report(engine.unbalanced_force(), double(k) / double(total_steps));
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
  fill_carry();  // before the last tracking sample: a resumed run samples where this one would have
  track();
  runner.sync();
  engine.export_contacts();
  res.target_reached = runner.run_steps() >= total_steps;
  s.run_values["target_reached"] = res.target_reached ? 1.0 : 0.0;
  s.run_values["funb"] = engine.unbalanced_force();
  fill_field(flow, s, spec, p0, res, fext, fwall);
  res.steps = runner.run_steps();
  res.factorizations = factorizations_before + flow.net.cholesky().factorizations();
  res.time_total = total_before + (now() - start);
  return res;
}

namespace {

const char* const kCarry = "/seep_resume";

}  // namespace

namespace {

// One mesh origin under `prefix` ("" for the current mesh, "factor_" for
// the mesh of an adopted factor).
void write_origin(H5Writer& w, const std::string& g, const std::string& prefix, const MeshOrigin& o) {
  const size_t n = o.position.size();
  w.attr(g, prefix + "order_metis_fill", o.order.metis_fill);
  w.write(g + "/" + prefix + "mesh_position", flatten(o.position), {n, 3}, "m", "particle positions the mesh was built from");
  w.write(g + "/" + prefix + "mesh_walls", std::vector<double>(o.walls.begin(), o.walls.end()), {6}, "m",
          "wall positions the mesh was built from");
  std::vector<int64_t> key;
  key.reserve(4 * o.order.key.size());
  for (const auto& k : o.order.key) key.insert(key.end(), k.begin(), k.end());
  w.write(g + "/" + prefix + "order_key", key, {o.order.key.size(), 4}, "1",
          "order memory before the mesh build: cells (sorted vertices) of the last factor");
  w.write(g + "/" + prefix + "order_rank", std::vector<int64_t>(o.order.rank.begin(), o.order.rank.end()),
          {o.order.rank.size()}, "1", "their elimination ranks");
  w.write(g + "/" + prefix + "order_parent", std::vector<int64_t>(o.order.parent.begin(), o.order.parent.end()),
          {o.order.parent.size()}, "1", "elimination tree of that factor: parent rank of each rank, -1 for roots");
}

MeshOrigin read_origin(H5Reader& r, const std::string& path, const std::string& g, const std::string& prefix) {
  MeshOrigin o;
  o.order.metis_fill = r.attr_double(g, prefix + "order_metis_fill");
  o.position = unflatten3(r.read_doubles(g + "/" + prefix + "mesh_position"));
  const auto walls = r.read_doubles(g + "/" + prefix + "mesh_walls");
  if (walls.size() != 6) throw InputError(path + ": " + g + "/" + prefix + "mesh_walls: expected 6 values");
  std::copy(walls.begin(), walls.end(), o.walls.begin());
  const auto key = r.read_int64(g + "/" + prefix + "order_key");
  o.order.key.resize(key.size() / 4);
  for (size_t k = 0; k < o.order.key.size(); ++k)
    for (int j = 0; j < 4; ++j) o.order.key[k][j] = static_cast<int32_t>(key[4 * k + j]);
  const auto rank = r.read_int64(g + "/" + prefix + "order_rank");
  o.order.rank.assign(rank.begin(), rank.end());
  if (o.order.rank.size() != o.order.key.size()) throw InputError(path + ": " + g + ": inconsistent sizes");
  if (r.has(g + "/" + prefix + "order_parent")) {  // absent in checkpoints of earlier versions
    const auto parent = r.read_int64(g + "/" + prefix + "order_parent");
    o.order.parent.assign(parent.begin(), parent.end());
    for (const int32_t p : o.order.parent)
      if (p < -1 || p >= static_cast<int64_t>(o.order.parent.size()))
        throw InputError(path + ": " + g + "/" + prefix + "order_parent: rank out of range");
  }
  return o;
}

}  // namespace

void write_seep_carry(H5Writer& w, const SeepCarry& c) {
  if (!c.valid) return;
  const std::string g = kCarry;
  w.group(g);
  w.attr(g, "since_mesh", c.since_mesh);
  w.attr(g, "mesh_interval", c.mesh_interval);
  w.attr(g, "fluid_interval", c.fluid_interval);
  w.attr(g, "since_fluid", c.since_fluid);
  w.attr(g, "ev_mesh", c.ev_mesh);
  w.attr(g, "transient", int64_t{c.transient ? 1 : 0});
  w.attr(g, "transient_ratio", c.transient_ratio);
  w.attr(g, "eroded_mass", c.eroded_mass);
  w.attr(g, "triangulations", c.triangulations);
  w.attr(g, "factorizations", c.factorizations);
  w.attr(g, "solves", c.solves);
  w.attr(g, "skipped_rebuilds", c.skipped_rebuilds);
  w.attr(g, "time_setup", c.time_setup);
  w.attr(g, "time_triangulate", c.time_triangulate);
  w.attr(g, "time_geometry", c.time_geometry);
  w.attr(g, "time_assemble", c.time_assemble);
  w.attr(g, "time_factorize", c.time_factorize);
  w.attr(g, "time_solve", c.time_solve);
  w.attr(g, "time_forces", c.time_forces);
  w.attr(g, "time_dem", c.time_dem);
  w.attr(g, "time_total", c.time_total);
  write_origin(w, g, "", c.mesh);
  if (!c.factor.position.empty()) {
    write_origin(w, g, "factor_", c.factor);
    w.attr(g, "stale_backsolves", c.stale_backsolves);
  }
  const size_t n = c.mesh.position.size(), nt = c.track_id.size();
  w.write(g + "/pressure", c.pressure, {c.pressure.size()}, "Pa", "pore pressures of the current mesh");
  w.write(g + "/x_fluid", flatten(c.x_fluid), {n, 3}, "m", "positions at the last fluid update");
  w.write(g + "/wall_fluid", std::vector<double>(c.wall_fluid.begin(), c.wall_fluid.end()), {6}, "m",
          "wall positions at the last fluid update");
  w.write(g + "/track_id", c.track_id, {nt}, "1", "tracking rows: particle id");
  w.write(g + "/row", c.row, {c.row.size()}, "1", "tracking row of each current particle");
  w.write(g + "/track_radius", c.track_radius, {nt}, "m", "tracking rows: radius");
  w.write(g + "/d_true", c.d_true, {nt}, "m", "D_true so far (eq. 3.18)");
  w.write(g + "/d_short", c.d_short, {nt}, "m", "D_short so far (eq. 3.18)");
  w.write(g + "/x_start", flatten(c.x_start), {nt, 3}, "m", "tracking start positions");
  w.write(g + "/x_last", flatten(c.x_last), {nt, 3}, "m", "positions at the last tracking sample");
  w.write(g + "/extracted", c.extracted, {nt}, "1", "1 if extracted");
  w.write(g + "/candidates", c.candidates, {c.candidates.size()}, "1", "extraction candidates (ids)");
  w.write(g + "/marked", c.marked, {c.marked.size()}, "1", "particles marked for extraction (ids)");
  const auto& fs = c.force_stats;
  w.write(g + "/fs_mean", std::vector<double>(fs.mean.begin(), fs.mean.end()), {3}, "N", "t = 0 force statistics");
  w.write(g + "/fs_stddev", std::vector<double>(fs.stddev.begin(), fs.stddev.end()), {3}, "N", "t = 0 force statistics");
  w.write(g + "/fs_edges", fs.edges, {fs.edges.size()}, "N", "t = 0 force statistics");
  w.write(g + "/fs_density", fs.density, {fs.density.size()}, "1/N", "t = 0 force statistics");
}

SeepCarry read_seep_carry(const std::string& path) {
  SeepCarry c;
  H5Reader r(path);
  const std::string g = kCarry;
  if (!r.has(g)) return c;
  auto d = [&](const char* name) { return r.read_doubles(g + "/" + name); };
  auto i = [&](const char* name) { return r.read_int64(g + "/" + name); };
  auto six = [&](const char* name) {
    const auto v = d(name);
    if (v.size() != 6) throw InputError(path + ": " + g + "/" + name + ": expected 6 values");
    std::array<double, 6> a{};
    std::copy(v.begin(), v.end(), a.begin());
    return a;
  };
  c.since_mesh = r.attr_int64(g, "since_mesh");
  if (r.has_attr(g, "mesh_interval")) {  // absent in checkpoints of earlier versions: the fixed intervals
    c.mesh_interval = r.attr_int64(g, "mesh_interval");
    c.fluid_interval = r.attr_int64(g, "fluid_interval");
    c.since_fluid = r.attr_int64(g, "since_fluid");
  }
  c.ev_mesh = r.attr_double(g, "ev_mesh");
  c.transient = r.attr_int64(g, "transient") != 0;
  c.transient_ratio = r.attr_double(g, "transient_ratio");
  c.eroded_mass = r.attr_double(g, "eroded_mass");
  if (r.has_attr(g, "solves")) {  // absent in checkpoints of earlier versions: 0, counted from the checkpoint on
    c.triangulations = r.attr_int64(g, "triangulations");
    c.factorizations = r.attr_int64(g, "factorizations");
    c.solves = r.attr_int64(g, "solves");
    c.skipped_rebuilds = r.attr_int64(g, "skipped_rebuilds");
    if (c.triangulations < 1 || c.factorizations < 1 || c.solves < 1 || c.skipped_rebuilds < 0)
      throw InputError(path + ": " + g + ": counters out of range");
    c.time_setup = r.attr_double(g, "time_setup");
    c.time_triangulate = r.attr_double(g, "time_triangulate");
    c.time_geometry = r.attr_double(g, "time_geometry");
    c.time_assemble = r.attr_double(g, "time_assemble");
    c.time_factorize = r.attr_double(g, "time_factorize");
    c.time_solve = r.attr_double(g, "time_solve");
    c.time_forces = r.attr_double(g, "time_forces");
    c.time_dem = r.attr_double(g, "time_dem");
    c.time_total = r.attr_double(g, "time_total");
    for (double t : {c.time_setup, c.time_triangulate, c.time_geometry, c.time_assemble, c.time_factorize,
                     c.time_solve, c.time_forces, c.time_dem, c.time_total})
      if (!(t >= 0) || !std::isfinite(t)) throw InputError(path + ": " + g + ": timings out of range");
  }
  c.mesh = read_origin(r, path, g, "");
  if (r.has(g + "/factor_mesh_position")) {
    c.factor = read_origin(r, path, g, "factor_");
    c.stale_backsolves = r.attr_int64(g, "stale_backsolves");
  }
  c.pressure = d("pressure");
  c.x_fluid = unflatten3(d("x_fluid"));
  c.wall_fluid = six("wall_fluid");
  c.track_id = i("track_id");
  c.row = i("row");
  c.track_radius = d("track_radius");
  c.d_true = d("d_true");
  c.d_short = d("d_short");
  c.x_start = unflatten3(d("x_start"));
  c.x_last = unflatten3(d("x_last"));
  const auto ex = i("extracted");
  c.extracted.assign(ex.begin(), ex.end());
  c.candidates = i("candidates");
  c.marked = i("marked");
  auto& fs = c.force_stats;
  const auto m = d("fs_mean"), sd = d("fs_stddev");
  if (m.size() != 3 || sd.size() != 3) throw InputError(path + ": " + g + ": bad force statistics");
  std::copy(m.begin(), m.end(), fs.mean.begin());
  std::copy(sd.begin(), sd.end(), fs.stddev.begin());
  fs.edges = d("fs_edges");
  fs.density = d("fs_density");
  const size_t nt = c.track_id.size();
  if (c.track_radius.size() != nt || c.d_true.size() != nt || c.d_short.size() != nt || c.x_start.size() != nt ||
      c.x_last.size() != nt || c.extracted.size() != nt)
    throw InputError(path + ": " + g + ": inconsistent sizes");
  for (int64_t v : c.row)
    if (v < 0 || static_cast<size_t>(v) >= nt) throw InputError(path + ": " + g + "/row: row out of range");
  c.valid = true;
  return c;
}

}  // namespace lab
