// The library speaks in its own terms and the tools in their flags; one
// meaning per flag name; one expression per angle conversion.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "dem/sample_prep.hpp"
#include "flow/seep.hpp"
#include "io/h5.hpp"
#include "io/state_file.hpp"
#include "test_helpers.hpp"

using namespace lab;
using labtest::Result;
using labtest::run;

namespace {

// The one-line usage error of `cmd`: exit 2, "error: " first, one line.
void expect_usage_error(const std::string& cmd, const std::string& starts_with) {
  const Result r = run(cmd);
  EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.err;
  EXPECT_EQ(r.err.rfind("error: " + starts_with, 0), 0u) << cmd << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << cmd << ": " << r.err;
}

std::string library_message(const std::function<void()>& call) {
  try {
    call();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

class FlagWording : public labtest::ScratchSuite<FlagWording> {
 protected:
  static void SetUpTestSuite() {
    make_dir("house2");
    const Result a = run(labtest::bin("gen-sample") + " --count 100 --funb 1e-2 --seed 1 --quiet -o " + path("s.h5"));
    ASSERT_EQ(a.exit_code, 0) << a.err;
    const Result b = run(labtest::bin("porenet") + " " + path("s.h5") + " --quiet -o " + path("net.h5"));
    ASSERT_EQ(b.exit_code, 0) << b.err;
  }
};

// transport's pressure gradient (Pa/m) is --pressure-gradient; --gradient,
// seep's dimensionless I, is refused there, with or without a value, by a
// line naming the new flag, and nothing is written.
TEST_F(FlagWording, TransportRefusesTheOldGradientSpelling) {
  const std::string transport = labtest::bin("transport") + " " + path("net.h5") + " --radii 0,0.2 --paths 0 --quiet";
  for (const char* old : {" --gradient 2", " --gradient=2", " --gradient"}) {
    expect_usage_error(transport + old + " -o " + path("old.h5"), "--gradient: renamed --pressure-gradient (Pa/m");
    EXPECT_FALSE(std::filesystem::exists(path("old.h5"))) << old;
  }
  const Result help = run("{ " + labtest::bin("transport") + " --help > " + path("help.txt") + "; }");
  ASSERT_EQ(help.exit_code, 0);
  std::ifstream in(path("help.txt"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("--pressure-gradient was --gradient"), std::string::npos) << text;
  // The new spelling is taken, in Pa/m, and recorded.
  ASSERT_EQ(run(transport + " --pressure-gradient 2.5 -o " + path("new.h5")).exit_code, 0);
  EXPECT_EQ(H5Reader(path("new.h5")).attr_double("/", "gradient"), 2.5);
}

// A spec the library refuses is named in the library's terms (no flag); the
// tools refuse the same values first, as usage errors naming their flags.
TEST_F(FlagWording, SpecViolationsInTheLibrarysWordsAndFlagsInTheTools) {
  SampleSpec one;
  one.count = 1;
  const std::string count = library_message([&] { make_cloud(one); });
  EXPECT_NE(count.find("needs at least 2 spheres"), std::string::npos) << count;
  SampleSpec huge;
  huge.min_radius = 1e308;
  const std::string radius = library_message([&] { make_cloud(huge); });
  EXPECT_EQ(radius.rfind("SampleSpec.min_radius gives spheres of radius", 0), 0u) << radius;
  huge.min_radius = 1e-3;
  huge.mean_radius = 1e150;
  EXPECT_EQ(unrepresentable_radius(huge).parameter, "mean_radius");
  EXPECT_FALSE(unrepresentable_radius(SampleSpec{}));

  State s = read_state(path("s.h5"));
  SeepSpec seep;
  seep.gradient = -1;
  const std::string gradient = library_message([&] { run_seep(s, seep, RunOptions{}, nullptr, nullptr); });
  EXPECT_EQ(gradient, "seep: the hydraulic gradient must be finite and >= 0");
  for (const std::string& m : {count, radius, gradient}) EXPECT_EQ(m.find("--"), std::string::npos) << m;

  const std::string gen = labtest::bin("gen-sample") + " --seed 1 --quiet -o " + path("g.h5");
  expect_usage_error(gen + " --count 1", "--count: 1 is not >= 2");
  expect_usage_error(gen + " --count 100 --min-radius 1e308", "--min-radius: gives spheres of radius");
  expect_usage_error(gen + " --count 100 --mean-radius 1e150", "--mean-radius: gives spheres of radius");
  expect_usage_error(labtest::bin("seep") + " " + path("s.h5") + " --gradient -1 --direction x -o " + path("f.h5"),
                     "--gradient: -1 is not >= 0");
}

// The angle helpers give the bits of the inline expressions they replaced
// (files written before hold those), on the angles the tools and pipelines
// use: probe directions every 5 deg, the envelope's 0.5 deg scan, friction
// and chain angles. A round trip is exact for most of them and within one
// ulp for all: not an identity (rad_to_deg(deg_to_rad(15)) != 15).
TEST(AngleHelpers, BitsOfTheFormerExpressionsAndRoundTripWithinAnUlp) {
  int exact = 0, total = 0;
  for (int k = -720; k <= 1440; ++k) {
    const double d = 0.5 * k;
    EXPECT_EQ(deg_to_rad(d), d * kPi / 180.0) << d;
    EXPECT_EQ(rad_to_deg(deg_to_rad(d)), deg_to_rad(d) * (180.0 / kPi)) << d;
    const double back = rad_to_deg(deg_to_rad(d));
    EXPECT_LE(std::abs(back - d), std::ldexp(std::abs(d), -52)) << d;
    exact += back == d;
    ++total;
  }
  EXPECT_GT(exact, total / 2);
  EXPECT_NE(rad_to_deg(deg_to_rad(15.0)), 15.0);  // why it is not claimed exact
  // pi / 6, pi / 4, pi / 2 as the compiler rounds them.
  EXPECT_EQ(deg_to_rad(30), 0x1.0c152382d7365p-1);
  EXPECT_EQ(deg_to_rad(45), 0x1.921fb54442d18p-1);
  EXPECT_EQ(deg_to_rad(90), 0x1.921fb54442d18p+0);
  EXPECT_EQ(rad_to_deg(kPi), 180.0);
}

}  // namespace
