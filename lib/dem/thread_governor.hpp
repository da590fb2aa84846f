// The thread count of each DEM step, chosen by measuring the steps.
//
// The engine's results are the same bits for any thread count (engine.hpp,
// "Parallelism"), so how many threads a step uses is a speed choice only,
// and it may change from one step to the next. On a quiet machine every
// thread the caller allows is fastest; when another process shares a core, a
// step of two fork-join regions waits at each barrier for a thread that the
// scheduler has taken off its core, and a step at one thread is several times
// faster (tests/bench/README.md, "Sharing the cores"). The governor keeps the
// count that its measurements find fastest among the ladder cap, cap/2, ...,
// 1 and tries a neighbouring count now and then, more often when the step
// time of its choice changes.
#pragma once
#include <chrono>
#include <cstdint>
#include <vector>

namespace lab {

class ThreadGovernor {
 public:
  // The thread count for the next step, in [1, cap], where cap is the
  // caller's limit (omp_get_max_threads() outside the step). A change of cap
  // starts the measurements anew.
  int begin_step(int cap);
  // Records the wall time of the step begun by begin_step().
  void end_step();
  // The same with the step's wall time given (tests).
  void record_step(double seconds);

  // A window of steps is at least this long, and at least kMinWindowSteps
  // steps: long enough to average the pair-list rebuilds in, short enough
  // that a trial at a slower count costs little.
  static constexpr double kWindowSeconds = 0.02;
  static constexpr int64_t kMinWindowSteps = 4;
  // Windows at the chosen count between two trials: from kMinInterval after
  // a change, doubling with every trial that confirms the choice, up to
  // kMaxInterval (a trial then costs at most about 1/64 of the run).
  static constexpr int kMinInterval = 4;
  static constexpr int kMaxInterval = 64;
  // A trial wins when its step time is below this fraction of the choice's;
  // the choice's step time rising above kDrift times its reference (the
  // machine's load changed) calls a trial at once.
  static constexpr double kWinMargin = 0.95;
  static constexpr double kDrift = 1.25;
  // A trial whose steps so far take kLosing times the choice's ends after a
  // quarter of a window.
  static constexpr double kLosing = 1.5;
  // The choice's step time is the best of its last kHomeWindows windows.
  static constexpr int kHomeWindows = 3;

  int chosen() const { return ladder_.empty() ? 1 : ladder_[home_]; }
  int64_t trials() const { return trials_; }
  int64_t changes() const { return changes_; }

 private:
  using clock = std::chrono::steady_clock;
  void close_window(double per_step);

  int cap_ = 0;
  std::vector<int> ladder_;          // cap, cap/2, ..., 1 (distinct)
  size_t home_ = 0, current_ = 0;    // ladder indices: the choice, this window's count
  bool trial_up_ = false;            // direction of the next trial on the ladder
  double home_step_ = 0, reference_ = 0;  // s per step: last window at home, reference for drift
  double recent_[kHomeWindows] = {};  // the choice's last windows, newest first
  int recent_count_ = 0;
  int interval_ = 1, since_trial_ = 0;
  clock::time_point start_;
  double window_seconds_ = 0;
  int64_t window_steps_ = 0;
  int64_t trials_ = 0, changes_ = 0;
};

}  // namespace lab
