// The thread governor (dem/thread_governor.hpp) on synthetic step times (the
// engine's bits under per-step thread counts: test_determinism.cpp).
#include <gtest/gtest.h>
#include <functional>

#include "dem/thread_governor.hpp"

namespace lab {
namespace {

// Runs `steps` steps whose wall time is step_time(threads, step); returns the
// total time and the count chosen at the end.
struct Outcome {
  double seconds = 0;
  int chosen = 0;
  int64_t trials = 0;
};
Outcome drive(ThreadGovernor& g, int cap, int64_t steps, const std::function<double(int, int64_t)>& step_time) {
  Outcome o;
  for (int64_t k = 0; k < steps; ++k) {
    const int t = g.begin_step(cap);
    EXPECT_GE(t, 1);
    EXPECT_LE(t, cap);
    const double dt = step_time(t, k);
    g.record_step(dt);
    o.seconds += dt;
  }
  o.chosen = g.chosen();
  o.trials = g.trials();
  return o;
}

// Quiet machine: two threads take 0.6 of one thread's step (1.7x). The
// governor keeps two, and its trials at one thread cost under 3 % of the
// run: trials double their interval up to 64 windows.
TEST(ThreadGovernor, KeepsAllThreadsWhenTheyAreFaster) {
  ThreadGovernor g;
  const double t1 = 200e-6;
  auto quiet = [&](int t, int64_t) { return t == 2 ? 0.6 * t1 : t1; };
  const int64_t steps = 200000;  // 24 s of steps at two threads
  const Outcome o = drive(g, 2, steps, quiet);
  EXPECT_EQ(o.chosen, 2);
  EXPECT_EQ(g.changes(), 0);
  EXPECT_LT(o.seconds, 1.03 * steps * 0.6 * t1);
}

// Another process shares a core: a two-thread step waits at its barriers
// (5x one thread's). The governor moves to one thread after its first trial
// and ends within 2 % of a one-thread run: its later trials at two threads
// stop after a quarter of a window (a whole 20 ms window each would cost
// about 3 %).
TEST(ThreadGovernor, FallsBackToOneThreadUnderContention) {
  ThreadGovernor g;
  const double t1 = 200e-6;
  auto shared = [&](int t, int64_t) { return t == 2 ? 5 * t1 : t1; };
  const int64_t steps = 100000;
  const Outcome o = drive(g, 2, steps, shared);
  EXPECT_EQ(o.chosen, 1);
  EXPECT_LT(o.seconds, 1.02 * steps * t1);
}

// The load comes and goes: the choice follows it within a few windows (the
// best of the choice's last three windows moving by a quarter calls a trial
// at once: about 0.11 s of two-thread steps here; the periodic trials alone
// could take 64 windows, several seconds at 5x).
TEST(ThreadGovernor, FollowsAChangeOfLoad) {
  ThreadGovernor g;
  const double t1 = 200e-6;
  const int64_t half = 50000;
  auto changing = [&](int t, int64_t k) {
    const bool loaded = k >= half;
    return t == 2 ? (loaded ? 5 * t1 : 0.6 * t1) : t1;
  };
  drive(g, 2, half, changing);
  EXPECT_EQ(g.chosen(), 2);
  ThreadGovernor& same = g;
  double at_two = 0;  // seconds of two-thread steps after the load came
  for (int64_t k = half; k < 2 * half; ++k) {
    const int t = same.begin_step(2);
    same.record_step(changing(t, k));
    if (t == 2) at_two += changing(t, k);
  }
  EXPECT_EQ(same.chosen(), 1);
  EXPECT_LT(at_two, 0.2);
  // and back when the other process ends
  for (int64_t k = 0; k < half; ++k) {
    const int t = same.begin_step(2);
    same.record_step(t == 2 ? 0.6 * t1 : t1);
  }
  EXPECT_EQ(same.chosen(), 2);
}

// One lucky trial window on a loaded machine is not kept for long: the
// next window at the new count is slower than the one it was adopted on,
// which calls a trial at fewer threads at once.
TEST(ThreadGovernor, ALuckyTrialIsRevertedAtOnce) {
  ThreadGovernor g;
  const double t1 = 200e-6;
  int64_t lucky_left = -1;
  // two threads are 5x slower, except for the first trial window at two
  // threads after step 20,000 (0.5x: 200 steps of 0.1 ms)
  auto noisy = [&](int t, int64_t k) {
    if (t == 1) return t1;
    if (k >= 20000 && lucky_left < 0) lucky_left = 200;
    if (lucky_left > 0) { --lucky_left; return 0.5 * t1; }
    return 5 * t1;
  };
  const int64_t steps = 60000;
  const Outcome o = drive(g, 2, steps, noisy);
  EXPECT_EQ(lucky_left, 0);  // the lucky window happened
  EXPECT_GE(g.changes(), 3);  // to one thread, to two on the lucky window, back
  EXPECT_EQ(o.chosen, 1);
  EXPECT_LT(o.seconds, 1.15 * steps * t1);
}

// A noisy quiet machine: two threads take 0.83 of one thread's step, but one
// window in four runs at 1.1 (the host's hiccups, rebuild-heavy windows).
// Judged by its last window alone, the choice would lose to a trial at one
// thread after each slow window; judged by the best of its last three it
// stays at two (measured on this project's VM: in its slow windows the
// governor kept 1.08 where fixed two threads gave 1.20).
TEST(ThreadGovernor, ASlowWindowDoesNotMakeATrialWin) {
  ThreadGovernor g;
  const double t1 = 200e-6;
  auto noisy = [&](int t, int64_t k) {
    if (t == 1) return t1;
    return (k / 120) % 4 == 3 ? 1.1 * t1 : 0.83 * t1;
  };
  const int64_t steps = 200000;
  const Outcome o = drive(g, 2, steps, noisy);
  EXPECT_EQ(o.chosen, 2);
  const double all_at_two = steps * t1 * (0.75 * 0.83 + 0.25 * 1.1);
  EXPECT_LT(o.seconds, 1.02 * all_at_two);
}

// The ladder of a larger cap: 8, 4, 2, 1. With 4 fastest the governor
// settles there from 8.
TEST(ThreadGovernor, ClimbsTheLadderToTheFastestCount) {
  ThreadGovernor g;
  auto curve = [](int t, int64_t) {
    switch (t) {
      case 8: return 300e-6;
      case 4: return 150e-6;
      case 2: return 200e-6;
      default: return 350e-6;
    }
  };
  drive(g, 8, 100000, curve);
  EXPECT_EQ(g.chosen(), 4);
}

// A cap of one: nothing to choose, nothing measured.
TEST(ThreadGovernor, CapOfOneIsOneThread) {
  ThreadGovernor g;
  for (int k = 0; k < 100; ++k) {
    EXPECT_EQ(g.begin_step(1), 1);
    g.record_step(1.0);
  }
  EXPECT_EQ(g.trials(), 0);
}

}  // namespace
}  // namespace lab
