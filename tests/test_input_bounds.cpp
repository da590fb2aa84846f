// Hostile inputs: no tool gives a fake result, crashes, runs without bound or
// writes a file its readers refuse. Each test is the reproducer of one case
// of tests/hostile_cases.md.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "dem/engine.hpp"
#include "dem/neighbors.hpp"
#include "io/h5.hpp"
#include "io/schema.hpp"
#include "io/schema_writer.hpp"
#include "io/state_file.hpp"
#include "test_helpers.hpp"

using namespace lab;
using labtest::Result;
using labtest::run;
namespace fs = std::filesystem;

namespace {

// One jammed sample of 100 spheres (and a second of another seed), with
// the derived files some tests need.
class InputBounds : public labtest::ScratchSuite<InputBounds> {
 protected:
  static void SetUpTestSuite() {
    make_dir("input-bounds");
    for (const char* seed : {"1", "2"}) {
      const Result r = run(labtest::bin("gen-sample") + " --count 100 --funb 1e-2 --seed " + seed + " --quiet -o " +
                           path(std::string("sample") + seed + ".h5"));
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
  }
  static std::string tool(const std::string& name) { return labtest::bin(name) + " "; }
  static std::string sample() { return path("sample1.h5"); }

  // The file `name` made by `cmd -o name` once per suite.
  static std::string made(const std::string& name, const std::string& cmd) {
    const std::string p = path(name);
    if (!fs::exists(p)) {
      const Result r = run(cmd + " --quiet -o " + p);
      EXPECT_EQ(r.exit_code, 0) << cmd << ": " << r.err;
    }
    return p;
  }
  static std::string chains() { return made("chains.h5", tool("chains") + sample()); }
  static std::string network() { return made("net.h5", tool("porenet") + sample()); }

  // A refused command: exit `code`, one stderr line "error: ..." containing
  // every string of `mention`, and no output file.
  static void expect_refused(const std::string& cmd, int code, const std::vector<std::string>& mention = {}) {
    const std::string out = path("never.h5");
    fs::remove(out);
    const Result r = run(cmd + " -o " + out);
    EXPECT_EQ(r.exit_code, code) << cmd << ": " << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << cmd << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << cmd << ": " << r.err;
    for (const auto& m : mention) EXPECT_NE(r.err.find(m), std::string::npos) << cmd << ": " << r.err;
    EXPECT_LT(r.err.size(), 500u) << cmd << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << cmd;
  }
  // A copy of sample1.h5 with one float64 dataset edited.
  static std::string edited(const std::string& name, const std::string& dataset,
                            const std::function<void(std::vector<double>&)>& edit) {
    const std::string p = path(name);
    fs::copy_file(sample(), p, fs::copy_options::overwrite_existing);
    labtest::edit_doubles(p, dataset, edit);
    return p;
  }
  static double seconds(const std::function<void()>& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

// The first contact pair of sample1.h5.
std::array<int64_t, 2> first_pair(const std::string& file) {
  const State s = read_state(file);
  return {s.contacts.pair.at(0)[0], s.contacts.pair.at(0)[1]};
}

}  // namespace

// ---- 9. coincident centres ---------------------------------------------------

// Two contacting particles moved onto one centre: every reader refuses the
// state with one line naming both ids (probe used to give W2n = -0.53).
TEST_F(InputBounds, CoincidentCentresAreRefusedNamingBothIds) {
  const auto pr = first_pair(sample());
  const std::string bad = edited("coincident.h5", "/particles/position", [&](std::vector<double>& x) {
    for (int c = 0; c < 3; ++c) x[3 * pr[1] + c] = x[3 * pr[0] + c];
  });
  const State s = read_state(sample());
  const std::string ids[] = {"id " + std::to_string(s.particles.id[pr[0]]), "id " + std::to_string(s.particles.id[pr[1]])};
  for (const std::string& cmd :
       {tool("probe") + bad + " --theta 30 --funb 1e-2", tool("chains") + bad, tool("porenet") + bad,
        tool("seep") + bad + " --gradient 1 --direction x --mode coupled --duration 1e-4", tool("stabilize") + bad,
        tool("erode") + bad + " --remove-rattlers", tool("triaxial") + bad})
    expect_refused(cmd, 1, {bad, "/particles/position", ids[0], ids[1], "same centre"});
}

// A state built in memory (not read from a file) with coincident centres is
// refused by the engine: no NaN force, no F_unb that could pass a test.
TEST_F(InputBounds, EngineRefusesCoincidentCentres) {
  State s = labtest::spheres({{0, 0, 0}, {0, 0, 0}, {0.5, 0, 0}}, {0.3, 0.3, 0.3}, 1.0);
  try {
    Engine e(s);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("same centre"), std::string::npos) << e.what();
  }
}

// ---- 10. outputs the readers would refuse --------------------------------------

// Writing goes through the schema: a value the schema refuses is not written.
TEST_F(InputBounds, SchemaWriterRefusesValuesTheSchemaRefuses) {
  const std::string p = path("writer.h5");
  {
    H5Writer w(p);
    SchemaWriter o(w, schema("porenet-v1"));
    EXPECT_THROW(o.put("/pdf/bin_edges", std::vector<double>{0, 1, INFINITY}, {3}), InputError);
    EXPECT_THROW(o.put("/pores/radius", std::vector<double>{0, -1}, {2}), InputError);
    EXPECT_THROW(o.put_attr("/@r_mean", std::nan("")), InputError);
    EXPECT_THROW(o.put_attr("/@core_fraction", 1.5), InputError);
    try {
      o.put("/pdf/bin_edges", std::vector<double>{0, 1, INFINITY}, {3});
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p + ": /pdf/bin_edges: value inf at index 2 is not finite"),
                std::string::npos) << e.what();
    }
    o.put("/pdf/bin_edges", std::vector<double>{0, 1, 2}, {3});  // fine values still go through
  }
  EXPECT_FALSE(fs::exists(p));  // never committed
}

TEST_F(InputBounds, NoToolWritesANonFiniteResult) {
  // Radii whose moment of inertia overflows: refused up front.
  expect_refused(tool("gen-sample") + "--count 100 --seed 1 --funb 1e-2 --mean-radius 1e150", 2, {"--mean-radius"});
  // Bin edges and thresholds that overflow: the output is refused.
  expect_refused(tool("porenet") + sample() + " --pdf-max 1e308", 1, {"/pdf/bin_edges"});
  expect_refused(tool("chains") + sample() + " --stress-ratio 1e308", 1, {"sigma1_threshold"});
}

// A particle shot out of the box is a diverging run (exit 1, nothing
// written), not an output with x = -8e194 m and F_unb = inf.
TEST_F(InputBounds, ParticleLeavingTheWallsStopsTheRun) {
  const std::string fast = edited("fast.h5", "/particles/velocity", [](std::vector<double>& v) { v[0] = 1e200; });
  expect_refused(tool("stabilize") + fast + " --max-steps 300", 1, {"left the box", "step"});
  expect_refused(tool("probe") + fast + " --theta 30 --funb 1e-2 --force --max-steps 300", 1, {"left the box"});
  // A servo target no packing holds drives the walls through each other.
  expect_refused(tool("triaxial") + sample() + " --confining 1e308 --max-steps 300", 1, {"walls crossed", "diverged"});
}

// A time interval below the time step is a bad command line (exit 2), in %g.
TEST_F(InputBounds, BurstIntervalBelowTheTimeStepIsAUsageError) {
  expect_refused(tool("seep") + sample() + " --gradient 1 --direction x --mode coupled --duration 1e-3 --max-steps 200 "
                 "--burst-every 1e-300", 2, {"--burst-every: 1e-300 s is shorter than the time step"});
}

// Walls so far apart that the box volume overflows: refused on input (a
// one-way seep gave "permeability nan").
TEST_F(InputBounds, BoxWhoseVolumeOverflowsIsRefused) {
  const std::string far = edited("far.h5", "/walls/position", [](std::vector<double>& w) {
    for (int k = 0; k < 6; ++k) w[k] = k % 2 ? 1e200 : -1e200;
  });
  expect_refused(tool("seep") + far + " --gradient 1 --direction x", 1, {far, "/walls/position", "volume"});
}

// ---- 11. transport ----------------------------------------------------------

// Paths do not depend on the gradient, also a subnormal one.
TEST_F(InputBounds, TransportPathsDoNotDependOnTheGradient) {
  const std::string net = network();
  const std::string a = made("grad1.h5", tool("transport") + net + " --radii 0,0.2 --paths 0");
  const std::string b = made("gradsub.h5", tool("transport") + net + " --radii 0,0.2 --paths 0 --pressure-gradient 4.9e-324");
  const std::string c = made("gradbig.h5", tool("transport") + net + " --radii 0,0.2 --paths 0 --pressure-gradient 1e300");
  const H5Reader ra(a), rb(b), rc(c);
  for (const char* d : {"/mean/percolation", "/mean/d_true", "/paths/d_short"}) {
    EXPECT_EQ(ra.read_doubles(d), rb.read_doubles(d)) << d;
    EXPECT_EQ(ra.read_doubles(d), rc.read_doubles(d)) << d;
  }
  EXPECT_EQ(ra.read_int64("/paths/end"), rb.read_int64("/paths/end"));
  EXPECT_GT(ra.read_doubles("/mean/percolation")[0], 0.5);
}

// A seep pressure file of another sample is refused, as porenet --chains
// refuses a chains file of another state.
TEST_F(InputBounds, TransportRefusesAPressureFileOfAnotherState) {
  const std::string net = network();
  const std::string other = made("seep2.h5", tool("seep") + path("sample2.h5") + " --gradient 1 --direction x");
  expect_refused(tool("transport") + net + " --pressure " + other, 1, {other, "/particles/radius", net});
  const std::string same = made("seep1.h5", tool("seep") + sample() + " --gradient 1 --direction x");
  const Result ok = run(tool("transport") + net + " --pressure " + same + " --quiet -o " + path("tp.h5"));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  // A NaN pressure: named by its index and value.
  const std::string nan = path("seepnan.h5");
  fs::copy_file(same, nan, fs::copy_options::overwrite_existing);
  labtest::edit_doubles(nan, "/flow/pore_pressure", [](std::vector<double>& p) { p[5] = std::nan(""); });
  expect_refused(tool("transport") + net + " --pressure " + nan, 1, {"/flow/pore_pressure", "nan at index 5"});
}

// ---- 12. w2env on doubtful probes ----------------------------------------------

TEST_F(InputBounds, W2envRefusesOneDirectionAndWarnsOnDoubtfulProbes) {
  const std::string probe = tool("probe") + sample() + " --funb 1e-2";
  const std::string p30 = made("p30.h5", probe + " --theta 30");
  const std::string p60 = made("p60.h5", probe + " --theta 60");
  const std::string big = made("p90big.h5", probe + " --theta 90 --magnitude 50000 --max-steps 200");
  const std::string cut = made("p120cut.h5", probe + " --theta 120 --max-steps 100");
  // One direction (also given twice): no envelope.
  expect_refused(tool("w2env") + p30, 1, {"direction"});
  expect_refused(tool("w2env") + p30 + " " + p30, 1, {"direction"});
  // Mixed magnitudes and an unconverged probe: warned on stderr and recorded.
  const std::string out = path("w2.h5");
  const Result r = run(tool("w2env") + p30 + " " + p60 + " " + big + " " + cut + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("magnitudes"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not converged"), std::string::npos) << r.err;
  const H5Reader h(out);
  validate_against_schema(h, "w2env-v1");
  EXPECT_EQ(h.attr_int64("/", "mixed_magnitudes"), 1);
  EXPECT_EQ(h.attr_int64("/", "unconverged_count"), 2);
  // Two converged probes of one magnitude: no warning.
  const Result clean = run(tool("w2env") + p30 + " " + p60 + " -o " + path("w2clean.h5"));
  ASSERT_EQ(clean.exit_code, 0) << clean.err;
  EXPECT_EQ(clean.err, "");
  const H5Reader hc(path("w2clean.h5"));
  EXPECT_EQ(hc.attr_int64("/", "mixed_magnitudes"), 0);
  EXPECT_EQ(hc.attr_int64("/", "unconverged_count"), 0);
}

// ---- 13. geometry the cell grids cannot take ------------------------------------

TEST_F(InputBounds, HugeRadiiAreRefusedNotACrash) {
  expect_refused(tool("gen-sample") + "--count 100 --seed 1 --funb 1e-2 --min-radius 1e308", 2, {"--min-radius"});
  expect_refused(tool("gen-sample") + "--count 100 --seed 1 --funb 1e-2 --min-radius 1e307", 2, {"--min-radius"});
  expect_refused(tool("gen-sample") + "--count 100 --seed 1 --funb 1e-2 --min-radius 1e-300", 2, {"--min-radius"});
}

TEST_F(InputBounds, CellGridTakesAnyFiniteBox) {
  // Two touching spheres in a box of 1e300 m, one sphere of radius 1e150 m.
  const std::vector<Vec3> x{{0, 0, 0}, {1, 0, 0}, {-1e299, 0, 0}};
  const std::vector<double> r{0.6, 0.6, 1e150};
  PairList out;
  build_pair_list(x, r, 0.0, Vec3{-1e300, -1e300, -1e300}, Vec3{1e300, 1e300, 1e300}, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out.i[0], 0);
  EXPECT_EQ(out.j[0], 1);
}

// ---- 14. sizes ------------------------------------------------------------------

TEST_F(InputBounds, SizeFlagsAreCheckedAgainstMemory) {
  const std::string c = chains();
  double t = seconds([&] {
    expect_refused(tool("autocorr") + c + " --seed 1 --profile-bins 2000000000", 2, {"--profile-bins", "memory"});
    expect_refused(tool("chains") + sample() + " --radius-bins 2000000000", 2, {"--radius-bins", "memory"});
    expect_refused(tool("chains") + sample() + " --sliding-bins 2000000000", 2, {"--sliding-bins", "memory"});
    expect_refused(tool("seep") + sample() + " --gradient 1 --direction x --profile-bins 2000000000", 2,
                   {"--profile-bins", "memory"});
  });
  EXPECT_LT(t, 5.0);
}

TEST_F(InputBounds, ChainLengthBeyondTheParticleCountEndsAtOnce) {
  const std::string out = path("longchain.h5");
  double t = seconds([&] {
    const Result r = run(tool("chains") + sample() + " --min-length 9223372036854775807 --quiet -o " + out);
    EXPECT_EQ(r.exit_code, 0) << r.err;
  });
  EXPECT_LT(t, 3.0);
  EXPECT_EQ(H5Reader(out).attr_int64("/", "chain_count"), 0);
}

TEST_F(InputBounds, IntegersThatDoNotFitAreRefused) {
  const std::string gen = tool("gen-sample") + "--seed 1 --quiet ";
  expect_refused(gen + "--max-steps 10 --count 9223372036854775808", 2, {"--count", "9223372036854775808"});
  expect_refused(gen + "--count 100 --max-steps 9223372036854775808", 2, {"--max-steps", "9223372036854775808"});
  expect_refused(gen + "--count 100 --max-steps -9223372036854775809", 2, {"--max-steps"});
  expect_refused(tool("chains") + sample() + " --radius-bins 99999999999", 2, {"--radius-bins", "99999999999"});
  // CLI11 reads "010" as octal 8 and "0x10" as 16: decimal only.
  expect_refused(gen + "--max-steps 10 --count 010", 2, {"--count", "010"});
  expect_refused(gen + "--max-steps 10 --count 0x10", 2, {"--count", "0x10"});
  expect_refused(gen + "--max-steps 10 --count 1e3", 2, {"--count", "1e3"});
}

// ---- 15. messages ----------------------------------------------------------------

TEST_F(InputBounds, EmptyNumbersAndEmptyListItemsAreRefused) {
  const std::string tr = tool("transport") + network() + " ";
  expect_refused(tr + "--theta ''", 2, {"--theta"});
  expect_refused(tr + "--radii 0,,0.1", 2, {"--radii"});
  expect_refused(tr + "--radii 0,0.1,", 2, {"--radii"});
  expect_refused(tr + "--radii ,0.1", 2, {"--radii"});
  expect_refused(tool("chains") + sample() + " --box 0,1,,0,1,0", 2, {"--box"});
}

// The engine's material check, on a state a schema accepts: which
// parameter, which value, which file.
TEST_F(InputBounds, MaterialOutOfRangeNamesTheParameterValueAndFile) {
  const std::string damp = edited("damping.h5", "/material/damping", [](std::vector<double>& v) { v[0] = 1.0; });
  expect_refused(tool("stabilize") + damp, 1, {damp, "/material/damping", "1"});
  const std::string safety = edited("safety.h5", "/material/timestep_safety", [](std::vector<double>& v) { v[0] = 2.0; });
  expect_refused(tool("stabilize") + safety, 1, {safety, "/material/timestep_safety", "2"});
}

TEST_F(InputBounds, DegenerateTriangulationSaysWhatTheGeometryIs) {
  auto line = [&](const std::string& name, std::vector<Vec3> x) {
    const State s = labtest::spheres(x, std::vector<double>(x.size(), 0.1), 2.0);
    write_state(path(name), s, Provenance{"test", "", {}, 1, std::nullopt});
    return path(name);
  };
  expect_refused(tool("porenet") + line("collinear.h5", {{-1, 0, 0}, {-0.5, 0, 0}, {0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}}),
                 1, {"collinear"});
  expect_refused(tool("porenet") + line("coplanar.h5", {{-1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0.5, 0.5, 0}}),
                 1, {"coplanar"});
}

TEST_F(InputBounds, HugeBoxInEraseAddsNoRawCppError) {
  const std::string wide = edited("wide.h5", "/walls/position", [](std::vector<double>& w) {
    for (int k = 0; k < 6; ++k) w[k] = k % 2 ? 1e6 : -1e6;
  });
  const Result r = run(tool("erode") + wide + " --add-rattlers 1e-4 --quiet -o " + path("wide_out.h5"));
  EXPECT_EQ(r.err.find("vector::"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("_M_"), std::string::npos) << r.err;
  if (r.exit_code != 0) {
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

TEST_F(InputBounds, UnreadableFileIsReportedAsSuch) {
  if (geteuid() != 0 || std::system("command -v setpriv > /dev/null") != 0) GTEST_SKIP() << "needs root and setpriv";
  const std::string dir = path("noperm");
  fs::create_directories(dir);
  const std::string f = dir + "/s.h5";
  fs::copy_file(sample(), f, fs::copy_options::overwrite_existing);
  chmod(dir.c_str(), 0777);
  chmod(f.c_str(), 0);
  const std::string out = dir + "/out.h5";
  const Result r = run("setpriv --reuid=65534 --regid=65534 --clear-groups " + tool("chains") + f + " -o " + out);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("ermission denied"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("not an HDF5 file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// Under a tight address-space limit HDF5 fails to allocate while reading:
// that is "out of memory", not "/walls/mode: cannot read values" or "is not
// a dataset". The limits where reading fails depend on the build, so a range
// is scanned up to the first one that runs.
TEST_F(InputBounds, OutOfMemoryWhileReadingIsReportedAsSuch) {
  int failures = 0;
  for (int kb = 24000; kb <= 48000; kb += 500) {
    const Result r = run("ulimit -v " + std::to_string(kb) + "; " + tool("chains") + sample() + " --quiet -o " +
                         path("oom.h5"));
    if (r.exit_code == 0) break;
    if (r.err.find("loading shared libraries") != std::string::npos || r.exit_code != 1) continue;
    ++failures;
    EXPECT_NE(r.err.find("memory"), std::string::npos) << kb << " kB: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << kb << " kB: " << r.err;
  }
  fs::remove(path("oom.h5"));
  if (failures == 0) GTEST_SKIP() << "no limit made the reading fail";
}

TEST_F(InputBounds, BinaryIdListIsRefusedInOneLine) {
  expect_refused(tool("erode") + sample() + " --remove-ids " + sample(), 1, {sample(), "binary"});
  const Result r = run(tool("erode") + sample() + " --remove-ids " + sample() + " -o " + path("x.h5"));
  for (char ch : r.err) EXPECT_TRUE(ch == '\n' || (ch >= 32 && ch < 127)) << r.err;
}
