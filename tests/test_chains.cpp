// chains: particle stress (eq. 2.3), the Peters et al. (2005) force chains,
// contact statistics, alpha (eq. 2.4-2.5), the series analysis and the tool.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/constants.hpp"
#include "dem/sample_prep.hpp"
#include "io/h5.hpp"
#include "io/state_file.hpp"
#include "io/xdmf.hpp"
#include "micro/chain_series.hpp"
#include "micro/chain_snapshot.hpp"
#include "micro/chains_file.hpp"
#include "test_helpers.hpp"

using namespace lab;
using namespace lab::micro;
namespace fs = std::filesystem;

namespace {

constexpr double kR = 1e-3;      // m
constexpr double kGap = 1e-6;    // m, overlap of the hand-built contacts
constexpr double kForce = 0.5;   // N

// Adds a contact i < j with a compressive normal force of magnitude f along
// the line of centres (and an optional shear force), on i exerted by j.
void touch(State& s, int64_t i, int64_t j, double f, const Vec3& shear = {}) {
  if (i > j) std::swap(i, j);
  const Vec3 d = s.particles.position[j] - s.particles.position[i];
  const Vec3 n = (1.0 / norm(d)) * d;
  s.contacts.pair.push_back({i, j});
  s.contacts.normal_force.push_back(-f * n);
  s.contacts.shear_force.push_back(shear);
  s.contacts.shear_displacement.push_back({});
}

// Spheres of radius kR at the given centres plus `rattlers` free spheres far
// away (they lower <sigma_1> so that path ends, loaded by one contact, pass
// the sigma_1 threshold); walls far from everything.
State build(const std::vector<Vec3>& centres, int rattlers) {
  std::vector<Vec3> x = centres;
  for (int k = 0; k < rattlers; ++k) x.push_back({-40 * kR + 3 * kR * k, 40 * kR, 40 * kR});
  return labtest::spheres(x, std::vector<double>(x.size(), kR), 100 * kR);
}

// A path of touching spheres: each step of length 2r - gap along the given directions.
std::vector<Vec3> path(Vec3 start, const std::vector<Vec3>& steps) {
  std::vector<Vec3> x{start};
  for (const Vec3& d : steps) x.push_back(x.back() + (2 * kR - kGap) / norm(d) * d);
  return x;
}

Vec3 tilted(double deg) { return {std::sin(deg_to_rad(deg)), 0, std::cos(deg_to_rad(deg))}; }

Snapshot analyze(const State& s, double theta = 45, int64_t lmin = 3, double ratio = 1) {
  SnapshotOptions o;
  o.chains.theta_max_deg = theta;
  o.chains.min_length = lmin;
  o.chains.stress_ratio = ratio;
  return analyze_snapshot(s, o);
}

// Column with a kink at particle `kink_at`: the part above it turns by `deg`.
State kinked_column(int n, int kink_at, double deg, int rattlers) {
  std::vector<Vec3> steps;
  for (int k = 0; k + 1 < n; ++k) steps.push_back(k < kink_at ? Vec3{0, 0, 1} : tilted(deg));
  State s = build(path({0, 0, 0}, steps), rattlers);
  for (int k = 0; k + 1 < n; ++k) touch(s, k, k + 1, kForce);
  return s;
}

}  // namespace

// eq. 2.3 on one sphere with three contacts (one with a shear force), walls
// out of reach: every component against the hand-computed tensor
// -(1/V) sum f (x) (x^c - x^p), and tr(sigma) V = -sum f . l.
TEST(ChainsStress, HandBuiltContactsGiveTheAnalyticTensor) {
  const Vec3 up{0, 0, 2 * kR - kGap}, side{2 * kR - kGap, 0, 0};
  const Vec3 obl = (2 * kR - kGap) * Vec3{0.6, 0, -0.8};
  State s = build({{0, 0, 0}, up, side, obl}, 0);
  touch(s, 0, 1, 0.7);
  touch(s, 0, 2, 0.3);
  touch(s, 0, 3, 0.5, {1e-2, 2e-2, 0});  // shear on 0 from 3
  const ParticleStress ps = particle_stress(s);
  const double V = 4.0 / 3.0 * kPi * kR * kR * kR;
  const double arm = kR - kGap / 2;  // centre to contact point
  double want[9] = {};
  auto add = [&](const Vec3& f, const Vec3& l) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) want[3 * i + j] -= f[i] * l[j] / V;
  };
  add({0, 0, -0.7}, {0, 0, arm});
  add({-0.3, 0, 0}, {arm, 0, 0});
  add(-0.5 * Vec3{0.6, 0, -0.8} + Vec3{1e-2, 2e-2, 0}, arm * Vec3{0.6, 0, -0.8});
  double sum_fl = 0.7 * arm + 0.3 * arm + 0.5 * arm - dot(Vec3{1e-2, 2e-2, 0}, arm * Vec3{0.6, 0, -0.8});
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(ps.tensor[k], want[k], 1e-12 * std::abs(want[8])) << k;
  EXPECT_NEAR(ps.trace(0) * V, sum_fl, 1e-13);
  EXPECT_GT(ps.tensor[8], 0);  // squeezed along z: compression positive
  // Principal values of the symmetric part: sum = trace, sigma_1 >= sigma_2 >= sigma_3,
  // and the major direction is an eigenvector.
  EXPECT_NEAR(ps.principal[0] + ps.principal[1] + ps.principal[2], ps.trace(0), 1e-9 * ps.trace(0));
  EXPECT_GE(ps.principal[0], ps.principal[1]);
  EXPECT_GE(ps.principal[1], ps.principal[2]);
  const Vec3 d = ps.major(0);
  for (int i = 0; i < 3; ++i) {
    double sd = 0;
    for (int j = 0; j < 3; ++j) sd += 0.5 * (want[3 * i + j] + want[3 * j + i]) * d[j];
    EXPECT_NEAR(sd, ps.principal[0] * d[i], 1e-9 * ps.principal[0]);
  }
  // The partners get the reaction: sphere 1 (one contact, force +0.7 z on it,
  // branch -arm z) has sigma_zz = 0.7 arm / V.
  EXPECT_NEAR(ps.tensor[9 + 8], 0.7 * arm / V, 1e-12 * 0.7 * arm / V);
}

// A sphere pressed on the zmin wall: the wall law k = E r, F = k delta gives
// sigma_zz = E r delta (r - delta/2) / V, and nothing without --no-walls.
TEST(ChainsStress, WallContactsUseTheEngineWallLaw) {
  State s = labtest::spheres({{0, 0, -0.01 + kR - kGap}}, {kR}, 0.01);
  const double V = 4.0 / 3.0 * kPi * kR * kR * kR;
  const ParticleStress ps = particle_stress(s, true);
  EXPECT_NEAR(ps.tensor[8], s.material.young * kR * kGap * (kR - kGap / 2) / V, 1e-9 * ps.tensor[8]);
  EXPECT_EQ(particle_stress(s, false).tensor[8], 0.0);
}

// A straight column of equally loaded spheres along sigma_1 is one chain of
// the column's length.
TEST(ChainsPeters, StraightColumnIsOneChain) {
  for (int n : {3, 6, 9}) {
    const State s = kinked_column(n, n, 0, 2 * n);
    const Snapshot a = analyze(s);
    ASSERT_EQ(a.chain_count, 1) << n;
    EXPECT_EQ(a.chains.length[0], n);
    for (int k = 0; k < n; ++k) EXPECT_EQ(a.chains.chained[k], 1) << k;
    EXPECT_EQ(a.chains.chained_count(), static_cast<size_t>(n));
    // Members in path order along the column.
    std::vector<int64_t> m(a.chains.members.begin(), a.chains.members.end());
    if (m.front() != 0) std::reverse(m.begin(), m.end());
    for (int k = 0; k < n; ++k) EXPECT_EQ(m[k], k);
    EXPECT_EQ(a.all.populations.cc, n - 1);
    EXPECT_EQ(a.all.rattlers, 2 * n);
  }
}

TEST(ChainsPeters, ColumnOfTwoIsNoChain) {
  const Snapshot a = analyze(kinked_column(2, 2, 0, 4));
  EXPECT_EQ(a.chain_count, 0);
  EXPECT_EQ(a.chains.chained_count(), 0u);
  EXPECT_EQ(a.all.populations.nn, 1);
  // ... but L_min = 2 accepts it.
  EXPECT_EQ(analyze(kinked_column(2, 2, 0, 4), 45, 2).chain_count, 1);
}

// Kink of 60 deg at particle 3 of 7: the kinked particle's major direction
// bisects its contacts (30 deg from each). theta_max = 45 keeps one chain of 7;
// theta_max = 25 < 30 splits it into 0-1-2 and 4-5-6 and drops particle 3.
// A 120 deg kink folds the column back: both contacts of particle 3 lie on
// the same side of its major direction, so no chain passes through it.
TEST(ChainsPeters, BendingBeyondThetaMaxSplitsTheColumn) {
  const State s60 = kinked_column(7, 3, 60, 14);
  const Snapshot a = analyze(s60, 45);
  ASSERT_EQ(a.chain_count, 1);
  EXPECT_EQ(a.chains.length[0], 7);
  const Snapshot b = analyze(s60, 25);
  ASSERT_EQ(b.chain_count, 2);
  EXPECT_EQ(b.chains.length[0], 3);
  EXPECT_EQ(b.chains.length[1], 3);
  EXPECT_EQ(b.chains.chained[3], 0);
  EXPECT_EQ(b.chains.chained_count(), 6u);

  const Snapshot c = analyze(kinked_column(7, 3, 120, 14), 45);
  ASSERT_EQ(c.chain_count, 2);
  EXPECT_NE(c.chains.chain_id[2], c.chains.chain_id[4]);
  EXPECT_EQ(c.chains.chained_count(), 7u);
}

// The chains file draws the chains as tubes: /chains/links holds the
// consecutive members of each chain (the 60 deg kink at theta_max = 25 gives
// the two chains 0-1-2 and 4-5-6, four segments), /chains/link_chain their
// chain, and the .xmf has a second temporal collection with one 2-node
// Polyline grid on the particle centres referencing them.
TEST(ChainsFile, ChainsAreWrittenAsPolylineSegments) {
  const State s = kinked_column(7, 3, 60, 14);
  SnapshotOptions o;
  o.chains.theta_max_deg = 25;
  const Snapshot a = analyze_snapshot(s, o);
  ASSERT_EQ(a.chain_count, 2);
  const std::string path = labtest::temp_path("chains-links", "c.h5");
  write_chains(path, {"in.h5"}, {s}, {a}, analyze_series({s}, {a}, o), o, Provenance{"chains", "chains in.h5", {}, 1, {}});
  std::set<std::pair<int64_t, int64_t>> got;
  std::vector<int64_t> pair, chain;
  {
    H5Reader r(path);
    pair = r.read_int64("/chains/links");
    chain = r.read_int64("/chains/link_chain");
  }
  ASSERT_EQ(pair.size(), 8u);
  ASSERT_EQ(chain.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    const int64_t i = std::min(pair[2 * k], pair[2 * k + 1]), j = std::max(pair[2 * k], pair[2 * k + 1]);
    got.insert({i, j});
    EXPECT_EQ(chain[k], a.chains.chain_id[i]) << k;  // the segment's chain is its members'
    EXPECT_EQ(chain[k], a.chains.chain_id[j]) << k;
  }
  EXPECT_EQ(got, (std::set<std::pair<int64_t, int64_t>>{{0, 1}, {1, 2}, {4, 5}, {5, 6}}));
  std::stringstream xmf;
  xmf << std::ifstream(xdmf_path(path)).rdbuf();
  const std::string t = xmf.str();
  EXPECT_NE(t.find("<Grid Name=\"chain_links\" GridType=\"Collection\" CollectionType=\"Temporal\">"), std::string::npos) << t;
  EXPECT_NE(t.find("<Topology TopologyType=\"Polyline\" NumberOfElements=\"4\" NodesPerElement=\"2\">\n"
                   "          <DataItem Dimensions=\"4 2\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">"
                   "chains-links-" + std::to_string(getpid()) + "-c.h5:/chains/links</DataItem>"),
            std::string::npos) << t;
  EXPECT_NE(t.find("<Attribute Name=\"chain_id\" AttributeType=\"Scalar\" Center=\"Cell\">"), std::string::npos) << t;
  fs::remove(path);
  fs::remove(xdmf_path(path));
}

// Y-shaped cluster: trunk 0-1-2 along z, two branches 2-3-5 and 2-4-6 at
// +-30 deg. Every particle can belong to a chain (7 chained), one pass of the
// algorithm gives one chain of 5 (the other branch, 2 particles, is too
// short). A side particle touching 1 makes one nc contact.
TEST(ChainsPeters, BranchedClusterHasMoreChainedParticlesThanItsLongestChain) {
  const double l = 2 * kR - kGap;
  std::vector<Vec3> x = path({0, 0, 0}, {{0, 0, 1}, {0, 0, 1}});
  const Vec3 u1 = tilted(30), u2 = tilted(-30);
  x.push_back(x[2] + l * u1);
  x.push_back(x[2] + l * u2);
  x.push_back(x[3] + l * u1);
  x.push_back(x[4] + l * u2);
  x.push_back(x[1] + Vec3{l, 0, 0});  // 7: side particle
  State s = build(x, 25);
  const double g = kForce / (2 * std::cos(kPi / 6));  // vertical balance at 2
  touch(s, 0, 1, kForce);
  touch(s, 1, 2, kForce);
  touch(s, 2, 3, g);
  touch(s, 2, 4, g);
  touch(s, 3, 5, g);
  touch(s, 4, 6, g);
  touch(s, 1, 7, 0.01 * kForce);
  const Snapshot a = analyze(s);
  EXPECT_EQ(a.chains.chained_count(), 7u);
  for (int k = 0; k < 7; ++k) EXPECT_EQ(a.chains.chained[k], 1) << k;
  EXPECT_EQ(a.chains.chained[7], 0);
  ASSERT_EQ(a.chain_count, 1);
  EXPECT_EQ(a.chains.length[0], 5);
  EXPECT_GT(static_cast<int64_t>(a.chains.chained_count()), a.chains.length[0]);
  EXPECT_EQ(a.all.populations.cc, 6);
  EXPECT_EQ(a.all.populations.nc, 1);
  EXPECT_EQ(a.all.populations.nn, 0);
  EXPECT_EQ(a.all.rattlers, 25);
  // Z_c of the chained particles: (1+3+3+2+2+1+1) / 7.
  EXPECT_NEAR(a.all.mean_coordination_chained, 13.0 / 7.0, 1e-15);
}

namespace {

// One small jammed packing shared by the tests below (gen-sample's library
// path: 400 spheres, r_max/r_min = 3.5, 20 kPa, F_unb < 2e-2).
class ChainsPacking : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    SampleSpec spec;
    spec.count = 400;
    spec.funb = 2e-2;
    spec.seed = 3;
    state_ = new State(make_cloud(spec));
    ASSERT_TRUE(prepare_sample(*state_, spec, RunOptions{}));
    dir_ = new fs::path(fs::temp_directory_path() / ("lab-chains-" + std::to_string(getpid())));
    fs::create_directories(*dir_);
    write_state(file("sample.h5"), *state_, Provenance{"test", "test", {}, 1, std::nullopt});
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete state_;
  }
  static std::string file(const std::string& name) { return (*dir_ / name).string(); }
  static State* state_;
  static fs::path* dir_;
};
State* ChainsPacking::state_ = nullptr;
fs::path* ChainsPacking::dir_ = nullptr;

int run(const std::string& cmd, std::string* err = nullptr) { return labtest::run_status(cmd, err); }

}  // namespace

// Sum over particles of tr(sigma^p) V^p / 3 is, for a packing in
// equilibrium, the virial of the wall forces: p' of eq. 2.5 equals the mean
// wall stress (up to the F_unb residual and the contact-point offsets).
TEST_F(ChainsPacking, ParticleStressesAverageToTheWallStress) {
  const Snapshot a = analyze(*state_);
  const auto sw = wall_stress(state_->walls);
  const double p_wall = (sw[0] + sw[4] + sw[8]) / 3;
  EXPECT_NEAR(a.alpha.p_all, p_wall, 0.005 * p_wall);  // measured: 2e-4
  // alpha with every particle fine is 1 - n times p'/p' ... = (1-n) V / V_solid = 1.
  SnapshotOptions o;
  o.fine_radius = 1.0;
  EXPECT_NEAR(analyze_snapshot(*state_, o).alpha.alpha, 1.0, 1e-12);
  // Fine particles carry less than their share (sec. 2.2.3): alpha < 1.
  EXPECT_LT(a.alpha.alpha, 1.0);
  EXPECT_GT(a.alpha.alpha, 0.0);
}

// Fig. 3.4: the number of chained particles increases with theta_max,
// decreases with L_min and with the stress threshold.
TEST_F(ChainsPacking, ThresholdsMoveTheCountAsFig34) {
  auto count = [&](double th, int64_t l, double ratio) { return analyze(*state_, th, l, ratio).chains.chained_count(); };
  EXPECT_LT(count(30, 3, 1), count(45, 3, 1));
  EXPECT_LT(count(45, 3, 1), count(60, 3, 1));
  EXPECT_GT(count(45, 2, 1), count(45, 3, 1));
  EXPECT_GT(count(45, 3, 1), count(45, 5, 1));
  EXPECT_GT(count(45, 3, 0.5), count(45, 3, 1));
  EXPECT_GT(count(45, 3, 1), count(45, 3, 2));
  const Snapshot a = analyze(*state_);
  // A jammed packing at the default thresholds: a minority of chained
  // particles (the thesis reports 23-31 %), chains of >= 3 contacting members.
  EXPECT_GT(a.all.chained_fraction, 0.1);
  EXPECT_LT(a.all.chained_fraction, 0.45);
  for (int64_t k = 0; k < a.chain_count; ++k) {
    EXPECT_GE(a.chains.length[k], 3);
    for (int64_t m = a.chains.offset[k]; m < a.chains.offset[k + 1]; ++m) {
      const int64_t p = a.chains.members[m];
      EXPECT_EQ(a.chains.chained[p], 1);
      EXPECT_EQ(a.chains.chain_id[p], k);
      if (m + 1 < a.chains.offset[k + 1]) {
        const int64_t q = a.chains.members[m + 1];
        bool touching = false;
        for (const auto& pr : state_->contacts.pair) touching |= (pr[0] == std::min(p, q) && pr[1] == std::max(p, q));
        EXPECT_TRUE(touching) << p << " " << q;
      }
    }
  }
  // Populations add up; sliding fraction is the share of contacts with I_p > 0.9.
  EXPECT_EQ(a.all.populations.cc + a.all.populations.nc + a.all.populations.nn,
            static_cast<int64_t>(state_->contacts.size()));
  int64_t near = 0;
  for (double ip : a.sliding_index) near += ip > 0.9;
  EXPECT_DOUBLE_EQ(a.all.sliding_fraction_0_9, static_cast<double>(near) / state_->contacts.size());
}

// The tool: output contract, schema validation on read-back, XDMF, time order,
// control box, and the error contract.
TEST_F(ChainsPacking, ToolWritesTheOutputContract) {
  State later = *state_;
  later.time += 0.01;
  write_state(file("later.h5"), later, Provenance{"test", "test", {}, 1, std::nullopt});
  const std::string out = file("chains.h5");
  std::string err;
  ASSERT_EQ(run(labtest::bin("chains") + " " + file("sample.h5") + " " + file("later.h5") +
                    " --box -1,1,-1,1,-1,1 -o " + out, &err), 0) << err;
  const SphereSample sp = read_spheres(out, 1);  // validates against chains-v1
  EXPECT_EQ(sp.chained.size(), state_->particles.size());
  H5Reader r(out);
  EXPECT_EQ(r.type("/particles/chained").name(), "uint8");
  EXPECT_EQ(r.shape("/particles/stress"), (std::vector<size_t>{400, 3, 3}));
  EXPECT_EQ(r.attr_string("/particles/stress", "unit"), "Pa");
  const Snapshot a = analyze(*state_);
  EXPECT_EQ(r.attr_double("/", "chained_fraction"), a.all.chained_fraction);
  EXPECT_EQ(r.attr_int64("/", "chain_count"), a.chain_count);
  EXPECT_EQ(r.attr_double("/", "mean_chain_length"), a.mean_chain_length);
  EXPECT_EQ(r.attr_double("/", "rattler_fraction"), a.all.rattler_fraction);
  EXPECT_EQ(r.attr_double("/", "sliding_fraction_0_9"), a.all.sliding_fraction_0_9);
  EXPECT_EQ(r.read_int64("/chains/length").size(), static_cast<size_t>(a.chain_count));
  EXPECT_EQ(r.read_doubles("/series/time"), (std::vector<double>{state_->time, later.time}));
  EXPECT_EQ(r.attr_int64("/", "box_particles"), 400);  // the box holds the whole sample
  EXPECT_EQ(r.attr_int64("/", "box_n_cc"), a.all.populations.cc);
  EXPECT_EQ(r.read_int64("/series/n_died"), (std::vector<int64_t>{0, 0}));
  EXPECT_TRUE(r.has("/snapshots/0001/particles/chained"));
  std::ifstream x(xdmf_path(out));
  std::stringstream xs;
  xs << x.rdbuf();
  EXPECT_NE(xs.str().find("chains.h5:/snapshots/0001/particles/chain_id"), std::string::npos);
  EXPECT_NE(xs.str().find("CollectionType=\"Temporal\""), std::string::npos);

  // Bad input: one error line, non-zero exit, nothing written.
  const std::string bad = file("bad.h5");
  EXPECT_NE(run(labtest::bin("chains") + " " + file("later.h5") + " " + file("sample.h5") + " -o " + bad, &err), 0);
  EXPECT_EQ(err.rfind("error: ", 0), 0u) << err;
  EXPECT_NE(err.find("time order"), std::string::npos) << err;
  { std::ofstream junk(file("junk.h5")); junk << "not hdf5"; }
  EXPECT_NE(run(labtest::bin("chains") + " " + file("junk.h5") + " -o " + bad, &err), 0);
  EXPECT_EQ(err.rfind("error: ", 0), 0u) << err;
  EXPECT_FALSE(fs::exists(bad));
  EXPECT_FALSE(fs::exists(xdmf_path(bad)));
  EXPECT_EQ(run(labtest::bin("chains") + " --help"), 0);
}

namespace {

// Three straight columns of 5 (A: particles 0-4, B: 5-9, C: 10-14) along z,
// 20 rattlers. Each column's top group (2,3,4) disappears at its own state:
// A loses contact 3-4 at state 1, B's top contact unloads to 1 % at state 2,
// C's top particle swings to 75 deg with 70 % of the force at state 3 (the
// middle particle's major direction turns by 21 deg, so contact 3-4 is 54 deg
// off it: misaligned; the top particle keeps sigma_1 = 0.35 of an interior
// one, above the threshold: not unloaded; still touching).
struct Sequence {
  std::vector<State> states;
  std::vector<Snapshot> snaps;
  SnapshotOptions options;
};

State columns(int stage) {
  std::vector<Vec3> x;
  for (int col = 0; col < 3; ++col) {
    const std::vector<Vec3> c = path({10 * kR * col, 0, 0}, {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
    x.insert(x.end(), c.begin(), c.end());
  }
  if (stage >= 1) x[4] = x[4] + Vec3{0, 0, 0.5 * kR};  // A: top particle lifted off
  if (stage >= 3) x[14] = x[13] + (2 * kR - kGap) * tilted(75);
  State s = build(x, 20);
  for (int col = 0; col < 3; ++col)
    for (int k = 0; k < 4; ++k) {
      const int64_t i = 5 * col + k;
      if (col == 0 && k == 3 && stage >= 1) continue;
      double f = kForce;
      if (col == 1 && k == 3 && stage >= 2) f = 0.01 * kForce;
      if (col == 2 && k == 3 && stage >= 3) f = 0.7 * kForce;
      touch(s, i, i + 1, f);
    }
  s.time = std::vector<double>{0, 0.1, 0.25, 0.45}[stage];
  if (stage == 2) s.particles.velocity[7] = {0, 0, 0.1};
  return s;
}

Sequence sequence() {
  Sequence q;
  for (int stage = 0; stage < 4; ++stage) {
    q.states.push_back(columns(stage));
    q.snaps.push_back(analyze_snapshot(q.states.back(), q.options));
  }
  return q;
}

}  // namespace

TEST(ChainsSeries, SyntheticSequenceReportsCausesAndTimes) {
  const Sequence q = sequence();
  const Series se = analyze_series(q.states, q.snaps, q.options);
  ASSERT_EQ(se.count, 4u);
  EXPECT_EQ(se.group_count, (std::vector<int64_t>{9, 8, 7, 6}));
  // One disappearance per column, at the state where it happens.
  ASSERT_EQ(se.event_group.size(), 3u);
  std::map<int64_t, size_t> by_middle;  // middle particle id -> event
  for (size_t e = 0; e < 3; ++e) by_middle[se.group_ids[se.event_group[e]][1]] = e;
  ASSERT_EQ(by_middle.size(), 3u);
  const size_t a = by_middle.at(3), b = by_middle.at(8), c = by_middle.at(13);
  EXPECT_EQ(se.group_ids[se.event_group[a]], (std::array<int64_t, 3>{2, 3, 4}));
  EXPECT_EQ(se.event_state[a], 1);
  EXPECT_DOUBLE_EQ(se.event_time[a], 0.1);
  EXPECT_EQ(se.event_primary[a], kContactLoss);
  EXPECT_TRUE(se.event_cause[a] & kContactLoss);
  EXPECT_EQ(se.event_state[b], 2);
  EXPECT_DOUBLE_EQ(se.event_time[b], 0.25);
  EXPECT_EQ(se.event_cause[b], kUnloading);  // contact kept, still aligned
  EXPECT_EQ(se.event_state[c], 3);
  EXPECT_DOUBLE_EQ(se.event_time[c], 0.45);
  EXPECT_EQ(se.event_cause[c], kMisalignment);  // contact kept, loaded
  EXPECT_EQ(se.disappeared, (std::vector<int64_t>{0, 1, 1, 1}));
  // Fig. 5.14: groups present at state 0 that will disappear: one per cause.
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(se.future_cause_fraction[k], 1.0 / 3, 1e-15);
  EXPECT_EQ(se.future_cause_fraction[3 * 2 + 2], 1.0);
  // Renewal against state 0: each top particle leaves the chains in turn.
  EXPECT_EQ(se.n_died, (std::vector<int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(se.n_born, (std::vector<int64_t>{0, 0, 0, 0}));
  EXPECT_EQ(se.n_chained, (std::vector<int64_t>{15, 14, 13, 12}));
  // Lifespans (time chained without a break from state 0) and detachment.
  EXPECT_EQ(se.lifespan_time[4], 0.0);
  EXPECT_EQ(se.lifespan_time[9], 0.1);
  EXPECT_EQ(se.lifespan_time[14], 0.25);
  EXPECT_EQ(se.lifespan_time[0], 0.45);
  EXPECT_TRUE(std::isnan(se.lifespan_time[20]));  // a rattler: never chained
  EXPECT_EQ(se.detachment_time[4], 0.1);
  EXPECT_EQ(se.detachment_state[4], 1);
  EXPECT_EQ(se.detachment_time[20], 0.0);
  EXPECT_EQ(se.detachment_state[9], -1);
  // eq. 4.7-4.8 at state 0: lifespan 1 for all; life expectancy 0 for A's top
  // group (last seen at state 0), (0.1 - 0)/0.45 for B's, (0.25 - 0)/0.45 for C's,
  // 1 for the six others: density on 10 bins of [0, 1] (bin width 0.1).
  const auto& pe = se.life_expectancy_pdf;
  EXPECT_NEAR(pe[0], 1.0 / 9 / 0.1, 1e-12);      // 0
  EXPECT_NEAR(pe[2], 1.0 / 9 / 0.1, 1e-12);      // 0.222
  EXPECT_NEAR(pe[5], 1.0 / 9 / 0.1, 1e-12);      // 0.556
  EXPECT_NEAR(pe[9], 6.0 / 9 / 0.1, 1e-12);      // 1
  EXPECT_NEAR(se.lifespan_pdf[9], 1.0 / 0.1, 1e-12);
  // Bending: C's top group turns by 75 deg between states 2 and 3; the mean
  // over the 7 groups of state 2 is (75 deg / 7) / 0.2 s.
  EXPECT_NEAR(se.mean_bending_rate[3], deg_to_rad(75) / 7 / 0.2, 1e-9);
  EXPECT_NEAR(se.mean_bending_rate[1], 0.0, 1e-12);
  // Kinetic energy per particle: one particle of mass rho 4/3 pi r^3 at 0.1 m/s among 35.
  const double m = 3000 * 4.0 / 3.0 * kPi * kR * kR * kR;
  EXPECT_NEAR(q.snaps[2].all.mean_kinetic_energy, 0.5 * m * 0.01 / 35, 1e-18);
}

// The control box counts only what is inside it: particles by centre,
// contacts by contact point; the two halves of the sample add up to the whole.
TEST_F(ChainsPacking, ControlBoxRestrictsTheCounts) {
  const auto& w = state_->walls.position;
  const double zmid = 0.5 * (w[4] + w[5]);
  ControlBox lower{true, {w[0], w[2], w[4]}, {w[1], w[3], zmid}};
  ControlBox upper{true, {w[0], w[2], std::nextafter(zmid, 1e300)}, {w[1], w[3], w[5]}};
  const Snapshot a = analyze(*state_);
  const RegionStats lo = region_stats(*state_, a, lower), hi = region_stats(*state_, a, upper);
  int64_t below = 0;
  for (const Vec3& x : state_->particles.position) below += x.z <= zmid;
  EXPECT_EQ(lo.particles, below);
  EXPECT_GT(lo.particles, 100);
  EXPECT_GT(hi.particles, 100);
  EXPECT_EQ(lo.particles + hi.particles, a.all.particles);
  EXPECT_EQ(lo.chained + hi.chained, a.all.chained);
  EXPECT_EQ(lo.rattlers + hi.rattlers, a.all.rattlers);
  EXPECT_EQ(lo.populations.cc + hi.populations.cc, a.all.populations.cc);
  EXPECT_EQ(lo.populations.nc + hi.populations.nc, a.all.populations.nc);
  EXPECT_EQ(lo.populations.nn + hi.populations.nn, a.all.populations.nn);
  EXPECT_EQ(lo.contacts + hi.contacts, static_cast<int64_t>(state_->contacts.size()));
  EXPECT_NEAR(lo.mean_kinetic_energy * lo.particles + hi.mean_kinetic_energy * hi.particles,
              a.all.mean_kinetic_energy * a.all.particles, 1e-12 * a.all.mean_kinetic_energy * a.all.particles + 1e-300);
}

// autocorr on a chains file: the chained and free phases partition the
// particles, so their volume fractions add up to that of all particles (each
// C(0) has a 95 % half-width of width/8 = 0.0025; DEM overlaps are ~1e-3 of
// a radius and negligible).
TEST_F(ChainsPacking, AutocorrPhasesOfAChainsFile) {
  const std::string chains = file("for-autocorr.h5");
  std::string err;
  ASSERT_EQ(run(labtest::bin("chains") + " " + file("sample.h5") + " --quiet -o " + chains, &err), 0) << err;
  double vf[3];
  const char* phases[3] = {"chained", "free", "all"};
  for (int k = 0; k < 3; ++k) {
    const std::string out = file(std::string("ac-") + phases[k] + ".h5");
    ASSERT_EQ(run(labtest::bin("autocorr") + " " + chains + " --phase " + phases[k] +
                      " --width 0.02 --h-count 8 --slope-samples 20000 --quiet -o " + out, &err), 0) << err;
    H5Reader r(out);
    vf[k] = r.attr_double("/", "volume_fraction");
    EXPECT_EQ(r.attr_string("/", "phase"), phases[k]);
    EXPECT_EQ(r.read_doubles("/axis_z/c_normalized").size(), 9u);
  }
  EXPECT_NEAR(vf[0] + vf[1], vf[2], 0.01);
  EXPECT_GT(vf[0], 0.05);
  EXPECT_GT(vf[2], 0.4);  // solid fraction of a loose packing (e ~ 0.8): ~0.55
  EXPECT_NE(run(labtest::bin("autocorr") + " " + chains + " --snapshot 1 -o " + file("ac-bad.h5"), &err), 0);
  EXPECT_NE(err.find("snapshot 1 out of range"), std::string::npos) << err;
}
