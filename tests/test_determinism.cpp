// Runs do not depend on the thread count: every sum that reaches the physics
// is taken in a fixed order (dem/reduce.hpp, partner-ordered gathers).
#include <gtest/gtest.h>
#include <omp.h>

#include <random>

#include "dem/engine.hpp"
#include "test_helpers.hpp"

using namespace lab;

namespace {

// A compressed, agitated lattice: 8,000 spheres and ~24,000 touching pairs,
// well above the size where the loops go parallel (dem/reduce.hpp kParallelMin).
State agitated_lattice() {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = 20;
  const double a = 2e-3, half = n * a / 2;
  const std::vector<Vec3> x = labtest::cell_centres(n, a);
  std::vector<double> r;
  for (size_t p = 0; p < x.size(); ++p) r.push_back(0.5 * a * (1.0 + 0.002 * (1 + u(rng))));
  State s = labtest::spheres(x, r, half);
  for (auto& v : s.particles.velocity) v = {0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng)};
  for (auto& w : s.particles.angular_velocity) w = {5 * u(rng), 5 * u(rng), 5 * u(rng)};
  for (int w = 0; w < 6; ++w) {
    s.walls.mode[w] = WallMode::Stress;
    s.walls.target[w] = 50e3;
  }
  s.walls.servo_max_speed = 0.01;
  return s;
}

State run_with_threads(int threads, int steps, bool time_phases = false) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  State s = agitated_lattice();
  Engine e(s);
  e.time_phases(time_phases);
  e.run(steps);
  if (time_phases) {
    const Engine::PhaseTimes& t = e.phase_times();
    EXPECT_GT(t.forces, 0.0);
    EXPECT_GT(t.integrate, 0.0);
    EXPECT_GT(t.neighbors, 0.0);  // the agitated lattice refreshes its list within 300 steps
    EXPECT_GT(e.filter_count(), 1);
  }
  e.export_contacts();
  omp_set_num_threads(saved);
  return s;
}

}  // namespace

// One thread runs the law and the sums in cache-sized blocks of pairs,
// several threads in two passes over pair and particle ranges: the same
// values summed in the same order, hence the same bits. Timing the phases
// changes nothing either.
TEST(Determinism, OneTwoAndThreeThreadsGiveIdenticalBits) {
  const State a = run_with_threads(1, 300), b = run_with_threads(1, 300, true), c = run_with_threads(2, 300),
              d = run_with_threads(3, 300);
  ASSERT_GT(a.contacts.size(), 4096u);
  for (const State* o : {&b, &c, &d}) {
    for (size_t p = 0; p < a.particles.size(); ++p)
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(a.particles.position[p][k], o->particles.position[p][k]) << p;
        ASSERT_EQ(a.particles.velocity[p][k], o->particles.velocity[p][k]) << p;
        ASSERT_EQ(a.particles.angular_velocity[p][k], o->particles.angular_velocity[p][k]) << p;
        ASSERT_EQ(a.particles.force[p][k], o->particles.force[p][k]) << p;
        ASSERT_EQ(a.particles.torque[p][k], o->particles.torque[p][k]) << p;
      }
    for (int w = 0; w < 6; ++w) EXPECT_EQ(a.walls.position[w], o->walls.position[w]);
    ASSERT_EQ(a.contacts.size(), o->contacts.size());
    for (size_t k = 0; k < a.contacts.size(); ++k)
      for (int q = 0; q < 3; ++q) ASSERT_EQ(a.contacts.shear_force[k][q], o->contacts.shear_force[k][q]);
  }
}

// The thread count may change at any step (the tools' default lets
// dem/thread_governor.hpp choose it step by step): 1, 2 and 3 threads in
// turn, changing every 7 steps, give the bits of one thread throughout; and
// so does the governor's own choice.
TEST(Determinism, PerStepThreadCountsGiveIdenticalBits) {
  const int saved = omp_get_max_threads();
  auto run = [](bool vary, bool adapt) {
    State s = agitated_lattice();
    Engine e(s);
    e.adapt_threads(adapt);
    for (int k = 0; k < 300; ++k) {
      if (vary) omp_set_num_threads(1 + (k / 7) % 3);
      e.step();
    }
    e.export_contacts();
    return s;
  };
  omp_set_num_threads(1);
  const State a = run(false, false);
  const State b = run(true, false);
  omp_set_num_threads(2);
  const State c = run(false, true);
  omp_set_num_threads(saved);
  for (const State* o : {&b, &c}) {
    for (size_t p = 0; p < a.particles.size(); ++p)
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(a.particles.position[p][k], o->particles.position[p][k]) << p;
        ASSERT_EQ(a.particles.angular_velocity[p][k], o->particles.angular_velocity[p][k]) << p;
        ASSERT_EQ(a.particles.force[p][k], o->particles.force[p][k]) << p;
      }
    ASSERT_EQ(a.contacts.size(), o->contacts.size());
    for (size_t k = 0; k < a.contacts.size(); ++k)
      for (int q = 0; q < 3; ++q) ASSERT_EQ(a.contacts.shear_force[k][q], o->contacts.shear_force[k][q]);
  }
}
