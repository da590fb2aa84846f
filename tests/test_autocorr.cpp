// autocorr: the two-point probability of a Boolean model of overlapping
// spheres against its closed form, the initial slope against -s/4
// (eq. 3.6), the stopping rule (eq. 3.9-3.10), the fit (eq. 3.5), the 2D
// porosity profile, and the tool.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/constants.hpp"
#include "io/h5.hpp"
#include "io/state_file.hpp"
#include "micro/autocorrelation.hpp"
#include "test_helpers.hpp"

using namespace lab;
using namespace lab::micro;
namespace fs = std::filesystem;

namespace {

constexpr double kR = 1.0;      // sphere radius
constexpr double kEdge = 60.0;  // sampled cube [0, 60]^3
constexpr double kVoid = 0.5;   // void fraction p of the model

// Boolean model: Poisson centres of intensity lambda in the cube grown by R
// (so that the sampled cube sees a stationary model), void fraction
// p = exp(-lambda 4/3 pi R^3).
struct Boolean {
  std::vector<Vec3> x;
  std::vector<double> r;
  Box3 box{{0, 0, 0}, {kEdge, kEdge, kEdge}};
};

const Boolean& boolean_model() {
  static const Boolean b = [] {
    Boolean m;
    const double lambda = -std::log(kVoid) / (4.0 / 3.0 * kPi * kR * kR * kR);
    const double L = kEdge + 2 * kR;
    std::mt19937_64 gen(12345);
    std::poisson_distribution<int64_t> count(lambda * L * L * L);
    std::uniform_real_distribution<double> u(-kR, kEdge + kR);
    const int64_t n = count(gen);
    for (int64_t k = 0; k < n; ++k) {
      m.x.push_back({u(gen), u(gen), u(gen)});
      m.r.push_back(kR);
    }
    return m;
  }();
  return b;
}

// Closed form for the void phase of the Boolean model of spheres:
// S2(h) = p^(1 + 3h/4R - h^3/16R^3) for h <= 2R, p^2 beyond. The solid phase
// (what autocorr measures: the union of the spheres) has
// C(h) = 1 - 2p + S2(h).
double solid_closed_form(double p, double h) {
  const double k = h <= 2 * kR ? 1 + 3 * h / (4 * kR) - h * h * h / (16 * kR * kR * kR) : 2.0;
  return 1 - 2 * p + std::pow(p, k);
}

int run(const std::string& cmd, std::string* err = nullptr) { return labtest::run_status(cmd, err); }

}  // namespace

TEST(AutocorrBoolean, MatchesClosedFormAndInitialSlope) {
  const Boolean& m = boolean_model();
  AutocorrOptions o;
  o.core = 1.0;
  o.width = 0.01;
  o.h_max = 3 * kR;
  o.h_count = 24;
  o.slope_h = 0.02 * kR;
  const AutocorrResult r = autocorrelation(m.x, m.r, m.x, m.r, m.box, o);
  const double p_hat = 1 - r.c0.value;  // void fraction of this realization
  // The realization's void fraction fluctuates around p by about
  // sqrt(p(1-p) A3 / V) (eq. 3.7), A3 ~ 12 R^3 for this model: 0.004 (3 sd allowed).
  EXPECT_NEAR(p_hat, kVoid, 0.012);
  double sum2 = 0;
  int count = 0;
  for (int a = 0; a < 3; ++a) {
    const AxisCorrelation& ax = r.axis[a];
    for (size_t j = 0; j < ax.h.size(); ++j) {
      const double dev = std::abs(ax.c[j] - solid_closed_form(p_hat, ax.h[j]));
      // Each estimate has a 95 % half-width below width/2, i.e. a standard
      // deviation below width/3.92 = 0.00255; the realization's own C(h)
      // differs from the ensemble closed form by ~0.001 at this size. A
      // point beyond `width` (3.9 sd) would be a 1-in-10^4 event per point.
      EXPECT_LT(dev, o.width) << "axis " << a << " h " << ax.h[j];
      EXPECT_LT(ax.half_width[j], o.width / 2);
      sum2 += dev * dev;
      ++count;
    }
  }
  // No bias: the rms deviation is the sampling noise (expected 0.0025, its
  // own spread ~8 % over 75 points); a bias of width/3 would fail.
  EXPECT_LT(std::sqrt(sum2 / count), 0.35 * o.width);
  // Initial slope: dS2/dh(0) = (3/4R) p ln p = -s/4, with s = -3 p ln p / R
  // the specific surface of the Boolean model.
  const double s = -3 * p_hat * std::log(p_hat) / kR;
  for (int a = 0; a < 3; ++a) {
    // The secant over slope_h differs from the tangent by ~ h/(2R) relative
    // (curvature of S2): 1 % here; the sampling half-width is ~1.5 %.
    EXPECT_NEAR(r.axis[a].initial_slope, -s / 4, 0.04 * s / 4) << a;
    EXPECT_LT(r.axis[a].initial_slope_half_width, 0.03 * s / 4);
  }
  EXPECT_NEAR(r.specific_surface, s, 0.03 * s);
  // Normalized function: 1 at h = 0 and ~0 beyond 2R.
  for (int a = 0; a < 3; ++a) {
    EXPECT_DOUBLE_EQ(r.axis[a].c_normalized[0], 1.0);
    EXPECT_NEAR(r.axis[a].c_normalized.back(), 0.0, 0.05);
    EXPECT_GT(r.axis[a].L, 0.2 * kR);
    EXPECT_LT(r.axis[a].L, 1.5 * kR);
    EXPECT_DOUBLE_EQ(r.axis[a].L_prime, 2 * std::cbrt(kPi) * r.axis[a].L);
  }
  EXPECT_DOUBLE_EQ(r.integral_range, 8 * kPi * r.axis[0].L * r.axis[1].L * r.axis[2].L);
}

// eq. 3.10: sampling stops at the first N whose 95 % interval is narrower
// than delta. Over 200 independent runs at one h, the estimates fall within
// delta/2 of the realization's value about 95 % of the time (binomial sd
// 1.5 %), and N is what the rule predicts, (1.96 / (delta/2))^2 C(1-C).
TEST(AutocorrBoolean, StoppingRuleDeliversTheRequestedWidth) {
  const Boolean& m = boolean_model();
  const SphereIndex index(m.x, m.r, m.box);
  const double h = 0.8 * kR, delta = 0.02;
  // Reference value of the realization: many more samples (half-width 5e-4).
  const Estimate ref = two_point(index, m.box, 2, h, 0.001, 99, 1000, 1LL << 34);
  int inside = 0, inside_quarter = 0;
  const int runs = 200;
  for (int k = 0; k < runs; ++k) {
    const Estimate e = two_point(index, m.box, 2, h, delta, mix_seed(7, 0, k), 100, 1LL << 30);
    EXPECT_LT(e.half_width, delta / 2);
    const double predicted = std::pow(1.96 / (delta / 2), 2) * ref.value * (1 - ref.value);
    EXPECT_NEAR(static_cast<double>(e.samples), predicted, 0.1 * predicted);
    inside += std::abs(e.value - ref.value) < delta / 2;
    inside_quarter += std::abs(e.value - ref.value) < delta / 4;
  }
  EXPECT_GE(inside, 0.90 * runs);
  EXPECT_LE(inside, 0.99 * runs);
  // Not oversampled: a quarter width holds only ~68 % (1 sigma).
  EXPECT_LT(inside_quarter, 0.80 * runs);
}

TEST(AutocorrFit, RecoversTheLengthOfAnExponential) {
  std::vector<double> h, y;
  for (int j = 0; j <= 30; ++j) {
    h.push_back(0.1 * j);
    y.push_back(std::exp(-h.back() / 0.37));
  }
  EXPECT_NEAR(fit_length(h, y), 0.37, 1e-6);
}

// One sphere of radius 1 centred in a 4 x 4 x 4 box: phi_2D(t) =
// 1 - pi (1 - t^2) / 16 within the sphere, 1 outside.
TEST(AutocorrProfile, PorosityOfOneSphere) {
  std::vector<double> pos, phi;
  const Box3 box{{-2, -2, -2}, {2, 2, 2}};
  porosity_profile({{0, 0, 0}}, {1.0}, box, 0, 40, pos, phi);
  ASSERT_EQ(pos.size(), 40u);
  for (size_t b = 0; b < pos.size(); ++b) {
    const double t = pos[b];
    const double want = std::abs(t) < 1 ? 1 - kPi * (1 - t * t) / 16 : 1.0;
    EXPECT_NEAR(phi[b], want, 1e-12) << t;
  }
}

// The tool on a state file (--phase all): output contract, same result for
// 1 and 2 threads, and bad input.
TEST(AutocorrTool, WritesTheContractAndIsDeterministic) {
  const fs::path dir = fs::temp_directory_path() / ("lab-autocorr-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const Boolean& m = boolean_model();
  // A state holding the spheres centred inside a 12^3 box (a state file
  // has every centre between its walls).
  std::vector<Vec3> x;
  std::vector<double> r;
  for (size_t k = 0; k < m.x.size(); ++k)
    if (m.x[k].x >= 0 && m.x[k].y >= 0 && m.x[k].z >= 0 && m.x[k].x < 12 && m.x[k].y < 12 && m.x[k].z < 12) {
      x.push_back(m.x[k] - Vec3{6, 6, 6});
      r.push_back(m.r[k]);
    }
  const State s = labtest::spheres(x, r, 6.0);
  const std::string in = (dir / "state.h5").string();
  write_state(in, s, Provenance{"test", "test", {}, 1, std::nullopt});
  const std::string cmd = labtest::bin("autocorr") + " " + in + " --phase all --width 0.02 --seed 5 ";
  std::string err;
  ASSERT_EQ(run(cmd + "--threads 1 -o " + (dir / "a1.h5").string(), &err), 0) << err;
  ASSERT_EQ(run(cmd + "--threads 2 -o " + (dir / "a2.h5").string(), &err), 0) << err;
  H5Reader a((dir / "a1.h5").string()), b((dir / "a2.h5").string());
  for (const char* ax : {"x", "y", "z"}) {
    const std::string g = std::string("/axis_") + ax;
    EXPECT_EQ(a.read_doubles(g + "/c_normalized"), b.read_doubles(g + "/c_normalized"));
    EXPECT_EQ(a.read_doubles(g + "/h").size(), a.read_doubles(g + "/c_normalized").size());
    EXPECT_GT(a.attr_double("/", std::string("L_") + ax), 0);
    EXPECT_EQ(a.attr_string("/", std::string("L_") + ax + "_unit"), "m");
  }
  EXPECT_GT(a.attr_double("/", "volume_fraction"), 0.3);
  EXPECT_LT(a.attr_double("/", "volume_fraction"), 0.7);

  EXPECT_NE(run(cmd + "--phase chained -o " + (dir / "bad.h5").string(), &err), 0);
  EXPECT_EQ(err.rfind("error: ", 0), 0u) << err;
  EXPECT_NE(run(cmd + "--axes w -o " + (dir / "bad.h5").string(), &err), 0);
  EXPECT_EQ(err.rfind("error: ", 0), 0u) << err;
  EXPECT_NE(run(cmd + "--h-max 100 -o " + (dir / "bad.h5").string(), &err), 0);
  EXPECT_EQ(err.rfind("error: ", 0), 0u) << err;
  EXPECT_FALSE(fs::exists(dir / "bad.h5"));
  fs::remove_all(dir);
}
