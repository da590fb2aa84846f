// erode (sec. 4.6): rattler removal, removal by id, particles added in pores.
#include <gtest/gtest.h>
#include <omp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/error.hpp"
#include "dem/engine.hpp"
#include "dem/sample_prep.hpp"
#include "edit/erode.hpp"
#include "edit/pores.hpp"
#include "io/h5.hpp"
#include "io/state_file.hpp"
#include "test_helpers.hpp"

using namespace lab;
namespace fs = std::filesystem;

namespace {

// A jammed frictional packing (35 deg, r_max = 3.5 r_min): about a third of
// its particles are rattlers, like the thesis' loose sample.
const State& frictional_packing() {
  static const State s = [] {
    SampleSpec spec;
    spec.count = 300;
    spec.radius_ratio = 3.5;
    spec.funb = 1e-2;
    spec.seed = 8;
    State st = make_cloud(spec);
    // One thread: a small sample gains nothing from two, and a loaded
    // machine makes spinning OpenMP threads slow (results do not depend on it).
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    prepare_sample(st, spec, RunOptions{});
    omp_set_num_threads(threads);
    return st;
  }();
  return s;
}

std::string tmp(const std::string& name) {
  return (fs::temp_directory_path() / ("lab-erode-" + std::to_string(getpid()) + "-" + name)).string();
}

int run(const std::string& cmd) {
  const int st = std::system((cmd + " > /dev/null 2>&1").c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace

// Hand-built: 0-1 touch, 2 touches the xmin wall, 3 and 4 are free. Removing
// the rattlers keeps ids 0, 1, 2 and renumbers the contact.
TEST(Erode, RattlersOfHandBuiltState) {
  State s = labtest::spheres({{0.0, 0.0, 0.0}, {0.19, 0.0, 0.0}, {-0.95, 0.5, 0.5}, {0.5, 0.5, -0.5}, {-0.5, -0.5, 0.5}},
                             {0.1, 0.1, 0.1, 0.1, 0.1}, 1.0);
  // Reorder so that the touching pair is (3, 4) in index space.
  std::swap(s.particles.position[0], s.particles.position[3]);
  std::swap(s.particles.position[1], s.particles.position[4]);
  s.contacts.pair = {{3, 4}};
  s.contacts.shear_displacement = {{1e-6, 0, 0}};
  s.contacts.normal_force = {{-1, 0, 0}};
  s.contacts.shear_force = {{0, 0.1, 0}};
  const auto r = find_rattlers(s);
  EXPECT_EQ(r, (std::vector<size_t>{0, 1}));
  EXPECT_EQ(remove_particles(s, r), 2u);
  EXPECT_EQ(s.particles.id, (std::vector<int64_t>{2, 3, 4}));
  ASSERT_EQ(s.contacts.size(), 1u);
  EXPECT_EQ(s.contacts.pair[0][0], 1);
  EXPECT_EQ(s.contacts.pair[0][1], 2);
  EXPECT_EQ(s.contacts.shear_displacement[0].x, 1e-6);
  EXPECT_THROW(indices_of_ids(s, {2, 7}, "ids.txt"), InputError);
}

// Removing the rattlers of a jammed packing leaves every particle with at
// least one contact (the removed ones carried none, so no contact is lost),
// and the wall stress recomputed from the remaining contacts equals the
// stress before, to rounding (a rattler exerts no force on any wall).
TEST(Erode, RemovingRattlersKeepsStress) {
  State s = frictional_packing();
  Engine e0(s);
  e0.refresh_forces();
  const auto sigma0 = wall_stress(s.walls);
  const size_t n0 = s.particles.size();
  const auto rat = find_rattlers(s);
  ASSERT_GT(rat.size(), n0 / 10);  // the test must remove something
  EXPECT_EQ(static_cast<int64_t>(rat.size()), e0.rattler_count());
  remove_particles(s, rat);
  const auto z = contact_counts(s);
  for (int32_t zc : z) EXPECT_GE(zc, 1);
  Engine e1(s);
  e1.refresh_forces();
  for (int32_t zc : e1.contacts_per_particle()) EXPECT_GE(zc, 1);
  const auto sigma1 = wall_stress(s.walls);
  for (int k : {0, 4, 8}) EXPECT_NEAR(sigma1[k], sigma0[k], 1e-9 * sigma0[k]);
}

// Added particles (r_th = r_min / 2, sec. 4.6.2) overlap no particle, no
// other added particle and no wall, lie in their pore (centre at the pore
// centre, radius no larger than the pore's) and get fresh ids.
TEST(Erode, AddedRattlersOverlapNothing) {
  State s = frictional_packing();
  const size_t n0 = s.particles.size();
  const auto pores = inscribed_pores(s);
  const double rmin = *std::min_element(s.particles.radius.begin(), s.particles.radius.end());
  const AddResult res = add_pore_particles(s, pores, 0.5 * rmin);
  ASSERT_GT(res.added, 0u);
  EXPECT_EQ(s.particles.size(), n0 + res.added);
  std::set<int64_t> ids(s.particles.id.begin(), s.particles.id.end());
  EXPECT_EQ(ids.size(), s.particles.size());
  const auto& x = s.particles.position;
  const auto& r = s.particles.radius;
  // Every added sphere is one of the pores, shrunk.
  size_t matched = 0;
  for (size_t p = n0; p < s.particles.size(); ++p) {
    EXPECT_GT(r[p], 0.5 * rmin);
    for (const auto& pore : pores)
      if (norm(pore.centre - x[p]) == 0.0 && r[p] <= pore.radius) { ++matched; break; }
    for (size_t q = 0; q < s.particles.size(); ++q) {
      if (q != p) {
        EXPECT_GE(norm(x[p] - x[q]), r[p] + r[q] - 1e-12 * r[p]) << p << " " << q;
      }
    }
    for (int w = 0; w < 6; ++w) {
      const double h = Walls::is_max(w) ? s.walls.position[w] - x[p][Walls::axis(w)] : x[p][Walls::axis(w)] - s.walls.position[w];
      EXPECT_GE(h, r[p] * (1 - 1e-12));
    }
  }
  EXPECT_EQ(matched, res.added);
}

// The tool: root attributes removed/added, stable ids, and the error
// contract (unknown id: non-zero exit, no output).
TEST(Erode, ToolEndToEnd) {
  const std::string in = tmp("in.h5"), out = tmp("out.h5"), ids = tmp("ids.txt"), bad = tmp("bad.h5");
  write_state(in, frictional_packing(), Provenance{"test", "test", {}, 1, std::nullopt});
  ASSERT_EQ(run(labtest::bin("erode") + " " + in + " --remove-rattlers -o " + out), 0);
  {
    H5Reader r(out);
    const State s = read_state(out);
    EXPECT_EQ(r.attr_int64("/", "removed"), static_cast<int64_t>(find_rattlers(frictional_packing()).size()));
    EXPECT_EQ(r.attr_int64("/", "added"), 0);
    std::set<int64_t> before(frictional_packing().particles.id.begin(), frictional_packing().particles.id.end());
    for (int64_t id : s.particles.id) EXPECT_TRUE(before.count(id));
  }
  std::ofstream(ids) << "# two ids\n" << frictional_packing().particles.id[3] << ", "
                     << frictional_packing().particles.id[5] << "\n";
  ASSERT_EQ(run(labtest::bin("erode") + " " + in + " --remove-ids " + ids + " -o " + out), 0);
  EXPECT_EQ(read_state(out).particles.size(), frictional_packing().particles.size() - 2);
  std::ofstream(ids) << "999999\n";
  EXPECT_NE(run(labtest::bin("erode") + " " + in + " --remove-ids " + ids + " -o " + bad), 0);
  EXPECT_FALSE(fs::exists(bad));
  EXPECT_NE(run(labtest::bin("erode") + " " + in + " -o " + bad), 0);  // no edit given
  EXPECT_FALSE(fs::exists(bad));
  for (const auto& f : {in, out, ids}) fs::remove(f);
  fs::remove(xdmf_path(in));
  fs::remove(xdmf_path(out));
}
