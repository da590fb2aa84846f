// Transport on pore networks (lib/transport, tools/transport): the
// propagation rule of eq. 3.14-3.15 on a hand-built network (expected
// choices, stops at narrow constrictions, D_true / D_short / tortuosity of
// eq. 3.16 by hand), percolation at r = 0 on a packing, pressure maps, and
// the file contract.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "geom/pore_network.hpp"
#include "geom/regular_triangulation.hpp"
#include "io/h5.hpp"
#include "io/schema.hpp"
#include "io/state_file.hpp"
#include "geom_helpers.hpp"
#include "test_helpers.hpp"
#include "transport/network_file.hpp"
#include "transport/propagation.hpp"
#include "transport/transport_run.hpp"

using namespace lab;
using namespace lab::transport;
namespace fs = std::filesystem;

namespace {

// x0 (0,0,0) - x1 (1,0,0) - x2 (1.5,1,0) - x3 (2,0,0) - x4 (3,0,0) -> exit at (4,0,0).
// Constrictions: 0-1 R 0.5, 1-2 R 0.6, 1-3 R 0.3, 2-3 R 0.4, 3-4 R 0.25; exit R 0.5.
// Linear pressure p = -x: from 1 the drag weights |dp|/l R^2 are
// 1-2: 0.5/sqrt(1.25) * 0.36 = 0.161 and 1-3: 1 * 0.09 = 0.09, so 2 wins;
// from 2 the only downstream neighbour is 3 (0.5/sqrt(1.25) * 0.16 = 0.072),
// but upstream 1 has the larger weight 0.161 (matters for the literal rule).
Network hand_network() {
  Network n;
  n.r_mean = 1.0;
  n.position = {{0, 0, 0}, {1, 0, 0}, {1.5, 1, 0}, {2, 0, 0}, {3, 0, 0}};
  n.power_center = n.position;
  n.pair = {{0, 1}, {1, 2}, {1, 3}, {2, 3}, {3, 4}};
  n.radius = {0.5, 0.6, 0.3, 0.4, 0.25};
  n.exit_pore = {4};
  n.exit_radius = {0.5};
  n.exit_position = {{4, 0, 0}};
  n.exit_power_position = n.exit_position;
  return n;
}

int run(const std::string& cmd) { return labtest::run_status(cmd); }
std::string tmp(const std::string& name) { return labtest::temp_path("lab-transport", name); }
using labtest::expect_error;

// Non-overlapping polydisperse spheres in [-L/2, L/2]^3.
void random_packing(int n, double L, unsigned seed, std::vector<Vec3>& x, std::vector<double>& r) {
  labtest::Cloud c = labtest::random_packing(n, -0.5 * L, 0.5 * L, 0.03 * L, 0.06 * L, seed);
  x = std::move(c.x);
  r = std::move(c.r);
}

// The network of a random packing as porenet builds it (core 0.8).
Network packing_network(bool power_nodes, unsigned seed) {
  std::vector<Vec3> x;
  std::vector<double> r;
  random_packing(500, 1.0, seed, x, r);
  const auto t = geom::build_regular_triangulation(x, r);
  const auto g = geom::pore_geometry(t, x, r);
  const auto pn = geom::select_network(t, g, geom::core_box({-0.5, 0.5, -0.5, 0.5, -0.5, 0.5}, 0.8));
  Network n;
  double rm = 0;
  for (double v : r) rm += v;
  n.r_mean = rm / r.size();
  n.power_center = pn.power_center;
  n.position = power_nodes ? pn.power_center : pn.center;
  n.pair = pn.pair;
  n.radius = pn.c_radius;
  n.exit_pore = pn.exit_pore;
  n.exit_radius = pn.exit_radius;
  n.exit_power_position = pn.exit_power_position;
  n.exit_position = power_nodes ? pn.exit_power_position : pn.exit_position;
  return n;
}

}  // namespace

TEST(Transport, HandBuiltNetworkPicksTheLargestDrag) {
  const Network n = hand_network();
  const PressureMap p = linear_pressure(n, 0.0, 1.0);
  EXPECT_DOUBLE_EQ(p.pore[3], -2.0);
  EXPECT_DOUBLE_EQ(p.exit[0], -4.0);
  const Moves m = build_moves(n, p, Rule::Accessible);
  EXPECT_EQ(next_move(m, 0, 0.0), 1);
  EXPECT_EQ(next_move(m, 1, 0.0), 2);   // 0.161 > 0.09
  EXPECT_EQ(next_move(m, 1, 0.59), 2);
  EXPECT_EQ(next_move(m, 1, 0.6), kNoMove);  // R > r is strict; 1-3 (0.3) too narrow as well
  EXPECT_EQ(next_move(m, 2, 0.0), 3);   // never upstream, although 1 has the larger weight
  EXPECT_EQ(next_move(m, 4, 0.0), -1);  // exit 0
  const double s = std::sqrt(1.25);
  struct Case {
    double r;
    std::vector<int64_t> nodes;
    bool perc;
    double d_true, d_short;
  };
  const Case cases[] = {
      {0.0, {0, 1, 2, 3, 4}, true, 1 + 2 * s + 1, 3.0},
      {0.26, {0, 1, 2, 3}, false, 1 + 2 * s, 2.0},      // 3-4 (0.25) too narrow
      {0.45, {0, 1, 2}, false, 1 + s, std::sqrt(3.25)},  // 2-3 (0.4) too narrow
      {0.55, {0}, false, 0.0, 0.0},                       // 0-1 (0.5) too narrow
  };
  for (const Case& c : cases) {
    bool perc = false;
    EXPECT_EQ(path_from(m, 0, c.r, &perc), c.nodes) << "r " << c.r;
    EXPECT_EQ(perc, c.perc) << "r " << c.r;
    const Paths all = all_paths(n, m, c.r);
    EXPECT_EQ(all.end[0], c.nodes.back());
    EXPECT_EQ(all.steps[0], static_cast<int32_t>(c.nodes.size()) - 1);
    EXPECT_EQ(all.percolated[0], c.perc ? 1 : 0);
    EXPECT_NEAR(all.d_true[0], c.d_true, 1e-14);
    EXPECT_NEAR(all.d_short[0], c.d_short, 1e-14);
    EXPECT_NEAR(all.tortuosity[0], c.d_short > 0 ? c.d_true / c.d_short : 1.0, 1e-14);
    // every start agrees with the step-by-step path
    for (int64_t st = 0; st < 5; ++st) {
      bool pc = false;
      const auto nodes = path_from(m, st, c.r, &pc);
      double dt = 0;
      for (size_t k = 1; k < nodes.size(); ++k) dt += norm(n.position[nodes[k]] - n.position[nodes[k - 1]]);
      EXPECT_EQ(all.end[st], nodes.back());
      EXPECT_EQ(all.percolated[st], pc ? 1 : 0);
      EXPECT_NEAR(all.d_true[st], dt, 1e-14);
    }
  }
  // From 1 with r = 0.35: 1-3 is closed, 1 -> 2 -> 3, then 3-4 is closed.
  EXPECT_EQ(path_from(m, 1, 0.35), (std::vector<int64_t>{1, 2, 3}));
  // The means over the 5 starts at r = 0.55: only 1 -> 2 (R 0.6) moves.
  const PathMeans mm = means(all_paths(n, m, 0.55));
  EXPECT_NEAR(mm.d_true, s / 5, 1e-14);
  EXPECT_NEAR(mm.moving, 0.2, 1e-15);
  EXPECT_NEAR(mm.tortuosity, 1.0, 1e-15);
}

TEST(Transport, LiteralRuleStopsWhenTheBestDragIsUpstream) {
  const Network n = hand_network();
  const Moves m = build_moves(n, linear_pressure(n, 0.0, 1.0), Rule::Literal);
  // from 1 the largest |grad p| R^2 is upstream (to 0: 1 * 0.25): stop
  EXPECT_EQ(path_from(m, 0, 0.0), (std::vector<int64_t>{0, 1}));
  EXPECT_EQ(next_move(m, 2, 0.0), kNoMove);  // upstream 1 (0.161) beats 3 (0.072)
  EXPECT_EQ(next_move(m, 3, 0.0), kNoMove);  // upstream 1 (1 * 0.09) beats downstream 4 (1 * 0.0625)
  EXPECT_EQ(next_move(m, 4, 0.0), -1);       // the exit (1 * 0.25) beats 3 (0.0625)
}

TEST(Transport, PressureDirectionAndScale) {
  const Network n = hand_network();
  // Reversed flow: from 4 towards 0; nothing leaves (the only exit is upstream).
  const Moves back = build_moves(n, linear_pressure(n, 180.0, 1.0), Rule::Accessible);
  bool perc = true;
  EXPECT_EQ(path_from(back, 4, 0.0, &perc), (std::vector<int64_t>{4, 3, 1, 0}));
  EXPECT_FALSE(perc);
  // theta = 90: along z, all nodes at z = 0, no pressure drop, no move
  const Moves up = build_moves(n, linear_pressure(n, 90.0, 1.0), Rule::Accessible);
  for (int64_t i = 0; i < 5; ++i) EXPECT_EQ(next_move(up, i, 0.0), kNoMove);
  // the gradient magnitude scales every weight alike: same paths
  const Network pn = packing_network(true, 3);
  for (double th : {0.0, 37.0, 90.0}) {
    const Paths a = all_paths(pn, build_moves(pn, linear_pressure(pn, th, 1.0), Rule::Accessible), 0.1 * pn.r_mean);
    const Paths b = all_paths(pn, build_moves(pn, linear_pressure(pn, th, 1e4), Rule::Accessible), 0.1 * pn.r_mean);
    EXPECT_EQ(a.end, b.end);
  }
}

TEST(Transport, ZeroRadiusReachesTheBoundary) {
  // Nodes at the power centres: at each vertex of the power diagram the four
  // edges leave along the outward normals of the tetrahedron, which span
  // space positively, so a linear pressure always has a strictly downstream
  // neighbour and every r = 0 path ends by leaving the network (Fig. 3.16).
  const Network n = packing_network(true, 5);
  ASSERT_GT(n.pore_count(), 500u);
  for (double th : {0.0, 90.0, 225.0}) {
    const Paths p = all_paths(n, build_moves(n, linear_pressure(n, th, 1.0), Rule::Accessible), 0.0);
    const PathMeans mm = means(p);
    EXPECT_DOUBLE_EQ(mm.percolation, 1.0) << "theta " << th;
    EXPECT_GT(mm.d_short, 5 * n.r_mean);
    EXPECT_GE(mm.tortuosity, 1.0);
    // paths run downstream: x_end . e >= x_start . e
    const double t = deg_to_rad(th);
    const Vec3 e{std::cos(t), 0, std::sin(t)};
    for (size_t i = 0; i < n.pore_count(); ++i) EXPECT_GE(dot(n.position[p.end[i]] - n.position[i], e), 0.0);
  }
  // a move open at r is open at every smaller r: the fraction of pores a
  // particle can leave never grows with r
  const Moves m = build_moves(n, linear_pressure(n, 0.0, 1.0), Rule::Accessible);
  double prev = 1.0;
  for (double rr : {0.0, 0.1, 0.2, 0.3, 0.4, 0.6}) {
    const PathMeans mm = means(all_paths(n, m, rr * n.r_mean));
    EXPECT_LE(mm.moving, prev);
    prev = mm.moving;
  }
  EXPECT_LT(prev, 1.0);
  EXPECT_GT(means(all_paths(n, m, 0.0)).moving, 0.8);  // the others leave at once through an exit
}

TEST(Transport, SeepPressureByNearestPowerCentre) {
  // A seep file of the same triangulation: pressures at the power centres
  // (listed in another order) give exactly the linear map's paths.
  const Network n = packing_network(true, 7);
  const PressureMap lin = linear_pressure(n, 30.0, 2.0);
  std::vector<Vec3> sc;
  std::vector<double> sp;
  for (size_t i = n.pore_count(); i-- > 0;) {
    sc.push_back(n.power_center[i]);
    sp.push_back(lin.pore[i]);
  }
  // exits: pores beyond the core, also part of the seep triangulation
  for (size_t e = 0; e < n.exit_count(); ++e) {
    sc.push_back(n.exit_power_position[e]);
    sp.push_back(lin.exit[e]);
  }
  size_t exact = 0;
  const PressureMap sp_map = seep_pressure(n, sc, sp, &exact);
  EXPECT_EQ(exact, n.pore_count());
  EXPECT_EQ(sp_map.pore, lin.pore);
  EXPECT_EQ(sp_map.exit, lin.exit);
  EXPECT_THROW(seep_pressure(n, {}, {}), InputError);
}

TEST(Transport, ToolsEndToEnd) {
  // porenet -> transport on a small packing: schema-valid output, contract
  // datasets, means equal to the per-path arrays, sweep, and errors.
  std::vector<Vec3> x;
  std::vector<double> r;
  random_packing(400, 1e-2, 11, x, r);
  State s = labtest::spheres(x, r, 0.5e-2);
  const std::string in = tmp("state.h5"), net = tmp("net.h5"), out = tmp("tr.h5"), bad = tmp("bad.h5");
  write_state(in, s, Provenance{"test", "test", {}, 1, std::nullopt});
  ASSERT_EQ(run(labtest::bin("porenet") + " " + in + " -o " + net), 0);
  ASSERT_EQ(run(labtest::bin("transport") + " " + net + " --theta 90 --radii 0,0.2,0.4 --sweep 4 -o " + out), 0);
  {
    H5Reader h(out);
    validate_against_schema(h, "transport-v1");
    const auto radius = h.read_doubles("/mean/radius", {3});
    const double rm = h.attr_double("/", "r_mean");
    EXPECT_NEAR(radius[1], 0.2 * rm, 1e-15 * rm);
    const auto dt = h.read_doubles("/mean/d_true", {3});
    const auto ds = h.read_doubles("/mean/d_short", {3});
    const auto tt = h.read_doubles("/mean/tortuosity", {3});
    const auto perc = h.read_doubles("/mean/percolation", {3});
    const auto pdt = h.read_doubles("/paths/d_true");
    const size_t P = pdt.size() / 3;
    double sum = 0;
    for (size_t i = 0; i < P; ++i) sum += pdt[P + i];
    EXPECT_NEAR(dt[1], sum / P, 1e-12 * (dt[1] + rm));
    EXPECT_DOUBLE_EQ(perc[0], 1.0);  // power-centre nodes, r = 0
    EXPECT_GE(dt[0], ds[0]);
    EXPECT_GE(tt[0], 1.0);
    EXPECT_EQ(h.read_doubles("/sweep/d_short", {4, 3}).size(), 12u);
    // the sweep's theta = 90 row equals the main run
    EXPECT_NEAR(h.read_doubles("/sweep/d_short")[3 * 1 + 1], ds[1], 1e-12 * rm);
    // the 60 drawn paths (default --paths) at r = 0 with an .xmf of them
    EXPECT_EQ(h.attr_int64("/path_lines", "radius_index"), 0);
    EXPECT_EQ(h.read_int64("/path_lines/start").size(), 60u);
  }
  EXPECT_TRUE(fs::exists(xdmf_path(out)));
  ASSERT_EQ(run(labtest::bin("transport") + " " + net + " --theta 90 --paths 0 -o " + out), 0);
  EXPECT_FALSE(fs::exists(xdmf_path(out)));  // nothing to show, no stale .xmf
  {
    H5Reader h(out);
    validate_against_schema(h, "transport-v1");
    EXPECT_FALSE(h.has("/path_lines"));
  }
  expect_error(labtest::bin("transport") + " " + net + " --theta 10 --pressure " + net + " -o " + bad);
  expect_error(labtest::bin("transport") + " " + net + " --radii -1 -o " + bad);
  expect_error(labtest::bin("transport") + " " + in + " -o " + bad);  // a state file is not a network
  expect_error(labtest::bin("transport") + " " + net + " --pressure " + net + " -o " + bad);  // no /flow
  EXPECT_FALSE(fs::exists(bad));
  for (const auto& f : {in, net, out, xdmf_path(in), xdmf_path(net)}) fs::remove(f);
}

TEST(Transport, SpreadStartsCoverTheNetwork) {
  // Farthest-point sampling: distinct pores, the first the deepest inside
  // the nodes' bounding box, and every pore closer to some start than the spacing of a regular grid
  // of as many points would allow at worst (half its cell diagonal, here
  // with a factor 2 of margin), which picking the first pores by index
  // would not give.
  const Network n = packing_network(true, 3);
  const size_t N = 27;
  const std::vector<int64_t> s = spread_starts(n, N);
  ASSERT_EQ(s.size(), N);
  EXPECT_EQ(std::set<int64_t>(s.begin(), s.end()).size(), N);
  Vec3 lo{1e9, 1e9, 1e9}, hi{-1e9, -1e9, -1e9};
  for (const Vec3& x : n.position)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);
  auto depth = [&](const Vec3& x) {
    return std::min({x.x - lo.x, hi.x - x.x, x.y - lo.y, hi.y - x.y, x.z - lo.z, hi.z - x.z});
  };
  auto covering = [&](const std::vector<int64_t>& starts) {
    double worst = 0;
    for (const Vec3& x : n.position) {
      double best = 1e300;
      for (int64_t k : starts) best = std::min(best, norm(x - n.position[k]));
      worst = std::max(worst, best);
    }
    return worst;
  };
  const double cell = norm(hi - lo) / 3.0;  // a 3 x 3 x 3 grid of the bounding box
  EXPECT_LT(covering(s), cell);
  std::vector<int64_t> first(N);
  std::iota(first.begin(), first.end(), int64_t{0});
  EXPECT_GT(covering(first), covering(s));
  for (size_t i = 0; i < n.pore_count(); ++i) EXPECT_GE(depth(n.position[s[0]]), depth(n.position[i]));
  EXPECT_EQ(spread_starts(n, n.pore_count() + 5).size(), n.pore_count());
  EXPECT_TRUE(spread_starts(n, 0).empty());
}

TEST(Transport, DrawnPathsMatchThePerStartResults) {
  // The polylines transport stores (--paths) are the paths of /paths: at the
  // smallest radius (r = 0 here) each one's length is its D_true, its
  // end-start distance its D_short, its last node the stored end pore, the
  // node distances grow to D_true, and all of them end on the boundary
  // (percolated) with power-centre nodes on a connected network (Fig. 3.16).
  std::vector<Vec3> x;
  std::vector<double> r;
  random_packing(400, 1e-2, 13, x, r);
  State st = labtest::spheres(x, r, 0.5e-2);
  const std::string in = tmp("dp_state.h5"), net = tmp("dp_net.h5"), out = tmp("dp_tr.h5");
  write_state(in, st, Provenance{"test", "test", {}, 1, std::nullopt});
  ASSERT_EQ(run(labtest::bin("porenet") + " " + in + " -o " + net), 0);
  ASSERT_EQ(run(labtest::bin("transport") + " " + net + " --theta 0 --radii 1.5,0,0.1 --paths 25 -o " + out), 0);
  H5Reader h(out);
  validate_against_schema(h, "transport-v1");
  const double rm = h.attr_double("/", "r_mean");
  const int64_t k = h.attr_int64("/path_lines", "radius_index");
  EXPECT_EQ(k, 1);  // the smallest radius, wherever it is in --radii
  EXPECT_EQ(h.attr_double("/path_lines", "radius"), 0.0);
  const auto start = h.read_int64("/path_lines/start");
  const auto off = h.read_int64("/path_lines/offset");
  const auto pos = h.read_doubles("/path_lines/position");
  const auto dist = h.read_doubles("/path_lines/distance");
  const auto seg = h.read_int64("/path_lines/segment");
  const auto dt = h.read_doubles("/paths/d_true"), ds = h.read_doubles("/paths/d_short");
  const auto end = h.read_int64("/paths/end"), perc = h.read_int64("/paths/percolated");
  ASSERT_EQ(start.size(), 25u);
  ASSERT_EQ(off.size(), 26u);
  const size_t P = dt.size() / 3;
  const Network nw = read_network(net, NodePosition::Power);
  size_t moved = 0, segments = 0;
  for (size_t p = 0; p < start.size(); ++p) {
    const size_t col = k * P + static_cast<size_t>(start[p]);
    auto at = [&](int64_t q) { return Vec3{pos[3 * q], pos[3 * q + 1], pos[3 * q + 2]}; };
    const int64_t a = off[p], b = off[p + 1];
    ASSERT_LT(a, b);
    double len = 0;
    for (int64_t q = a + 1; q < b; ++q) {
      len += norm(at(q) - at(q - 1));
      EXPECT_NEAR(dist[q], len, 1e-12 * rm);
    }
    EXPECT_EQ(dist[a], 0.0);
    EXPECT_NEAR(len, dt[col], 1e-9 * rm) << "path " << p;
    EXPECT_NEAR(norm(at(b - 1) - at(a)), ds[col], 1e-9 * rm) << "path " << p;
    EXPECT_EQ(norm(at(a) - nw.position[start[p]]), 0.0);
    EXPECT_EQ(norm(at(b - 1) - nw.position[end[col]]), 0.0);
    EXPECT_EQ(perc[col], 1) << "path " << p;
    moved += b - a > 1;
    segments += b - a - 1;
  }
  EXPECT_EQ(seg.size(), 2 * segments);
  EXPECT_GT(moved, 20u);  // most start pores are inside, not at an exit
  // the .xmf beside the file: the segments as a Polyline over the node positions
  std::ifstream xf(xdmf_path(out));
  const std::string xmf((std::istreambuf_iterator<char>(xf)), std::istreambuf_iterator<char>());
  EXPECT_NE(xmf.find("TopologyType=\"Polyline\" NumberOfElements=\"" + std::to_string(segments) + "\""), std::string::npos)
      << xmf;
  EXPECT_NE(xmf.find(":/path_lines/segment<"), std::string::npos) << xmf;
  EXPECT_NE(xmf.find(":/path_lines/position<"), std::string::npos) << xmf;
  for (const auto& f : {in, net, out, xdmf_path(in), xdmf_path(net), xdmf_path(out)}) fs::remove(f);
}

// run_transport (lib/transport/transport_run.hpp) is the whole analysis the
// tool writes: the paths of each radius as all_paths gives them on the
// unit-gradient map, and a spec out of range refused in its own terms.
TEST(Transport, RunTransportGathersThePathsOfEveryRadius) {
  const Network n = hand_network();
  TransportSpec spec;
  spec.radius_over_rmean = {0, 0.5};
  spec.gradient = 1e-310;  // subnormal: the paths are those of the unit map
  spec.drawn = 2;
  const TransportFile f = run_transport(n, spec);
  ASSERT_EQ(f.paths.size(), 2u);
  const Moves m = build_moves(n, linear_pressure(n, 0, 1.0), Rule::Accessible);
  for (size_t k = 0; k < 2; ++k) {
    const Paths p = all_paths(n, m, spec.radius_over_rmean[k] * n.r_mean);
    EXPECT_EQ(f.paths[k].d_true, p.d_true);
    EXPECT_EQ(f.paths[k].percolated, p.percolated);
  }
  EXPECT_EQ(f.pore_count, n.pore_count());
  EXPECT_FALSE(f.seep);
  spec.radius_over_rmean = {};
  EXPECT_THROW(run_transport(n, spec), std::invalid_argument);
  spec.radius_over_rmean = {-1};
  EXPECT_THROW(run_transport(n, spec), std::invalid_argument);
}
