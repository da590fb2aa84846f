// probe end to end on a small stabilized sample (sec. 4.2.2-4.2.4, 4.4.1).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/constants.hpp"
#include "dem/engine.hpp"
#include "dem/loading.hpp"
#include "directional/probe_file.hpp"
#include "directional/stress_probe.hpp"
#include "io/h5.hpp"
#include "io/state_file.hpp"
#include "test_helpers.hpp"

using namespace lab;
namespace fs = std::filesystem;

namespace {


// 300 spheres at sigma_xx = sigma_yy = 100 kPa, eta = q/p = 0.3, F_unb < 1e-4.
class Probe : public labtest::ScratchSuite<Probe> {
 protected:
  static void SetUpTestSuite() {
    make_dir("probe");
    auto r = labtest::run(labtest::bin("gen-sample") + " --count 300 --radius-ratio 3.5 --funb 2e-2 --seed 5 -o " +
                          path("sample.h5"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = labtest::run(labtest::bin("stabilize") + " " + path("sample.h5") +
                     " --eta 0.3 --confining 100e3 --funb 1e-4 -o " + path("stable.h5"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static std::string probe(const std::string& in, const std::string& args, const std::string& out) {
    return labtest::bin("probe") + " " + path(in) + " --funb 1e-4 " + args + " -o " + path(out);
  }
};

Tensor3 attr_tensor(const H5Reader& h, const char* name) {
  const auto v = h.attr_doubles("/", name);
  Tensor3 t{};
  std::copy(v.begin(), v.end(), t.begin());
  return t;
}

}  // namespace

TEST_F(Probe, StableDirectionFollowsTheRampAndReachesEquilibrium) {
  const double S = 5e3, rate = 142e3;
  const auto r = labtest::run(probe("stable.h5", "--theta 30", "p30.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  H5Reader h(path("p30.h5"));
  EXPECT_EQ(h.attr_int64("/", "converged"), 1);
  EXPECT_GT(h.attr_double("/", "w2"), 0.0);
  EXPECT_LT(h.attr_double("/", "funb"), 1e-4);
  // Final stresses within the 1 % of |ds| the hold phase requires.
  const Tensor3 ds = attr_tensor(h, "dsigma"), target = probe_increment(deg_to_rad(30), S);
  for (int k : {0, 4, 8}) EXPECT_NEAR(ds[k], target[k], 0.01 * S) << k;
  // At the end of the ramp the measured increment follows the imposed one within 2 % of |ds|.
  const auto t = h.read_doubles("/history/probe_time");
  size_t end = 0;
  for (size_t k = 0; k < t.size(); ++k)
    if (t[k] <= S / rate) end = k;
  ASSERT_GT(t[end], 0.9 * S / rate);
  double err2 = 0;
  for (const char* c : {"xx", "yy", "zz"}) {
    const double imposed = h.read_doubles(std::string("/history/imposed_dsigma_") + c)[end];
    const double measured = h.read_doubles(std::string("/history/dsigma_") + c)[end];
    err2 += std::pow(measured - imposed, 2);
  }
  EXPECT_LT(std::sqrt(err2), 0.02 * S);
  // The normalized W2 attribute is that of the stored increments.
  EXPECT_NEAR(h.attr_double("/", "w2_normalized"), normalized_second_order_work(ds, attr_tensor(h, "dstrain")), 1e-12);
}

TEST_F(Probe, ElasticProbeAndItsReverseReturnTheStrainToItsStart) {
  auto r = labtest::run(probe("stable.h5", "--theta 30 --friction 90", "e30.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = labtest::run(probe("e30.h5", "--theta 210 --friction 90", "e30back.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ProbeRecord a = read_probe_record(path("e30.h5")), b = read_probe_record(path("e30back.h5"));
  EXPECT_EQ(a.result.friction_deg, 90.0);
  Tensor3 sum{};
  for (int k = 0; k < 9; ++k) sum[k] = a.result.dstrain[k] + b.result.dstrain[k];
  EXPECT_LT(frobenius(sum), 0.05 * frobenius(a.result.dstrain));
  EXPECT_GT(frobenius(a.result.dstrain), 0.0);
}

TEST_F(Probe, RefusesAStateNotAtEquilibriumUnlessForced) {
  State s = read_state(path("stable.h5"));
  ASSERT_GT(s.contacts.size(), 0u);
  // Push one particle 20 % of its radius into a neighbour.
  const auto pair = s.contacts.pair[0];
  const Vec3 d = s.particles.position[pair[1]] - s.particles.position[pair[0]];
  s.particles.position[pair[0]] += d * (0.2 * s.particles.radius[pair[0]] / norm(d));
  write_state(path("pushed.h5"), s, Provenance{"test", "", {}, 1, std::nullopt});
  auto r = labtest::run(probe("pushed.h5", "--theta 30", "x.h5"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("not at equilibrium"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("x.h5")));
  r = labtest::run(probe("pushed.h5", "--theta 30 --force --max-steps 200", "x.h5"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  H5Reader h(path("x.h5"));
  EXPECT_EQ(h.attr_int64("/", "converged"), 0);
}

TEST_F(Probe, StiffnessChangeIntermediateStatesRampStartAndControlBox) {
  const State in = read_state(path("stable.h5"));
  // A control box reaching 1 m past every wall holds every particle centre.
  std::string box;
  for (int w = 0; w < 6; ++w)
    box += (w ? "," : "") + std::to_string(in.walls.position[w] + (w % 2 ? 1.0 : -1.0));
  const auto r = labtest::run(probe("stable.h5", "--theta 120 --stiffness-scale 0.98 --stiffness-step 0.01 "
                                    "--save-every 5000 --save-ramp-start --box " + box + " --max-steps 60000", "k.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const State s = read_state(path("k.h5"));
  H5Reader h(path("k.h5"));
  // Two stages of 0.01 reach k_n^new / k_n = 0.98 before the ramp.
  EXPECT_NEAR(s.material.young / in.material.young, 0.98, 1e-12);
  EXPECT_NEAR(h.attr_double("/", "stiffness_scale"), 0.98, 1e-12);
  EXPECT_EQ(h.attr_int64("/", "converged"), 1);
  // The history shows both stages before the ramp (Fig. 4.10).
  const auto scale = h.read_doubles("/history/stiffness_scale");
  EXPECT_NEAR(scale.front(), 0.99, 1e-12);
  EXPECT_NEAR(scale.back(), 0.98, 1e-12);
  EXPECT_TRUE(fs::exists(path("k_step000005000.h5")));
  EXPECT_TRUE(fs::exists(path("k_step000010000.h5")));
  EXPECT_EQ(read_state(path("k_step000010000.h5")).particles.size(), s.particles.size());
  // The ramp-start state: the softened sample back at equilibrium at the held
  // stress (F_unb below the tolerance, stresses within 1 % of |ds| = 5 kPa),
  // where the probe frame starts (the probe's initial_stress).
  const State ramp = read_state(path("k_ramp.h5"));
  EXPECT_NEAR(ramp.material.young / in.material.young, 0.98, 1e-12);
  const auto s0 = wall_stress(in.walls), s1 = wall_stress(ramp.walls);
  const auto initial = h.attr_doubles("/", "initial_stress");
  for (int k : {0, 4, 8}) {
    EXPECT_NEAR(s1[k], s0[k], 0.01 * 5e3) << k;
    EXPECT_EQ(s1[k], initial[k]) << k;
  }
  // Every particle is in the box: the box columns are the whole sample's,
  // bit for bit (the same terms summed in the same order).
  const auto ke = h.read_doubles("/history/kinetic_energy"), box_ke = h.read_doubles("/history/box_kinetic_energy");
  const auto count = h.read_doubles("/history/box_particles");
  ASSERT_EQ(box_ke.size(), ke.size());
  for (size_t k = 0; k < ke.size(); ++k) {
    EXPECT_EQ(box_ke[k], ke[k]) << k;
    EXPECT_EQ(count[k], static_cast<double>(s.particles.size())) << k;
  }
  EXPECT_EQ(labtest::run(probe("stable.h5", "--theta 120 --box 0,1,0,1,1,0", "bad.h5")).exit_code, 2);
}

// The control-box measure against a direct sum: two complementary boxes split
// the sample's kinetic energy and particles, an empty box has neither.
TEST_F(Probe, ControlBoxKineticEnergySplitsTheSample) {
  State s = read_state(path("stable.h5"));
  for (size_t p = 0; p < s.particles.size(); ++p) {
    s.particles.velocity[p] = {1e-3 * std::sin(1.0 * p), 2e-3 * std::cos(3.0 * p), 1e-3};
    s.particles.angular_velocity[p] = {0.1 * std::cos(2.0 * p), 0.0, 0.05};
  }
  Engine engine(s);
  const double mid = 0.5 * (s.walls.position[0] + s.walls.position[1]);
  const Vec3 lo{-1, -1, -1}, hi{1, 1, 1};
  int64_t na = 0, nb = 0, n0 = 0;
  const double a = engine.kinetic_energy_in(lo, {mid, 1, 1}, na);
  const double b = engine.kinetic_energy_in({std::nextafter(mid, 2.0), -1, -1}, hi, nb);
  double direct = 0;
  int64_t below = 0;
  for (size_t p = 0; p < s.particles.size(); ++p) {
    if (s.particles.position[p].x > mid) continue;
    const double r = s.particles.radius[p], m = s.material.density * 4.0 / 3.0 * kPi * r * r * r;
    direct += 0.5 * m * norm2(s.particles.velocity[p]) + 0.5 * 0.4 * m * r * r * norm2(s.particles.angular_velocity[p]);
    ++below;
  }
  EXPECT_EQ(na, below);
  EXPECT_EQ(na + nb, static_cast<int64_t>(s.particles.size()));
  // sums of a few hundred positive terms in another order: rounding only
  EXPECT_NEAR(a, direct, 1e-12 * direct);
  EXPECT_NEAR(a + b, engine.kinetic_energy(), 1e-12 * engine.kinetic_energy());
  EXPECT_GT(a, 0.2 * engine.kinetic_energy());
  EXPECT_EQ(engine.kinetic_energy_in({2, 2, 2}, {3, 3, 3}, n0), 0.0);
  EXPECT_EQ(n0, 0);
}

TEST_F(Probe, ResumedAfterAPeriodicCheckpointIsExact) {
  ProbeSpec spec;
  spec.theta_deg = 210.5;
  spec.rate = 1e6;  // ramp within the 2,500 steps of the check
  spec.funb = 1e-12;
  labtest::expect_crash_resume_exact(read_state(path("stable.h5")), path("crash-probe.h5"),
                                     [&](State& st, const RunOptions& o) {
                                       ProbeRecord rec;
                                       run_probe(st, spec, o, nullptr, rec);
                                     });
}

TEST(ProbeHelp, ProbeAndW2envHaveHelpAndVersion) {
  for (const char* tool : {"probe", "w2env"}) {
    EXPECT_EQ(labtest::run(labtest::bin(tool) + " --help").exit_code, 0) << tool;
    EXPECT_EQ(labtest::run(labtest::bin(tool) + " --version").exit_code, 0) << tool;
  }
}
