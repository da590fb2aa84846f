#include "flow/coupled_run.hpp"

#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "dem/loading.hpp"
#include "dem/measures.hpp"
#include "edit/erode.hpp"

namespace lab::seep_detail {

using pfv::CellKind;
using pfv::FlowNetwork;
using pfv::FlowSettings;
using pfv::Mesh;

namespace {

// Caps of the adaptive intervals (SeepSpec): the K-step rebuild check
// stretches to 8 K while each new mesh keeps the cells of the last, the
// fluid update to 10 M while the flow stays steady.
constexpr int64_t kMeshStretch = 8, kFluidStretch = 10;

double volumetric_strain(const Walls& w, const Vec3& ref) {
  const auto e = wall_strain(w, ref);
  return e[0] + e[4] + e[8];
}

// A time of the save grid (--save-times, the dense grid k burst_every) is
// due at the first step within half a step of it. A resumed run skips the
// times due up to its checkpoint's step by the same test, so it saves
// exactly the states of the uninterrupted run.
bool due(double run_time, double at, double dt) { return run_time >= at - 0.5 * dt; }

}  // namespace

std::string save_time_label(double t) {
  char label[64];
  std::snprintf(label, sizeof label, "t%g", t);
  return label;
}

void CoupledRun::start_fresh() {
  c_ = SeepCarry{};
  const size_t n0 = s_.particles.size();
  // The mesh is a function of the positions it is built from and of the
  // order memory of the previous build: both are kept for the checkpoints.
  c_.mesh = {s_.particles.position, s_.walls.position, {}};
  c_.ev_mesh = volumetric_strain(s_.walls, s_.reference_length);
  // Adaptive intervals (see SeepSpec): the K-step rebuild check and the
  // fluid update, stretched while the packing is at rest.
  c_.mesh_interval = spec_.retriangulate_every;
  c_.fluid_interval = spec_.fluid_every;
  c_.row.resize(n0);
  for (size_t p = 0; p < n0; ++p) c_.row[p] = static_cast<int64_t>(p);
  c_.track_id = s_.particles.id;
  c_.track_radius = s_.particles.radius;
  c_.d_true.assign(n0, 0.0);
  c_.d_short.assign(n0, 0.0);
  c_.extracted.assign(n0, 0);
  c_.x_start = c_.x_last = s_.particles.position;
  c_.wall_fluid = s_.walls.position;
  c_.x_fluid = s_.particles.position;
  build_flow(flow_, s_, fs_, c_);
  fext_ = flow_.steady_force;
  fwall_ = flow_.steady_wall;
  c_.force_stats = force_statistics(fext_, spec_.histogram_bins);
}

// The same mesh and factor as the interrupted run, then its transient field.
void CoupledRun::resume() {
  const size_t n = s_.particles.size();
  if (c_.mesh.position.size() != n || c_.x_fluid.size() != n || c_.row.size() != n || c_.track_id.empty() ||
      (!c_.factor.position.empty() && c_.factor.position.size() != n))
    throw InputError("seep: /seep_resume does not match the checkpoint's particles");
  SeepCounters rebuild;  // not counted: the uninterrupted run did not rebuild here
  if (c_.factor.position.empty()) {
    flow_.net.restore_order_memory(c_.mesh.order);
    build_flow(flow_, at_origin(c_.mesh), fs_, rebuild);
  } else {  // the factor's mesh first, then the current one adopting it
    flow_.net.restore_order_memory(c_.factor.order);
    build_flow(flow_, at_origin(c_.factor), fs_, rebuild);
    build_flow(flow_, at_origin(c_.mesh), fs_, rebuild, true);
    if (!flow_.net.factor_adopted())
      throw InputError("seep: /seep_resume: the current mesh does not adopt the factor of its mesh");
    flow_.net.set_stale_backsolves(c_.stale_backsolves);
  }
  factorizations_before_ = c_.factorizations - flow_.net.cholesky().factorizations();
  total_before_ = c_.time_total;
  fext_ = flow_.steady_force;
  fwall_ = flow_.steady_wall;
  if (c_.transient) {
    if (c_.pressure.size() != flow_.net.cell_count())
      throw InputError("seep: /seep_resume pressure does not match the rebuilt mesh");
    flow_.net.set_pressure(c_.pressure);
    flow_.net.forces(fext_, fwall_);
  }
  if (c_.mesh_interval <= 0) c_.mesh_interval = spec_.retriangulate_every;
  if (c_.fluid_interval <= 0) {  // a checkpoint of the fixed intervals
    c_.fluid_interval = spec_.fluid_every;
    c_.since_fluid = c_.since_mesh % spec_.fluid_every;
  }
}

// What a checkpoint holds beside the members the run works in.
void CoupledRun::snapshot() {
  c_.valid = true;
  const bool adopted = flow_.net.factor_adopted();
  if (!adopted) c_.factor = MeshOrigin{};  // no longer read: the next rebuild starts from the current mesh
  c_.stale_backsolves = adopted ? flow_.net.stale_backsolves() : 0;
  c_.pressure = flow_.net.pressure();
  c_.factorizations = factorizations_before_ + flow_.net.cholesky().factorizations();
  c_.time_total = total_before_ + (now() - start_);
}

bool CoupledRun::moved_since_mesh() const {
  const double d = spec_.retriangulate_displacement;
  if (!(d > 0)) return true;
  double mean_radius = 0;
  for (double r : s_.particles.radius) mean_radius += r;
  mean_radius /= static_cast<double>(s_.particles.size());
  for (int w = 0; w < 6; ++w)
    if (std::abs(s_.walls.position[w] - c_.mesh.walls[w]) > d * mean_radius) return true;
  const size_t n = s_.particles.size();
  for (size_t p = 0; p < n; ++p) {
    const double r = d * s_.particles.radius[p];
    if (norm2(s_.particles.position[p] - c_.mesh.position[p]) > r * r) return true;
  }
  return false;
}

void CoupledRun::track(std::vector<double>& d_true, std::vector<double>& d_short, std::vector<Vec3>& x_last) const {
  for (size_t p = 0; p < s_.particles.size(); ++p) {
    const Vec3& x = s_.particles.position[p];
    const size_t i = static_cast<size_t>(c_.row[p]);
    d_true[i] += norm(x - x_last[i]);  // eq. 3.18
    x_last[i] = x;
    d_short[i] = norm(x - c_.x_start[i]);
  }
}

void CoupledRun::record() {
  record_history(s_, engine_);
  const auto z = engine_.contacts_per_particle();
  double transportable = 0, clogged = 0;
  for (int32_t zc : z) {
    transportable += zc < 3 ? 1 : 0;
    clogged += zc == 3 ? 1 : 0;
  }
  History& h = s_.history;
  auto put = [&](const char* name, const char* unit, const char* desc, double v) {
    // A new column is created padded to the current row count (this row included).
    auto& col = h.columns[h.define(name, unit, desc)].values;
    if (col.size() < h.rows()) col.push_back(v);
    else col.back() = v;
  };
  put("transportable", "1", "particles with Z_c < 3 (Fig. 3.20)", transportable);
  put("clogged", "1", "particles with Z_c = 3 (Fig. 3.20)", clogged);
  put("core_pressure", "Pa", "mean pore pressure in the central box [0.45, 0.55]^3 (Fig. 5.10)",
      core_pressure(flow_.net, s_));
  put("flux_in", "m^3/s", "flux entering through the upstream face", flow_.net.flux_in());
  put("flux_out", "m^3/s", "flux leaving through the downstream face", flow_.net.flux_out());
  put("eroded_mass", "kg", "mass of the particles extracted so far (Fig. 5.24)", c_.eroded_mass);
  put("transient_ratio", "1", "sum |dV/dt| / through flux at the last fluid update", c_.transient_ratio);
  Vec3 tot{};
  for (const Vec3& f : fext_) tot += f;
  put("fluid_force_x", "N", "sum of the fluid forces on the particles, x", tot.x);
  put("fluid_force_y", "N", "sum of the fluid forces on the particles, y", tot.y);
  put("fluid_force_z", "N", "sum of the fluid forces on the particles, z", tot.z);
}

// Extraction (sec. 5.2.3): every K1 steps the correction and prediction of
// the candidates, every K2 steps the deletion of the marked particles.
bool CoupledRun::extract(int64_t k) {
  State& s = s_;
  if (k % spec_.predict_every == 0) {
    const auto z = engine_.contacts_per_particle();
    std::unordered_map<int64_t, size_t> index;
    for (size_t p = 0; p < s.particles.size(); ++p) index[s.particles.id[p]] = p;
    // Correction: candidates that bounced back on the downstream wall.
    for (int64_t id : c_.candidates) {
      auto it = index.find(id);
      if (it != index.end() && dot(s.particles.velocity[it->second], nd_) < 0) {
        auto at = std::lower_bound(c_.marked.begin(), c_.marked.end(), id);
        if (at == c_.marked.end() || *at != id) c_.marked.insert(at, id);
      }
    }
    c_.candidates.clear();
    // Prediction: rattlers that would cross the downstream wall within K1 steps.
    const double horizon = spec_.predict_every * dt_;
    for (size_t p = 0; p < s.particles.size(); ++p) {
      if (z[p] != 0 || marked(s.particles.id[p])) continue;
      const Vec3& x = s.particles.position[p];
      const double hgap =
          Walls::is_max(down_) ? s.walls.position[down_] - x[spec_.axis] : x[spec_.axis] - s.walls.position[down_];
      if (hgap - dot(s.particles.velocity[p], nd_) * horizon < s.particles.radius[p])
        c_.candidates.push_back(s.particles.id[p]);
    }
  }
  if (k % spec_.delete_every != 0 || c_.marked.empty()) return false;
  std::vector<size_t> idx;
  for (size_t p = 0; p < s.particles.size(); ++p)
    if (marked(s.particles.id[p])) idx.push_back(p);
  track();
  for (size_t p : idx) {
    c_.extracted[c_.row[p]] = 1;
    const double r = s.particles.radius[p];
    c_.eroded_mass += s.material.density * 4.0 / 3.0 * kPi * r * r * r;
  }
  engine_.export_contacts();
  std::vector<int64_t> keep_row;
  {
    std::vector<char> gone(s.particles.size(), 0);
    for (size_t p : idx) gone[p] = 1;
    for (size_t p = 0; p < s.particles.size(); ++p)
      if (!gone[p]) keep_row.push_back(c_.row[p]);
  }
  remove_particles(s, idx);
  c_.row = keep_row;
  engine_.reset();
  c_.marked.clear();
  return true;
}

// After a deletion, every K steps unless nothing moved since the last mesh
// (checked at the interval, then every K steps), or past the strain tolerance.
bool CoupledRun::rebuild_due(bool extracted, double ev) {
  bool due = extracted;
  const int64_t K = spec_.retriangulate_every;
  if (!due && c_.since_mesh >= c_.mesh_interval && (c_.since_mesh - c_.mesh_interval) % K == 0) {
    if (moved_since_mesh()) due = true;
    else ++c_.skipped_rebuilds;
  }
  return due || std::abs(ev - c_.ev_mesh) > spec_.retriangulate_strain;
}

void CoupledRun::remesh(bool extracted, double ev) {
  // Steady flow: the new mesh may adopt the factor of the last one (no
  // factorization at rest); not after an extraction (other vertices).
  if (!flow_.net.factor_adopted()) c_.factor = c_.mesh;  // the factor is of the current mesh
  c_.mesh = {s_.particles.position, s_.walls.position, flow_.net.order_memory()};
  build_flow(flow_, s_, fs_, c_, !c_.transient && !extracted);
  if (!flow_.net.factor_adopted()) c_.factor = c_.mesh;
  // At rest (the new mesh has the cells of the factor's: it adopted it)
  // the next rebuild waits twice as long, up to kMeshStretch K.
  const int64_t K = spec_.retriangulate_every;
  c_.mesh_interval = flow_.net.timings().reused_factor ? std::min(2 * c_.mesh_interval, kMeshStretch * K) : K;
  c_.since_fluid = 0;
  fext_ = flow_.steady_force;
  fwall_ = flow_.steady_wall;
  engine_.set_external_force(&fext_);
  c_.transient = false;
  c_.since_mesh = 0;
  c_.ev_mesh = ev;
  c_.x_fluid = s_.particles.position;
  c_.wall_fluid = s_.walls.position;
  mean_velocity_.resize(s_.particles.size());
}

// Mean velocities over the last fluid interval (positions since the
// previous update), then the rates with the frozen gradients; the transient
// is solved when it matters (SeepSpec::solve_tolerance).
void CoupledRun::update_fluid() {
  const double span = static_cast<double>(c_.since_fluid) * dt_;
  c_.since_fluid = 0;
  const size_t n = s_.particles.size();
  for (size_t p = 0; p < n; ++p) mean_velocity_[p] = (1.0 / span) * (s_.particles.position[p] - c_.x_fluid[p]);
  for (int w = 0; w < 6; ++w) wall_velocity_[w] = (s_.walls.position[w] - c_.wall_fluid[w]) / span;
  c_.x_fluid = s_.particles.position;
  c_.wall_fluid = s_.walls.position;
  const double t1 = now();
  flow_.net.volume_rate(mean_velocity_, wall_velocity_, rate_);
  double total = 0;
  for (double r : rate_) total += std::abs(r);
  c_.transient_ratio = flow_.through_flux > 0 ? total / flow_.through_flux : 0.0;
  if (total > spec_.solve_tolerance * flow_.through_flux) {
    flow_.net.solve(rate_);
    const double t2 = now();
    flow_.net.forces(fext_, fwall_);
    c_.time_solve += t2 - t1;
    c_.time_forces += now() - t2;
    ++c_.solves;
    c_.transient = true;
    c_.fluid_interval = spec_.fluid_every;
  } else if (c_.transient) {
    flow_.net.solve();
    ++c_.solves;
    fext_ = flow_.steady_force;
    fwall_ = flow_.steady_wall;
    c_.transient = false;
    c_.fluid_interval = spec_.fluid_every;
    c_.time_solve += now() - t1;
  } else {  // steady and still steady: check half as often, up to kFluidStretch M
    c_.fluid_interval = std::min(2 * c_.fluid_interval, kFluidStretch * spec_.fluid_every);
    c_.time_solve += now() - t1;
  }
}

// The pressure profile along the flow at a save (Fig. 5.11): the pressures of
// the last fluid update, transient part included.
void CoupledRun::record_profile(double t) {
  const PressureProfile pr = pressure_profile(flow_.net, s_, spec_, fs_.upstream_pressure);
  c_.profile_time.push_back(t);
  c_.profile_position.insert(c_.profile_position.end(), pr.position.begin(), pr.position.end());
  c_.profile_mean.insert(c_.profile_mean.end(), pr.mean.begin(), pr.mean.end());
  c_.profile_stddev.insert(c_.profile_stddev.end(), pr.stddev.begin(), pr.stddev.end());
}

// The burst window (SeepSpec::burst_every): the last step whose mean
// kinetic energy per particle exceeds the threshold, at its velocities
// (t - dt/2), as the history's kinetic_energy column.
void CoupledRun::watch_burst() {
  if (!(spec_.burst_every > 0) || s_.particles.size() == 0) return;
  if (engine_.kinetic_energy() / static_cast<double>(s_.particles.size()) > spec_.burst_energy)
    c_.burst_last = s_.time - t_start_;
}

// The states of --save-times reached by this step, and the dense state of
// a burst window (not at the last step: its state is the output).
void CoupledRun::save_due(bool last) {
  const double t = s_.time - t_start_;
  std::vector<std::string> labels;
  char label[64];
  for (; next_save_ < spec_.save_times.size() && due(t, spec_.save_times[next_save_], dt_); ++next_save_) {
    labels.push_back(save_time_label(spec_.save_times[next_save_]));
    record_profile(spec_.save_times[next_save_]);
  }
  if (spec_.burst_every > 0 && due(t, static_cast<double>(next_dense_) * spec_.burst_every, dt_)) {
    // burst_every >= dt: one grid time per step; %.9g names the grid times
    // k burst_every as they are written (0.003, not 0.0030000000000000001)
    // and as %g names an equal --save-times value.
    std::snprintf(label, sizeof label, "t%.9g", static_cast<double>(next_dense_) * spec_.burst_every);
    while (due(t, static_cast<double>(next_dense_) * spec_.burst_every, dt_)) ++next_dense_;
    const bool inside = c_.burst_last >= 0 && t - c_.burst_last <= spec_.burst_tail;
    if (inside && !last && std::find(labels.begin(), labels.end(), label) == labels.end()) labels.push_back(label);
  }
  if (labels.empty()) return;
  engine_.export_contacts();
  runner_.sync();
  for (const std::string& l : labels)
    if (save_) save_(l, s_);
}

void CoupledRun::run(SeepResult& res) {
  if (spec_.burst_every > 0 && spec_.burst_every < dt_) {
    char msg[160];
    std::snprintf(msg, sizeof msg, "seep: the dense-saving interval %g s is shorter than the time step %g s",
                  spec_.burst_every, dt_);
    throw InputError(msg);
  }
  if (fresh_) start_fresh();
  else resume();
  engine_.set_external_force(&fext_);
  if (fresh_) record();
  {  // the save times due at the start: the input's (t = 0) or those of the checkpoint's step
    const double t = s_.time - t_start_;
    while (next_save_ < spec_.save_times.size() && due(t, spec_.save_times[next_save_], dt_)) ++next_save_;
    if (spec_.burst_every > 0)
      while (due(t, static_cast<double>(next_dense_) * spec_.burst_every, dt_)) ++next_dense_;
  }
  mean_velocity_.resize(s_.particles.size());
  c_.time_setup += now() - start_;
  while (runner_.run_steps() < total_steps_) {
    const double t0 = now();
    if (!runner_.step()) break;
    c_.time_dem += now() - t0;
    ++c_.since_mesh;
    ++c_.since_fluid;
    const int64_t k = runner_.run_steps();
    const bool extracted = spec_.extract && extract(k);
    const double ev = volumetric_strain(s_.walls, s_.reference_length);
    if (rebuild_due(extracted, ev)) remesh(extracted, ev);
    else if (c_.since_fluid >= c_.fluid_interval) update_fluid();
    if (k % history_every_ == 0 || k == total_steps_) {
      track();
      record();
    }
    if (progress_ && runner_.check_due()) runner_.report(engine_.unbalanced_force(), double(k) / double(total_steps_));
    watch_burst();
    save_due(k == total_steps_);
    runner_.end_of_step();
  }
  // The carry before the last tracking sample: a resumed run samples where
  // this one would have; the result takes that sample.
  snapshot();
  res.track_id = c_.track_id;
  res.track_radius = c_.track_radius;
  res.d_true = c_.d_true;
  res.d_short = c_.d_short;
  res.extracted = c_.extracted;
  std::vector<Vec3> x_last = c_.x_last;
  track(res.d_true, res.d_short, x_last);
  runner_.sync();
  engine_.export_contacts();
  res.target_reached = runner_.run_steps() >= total_steps_;
  SeepProgress progress(s_);
  progress.target_reached = res.target_reached;
  progress.funb = engine_.unbalanced_force();
  fill_field(flow_, s_, spec_, fs_.upstream_pressure, res, fext_, fwall_);
  res.steps = runner_.run_steps();
  res.eroded_mass = c_.eroded_mass;
  res.force_stats = c_.force_stats;
  res.profile_time = c_.profile_time;
  res.profile_position = c_.profile_position;
  res.profile_mean = c_.profile_mean;
  res.profile_stddev = c_.profile_stddev;
  static_cast<SeepCounters&>(res) = c_;
  res.time_total = total_before_ + (now() - start_);
}

}  // namespace lab::seep_detail
