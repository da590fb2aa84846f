#include "dem/runner.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "state/progress.hpp"

namespace lab {

namespace {

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

void check_finite(const State& s) {
  const Particles& p = s.particles;
  for (size_t i = 0; i < p.size(); ++i) {
    const char* what = !finite(p.position[i]) ? "position" : !finite(p.velocity[i]) ? "velocity"
                       : !finite(p.force[i])  ? "force" : nullptr;
    if (!what) continue;
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "step %lld (t = %.6g s): particle %zu (id %lld) has a non-finite %s: the run diverged "
                  "(time step %.3g s)",
                  static_cast<long long>(s.step), s.time, i, static_cast<long long>(p.id[i]), what, s.timestep);
    throw std::runtime_error(msg);
  }
}

Runner::Runner(State& state, Engine& engine, const RunOptions& options)
    : s_(state), e_(engine), options_(options) {
  if (options_.check_every < 1) options_.check_every = 1;
  run_steps_ = RunProgress(s_).run_steps.get_or(0);
}

bool Runner::step() {
  if (budget_exhausted()) return false;
  e_.step();
  ++run_steps_;
  if (check_due()) check_finite(s_);
  return true;
}

void Runner::end_of_step() {
  if (options_.checkpoint_every > 0 && options_.checkpoint && run_steps_ % options_.checkpoint_every == 0) {
    sync();
    e_.export_contacts();
    options_.checkpoint(s_);
  }
}

void Runner::report(double funb, double fraction) const {
  if (!options_.progress) return;
  // Without a known end (equilibrium phases), the step budget bounds the run.
  if (fraction < 0 && options_.max_steps > 0) fraction = double(run_steps_) / double(options_.max_steps);
  options_.progress(s_, funb, fraction);
}

void Runner::sync() { RunProgress(s_).run_steps = run_steps_; }

}  // namespace lab
