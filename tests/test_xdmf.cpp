// The XDMF writer (lib/io/xdmf): the exact text ParaView's Xdmf3 reader is
// given (element nesting, indentation, DataItem attributes, escaping of the
// referenced file name), misuse of the grid nesting, and the atomic write of
// the .xmf beside the .h5 (no temporary left behind, on success or failure).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "io/h5.hpp"
#include "io/xdmf.hpp"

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

TEST(Xdmf, CommitWritesBothFilesOrLeavesNoTemporary) {
  const fs::path dir = fs::temp_directory_path() / ("lab-xdmf-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string h5 = (dir / "out.h5").string();
  EXPECT_EQ(xdmf_path(h5), (dir / "out.xmf").string());
  {
    H5Writer w(h5);
    w.write("/v", std::vector<double>{1.0, 2.0}, {2}, "m");
    commit_with_xdmf(w, "<Xdmf/>\n");
  }
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"out.h5", "out.xmf"}));
  EXPECT_EQ(slurp((dir / "out.xmf").string()), "<Xdmf/>\n");

  // The .xmf cannot replace a directory: an error, and no temporary stays.
  const std::string h5b = (dir / "blocked.h5").string();
  fs::create_directories(dir / "blocked.xmf" / "inside");
  {
    H5Writer w(h5b);
    w.write("/v", std::vector<double>{1.0}, {1}, "m");
    EXPECT_THROW(commit_with_xdmf(w, "<Xdmf/>\n"), InputError);
  }
  for (const auto& name : listing(dir)) EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
  fs::remove_all(dir);
}
