// Small builders shared by the tests.
#pragma once
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "dem/runner.hpp"
#include "io/state_file.hpp"
#include "state/state.hpp"

namespace labtest {

// The centres of the m^3 cells of side a of the cube [-m a / 2, m a / 2]^3.
inline std::vector<lab::Vec3> cell_centres(int m, double a) {
  const double half = m * a / 2;
  std::vector<lab::Vec3> x;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k) x.push_back({-half + a * (i + 0.5), -half + a * (j + 0.5), -half + a * (k + 0.5)});
  return x;
}

// A state with the given spheres (zero velocity) inside fixed walls at +-half.
inline lab::State spheres(const std::vector<lab::Vec3>& x, const std::vector<double>& r, double half) {
  lab::State s;
  s.particles.resize(x.size());
  for (size_t p = 0; p < x.size(); ++p) {
    s.particles.id[p] = static_cast<int64_t>(p);
    s.particles.position[p] = x[p];
    s.particles.radius[p] = r[p];
  }
  for (int w = 0; w < 6; ++w) {
    s.walls.position[w] = lab::Walls::is_max(w) ? half : -half;
    s.walls.mode[w] = lab::WallMode::Fixed;
  }
  s.reference_length = {2 * half, 2 * half, 2 * half};
  return s;
}

// A fixture whose tests share one scratch directory: the suite's
// SetUpTestSuite calls make_dir first; the directory goes after the suite.
template <class Suite>
class ScratchSuite : public testing::Test {
 protected:
  static void make_dir(const std::string& name) {
    dir_ = std::filesystem::temp_directory_path() / ("lab-" + name + "-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }
  static std::string path(const std::string& file) { return (dir_ / file).string(); }
  static inline std::filesystem::path dir_;
};

// Directory of the built tools (set by `make test`).
inline std::string bin(const std::string& tool) {
  const char* d = std::getenv("LAB_BIN");
  return std::string(d ? d : "bin") + "/" + tool;
}

// Runs a shell command; its exit code and stderr.
struct Result {
  int exit_code = -1;
  std::string err;
};

inline Result run(const std::string& args) {
  static int counter = 0;
  const std::string err_file = (std::filesystem::temp_directory_path() / ("lab-test-err-" + std::to_string(getpid()) + "-" +
                                                             std::to_string(counter++))).string();
  const int status = std::system((args + " > /dev/null 2> " + err_file).c_str());
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  std::filesystem::remove(err_file);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

// Exit code of a shell command; its stderr in *err when given.
inline int run_status(const std::string& cmd, std::string* err = nullptr) {
  const Result r = run(cmd);
  if (err) *err = r.err;
  return r.exit_code;
}

// A refused command: non-zero exit and one stderr line starting with "error:".
inline void expect_error(const std::string& cmd) {
  const Result r = run(cmd);
  EXPECT_NE(r.exit_code, 0) << cmd;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << cmd << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << cmd << ": " << r.err;
}

// Rewrites a float64 dataset of an existing file in place: `edit` gets its
// values (flattened) and changes them.
inline void edit_doubles(const std::string& path, const std::string& dataset,
                         const std::function<void(std::vector<double>&)>& edit) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
  const hid_t space = H5Dget_space(d);
  std::vector<double> v(H5Sget_simple_extent_npoints(space));
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  edit(v);
  H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
}

// A per-process temporary path, "<tmp>/<prefix>-<pid>-<name>".
inline std::string temp_path(const std::string& prefix, const std::string& name) {
  return (std::filesystem::temp_directory_path() / (prefix + "-" + std::to_string(getpid()) + "-" + name)).string();
}

inline void expect_same_particles(const lab::State& a, const lab::State& b) {
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (size_t p = 0; p < a.particles.size(); ++p) {
    ASSERT_EQ(a.particles.radius[p], b.particles.radius[p]) << p;
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(a.particles.position[p][c], b.particles.position[p][c]) << p;
      ASSERT_EQ(a.particles.velocity[p][c], b.particles.velocity[p][c]) << p;
      ASSERT_EQ(a.particles.angular_velocity[p][c], b.particles.angular_velocity[p][c]) << p;
      ASSERT_EQ(a.particles.force[p][c], b.particles.force[p][c]) << p;
    }
  }
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (size_t c = 0; c < a.contacts.size(); ++c)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(a.contacts.shear_displacement[c][k], b.contacts.shear_displacement[c][k]);
  for (int w = 0; w < 6; ++w) ASSERT_EQ(a.walls.position[w], b.walls.position[w]);
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.time, b.time);
}


// A run interrupted right after a periodic checkpoint (as by a crash) and
// resumed from it ends exactly where the uninterrupted run ends. The
// checkpoint steps are multiples of the check interval, where the loading
// programs also test equilibrium and record history.
template <class Run>
void expect_crash_resume_exact(lab::State start, const std::string& ckpt, Run&& run_program) {
  start.run_values.clear();  // a new run, as cli::DynamicRun::start makes it
  start.history = lab::History{};
  lab::RunOptions with_ckpt;
  with_ckpt.max_steps = 2500;
  with_ckpt.checkpoint_every = 1000;
  bool written = false;
  with_ckpt.checkpoint = [&](const lab::State& s) {
    if (written) return;
    lab::write_state(ckpt, s, lab::Provenance{"test", "", {}, 1, std::nullopt});
    written = true;
  };
  lab::State straight = start;
  run_program(straight, with_ckpt);
  ASSERT_TRUE(written);
  lab::State resumed = lab::read_state(ckpt);
  lab::RunOptions plain;
  plain.max_steps = 2500;
  run_program(resumed, plain);
  expect_same_particles(straight, resumed);
  ASSERT_EQ(straight.history.rows(), resumed.history.rows());
  for (const auto& col : straight.history.columns) EXPECT_EQ(col.values, *resumed.history.find(col.name)) << col.name;
  EXPECT_EQ(straight.run_values, resumed.run_values);
}

}  // namespace labtest
