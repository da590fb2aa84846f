// The tools on a full disk: an output that cannot be written gives exit code
// 1 and one line "error: OUT: ...", keeps the previous OUT.h5 and OUT.xmf
// byte for byte and leaves nothing else. The disk is emulated without
// privileges by a file size limit (ulimit -f, 1 KiB blocks in bash) with
// SIGXFSZ ignored, so write(2) fails with EFBIG as it fails with ENOSPC.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "test_helpers.hpp"

namespace fs = std::filesystem;
using labtest::Result;
using labtest::run;

namespace {

class FullDisk : public labtest::ScratchSuite<FullDisk> {
 protected:
  // Inputs written without a limit: a small jammed sample, its chains and pore network files.
  static void SetUpTestSuite() {
    make_dir("full-disk");
    for (const std::string& cmd :
         {labtest::bin("gen-sample") + " --count 60 --seed 3 --funb 2e-2 -o " + path("sample.h5"),
          labtest::bin("chains") + " " + path("sample.h5") + " -o " + path("chains.h5"),
          labtest::bin("porenet") + " " + path("sample.h5") + " -o " + path("net.h5")}) {
      const Result r = run(cmd);
      ASSERT_EQ(r.exit_code, 0) << cmd << ": " << r.err;
    }
  }
  static std::set<std::string> listing() {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.insert(e.path().filename().string());
    return names;
  }
  static std::string slurp(const std::string& p) {
    std::stringstream ss;
    ss << std::ifstream(p, std::ios::binary).rdbuf();
    return ss.str();
  }

  // Runs `tool args -o out.h5` where files may not exceed 16 KiB (every
  // output here is larger: the smallest, the stabilized state, is ~50 KiB).
  void expect_refused(const std::string& tool, const std::string& args) {
    const std::string out = path("out.h5"), xmf = path("out.xmf");
    std::ofstream(out) << "previous h5 of " << tool << "\n";
    std::ofstream(xmf) << "previous xmf of " << tool << "\n";
    const std::string old_h5 = slurp(out), old_xmf = slurp(xmf);
    const std::set<std::string> before = listing();
    const Result r = run("bash -c \"trap '' XFSZ; ulimit -f 16; exec " + labtest::bin(tool) + " " + args + " -o " +
                         out + "\"");
    EXPECT_EQ(r.exit_code, 1) << tool << " (128+N: killed by signal N): " << r.err;
    EXPECT_EQ(r.err.rfind("error: " + out + ": ", 0), 0u) << tool << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << tool << ": " << r.err;
    EXPECT_EQ(slurp(out), old_h5) << tool;
    EXPECT_EQ(slurp(xmf), old_xmf) << tool;
    EXPECT_EQ(listing(), before) << tool;  // no temporary, no checkpoint
  }

};

}  // namespace

TEST_F(FullDisk, GenSample) { expect_refused("gen-sample", "--count 30 --seed 4 --funb 5e-2"); }
TEST_F(FullDisk, Stabilize) { expect_refused("stabilize", path("sample.h5") + " --funb 0.05"); }
TEST_F(FullDisk, Triaxial) {
  expect_refused("triaxial", path("sample.h5") + " --axial-strain 0.001 --strain-rate 1 --funb 0.5");
}
TEST_F(FullDisk, Erode) { expect_refused("erode", path("sample.h5") + " --remove-rattlers"); }
TEST_F(FullDisk, Chains) { expect_refused("chains", path("sample.h5")); }
TEST_F(FullDisk, Porenet) { expect_refused("porenet", path("sample.h5")); }
// Files without an .xmf (H5Writer::commit alone).
TEST_F(FullDisk, Transport) { expect_refused("transport", path("net.h5")); }
