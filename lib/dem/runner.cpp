#include "dem/runner.hpp"

namespace lab {

Runner::Runner(State& state, Engine& engine, const RunOptions& options)
    : s_(state), e_(engine), options_(options) {
  if (options_.check_every < 1) options_.check_every = 1;
  auto it = s_.run_values.find("run_steps");
  run_steps_ = it == s_.run_values.end() ? 0 : static_cast<int64_t>(it->second);
}

bool Runner::step() {
  if (budget_exhausted()) return false;
  e_.step();
  ++run_steps_;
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

void Runner::sync() { s_.run_values["run_steps"] = static_cast<double>(run_steps_); }

}  // namespace lab
