// Contact law and integrator against closed forms (thesis sec. 2.3.1).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/constants.hpp"
#include "dem/engine.hpp"
#include "test_helpers.hpp"

using namespace lab;

namespace {
double sphere_mass(double rho, double r) { return rho * 4.0 / 3.0 * kPi * r * r * r; }
}  // namespace

// Head-on undamped collision of two equal spheres: linear spring of
// k_n = E R (eq. 2.16 with R = R'), reduced mass m/2, so the contact lasts half
// a period pi sqrt(m*/k_n) and the restitution coefficient is exactly 1.
TEST(Contact, BinaryCollisionDurationAndRestitution) {
  const double R = 1e-3, v0 = 0.05;
  State s = labtest::spheres({{-R - 1e-7, 0, 0}, {R + 1e-7, 0, 0}}, {R, R}, 1.0);
  s.material.damping = 0.0;
  s.particles.velocity = {{v0, 0, 0}, {-v0, 0, 0}};
  const double m = sphere_mass(s.material.density, R), kn = s.material.young * R;
  const double duration = kPi * std::sqrt(0.5 * m / kn);
  s.timestep = duration / 400;
  Engine e(s);
  int64_t in_contact = 0;
  for (int k = 0; k < 4000; ++k) {
    e.step();
    if (e.contact_count() > 0) ++in_contact;
  }
  // The contact starts and ends between steps: the count is within 2 steps
  // of the exact duration (0.5 % at 400 steps per contact).
  EXPECT_NEAR(in_contact * s.timestep, duration, 2.0 * s.timestep);
  // Leapfrog is symplectic; the only loss comes from the partial steps at
  // contact onset and release, O((omega dt)^2) = O(6e-5).
  const double v_after = s.particles.velocity[1].x - s.particles.velocity[0].x;
  EXPECT_NEAR(v_after / (2 * v0), 1.0, 1e-3);
  EXPECT_NEAR(s.particles.velocity[0].x, -v0, 1e-3 * v0);
}

// Imposed tangential sliding: the spheres are made so heavy that contact
// forces do not change their motion, so the kinematics are prescribed.
struct SlidingPair : testing::Test {
  const double R = 1e-3, delta = 1e-6, vt = 1e-3;
  State s = labtest::spheres({{0, 0, 0}, {2 * R - delta, 0, 0}}, {R, R}, 1.0);
  void SetUp() override {
    s.material.density = 1e25;
    s.material.damping = 0.0;
    s.timestep = 1e-6;
  }
  double kn() const { return s.material.young * R; }
  double kt() const { return s.material.stiffness_ratio * kn(); }
  // Contact forces as exported for the state file (on sphere 0).
  double fn(Engine& e) { e.export_contacts(); return s.contacts.size() ? norm(s.contacts.normal_force[0]) : 0.0; }
  double ft(Engine& e) { e.export_contacts(); return s.contacts.size() ? norm(s.contacts.shear_force[0]) : 0.0; }
};

TEST_F(SlidingPair, ElasticLoadingThenCoulombCapThenElasticUnloading) {
  s.particles.velocity[1] = {0, vt, 0};
  Engine e(s);
  const double tan_phi = std::tan(deg_to_rad(s.material.friction_deg));
  // Elastic branch: F_t = k_t u with u = alpha v_t t, alpha = 2R / (2R - delta)
  // of eq. 2.25 (exact for a straight path up to the second-order tilt of n,
  // relative 1e-6 here).
  const double alpha = 2 * R / (2 * R - delta);
  for (int k = 1; k <= 5; ++k) {
    e.step();
    EXPECT_NEAR(ft(e), kt() * alpha * vt * s.timestep * k, 1e-6 * kt() * vt * s.timestep * k);
  }
  // Drive well past the sliding threshold (F_n tan phi / (k_t v_t dt) steps).
  const int to_slide = static_cast<int>(tan_phi * fn(e) / (kt() * vt * s.timestep)) + 50;
  for (int k = 0; k < to_slide; ++k) {
    e.step();
    ASSERT_LE(ft(e), tan_phi * fn(e) * (1 + 1e-12));  // never above the cap
  }
  EXPECT_NEAR(ft(e), tan_phi * fn(e), 1e-12 * tan_phi * fn(e));  // sliding: on the cap
  // u was rescaled with the force: reversing the motion unloads elastically
  // at once, with slope k_t v_t dt per step (no dead band).
  s.particles.velocity[1] = {0, -vt, 0};
  const double cap = ft(e);
  e.step();
  e.step();
  EXPECT_NEAR(cap - ft(e), 2 * kt() * alpha * vt * s.timestep, 1e-3 * kt() * vt * s.timestep);
  e.export_contacts();
  ASSERT_EQ(s.contacts.size(), 1u);
  EXPECT_NEAR(norm(s.contacts.shear_force[0]), kt() * norm(s.contacts.shear_displacement[0]), 1e-12 * cap);
}

// Sec. 2.3.1 ratcheting cycle: translate p' along n, rotate it, translate
// back, rotate back. With the branch vector R n of eq. 2.24 the shear
// displacement returns to zero; eq. 2.19 (arm R - delta/2) would not.
TEST_F(SlidingPair, RatchetingCycleReturnsZeroShear) {
  Engine e(s);
  const int n = 20;
  const double vn = 2e-3, w = 0.5;
  s.particles.velocity[1] = {-vn, 0, 0};  // deeper overlap
  e.run(n);
  s.particles.velocity[1] = {};
  s.particles.angular_velocity[1] = {0, 0, w};
  e.run(n);
  const double loaded = ft(e);
  s.particles.angular_velocity[1] = {};
  s.particles.velocity[1] = {vn, 0, 0};
  e.run(n);
  s.particles.velocity[1] = {};
  s.particles.angular_velocity[1] = {0, 0, -w};
  e.run(n);
  ASSERT_GT(loaded, 1e-3 * kt() * R * w * n * s.timestep);
  EXPECT_LT(ft(e), 1e-9 * loaded);
}

// Eq. 4.1 on three aligned spheres with overlaps d and 2d: contact forces f
// and 2f, resultants f, f, 2f, so F_unb = (4f/3) / (3f/2) = 8/9.
TEST(Measures, UnbalancedForceHandBuilt) {
  const double R = 1e-3, d = 1e-6;
  State s = labtest::spheres({{0, 0, 0}, {2 * R - d, 0, 0}, {4 * R - 3 * d, 0, 0}}, {R, R, R}, 1.0);
  Engine e(s);
  e.refresh_forces();
  EXPECT_EQ(e.contact_count(), 2);
  EXPECT_NEAR(e.unbalanced_force(), 8.0 / 9.0, 1e-6);  // overlaps carry 1e-10 m rounding: 1e-6 relative
  EXPECT_EQ(e.rattler_count(), 0);
}

// Undamped, frictionless elastic gas in a closed box: kinetic + elastic energy
// is conserved. Leapfrog has no drift; what remains is the offset between the
// kinetic energy, taken at t - dt/2, and the elastic one at t: O(omega dt) of
// the energy stored in contacts. At dt = 0.1 of the critical estimate this
// measures 4e-4 over 20,000 steps; 2e-3 leaves a factor 5 and still catches
// any drift or a wrong contact force (a 1 % stiffness error alone gives more).
TEST(Energy, ElasticGasInClosedBoxConservesEnergy) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const double R = 1e-3, half = 8e-3;
  std::vector<Vec3> x;
  std::vector<double> r;
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b)
      for (int c = 0; c < 6; ++c) {
        x.push_back({-half + 1.4e-3 + 2.6e-3 * a, -half + 1.4e-3 + 2.6e-3 * b, -half + 1.4e-3 + 2.6e-3 * c});
        r.push_back(R * (0.8 + 0.2 * ((a + b + c) % 3)));
      }
  State s = labtest::spheres(x, r, half);
  s.material.damping = 0.0;
  s.material.friction_deg = 0.0;
  s.material.timestep_safety = 0.1;
  for (auto& v : s.particles.velocity) v = {u(rng), u(rng), u(rng)};
  Engine e(s);
  auto total = [&] { return e.kinetic_energy() + e.elastic_energy(); };
  const double e0 = total();
  double worst = 0.0;
  int64_t collisions_seen = 0;
  for (int k = 0; k < 20000; ++k) {
    e.step();
    if (k % 100 == 0) {
      worst = std::max(worst, std::abs(total() / e0 - 1.0));
      collisions_seen += e.contact_count() + e.wall_contact_count();
    }
  }
  EXPECT_GT(collisions_seen, 50);
  EXPECT_LT(worst, 2e-3);
}

// A free sphere counts in the F_unb average over particles (as in YADE) and is
// a rattler: resultants f, f, 2f, 0 over contacts f, 2f give (4f/4)/(3f/2).
TEST(Measures, RattlerCountsInTheUnbalancedForceAndAsRattler) {
  const double R = 1e-3, d = 1e-6;
  State s = labtest::spheres({{0, 0, 0}, {2 * R - d, 0, 0}, {4 * R - 3 * d, 0, 0}, {0, 5 * R, 0}},
                             {R, R, R, R}, 1.0);
  Engine e(s);
  e.refresh_forces();
  EXPECT_NEAR(e.unbalanced_force(), 2.0 / 3.0, 1e-6);
  EXPECT_EQ(e.rattler_count(), 1);
}

TEST_F(SlidingPair, SlidingIndexIsOneOnTheCapAndBelowBefore) {
  s.particles.velocity[1] = {0, vt, 0};
  Engine e(s);
  e.run(5);
  e.export_contacts();
  const double elastic = sliding_index(s.contacts.normal_force[0], s.contacts.shear_force[0], s.material.friction_deg);
  EXPECT_GT(elastic, 0.0);
  EXPECT_LT(elastic, 0.1);
  e.run(2000);  // past the cap, reached after tan(phi) F_n / (k_t v dt) = 1,670 steps
  e.export_contacts();
  EXPECT_NEAR(sliding_index(s.contacts.normal_force[0], s.contacts.shear_force[0], s.material.friction_deg), 1.0,
              1e-12);
}
