// Directional analysis (sec. 2.2.4, 4.2.2, 4.4): second-order work, cones, the
// elasto-plastic model of eq. 4.10-4.26 and w2env on synthetic probe files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/constants.hpp"
#include "directional/analysis.hpp"
#include "directional/elastoplastic.hpp"
#include "directional/probe_file.hpp"
#include "io/h5.hpp"
#include "io/state_file.hpp"
#include "test_helpers.hpp"

using namespace lab;
namespace fs = std::filesystem;

namespace {

double rad(double deg) { return deg * kPi / 180.0; }
double deg(double r) { return r * 180.0 / kPi; }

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
