// The XDMF writer (lib/io/xdmf): the exact text ParaView's Xdmf3 reader is
// given (element nesting, indentation, DataItem attributes, escaping of the
// referenced file name), misuse of the grid nesting, and the atomic write of
// the .xmf beside the .h5 (no temporary left behind, on success or failure;
// the pair of one writer among concurrent writers).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/error.hpp"
#include "io/h5.hpp"
#include "io/state_file.hpp"
#include "io/xdmf.hpp"
#include "test_helpers.hpp"

using namespace lab;
namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& path) {
  std::stringstream ss;
  ss << std::ifstream(path).rdbuf();
  return ss.str();
}

// Names of the entries of a directory, sorted.
std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(Xdmf, TemporalCollectionAndPolylineText) {
  XdmfWriter x("run.h5");
  x.begin_temporal_collection("series");
  x.begin_grid("s0");
  x.time("0.5");
  x.topology("Polyvertex", 2, 1);
  x.geometry_xyz({"/particles/position", {2, 3}, "Float", 8});
  x.attribute("stress", "Tensor", "Node", {"/particles/stress", {2, 3, 3}, "Float", 8});
  x.end_grid();
  x.end_grid();
  x.begin_grid("lines");
  const XdmfData pair{"/pair", {1, 2}, "Int", 8};
  x.topology("Polyline", 1, 2, &pair);
  x.attribute("flag", "Scalar", "Cell", {"/flag", {1}, "UChar", 1});
  x.end_grid();
  const std::string expected =
      "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      "<Xdmf Version=\"3.0\">\n"
      "  <Domain>\n"
      "    <Grid Name=\"series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n"
      "      <Grid Name=\"s0\" GridType=\"Uniform\">\n"
      "        <Time Value=\"0.5\"/>\n"
      "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"2\" NodesPerElement=\"1\"/>\n"
      "        <Geometry GeometryType=\"XYZ\">\n"
      "          <DataItem Dimensions=\"2 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">run.h5:/particles/position</DataItem>\n"
      "        </Geometry>\n"
      "        <Attribute Name=\"stress\" AttributeType=\"Tensor\" Center=\"Node\">\n"
      "          <DataItem Dimensions=\"2 3 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">run.h5:/particles/stress</DataItem>\n"
      "        </Attribute>\n"
      "      </Grid>\n"
      "    </Grid>\n"
      "    <Grid Name=\"lines\" GridType=\"Uniform\">\n"
      "      <Topology TopologyType=\"Polyline\" NumberOfElements=\"1\" NodesPerElement=\"2\">\n"
      "        <DataItem Dimensions=\"1 2\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">run.h5:/pair</DataItem>\n"
      "      </Topology>\n"
      "      <Attribute Name=\"flag\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      "        <DataItem Dimensions=\"1\" NumberType=\"UChar\" Precision=\"1\" Format=\"HDF\">run.h5:/flag</DataItem>\n"
      "      </Attribute>\n"
      "    </Grid>\n"
      "  </Domain>\n"
      "</Xdmf>\n";
  EXPECT_EQ(x.text(), expected);
}

TEST(Xdmf, EscapesTheFileNameAndRefusesBadNesting) {
  XdmfWriter x("a&b<'\">.h5");
  x.begin_grid("g");
  x.geometry_xyz({"/p", {1, 3}, "Float", 8});
  EXPECT_THROW(x.text(), std::logic_error);  // grid still open
  x.end_grid();
  EXPECT_NE(x.text().find(">a&amp;b&lt;&apos;&quot;&gt;.h5:/p</DataItem>"), std::string::npos) << x.text();
  EXPECT_THROW(x.end_grid(), std::logic_error);
}

// A small valid document, as the tools' writers make them.
std::string document(const std::string& h5_name, size_t n) {
  XdmfWriter x(h5_name);
  x.begin_grid("particles");
  x.topology("Polyvertex", n, 1);
  x.geometry_xyz({"/p", {n, 3}, "Float", 8});
  x.end_grid();
  return x.text();
}

// The particle count of a state's .xmf (its Polyvertex NumberOfElements).
int64_t xmf_count(const std::string& xmf) {
  const std::string text = slurp(xmf), key = "NumberOfElements=\"";
  const size_t at = text.find(key);
  return at == std::string::npos ? -1 : std::stoll(text.substr(at + key.size()));
}

TEST(Xdmf, CommitWritesBothFilesOrLeavesNoTemporary) {
  const fs::path dir = fs::temp_directory_path() / ("lab-xdmf-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string h5 = (dir / "out.h5").string();
  EXPECT_EQ(xdmf_path(h5), (dir / "out.xmf").string());
  {
    H5Writer w(h5);
    w.write("/v", std::vector<double>{1.0, 2.0}, {2}, "m");
    commit_with_xdmf(w, document("out.h5", 2));
  }
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"out.h5", "out.xmf"}));
  EXPECT_EQ(slurp((dir / "out.xmf").string()), document("out.h5", 2));

  // The .xmf cannot replace a directory: an error, and no temporary stays.
  const std::string h5b = (dir / "blocked.h5").string();
  fs::create_directories(dir / "blocked.xmf" / "inside");
  {
    H5Writer w(h5b);
    w.write("/v", std::vector<double>{1.0}, {1}, "m");
    EXPECT_THROW(commit_with_xdmf(w, document("blocked.h5", 1)), InputError);
  }
  for (const auto& name : listing(dir)) EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
  fs::remove_all(dir);
}

// The two renames of a commit wait for the exclusive lock of the directory:
// while the test holds it, the old pair stays; released, the commit ends.
TEST(Xdmf, CommitRenamesUnderTheDirectoryLock) {
  const fs::path dir = fs::temp_directory_path() / ("lab-xdmf-lock-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string h5 = (dir / "out.h5").string(), xmf = (dir / "out.xmf").string();
  std::ofstream(h5) << "old h5";
  std::ofstream(xmf) << "old xmf";
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  H5Writer w(h5);
  w.write("/v", std::vector<double>{1.0, 2.0, 3.0}, {3}, "m");
  std::exception_ptr failure;
  std::thread commit([&] {
    try {
      commit_with_xdmf(w, document("out.h5", 3));
    } catch (...) {
      failure = std::current_exception();
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(slurp(h5), "old h5");
  EXPECT_EQ(slurp(xmf), "old xmf");
  ::close(fd);  // releases the lock
  commit.join();
  ASSERT_FALSE(failure);
  EXPECT_EQ(slurp(xmf), document("out.h5", 3));
  EXPECT_EQ(H5Reader(h5).shape("/v"), (std::vector<size_t>{3}));
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"out.h5", "out.xmf"}));
  fs::remove_all(dir);
}

// Writers racing on one output (processes started together, each writing its
// own particle count many times) leave an .h5 and an .xmf of the same write,
// and a reader taking a shared lock of the directory never sees a mixed pair.
TEST(Xdmf, ConcurrentWritersLeaveAMatchingPair) {
  const fs::path dir = fs::temp_directory_path() / ("lab-xdmf-race-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string h5 = (dir / "out.h5").string(), xmf = (dir / "out.xmf").string();
  constexpr int kWriters = 6, kWrites = 15;
  int start[2];
  ASSERT_EQ(::pipe(start), 0);
  std::vector<pid_t> children;
  for (int k = 0; k < kWriters; ++k) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(start[1]);
      char c;
      (void)!::read(start[0], &c, 1);  // returns at EOF: all writers start together
      const size_t n = 1 + static_cast<size_t>(k);
      const State s = labtest::spheres(std::vector<Vec3>(n, Vec3{0, 0, 0}), std::vector<double>(n, 0.1), 1.0);
      int code = 0;
      try {
        for (int i = 0; i < kWrites; ++i) write_state(h5, s, Provenance{"test", "", {}, 1, std::nullopt});
      } catch (...) {
        code = 1;
      }
      ::_exit(code);
    }
    children.push_back(pid);
  }
  ::close(start[0]);
  ::close(start[1]);
  // Meanwhile a reader holding a shared lock of the directory always sees a
  // matching pair (between the two renames of an unlocked writer it would not).
  int looks = 0, mismatches = 0;
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_GE(dir_fd, 0);
  for (size_t done = 0; done < children.size();) {
    ASSERT_EQ(::flock(dir_fd, LOCK_SH), 0);
    if (fs::exists(h5) && fs::exists(xmf)) {
      ++looks;
      mismatches += xmf_count(xmf) != H5Reader(h5).attr_int64("/", "particle_count");
    }
    ::flock(dir_fd, LOCK_UN);
    for (pid_t& pid : children) {
      int status = 0;
      if (pid > 0 && ::waitpid(pid, &status, WNOHANG) == pid) {
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
        pid = -1;
        ++done;
      }
    }
  }
  ::close(dir_fd);
  EXPECT_GT(looks, 10);
  EXPECT_EQ(mismatches, 0) << looks << " looks";
  const int64_t n = H5Reader(h5).attr_int64("/", "particle_count");
  EXPECT_EQ(xmf_count(xmf), n);
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"out.h5", "out.xmf"}));
  fs::remove_all(dir);
}
