// Sample preparation: radius distributions, rescaling invariance.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "dem/engine.hpp"
#include "dem/sample_prep.hpp"

using namespace lab;

// Uniform by number on [r_min, 3.5 r_min]: the sample mean of 4,000 radii is
// within 4 standard errors (sigma = 2.5 r_min / sqrt(12)) of 2.25 r_min.
TEST(SamplePrep, UniformRadiiByNumber) {
  SampleSpec spec;
  spec.count = 4000;
  spec.radius_ratio = 3.5;
  spec.seed = 5;
  const State s = make_cloud(spec);
  const auto& r = s.particles.radius;
  const double mean = std::accumulate(r.begin(), r.end(), 0.0) / r.size();
  const double se = 2.5 * spec.min_radius / std::sqrt(12.0 * r.size());
  EXPECT_NEAR(mean, 2.25 * spec.min_radius, 4 * se);
  EXPECT_GE(*std::min_element(r.begin(), r.end()), spec.min_radius);
  EXPECT_LE(*std::max_element(r.begin(), r.end()), 3.5 * spec.min_radius);
}

// A mass-passing table linear from 1 mm (0 %) to 2 mm (100 %): half of the
// mass is in spheres below 1.5 mm. The estimate from 4,000 spheres has a
// standard error below 0.01 (mass-weighted Bernoulli with weights varying by
// 8x); 0.04 is 4 standard errors.
TEST(SamplePrep, PsdTableIsFollowedByMass) {
  SampleSpec spec;
  spec.count = 4000;
  spec.psd = {{1e-3, 0.0}, {2e-3, 1.0}};
  spec.seed = 6;
  const State s = make_cloud(spec);
  double below = 0, total = 0;
  for (double r : s.particles.radius) {
    ASSERT_GE(r, 1e-3);
    ASSERT_LE(r, 2e-3);
    total += r * r * r;
    if (r < 1.5e-3) below += r * r * r;
  }
  EXPECT_NEAR(below / total, 0.5, 0.04);
}

TEST(SamplePrep, CloudHasNoOverlapAndIsInsideTheBox) {
  SampleSpec spec;
  spec.count = 500;
  spec.seed = 8;
  const State s = make_cloud(spec);
  const auto& P = s.particles;
  for (size_t a = 0; a < P.size(); ++a) {
    for (int ax = 0; ax < 3; ++ax) {
      ASSERT_GE(P.position[a][ax] - P.radius[a], s.walls.position[2 * ax]);
      ASSERT_LE(P.position[a][ax] + P.radius[a], s.walls.position[2 * ax + 1]);
    }
    for (size_t b = a + 1; b < P.size(); ++b)
      ASSERT_GE(norm(P.position[a] - P.position[b]), P.radius[a] + P.radius[b]);
  }
}

// Scaling every length by f scales k_n = E 2RR'/(R+R') and the overlaps by f,
// forces by f^2 and face areas by f^2: wall stresses are unchanged, which is
// what lets gen-sample rescale to a mean radius (to rounding, 1e-12).
TEST(SamplePrep, RescalingLeavesStressesUnchanged) {
  SampleSpec spec;
  spec.count = 300;
  spec.seed = 4;
  State s = make_cloud(spec);
  for (auto& r : s.particles.radius) r *= 1.3;  // force overlaps
  for (int w = 0; w < 6; ++w) s.walls.position[w] *= 0.95;
  {
    Engine e(s);
    e.refresh_forces();
    e.export_contacts();
  }
  const auto before = wall_stress(s.walls);
  ASSERT_GT(before[0], 0.0);
  State t = s;
  rescale_lengths(t, 0.01);
  Engine e(t);
  e.refresh_forces();
  const auto after = wall_stress(t.walls);
  for (int k : {0, 4, 8}) EXPECT_NEAR(after[k] / before[k], 1.0, 1e-12);
}
