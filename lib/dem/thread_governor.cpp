#include "dem/thread_governor.hpp"

#include <algorithm>

namespace lab {

int ThreadGovernor::begin_step(int cap) {
  cap = std::max(1, cap);
  if (cap != cap_) {
    *this = ThreadGovernor{};
    cap_ = cap;
    for (int t = cap;; t /= 2) {
      if (ladder_.empty() || ladder_.back() != t) ladder_.push_back(t);
      if (t == 1) break;
    }
  }
  if (ladder_.size() > 1) start_ = clock::now();
  return ladder_[current_];
}

void ThreadGovernor::end_step() {
  if (ladder_.size() > 1) record_step(std::chrono::duration<double>(clock::now() - start_).count());
}

void ThreadGovernor::record_step(double seconds) {
  if (ladder_.size() < 2) return;
  window_seconds_ += seconds;
  ++window_steps_;
  // A trial already far slower than the choice after a quarter of a window
  // ends there: on a loaded machine a step at more threads can take many
  // times the window. (Not after one step: a pair-list rebuild costs
  // several steps, and would end a trial that is winning.)
  const bool losing = current_ != home_ && window_seconds_ >= 0.25 * kWindowSeconds &&
                      window_seconds_ > kLosing * home_step_ * double(window_steps_);
  if (!losing && (window_steps_ < kMinWindowSteps || window_seconds_ < kWindowSeconds)) return;
  const double per_step = window_seconds_ / static_cast<double>(window_steps_);
  window_seconds_ = 0;
  window_steps_ = 0;
  close_window(per_step);
}

void ThreadGovernor::close_window(double per_step) {
  if (current_ != home_) {  // a trial ended
    ++trials_;
    if (per_step < kWinMargin * home_step_) {
      home_ = current_;
      home_step_ = per_step;
      recent_count_ = 0;
      ++changes_;
      interval_ = kMinInterval;
    } else {
      interval_ = std::min(2 * interval_, kMaxInterval);
    }
    current_ = home_;
    reference_ = home_step_;
    since_trial_ = 0;
    return;
  }
  // The choice's step time: the best of its last few windows since the
  // last change (one slow window, a rebuild or a hiccup, does not make a
  // trial win).
  if (recent_count_ < kHomeWindows) ++recent_count_;
  for (int k = recent_count_ - 1; k > 0; --k) recent_[k] = recent_[k - 1];
  recent_[0] = per_step;
  home_step_ = *std::min_element(recent_, recent_ + recent_count_);
  if (reference_ == 0) reference_ = per_step;
  // Index 0 is the most threads: "up" is towards it.
  const size_t last = ladder_.size() - 1;
  // The load changed: slower steps call a trial at fewer threads, faster
  // ones a trial at more (where the ladder has them).
  // (Judged on the best of the last windows too: one slow window is noise.)
  const bool slower = home_step_ > kDrift * reference_, faster = kDrift * home_step_ < reference_;
  if ((slower && home_ < last) || (faster && home_ > 0)) {
    reference_ = home_step_ = per_step;
    recent_count_ = 1;
    since_trial_ = interval_ = kMinInterval;
    trial_up_ = faster;
  } else if (slower || faster) {
    reference_ = home_step_;
  }
  if (++since_trial_ < interval_) return;
  current_ = home_ == 0 ? 1 : home_ == last ? last - 1 : trial_up_ ? home_ - 1 : home_ + 1;
  trial_up_ = !trial_up_;
}

}  // namespace lab
