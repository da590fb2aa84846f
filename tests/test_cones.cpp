// Instability cones located by probe rounds (lib/directional/cone_search):
// next_directions on analytic W2n(theta), and w2env --next-directions on
// synthetic probe files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/constants.hpp"
#include "directional/cone_search.hpp"
#include "directional/probe_file.hpp"
#include "directional/second_order_work.hpp"
#include "io/h5.hpp"
#include "io/schema.hpp"
#include "io/state_file.hpp"
#include "test_helpers.hpp"

using namespace lab;
namespace fs = std::filesystem;

namespace {

double rad(double deg) { return deg_to_rad(deg); }

// Circular distance in degrees.
double sep(double a, double b) {
  const double d = std::abs(std::fmod(a - b + 720.0, 360.0));
  return std::min(d, 360.0 - d);
}

// W2n < 0 within half_width of centre: the brief's cos(theta - 210) - cos(12)
// with the sign that makes 210 +- 12 the cone, halved to stay in [-1, 1].
double single_cone(double t) { return 0.5 * (std::cos(rad(12)) - std::cos(rad(t - 210))); }
// Two cones, [13.435, 66.565] and [193.435, 246.565] (cos(2 (t - 40)) > 0.6).
double two_cones(double t) { return 0.3 - 0.5 * std::cos(rad(2 * (t - 40))); }
// A cone 6 deg wide around 100, between coarse directions 90.5 and 120.5.
double narrow_cone(double t) { return (1 - std::cos(rad(t - 100))) - (1 - std::cos(rad(3))); }
// A cone through 0: 350 +- 25.
double wrapping_cone(double t) { return 0.5 * (std::cos(rad(25)) - std::cos(rad(t - 350))); }
// Sharp edges at 200 +- 17 (a tanh step): the interpolants' estimates are
// poor there and the bisection safeguard must finish the edges.
double sharp_cone(double t) { return 0.3 * std::tanh((sep(t, 200) - 17) / 0.3); }
// Stable: minimum 0.1 (above the margin) and 0.02 (below it) at 100.
double stable_high(double t) { return 0.5 + 0.4 * std::cos(rad(t - 280)); }
double stable_low(double t) { return 0.02 + (1 - std::cos(rad(t - 100))); }

// The cones' true edges against the search's brackets and estimates.
void expect_edges(const ConeSearchResult& r, const std::vector<std::pair<double, double>>& truth, double tol) {
  ASSERT_EQ(r.cones.size(), truth.size());
  for (size_t k = 0; k < truth.size(); ++k) {
    const BracketedCone& c = r.cones[k];
    EXPECT_FALSE(c.full);
    for (const auto& [edge, t] : {std::pair{c.start, truth[k].first}, std::pair{c.end, truth[k].second}}) {
      EXPECT_LE(edge.width(), tol + 1e-9) << "cone " << k;
      // The true edge lies inside the bracket, the estimate within tol of it.
      EXPECT_NEAR(sep(edge.stable_deg, t) + sep(t, edge.unstable_deg), edge.width(), 1e-6) << "cone " << k << " edge " << t;
      EXPECT_LE(sep(edge.estimate_deg, t), tol) << "cone " << k << " edge " << t;
    }
  }
}

double cone_half(double c, double a) { return rad_to_deg(std::acos(c)) * a; }

}  // namespace

TEST(ConeSearch, RoundZeroIsTheCoarseFanThroughTheThesisDirections) {
  const ConeSearchOptions o;
  const std::vector<double> fan = next_directions({}, {}, o);
  ASSERT_EQ(fan.size(), 12u);
  for (int k = 0; k < 12; ++k) EXPECT_DOUBLE_EQ(fan[k], 0.5 + 30 * k);
  EXPECT_EQ(fan, coarse_fan(o));
  ConeSearchOptions o8 = o;
  o8.coarse_count = 8, o8.coarse_offset_deg = 0;
  EXPECT_EQ(coarse_fan(o8), (std::vector<double>{0, 45, 90, 135, 180, 225, 270, 315}));
}

TEST(ConeSearch, SingleConeEdgesWithinTheTolerance) {
  const ConeSearchOptions o;
  const ConeSearchResult r = search_cones(single_cone, o);
  EXPECT_TRUE(r.done);
  expect_edges(r, {{198, 222}}, o.edge_tolerance_deg);
  // 12 coarse + 2 per edge in one round; a uniform fan of this precision
  // has 360 directions, a 10 deg fan 36.
  EXPECT_EQ(r.theta_deg.size(), 16u);
  EXPECT_EQ(r.rounds, 2);
}

TEST(ConeSearch, TwoCones) {
  const ConeSearchOptions o;
  const ConeSearchResult r = search_cones(two_cones, o);
  EXPECT_TRUE(r.done);
  const double h = cone_half(0.6, 0.5);  // 26.565
  expect_edges(r, {{40 - h, 40 + h}, {220 - h, 220 + h}}, o.edge_tolerance_deg);
  EXPECT_LE(r.theta_deg.size(), 24u);  // 12 coarse + 12 (24 at this commit)
  EXPECT_LE(r.rounds, 3);
}

TEST(ConeSearch, NarrowConeHiddenBetweenPositiveCoarseDirections) {
  const ConeSearchOptions o;
  // The coarse fan alone sees no cone: its minimum 0.012 at 90.5 is below the margin.
  const std::vector<double> fan = coarse_fan(o);
  std::vector<double> w;
  for (double t : fan) w.push_back(narrow_cone(t));
  EXPECT_TRUE(bracketed_cones(fan, w).empty());
  for (double v : w) EXPECT_GT(v, 0);
  const ConeSearchResult r = search_cones(narrow_cone, o);
  EXPECT_TRUE(r.done);
  expect_edges(r, {{97, 103}}, o.edge_tolerance_deg);
  EXPECT_LE(r.theta_deg.size(), 17u);
  EXPECT_LE(r.rounds, 3);
  // Without the near-zero search (margin 0) the cone stays hidden.
  ConeSearchOptions blind = o;
  blind.margin = 0;
  const ConeSearchResult b = search_cones(narrow_cone, blind);
  EXPECT_TRUE(b.cones.empty());
  EXPECT_EQ(b.theta_deg.size(), 12u);
}

TEST(ConeSearch, ConeThroughZeroWraps) {
  const ConeSearchOptions o;
  const ConeSearchResult r = search_cones(wrapping_cone, o);
  EXPECT_TRUE(r.done);
  expect_edges(r, {{325, 15}}, o.edge_tolerance_deg);
  EXPECT_LE(r.theta_deg.size(), 16u);
}

TEST(ConeSearch, SharpEdgesFallBackToBisection) {
  for (double tol : {1.0, 0.25}) {
    ConeSearchOptions o;
    o.edge_tolerance_deg = tol;
    const ConeSearchResult r = search_cones(sharp_cone, o, 8);
    EXPECT_TRUE(r.done) << tol;
    expect_edges(r, {{183, 217}}, tol);
    EXPECT_LE(r.rounds, 8) << tol;
  }
}

TEST(ConeSearch, StableEnvelopesEndAfterRoundZeroOrTheMinimum) {
  const ConeSearchOptions o;
  const ConeSearchResult high = search_cones(stable_high, o);
  EXPECT_TRUE(high.done);
  EXPECT_TRUE(high.cones.empty());
  EXPECT_EQ(high.theta_deg.size(), 12u);
  EXPECT_EQ(high.rounds, 1);
  const ConeSearchResult low = search_cones(stable_low, o);
  EXPECT_TRUE(low.done);
  EXPECT_TRUE(low.cones.empty());
  EXPECT_LE(low.theta_deg.size(), 14u);  // the minimum's vertex (13 at this commit)
  double best = 360;
  for (double t : low.theta_deg) best = std::min(best, sep(t, 100));
  EXPECT_LT(best, o.edge_tolerance_deg);
}

TEST(ConeSearch, NewDirectionsAreOnTheGridDistinctAndPrintExactly) {
  ConeSearchOptions o;
  o.edge_tolerance_deg = 0.3;
  std::vector<double> th, w;
  std::set<double> seen;
  for (int round = 0; round < 8; ++round) {
    const std::vector<double> next = next_directions(th, w, o);
    if (next.empty()) break;
    for (size_t k = 0; k < next.size(); ++k) {
      if (k > 0) {
        EXPECT_LT(next[k - 1], next[k]);
      }
      EXPECT_GE(next[k], 0);
      EXPECT_LT(next[k], 360);
      EXPECT_TRUE(seen.insert(next[k]).second) << next[k];
      char buf[64];
      std::snprintf(buf, sizeof buf, "%g", next[k]);
      EXPECT_EQ(std::stod(buf), next[k]);
      th.push_back(next[k]), w.push_back(two_cones(next[k]));
    }
  }
  EXPECT_TRUE(next_directions(th, w, o).empty());
}

TEST(ConeSearch, RefusesBadInputsAndOptions) {
  const ConeSearchOptions o;
  EXPECT_THROW(next_directions({0, 90, 180}, {1, 1}, o), std::invalid_argument);
  EXPECT_THROW(next_directions({0, 90, 180, 360}, {1, 1, 1, 1}, o), std::invalid_argument);  // 0 twice
  EXPECT_THROW(next_directions({0, 90, NAN}, {1, 1, 1}, o), std::invalid_argument);
  ConeSearchOptions bad = o;
  bad.edge_tolerance_deg = 0;
  EXPECT_THROW(next_directions({}, {}, bad), std::invalid_argument);
  bad = o, bad.margin = -1;
  EXPECT_THROW(next_directions({}, {}, bad), std::invalid_argument);
  bad = o, bad.coarse_count = 2;
  EXPECT_THROW(coarse_fan(bad), std::invalid_argument);
}

// ---- w2env --next-directions ----

namespace {

class ConeSearchTool : public labtest::ScratchSuite<ConeSearchTool> {
 protected:
  static void SetUpTestSuite() { make_dir("cones"); }
  // A probe of direction theta whose strain makes W2n = w: the Rendulic
  // strain at the angle acos(w) from the stress increment.
  static std::string write_probe(double theta, double w) {
    ProbeResult p;
    p.source = "synthetic";
    p.theta_deg = theta;
    p.magnitude = 5e3;
    p.friction_deg = 35;
    p.initial_stress = {100e3, 0, 0, 0, 100e3, 0, 0, 0, 150e3};
    p.dsigma = probe_increment(rad(theta), p.magnitude);
    const double psi = rad(theta) + std::acos(w);
    p.dstrain = {};
    p.dstrain[0] = p.dstrain[4] = 1e-4 * std::cos(psi) / std::sqrt(2.0);
    p.dstrain[8] = 1e-4 * std::sin(psi);
    p.converged = true;
    char name[64];
    std::snprintf(name, sizeof name, "p%g.h5", theta);
    State s = labtest::spheres({{0, 0, 0}}, {1e-3}, 2e-3);
    ProbeRecord rec{p, 142e3, 1.0, 1e-5, 5e-6};
    write_state(path(name), s, Provenance{"test", "", {}, 1, std::nullopt}, [&](H5Writer& h) { write_probe_attributes(h, rec); });
    return path(name);
  }
  static std::string read_text(const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
};

}  // namespace

TEST_F(ConeSearchTool, WritesTheNextRoundAndTheBracketsUntilDone) {
  const ConeSearchOptions o;
  std::vector<double> th, w;
  std::string files;
  for (double t : coarse_fan(o)) th.push_back(t), w.push_back(single_cone(t)), files += " " + write_probe(t, w.back());
  const std::string next = path("next.txt"), env = path("env.h5");
  auto r = labtest::run(labtest::bin("w2env") + files + " --next-directions " + next + " --search-round 0 -o " + env);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The file: next_directions of the probes, one "%g" a line.
  const std::vector<double> expect = next_directions(th, w, o);
  ASSERT_EQ(expect.size(), 4u);
  std::string lines;
  for (double t : expect) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g\n", t);
    lines += buf;
  }
  EXPECT_EQ(read_text(next), lines);
  {
    H5Reader h(env);
    validate_against_schema(h, "w2env-v1");
    EXPECT_EQ(h.attr_int64("/", "cone_count"), 1);
    EXPECT_EQ(h.attr_int64("/", "next_direction_count"), 4);
    EXPECT_EQ(h.attr_int64("/", "search_done"), 0);
    EXPECT_EQ(h.attr_int64("/", "edges_resolved"), 0);
    EXPECT_EQ(h.attr_int64("/", "search_round"), 0);
    EXPECT_DOUBLE_EQ(h.attr_double("/", "edge_tolerance"), 1.0);
    EXPECT_DOUBLE_EQ(h.attr_double("/", "margin"), 0.05);
    const auto sb = h.read_doubles("/cones/start_bracket", {1, 2});
    const auto eb = h.read_doubles("/cones/end_bracket", {1, 2});
    EXPECT_NEAR(sb[0], 180.5, 1e-9); EXPECT_NEAR(sb[1], 210.5, 1e-9);
    EXPECT_NEAR(eb[0], 240.5, 1e-9); EXPECT_NEAR(eb[1], 210.5, 1e-9);
    const auto se = h.read_doubles("/cones/start_estimate", {1});
    EXPECT_GT(se[0], 180.5); EXPECT_LT(se[0], 210.5);
  }
  // Round 1: the file's directions probed; the search is done, the edges
  // bracketed to 1 deg, the file empty.
  for (double t : expect) files += " " + write_probe(t, single_cone(t));
  r = labtest::run(labtest::bin("w2env") + files + " --next-directions " + next + " --search-round 1 -o " + env);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(next));
  EXPECT_EQ(fs::file_size(next), 0u);
  H5Reader h(env);
  EXPECT_EQ(h.attr_int64("/", "probe_count"), 16);
  EXPECT_EQ(h.attr_int64("/", "search_done"), 1);
  EXPECT_EQ(h.attr_int64("/", "edges_resolved"), 1);
  const auto sb = h.read_doubles("/cones/start_bracket", {1, 2});
  const auto eb = h.read_doubles("/cones/end_bracket", {1, 2});
  EXPECT_LE(sb[0], 198); EXPECT_GE(sb[1], 198); EXPECT_LE(sb[1] - sb[0], 1.0);
  EXPECT_GE(eb[0], 222); EXPECT_LE(eb[1], 222); EXPECT_LE(eb[0] - eb[1], 1.0);
  EXPECT_NEAR(h.read_doubles("/cones/start_estimate", {1})[0], 198, 0.1);
  EXPECT_NEAR(h.read_doubles("/cones/end_estimate", {1})[0], 222, 0.1);
  // Without --next-directions: brackets, no search attributes.
  ASSERT_EQ(labtest::run(labtest::bin("w2env") + files + " -o " + path("plain.h5")).exit_code, 0);
  H5Reader plain(path("plain.h5"));
  EXPECT_TRUE(plain.has_attr("/", "cone_count"));
  EXPECT_FALSE(plain.has_attr("/", "search_done"));
  validate_against_schema(plain, "w2env-v1");
}

TEST_F(ConeSearchTool, RefusesBadSearchOptionsAndCreatesNothing) {
  std::string files;
  for (double t : {0.5, 120.5, 240.5}) files += " " + write_probe(t, 0.5);
  const std::string w2env = labtest::bin("w2env") + files;
  const std::string out = path("bad.h5"), next = path("bad.txt");
  for (const std::string& flags : std::vector<std::string>{std::string(" --next-directions ") + next + " --edge-tolerance 0", " --next-directions " + next + " --margin -0.1",
        " --next-directions " + next + " --edge-tolerance nan", " --edge-tolerance 2",  // needs --next-directions
        " --next-directions " + out, " --next-directions " + path("p0.5.h5")}) {
    const std::string before = read_text(path("p0.5.h5"));
    const auto r = labtest::run(w2env + flags + " -o " + out);
    EXPECT_EQ(r.exit_code, 2) << flags << ": " << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << flags << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << flags;
    EXPECT_FALSE(fs::exists(next)) << flags;
    EXPECT_EQ(read_text(path("p0.5.h5")), before) << flags;
  }
  // A failed analysis (an unreadable probe) leaves no directions file either.
  std::ofstream(path("junk.h5")) << "not hdf5";
  const auto r = labtest::run(w2env + " " + path("junk.h5") + " --next-directions " + next + " -o " + out);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_FALSE(fs::exists(next));
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}
