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
  std::vector<Vec3> x;
  std::vector<double> r;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        x.push_back({-half + a * (i + 0.5), -half + a * (j + 0.5), -half + a * (k + 0.5)});
        r.push_back(0.5 * a * (1.0 + 0.002 * (1 + u(rng))));
      }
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

State run_with_threads(int threads, int steps) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  State s = agitated_lattice();
  Engine e(s);
  e.run(steps);
  e.export_contacts();
  omp_set_num_threads(saved);
  return s;
}

}  // namespace

TEST(Determinism, OneAndTwoThreadsGiveIdenticalBits) {
  const State a = run_with_threads(1, 300), b = run_with_threads(2, 300);
  ASSERT_GT(a.contacts.size(), 4096u);
  for (size_t p = 0; p < a.particles.size(); ++p)
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(a.particles.position[p][c], b.particles.position[p][c]) << p;
      ASSERT_EQ(a.particles.angular_velocity[p][c], b.particles.angular_velocity[p][c]) << p;
    }
  for (int w = 0; w < 6; ++w) EXPECT_EQ(a.walls.position[w], b.walls.position[w]);
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (size_t c = 0; c < a.contacts.size(); ++c)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(a.contacts.shear_force[c][k], b.contacts.shear_force[c][k]);
}
