// Directional analysis (sec. 2.2.4, 4.2.2, 4.4): second-order work, cones, the
// elasto-plastic model of eq. 4.10-4.26 and w2env on synthetic probe files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/constants.hpp"
#include "dem/measures.hpp"
#include "directional/analysis.hpp"
#include "directional/analysis_file.hpp"
#include "directional/elastoplastic.hpp"
#include "directional/probe_file.hpp"
#include "io/h5.hpp"
#include "io/schema.hpp"
#include "io/state_file.hpp"
#include "test_helpers.hpp"

using namespace lab;
namespace fs = std::filesystem;

namespace {

double rad(double deg) { return deg_to_rad(deg); }
double deg(double r) { return rad_to_deg(r); }

// Table 4.1 (eta = 0.45).
const ElasticParams kTableElastic{25.2e6, 32.5e6, 0.31};
const PlasticParams kTablePlastic{rad(113.8), rad(25.9), 4.69e-2};

Tensor3 axisymmetric(const Rendulic& r) {
  Tensor3 t{};
  t[0] = t[4] = r.h / std::sqrt(2.0);
  t[8] = r.v;
  return t;
}

ProbeResult synthetic(double theta_deg, double magnitude, const Rendulic& strain, double friction) {
  ProbeResult p;
  p.source = "synthetic";
  p.theta_deg = theta_deg;
  p.magnitude = magnitude;
  p.friction_deg = friction;
  p.initial_stress = {100e3, 0, 0, 0, 100e3, 0, 0, 0, 150e3};
  p.dsigma = probe_increment(rad(theta_deg), magnitude);
  p.dstrain = axisymmetric(strain);
  p.converged = true;
  return p;
}

class W2envFiles : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("lab-w2env-" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // A probe output file: a tiny valid state with the probe attributes.
  std::string write_probe(const std::string& name, const ProbeResult& r) {
    State s = labtest::spheres({{0, 0, 0}}, {1e-3}, 2e-3);
    ProbeRecord rec{r, 142e3, 1.0, 1e-5, 5e-6};
    const std::string path = (dir_ / name).string();
    write_state(path, s, Provenance{"test", "", {}, 1, std::nullopt}, [&](H5Writer& w) { write_probe_attributes(w, rec); });
    return path;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

}  // namespace

TEST(SecondOrderWork, RendulicProbeHasTheRequestedNormAndDirection) {
  for (double t : {0.0, 30.5, 90.0, 210.5, 300.0}) {
    const Tensor3 d = probe_increment(rad(t), 5e3);
    EXPECT_NEAR(frobenius(d), 5e3, 1e-9);  // |ds|^2 = 2 ds_xx^2 + ds_zz^2 (eq. 4.4)
    const Rendulic r = rendulic(d);
    EXPECT_NEAR(wrap_degrees(deg(std::atan2(r.v, r.h))), t, 1e-9);
  }
  // Scalar products in the Rendulic plane are the full tensor products.
  const Tensor3 a = probe_increment(0.3, 2.0), b = axisymmetric({0.7, -1.1});
  EXPECT_NEAR(double_dot(a, b), rendulic(a).h * 0.7 + rendulic(a).v * -1.1, 1e-12);
}

TEST(SecondOrderWork, ConesAreInterpolatedZeroCrossingsIncludingWrapAround) {
  // f = cos(theta - 200 deg) + 0.5 is negative on (200 + 120, 200 + 240) = (320, 80) wrapping through 0.
  std::vector<double> th, v;
  for (int k = 0; k < 360; k += 5) th.push_back(k), v.push_back(std::cos(rad(k - 200.0)) - 0.5);
  // cos(x) - 0.5 < 0 for x in (60, 300): theta in (260, 500) = (260, 140) wrapping.
  auto cones = negative_ranges(th, v);
  ASSERT_EQ(cones.size(), 1u);
  EXPECT_NEAR(cones[0].start_deg, 260.0, 0.2);  // linear interpolation of a cosine at 5 deg spacing
  EXPECT_NEAR(cones[0].end_deg, 140.0, 0.2);
  EXPECT_NEAR(cones[0].width(), 240.0, 0.4);
  // Two separate cones, and none.
  for (auto& x : v) x = -x;
  EXPECT_EQ(negative_ranges(th, v).size(), 1u);
  std::vector<double> two;
  for (double t : th) two.push_back(std::cos(rad(2 * t)) + 0.5);
  EXPECT_EQ(negative_ranges(th, two).size(), 2u);
  std::vector<double> pos(th.size(), 1.0);
  EXPECT_TRUE(negative_ranges(th, pos).empty());
}

TEST(ElastoPlastic, IsotropicTiltAndPoissonBounds) {
  // eq. 4.17: the isotropic tilt does not depend on E and nu: theta_t = -54.7 deg.
  for (double nu : {0.1, 0.25, 0.4}) {
    const Tilt t = ellipse_tilt({30e6, 30e6, nu});
    EXPECT_NEAR(deg(t.theta_major), -45.0 - 0.5 * deg(std::atan2(1.0, 2 * std::sqrt(2.0))), 1e-9);
    EXPECT_NEAR(deg(t.theta_major), -54.74, 0.01);
  }
  // eq. 4.26 at E_v = E_h: the classical -1 < nu < 1/2.
  const PoissonBounds b = admissible_poisson(1.0);
  EXPECT_NEAR(b.lo, -1.0, 1e-12);
  EXPECT_NEAR(b.hi, 0.5, 1e-12);
  EXPECT_TRUE(elastically_admissible(kTableElastic));
  EXPECT_FALSE(elastically_admissible({25e6, 32e6, 0.6}));
}

TEST(ElastoPlastic, TiltIsTheDirectionOfLargestElasticResponse) {
  double best = 0, best_t = 0;
  for (int k = 0; k < 36000; ++k) {
    const double t = rad(k * 0.01);
    const Rendulic e = elastic_strain(kTableElastic, {std::cos(t), std::sin(t)});
    if (std::hypot(e.h, e.v) > best) best = std::hypot(e.h, e.v), best_t = t;
  }
  const double tilt = std::remainder(ellipse_tilt(kTableElastic).theta_major - best_t, kPi);
  EXPECT_NEAR(tilt, 0.0, rad(0.02));
}

TEST(ElastoPlastic, MohrCoulombHalfPlaneOfTheThesis) {
  // Sec. 4.4.1: phi_m = 33.4 deg gives the plastic half-plane [68, 248] deg.
  const double s = std::sin(rad(33.4));
  const MohrCoulombRange m = mohr_coulomb_range(100e3, 100e3 * (1 + s) / (1 - s));
  EXPECT_NEAR(deg(m.phi_m), 33.4, 1e-9);
  EXPECT_NEAR(deg(m.start), 68.0, 0.5);
  EXPECT_NEAR(deg(m.end), 248.0, 0.5);
}

namespace {
// eq. 4.19 evaluated directly on the stresses after a probe of direction t:
// d = (s_I + s_III)/2 sin(phi_m) - (s_I - s_III)/2, s_I = s_zz, s_III = s_xx.
double mohr_coulomb_distance(double sxx, double szz, double phi_m, double t, double S) {
  const double xx = sxx + S * std::cos(t) / std::sqrt(2.0), zz = szz + S * std::sin(t);
  return 0.5 * (zz + xx) * std::sin(phi_m) - 0.5 * (zz - xx);
}
}  // namespace

// Sec. 4.4.1 at eta = 0.45. Through eq. 4.20 as printed, the thesis's own
// numbers (33.4 deg, [68, 248] deg); through the stresses of a state of
// eta = q/p = 0.45 (eq. 4.2), 12.1 deg and [47.2, 227.2] deg. Both half-planes
// are checked against eq. 4.19 evaluated directly: d < 0 inside, > 0 outside.
TEST(ElastoPlastic, MohrCoulombHalfPlaneAsPrintedAndFromTheStresses) {
  const MohrCoulombRange printed = mohr_coulomb_range_as_printed(0.45);
  EXPECT_NEAR(deg(printed.phi_m), 33.4, 0.05);
  EXPECT_NEAR(deg(printed.start), 67.7, 0.05);
  EXPECT_NEAR(deg(printed.end), 247.7, 0.05);
  const double s0 = 100e3, szz = axial_stress_for_eta(s0, 0.45);
  EXPECT_NEAR(invariants({s0, 0, 0, 0, s0, 0, 0, 0, szz}).eta, 0.45, 1e-12);
  const MohrCoulombRange m = mohr_coulomb_range(s0, szz);
  EXPECT_NEAR(std::sin(m.phi_m), 3 * 0.45 / (6 + 0.45), 1e-12);  // sin(phi_m) = 3 eta / (6 + eta)
  EXPECT_NEAR(deg(m.phi_m), 12.08, 0.01);
  EXPECT_NEAR(deg(m.start), 47.25, 0.01);
  EXPECT_NEAR(deg(m.end), 227.25, 0.01);
  // The printed axial stress has sin(phi_m) = 3 eta / (2 + eta).
  EXPECT_NEAR(std::sin(printed.phi_m), 3 * 0.45 / (2 + 0.45), 1e-12);
  for (const auto& [sxx, s_zz, r] : {std::tuple{s0, szz, m}, std::tuple{s0, s0 * 1.9 / 0.55, printed}}) {
    for (double t : {deg(r.start) + 1, deg(r.end) - 1, 0.5 * deg(r.start + r.end)})
      EXPECT_LT(mohr_coulomb_distance(sxx, s_zz, r.phi_m, rad(t), 10.0), 0) << t;
    for (double t : {deg(r.start) - 1, deg(r.end) + 1, deg(r.start) - 90})
      EXPECT_GT(mohr_coulomb_distance(sxx, s_zz, r.phi_m, rad(t), 10.0), 0) << t;
  }
  // Limiting cases: isotropic (phi_m = 0), the half-plane of increasing q,
  // sin(theta) > cos(theta)/sqrt(2), from atan(1/sqrt(2)) = 35.26 deg; a vanishing
  // lateral stress (phi_m -> 90 deg), the half-plane of d sigma_xx < 0, [90, 270] deg.
  const MohrCoulombRange iso = mohr_coulomb_range(s0, s0);
  EXPECT_NEAR(deg(iso.phi_m), 0, 1e-12);
  EXPECT_NEAR(deg(iso.start), deg(std::atan(1 / std::sqrt(2.0))), 1e-9);
  const MohrCoulombRange limit = mohr_coulomb_range(1e-9 * s0, s0);
  EXPECT_NEAR(deg(limit.start), 90, 1e-3);
  EXPECT_NEAR(deg(limit.end), 270, 1e-3);
  EXPECT_THROW(mohr_coulomb_range_as_printed(1.0), std::invalid_argument);
  // The fit's own half-plane (eq. 4.18): phi + dphi -/+ 90 deg, Table 4.1 [49.7, 229.7] deg.
  const HalfPlane h = plastic_half_plane(kTablePlastic);
  EXPECT_NEAR(deg(h.start), 49.7, 1e-9);
  EXPECT_NEAR(deg(h.end), 229.7, 1e-9);
}

// Sec. 4.6.3: the refits keep the reference's loading normal (Table 4.2:
// phi - 10 deg, dphi + 10 deg without rattlers). With phi and dphi kept, eps_p
// alone is the projection of the flow on the reference direction, eps_p cos(10 deg).
TEST(ElastoPlastic, RefitsWithTheReferenceNormalAndFlow) {
  const PlasticParams removed{rad(113.8 - 10), rad(25.9 + 10), 0.21};
  std::vector<double> theta;
  std::vector<Rendulic> pl;
  for (int k = 0; k < 360; k += 30) theta.push_back(rad(k + 0.5)), pl.push_back(plastic_strain(removed, theta.back()));
  FitResult fit;
  const PlasticParams p = fit_plastic_with_normal(theta, pl, kTablePlastic.phi + kTablePlastic.dphi, &fit);
  EXPECT_NEAR(deg(p.phi), 103.8, 1e-9);
  EXPECT_NEAR(deg(p.dphi), 35.9, 1e-9);
  EXPECT_NEAR(p.eps_p, 0.21, 1e-12);
  EXPECT_NEAR(fit.rms, 0, 1e-12);
  const PlasticParams q = fit_plastic_intensity(theta, pl, kTablePlastic, &fit);
  EXPECT_EQ(q.phi, kTablePlastic.phi);
  EXPECT_EQ(q.dphi, kTablePlastic.dphi);
  EXPECT_NEAR(q.eps_p, 0.21 * std::cos(rad(10)), 1e-12);
  // the residual is the flow's component normal to the reference direction
  double r = 0;
  for (double t : theta) r += std::pow(0.21 * std::sin(rad(10)) * std::max(0.0, std::cos(t - removed.phi - removed.dphi)), 2);
  EXPECT_NEAR(fit.rms, std::sqrt(r / (2.0 * theta.size())), 1e-12);
}

TEST(ElastoPlastic, AnalyticW2OfEq423MatchesTheDirectProductInThePlasticHalfPlane) {
  const double S = 5e3;
  const W2Coefficients c = w2_coefficients(kTableElastic, kTablePlastic, S);
  for (int k = 0; k < 360; ++k) {
    const double t = rad(k + 0.5);
    if (std::cos(t - kTablePlastic.phi - kTablePlastic.dphi) <= 0) continue;
    const double analytic = S * std::hypot(c.beta, c.gamma) * (c.alpha / std::hypot(c.beta, c.gamma) +
                                                               std::cos(2 * t - c.phi0));  // eq. 4.23
    EXPECT_NEAR(model_w2(kTableElastic, kTablePlastic, t, S), analytic, 1e-12 * S * c.alpha) << k;
  }
}

TEST(ElastoPlastic, FitsRecoverTheModelParameters) {
  std::vector<Rendulic> ds, de;
  std::vector<double> theta;
  std::vector<Rendulic> pl;
  for (int k = 0; k < 360; k += 10) {
    const double t = rad(k);
    ds.push_back({5e3 * std::cos(t), 5e3 * std::sin(t)});
    de.push_back(elastic_strain(kTableElastic, ds.back()));
    theta.push_back(t);
    pl.push_back(plastic_strain(kTablePlastic, t));
  }
  const ElasticParams e = fit_elastic(ds, de);
  EXPECT_NEAR(e.E_h / kTableElastic.E_h, 1.0, 1e-9);
  EXPECT_NEAR(e.E_v / kTableElastic.E_v, 1.0, 1e-9);
  EXPECT_NEAR(e.nu / kTableElastic.nu, 1.0, 1e-9);
  const PlasticParams p = fit_plastic(theta, pl);
  EXPECT_NEAR(p.phi / kTablePlastic.phi, 1.0, 1e-6);
  EXPECT_NEAR(p.dphi / kTablePlastic.dphi, 1.0, 1e-6);
  EXPECT_NEAR(p.eps_p / kTablePlastic.eps_p, 1.0, 1e-6);
}

TEST(ElastoPlastic, PlasticIntensityControlsTheConeAsInFig426) {
  // alpha^2 <= beta^2 + gamma^2 (eq. 4.25) holds for eps_p and eps_p/20, fails for eps_p/50.
  for (double f : {1.0, 20.0, 50.0}) {
    PlasticParams p = kTablePlastic;
    p.eps_p /= f;
    EXPECT_EQ(cone_possible(w2_coefficients(kTableElastic, p, 5e3)), f < 30) << f;
  }
}

TEST_F(W2envFiles, IsotropicElasticityGivesTheClosedFormEnvelopeAndNoCone) {
  const double E = 40e6, nu = 0.28, S = 5e3;
  std::vector<std::string> files;
  std::vector<double> expected;
  for (int k = 0; k < 36; ++k) {
    const double t = rad(10.0 * k);
    // Isotropic Hooke: d eps_ii = (ds_ii - nu (ds_jj + ds_kk)) / E.
    const Tensor3 d = probe_increment(t, S);
    Tensor3 e{};
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, l = (i + 2) % 3;
      e[4 * i] = (d[4 * i] - nu * (d[4 * j] + d[4 * l])) / E;
    }
    ProbeResult r = synthetic(10.0 * k, S, {}, 35.0);
    r.dstrain = e;
    files.push_back(write_probe("iso" + std::to_string(k) + ".h5", r));
    // Closed form: ds:de = S^2/E [(1-nu) cos^2 + sin^2 - 2 sqrt(2) nu sin cos].
    const double c = std::cos(t), s = std::sin(t);
    const double w2 = S * S / E * ((1 - nu) * c * c + s * s - 2 * std::sqrt(2.0) * nu * s * c);
    const double eh = S / E * ((1 - nu) * c - std::sqrt(2.0) * nu * s), ev = S / E * (s - std::sqrt(2.0) * nu * c);
    expected.push_back(w2 / (S * std::hypot(eh, ev)));
  }
  std::string cmd = labtest::bin("w2env");
  for (const auto& f : files) cmd += " " + f;
  const auto r = labtest::run(cmd + " -o " + path("env.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  H5Reader h(path("env.h5"));
  const auto w2n = h.read_doubles("/envelope/w2_normalized", {36});
  const auto th = h.read_doubles("/envelope/theta", {36});
  for (int k = 0; k < 36; ++k) {
    EXPECT_NEAR(th[k], 10.0 * k, 1e-12);
    EXPECT_NEAR(w2n[k], expected[k], 1e-9) << k;
  }
  EXPECT_EQ(h.attr_int64("/", "unstable"), 0);
  EXPECT_EQ(h.attr_int64("/", "cone_count"), 0);
}

namespace {
// The cone of eq. 4.23: cos(2 theta - phi0) < -alpha / rho, on the branch
// inside the plastic half-plane; degrees.
Cone analytic_cone(const ElasticParams& e, const PlasticParams& p, double S) {
  const W2Coefficients c = w2_coefficients(e, p, S);
  const double rho = std::hypot(c.beta, c.gamma), a = std::acos(-c.alpha / rho);
  Cone cone;
  for (int branch = 0; branch < 2; ++branch) {
    const double s0 = 0.5 * (a + c.phi0) + branch * kPi, e0 = 0.5 * (2 * kPi - a + c.phi0) + branch * kPi;
    if (std::cos(0.5 * (s0 + e0) - p.phi - p.dphi) > 0) cone = {wrap_degrees(deg(s0)), wrap_degrees(deg(e0))};
  }
  return cone;
}

void expect_table_41(double E_h, double E_v, double nu, double phi_deg, double dphi_deg, double eps_p, double eps_p_true) {
  EXPECT_NEAR(E_h / kTableElastic.E_h, 1.0, 0.01);
  EXPECT_NEAR(E_v / kTableElastic.E_v, 1.0, 0.01);
  EXPECT_NEAR(nu / kTableElastic.nu, 1.0, 0.01);
  EXPECT_NEAR(phi_deg / 113.8, 1.0, 0.01);
  EXPECT_NEAR(dphi_deg / 25.9, 1.0, 0.01);
  EXPECT_NEAR(eps_p / eps_p_true, 1.0, 0.01);
}
}  // namespace

// Probe files every 2 degrees from the model with the parameters of Table 4.1.
// The sampled cone edges are linear interpolations between neighbouring
// directions, and the cone ends at the wedge-path discontinuity of the
// plastic half-plane (sec. 4.4.2): they are compared within half the spacing.
TEST_F(W2envFiles, ElastoPlasticProbesGiveBackTable41AndThePredictedCone) {
  const double S = 5e3;
  std::string probes, elastic;
  for (int k = 0; k < 360; k += 2) {
    const double t = rad(k);
    const Rendulic el = elastic_strain(kTableElastic, {S * std::cos(t), S * std::sin(t)});
    elastic += " " + write_probe("e" + std::to_string(k) + ".h5", synthetic(k, S, el, 90.0));
    probes += " " + write_probe("p" + std::to_string(k) + ".h5",
                                synthetic(k, S, model_strain(kTableElastic, kTablePlastic, t, S), 35.0));
  }
  const auto r = labtest::run(labtest::bin("w2env") + probes + " --elastic" + elastic + " -o " + path("env.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  H5Reader h(path("env.h5"));
  expect_table_41(h.attr_double("/", "E_h"), h.attr_double("/", "E_v"), h.attr_double("/", "nu"),
                  h.attr_double("/", "phi_deg"), h.attr_double("/", "dphi_deg"), h.attr_double("/", "eps_p"),
                  kTablePlastic.eps_p);
  EXPECT_EQ(h.attr_int64("/", "cone_possible"), 1);
  EXPECT_EQ(h.attr_int64("/", "elastically_admissible"), 1);
  const Cone cone = analytic_cone(kTableElastic, kTablePlastic, S);
  ASSERT_EQ(h.attr_int64("/", "unstable"), 1);
  ASSERT_EQ(h.attr_int64("/", "cone_count"), 1);
  EXPECT_NEAR(h.read_doubles("/cones/start")[0], cone.start_deg, 1.0);
  EXPECT_NEAR(h.read_doubles("/cones/end")[0], cone.end_deg, 1.0);
  // The cone of the fitted model on its 0.5 degree grid.
  EXPECT_NEAR(h.read_doubles("/model/cone_start")[0], cone.start_deg, 0.25);
  EXPECT_NEAR(h.read_doubles("/model/cone_end")[0], cone.end_deg, 0.25);
}

// The same with eps_p / 20 (Fig. 4.26), through the library at 0.5 degree.
TEST(ElastoPlastic, SmallerPlasticIntensityGivesTheNarrowerPredictedCone) {
  PlasticParams plastic = kTablePlastic;
  plastic.eps_p /= 20;
  const double S = 5e3;
  std::vector<ProbeResult> total, elastic;
  for (int k = 0; k < 720; ++k) {
    const double t = rad(0.5 * k);
    elastic.push_back(synthetic(0.5 * k, S, elastic_strain(kTableElastic, {S * std::cos(t), S * std::sin(t)}), 90));
    total.push_back(synthetic(0.5 * k, S, model_strain(kTableElastic, plastic, t, S), 35));
  }
  const DirectionalAnalysis a = analyze_directions(total, elastic);
  ASSERT_TRUE(a.model);
  expect_table_41(a.model->elastic.E_h, a.model->elastic.E_v, a.model->elastic.nu, deg(a.model->plastic.phi),
                  deg(a.model->plastic.dphi), a.model->plastic.eps_p, plastic.eps_p);
  const Cone cone = analytic_cone(kTableElastic, plastic, S), full = analytic_cone(kTableElastic, kTablePlastic, S);
  ASSERT_EQ(a.envelope.cones.size(), 1u);
  EXPECT_NEAR(a.envelope.cones[0].start_deg, cone.start_deg, 0.25);
  EXPECT_NEAR(a.envelope.cones[0].end_deg, cone.end_deg, 0.25);
  EXPECT_LT(cone.width(), full.width());
}

TEST_F(W2envFiles, RefusesProbesOfDifferentStatesAndSameDirectionTwice) {
  ProbeResult a = synthetic(10, 5e3, {1e-4, 1e-4}, 35), b = synthetic(20, 5e3, {1e-4, 2e-4}, 35);
  b.initial_stress[8] *= 1.01;
  const std::string fa = write_probe("a.h5", a), fb = write_probe("b.h5", b), fa2 = write_probe("a2.h5", a);
  auto r = labtest::run(labtest::bin("w2env") + " " + fa + " " + fb + " -o " + path("x.h5"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("error: "), std::string::npos);
  EXPECT_NE(r.err.find("initial_stress"), std::string::npos) << r.err;
  r = labtest::run(labtest::bin("w2env") + " " + fa + " " + fa2 + " -o " + path("x.h5"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("same direction"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("x.h5")));
  // A plain state file is not a probe.
  State s = labtest::spheres({{0, 0, 0}}, {1e-3}, 2e-3);
  write_state(path("plain.h5"), s, Provenance{"test", "", {}, 1, std::nullopt});
  r = labtest::run(labtest::bin("w2env") + " " + path("plain.h5") + " -o " + path("x.h5"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("probe_schema_version"), std::string::npos) << r.err;
}

// w2env --eps-p-factors and --reference (Fig. 4.21, 4.23, 4.25, 4.26, 4.35,
// Table 4.2) on probes of the model: the reference analysis of Table 4.1
// probes, then the probes of Table 4.2's sample without rattlers refitted
// against it. Every file validates against the schema.
TEST_F(W2envFiles, ScanAndRefitAgainstAReferenceModel) {
  const double S = 5e3;
  const PlasticParams removed{rad(113.8 - 10), rad(25.9 + 10), 0.21};
  std::string probes, elastic, changed;
  for (int k = 0; k < 360; k += 10) {
    const double t = rad(k + 0.5);
    const Rendulic el = elastic_strain(kTableElastic, {S * std::cos(t), S * std::sin(t)});
    const std::string n = std::to_string(k) + ".h5";
    elastic += " " + write_probe("e" + n, synthetic(k + 0.5, S, el, 90.0));
    probes += " " + write_probe("p" + n, synthetic(k + 0.5, S, model_strain(kTableElastic, kTablePlastic, t, S), 35.0));
    changed += " " + write_probe("n" + n, synthetic(k + 0.5, S, model_strain(kTableElastic, removed, t, S), 35.0));
  }
  auto r = labtest::run(labtest::bin("w2env") + probes + " --elastic" + elastic + " --eps-p-factors 1,0.05,0.02,0.01 -o " +
                        path("ref.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  {
    H5Reader h(path("ref.h5"));
    validate_against_schema(h, kW2envSchemaName);
    EXPECT_NEAR(h.attr_double("/", "plastic_fit_range_start"), 49.7, 0.05);
    EXPECT_NEAR(h.attr_double("/", "plastic_fit_range_end"), 229.7, 0.05);
    EXPECT_EQ(h.attr_int64("/", "elastic_from_reference"), 0);
    // The model's parts: elastic + plastic = total, |plastic| = eps_p max(0, cos(theta - phi - dphi)).
    const auto th = h.read_doubles("/model/theta", {720});
    const auto tot = h.read_doubles("/model/strain_rendulic", {720, 2});
    const auto el = h.read_doubles("/model/elastic_strain_rendulic", {720, 2});
    const auto pl = h.read_doubles("/model/plastic_strain_rendulic", {720, 2});
    for (int k = 0; k < 720; ++k) {
      EXPECT_NEAR(el[2 * k] + pl[2 * k], tot[2 * k], 1e-15);
      EXPECT_NEAR(el[2 * k + 1] + pl[2 * k + 1], tot[2 * k + 1], 1e-15);
      const double g = kTablePlastic.eps_p * std::max(0.0, std::cos(rad(th[k]) - kTablePlastic.phi - kTablePlastic.dphi));
      EXPECT_NEAR(std::hypot(pl[2 * k], pl[2 * k + 1]), g, 1e-3 * kTablePlastic.eps_p) << th[k];
    }
    // Fig. 4.26: factor 1 is the model itself; eq. 4.25 holds down to eps_p/20, and the cone narrows.
    const auto w = h.read_doubles("/scan/w2_normalized", {4, 720});
    const auto wn = h.read_doubles("/model/w2_normalized", {720});
    for (int k = 0; k < 720; ++k) EXPECT_EQ(w[k], wn[k]);
    EXPECT_EQ(h.read_int64("/scan/cone_possible"), (std::vector<int64_t>{1, 1, 0, 0}));
    const auto width = h.read_doubles("/scan/cone_width", {4});
    const Cone full = analytic_cone(kTableElastic, kTablePlastic, S);
    EXPECT_NEAR(width[0], full.width(), 0.5);
    EXPECT_GT(width[0], width[1]);
    EXPECT_EQ(width[2], 0);
    EXPECT_EQ(width[3], 0);
    // Fig. 4.25: the bound of eq. 4.26 at E_v = E_h is the isotropic -1 < nu < 1/2.
    const auto ratio = h.read_doubles("/admissibility/ev_over_eh", {201});
    const auto lo = h.read_doubles("/admissibility/nu_min", {201}), hi = h.read_doubles("/admissibility/nu_max", {201});
    EXPECT_NEAR(ratio[100], 1.0, 1e-12);
    EXPECT_NEAR(lo[100], -1.0, 1e-9);
    EXPECT_NEAR(hi[100], 0.5, 1e-9);
    // The state's stress ratio and both Mohr-Coulomb half-planes.
    EXPECT_NEAR(h.attr_double("/", "stress_ratio"), invariants(synthetic(0, S, {}, 35).initial_stress).eta, 1e-12);
    EXPECT_TRUE(h.has_attr("/", "plastic_range_printed_start"));
  }
  r = labtest::run(labtest::bin("w2env") + changed + " --reference " + path("ref.h5") + " -o " + path("refit.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  H5Reader h(path("refit.h5"));
  validate_against_schema(h, kW2envSchemaName);
  EXPECT_EQ(h.attr_int64("/", "elastic_from_reference"), 1);
  EXPECT_NEAR(h.attr_double("/", "E_h") / kTableElastic.E_h, 1.0, 0.01);
  EXPECT_NEAR(h.attr_double("/", "reference_phi_deg"), 113.8, 0.5);
  EXPECT_NEAR(h.attr_double("/", "phi_deg"), 103.8, 0.5);
  EXPECT_NEAR(h.attr_double("/", "dphi_deg"), 35.9, 0.5);
  EXPECT_NEAR(h.attr_double("/", "eps_p") / 0.21, 1.0, 0.01);
  EXPECT_NEAR(h.attr_double("/", "eps_p_fixed_flow") / (0.21 * std::cos(rad(10))), 1.0, 0.01);
  EXPECT_EQ(h.read_doubles("/model/w2_normalized_fixed_flow").size(), 720u);
  // A reference excludes elastic probes; a scan needs a model; a reference needs one.
  EXPECT_EQ(labtest::run(labtest::bin("w2env") + changed + " --reference " + path("ref.h5") + " --elastic" + elastic +
                         " -o " + path("x.h5")).exit_code, 2);
  EXPECT_EQ(labtest::run(labtest::bin("w2env") + changed + " --eps-p-factors 0.5 -o " + path("x.h5")).exit_code, 2);
  ASSERT_EQ(labtest::run(labtest::bin("w2env") + changed + " -o " + path("plain.h5")).exit_code, 0);
  r = labtest::run(labtest::bin("w2env") + changed + " --reference " + path("plain.h5") + " -o " + path("x.h5"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no fitted model"), std::string::npos) << r.err;
}
