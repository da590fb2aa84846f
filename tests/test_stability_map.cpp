// The stability map's file (pipelines/stabmap.py, data-schema/stabmap-v1.schema):
// written by the Python script from cone-search files, it must pass the
// compiled-in schema the tools validate with, and its bracket and next stress
// ratio must follow from the points' verdicts (pipelines/README.md,
// "Stability maps").
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/h5.hpp"
#include "io/schema.hpp"
#include "test_helpers.hpp"

namespace {

using namespace lab;

// The attributes of a w2env cone-search file that the map reads, one cone
// [start, end] when unstable.
void search_file(const std::string& path, double eta, bool unstable, double start = 200.0, double end = 230.0) {
  H5Writer w(path);
  w.attr("/", "schema", "granular-lab/w2env");
  w.attr("/", "stress_ratio", eta + 0.003);
  w.attr("/", "unstable", int64_t{unstable});
  w.attr("/", "cone_count", int64_t{unstable});
  w.attr("/", "w2n_min", unstable ? -0.1 : 0.3);
  w.attr("/", "theta_w2n_min", 215.0);
  w.attr("/", "probe_count", int64_t{unstable ? 20 : 12});
  w.attr("/", "search_done", int64_t{1});
  const std::vector<double> lo = unstable ? std::vector<double>{start} : std::vector<double>{};
  const std::vector<double> hi = unstable ? std::vector<double>{end} : std::vector<double>{};
  w.write("/cones/start_estimate", lo, {lo.size()}, "deg");
  w.write("/cones/end_estimate", hi, {hi.size()}, "deg");
  w.write("/cones/start", lo, {lo.size()}, "deg");
  w.write("/cones/end", hi, {hi.size()}, "deg");
  w.commit();
}

class StabilityMap : public labtest::ScratchSuite<StabilityMap> {
 protected:
  static void SetUpTestSuite() {
    make_dir("stabmap");
    std::filesystem::create_directories(path("cones"));
    search_file(path("cones/eta0.2.h5"), 0.2, false);
    search_file(path("cones/eta0.3.h5"), 0.3, false);
    // a cone across 0 deg: 350 to 20, 30 deg wide
    search_file(path("cones/eta0.4.h5"), 0.4, true, 350.0, 20.0);
    search_file(path("cones/eta0.5.h5"), 0.5, true);
  }
  static std::string points() {
    return "0,1," + path("cones/eta0.2.h5") + " 0,1," + path("cones/eta0.3.h5") + " 0,0," + path("cones/eta0.4.h5") +
           " 1,0," + path("cones/eta0.5.h5");
  }
  static int script(const std::string& args) {
    return labtest::run_status("/usr/bin/python3 pipelines/stabmap.py " + args);
  }
};

TEST_F(StabilityMap, CollectWritesTheSchema) {
  const std::string out = path("map.h5");
  ASSERT_EQ(script("collect --sample loose --tolerance 0.01 " + points() + " -o " + out), 0);
  H5Reader r(out);
  EXPECT_NO_THROW(validate_against_schema(r, "stabmap-v1"));
  EXPECT_EQ(r.attr_string("/", "status"), "open");  // [0.3, 0.4] is wider than 0.01: not bisected yet
  EXPECT_EQ(r.attr_double("/", "bracket_stable"), 0.3);
  EXPECT_EQ(r.attr_double("/", "eta_c"), 0.4);
  const auto width = r.read_doubles("/points/cone_width");
  ASSERT_EQ(width.size(), 4u);
  EXPECT_NEAR(width[2], 30.0, 1e-12);  // (20 - 350) mod 360
  EXPECT_NEAR(width[3], 30.0, 1e-12);
  EXPECT_EQ(width[0], 0.0);
  EXPECT_EQ(r.read_int64("/points/probe_count")[3], 20);
  EXPECT_EQ(r.read_int64("/points/reused")[2], 0);
  // within a tolerance of 0.1 the same points are bracketed
  ASSERT_EQ(script("collect --sample loose --tolerance 0.1 " + points() + " -o " + out), 0);
  EXPECT_EQ(H5Reader(out).attr_string("/", "status"), "bracketed");
}

TEST_F(StabilityMap, AFileWithoutUnitsFailsTheSchema) {
  // the validator sees a unit attribute missing: the test above can fail
  const std::string out = path("bad.h5");
  ASSERT_EQ(script("collect --sample loose --tolerance 0.01 " + points() + " -o " + out), 0);
  {
    const hid_t f = H5Fopen(out.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    H5Adelete_by_name(f, "/points/eta", "unit", H5P_DEFAULT);
    H5Fclose(f);
  }
  H5Reader r(out);
  EXPECT_THROW(validate_against_schema(r, "stabmap-v1"), std::exception);
}

TEST_F(StabilityMap, NextIsTheBracketsMiddleUntilTheTolerance) {
  const std::string next = path("next.txt");
  ASSERT_EQ(script("next --tolerance 0.01 " + points() + " -o " + next), 0);
  std::ifstream in(next);
  std::string v;
  in >> v;
  EXPECT_EQ(v, "0.35");
  // a bracket of 0.1 is within a tolerance of 0.1: nothing to visit
  ASSERT_EQ(script("next --tolerance 0.1 " + points() + " -o " + next), 0);
  EXPECT_EQ(std::filesystem::file_size(next), 0u);
}

}  // namespace
