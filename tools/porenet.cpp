// porenet: pore network of a packing (thesis §3.3.1-3.3.2): regular
// triangulation, pores, constrictions, their radius densities and
// connectivity, restricted to a core box. Output: data-schema/porenet-v1.schema.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "cli/cli.hpp"
#include "core/error.hpp"
#include "geom/pore_network.hpp"
#include "geom/regular_triangulation.hpp"
#include "io/h5.hpp"
#include "io/schema.hpp"
#include "io/state_io.hpp"

namespace {

using namespace lab;

std::vector<double> flat3(const std::vector<Vec3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const Vec3& a : v) out.insert(out.end(), {a.x, a.y, a.z});
  return out;
}

template <size_t K>
std::vector<int64_t> flatk(const std::vector<std::array<int64_t, K>>& v) {
  std::vector<int64_t> out;
  out.reserve(K * v.size());
  for (const auto& a : v) out.insert(out.end(), a.begin(), a.end());
  return out;
}

// ParaView: the pores as points with a radius (Glyph: sphere, scale by radius,
// factor 2) and the constrictions as 2-point lines with a radius (Tube, vary
// radius by the absolute scalar).
std::string xdmf_text(const std::string& h5, size_t np, size_t nc) {
  const std::string P = std::to_string(np), C = std::to_string(nc);
  auto item = [&](const std::string& ds, const std::string& dims, bool integer) {
    return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + (integer ? "Int" : "Float") +
           "\" Precision=\"8\" Format=\"HDF\">" + h5 + ":" + ds + "</DataItem>";
  };
  const std::string geometry = "      <Geometry GeometryType=\"XYZ\">\n        " + item("/pores/center", P + " 3", false) +
                               "\n      </Geometry>\n";
  return "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n"
         "    <Grid Name=\"pores\" GridType=\"Uniform\">\n"
         "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + P + "\" NodesPerElement=\"1\"/>\n" +
         geometry +
         "      <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n        " +
         item("/pores/radius", P, false) + "\n      </Attribute>\n"
         "      <Attribute Name=\"clip\" AttributeType=\"Scalar\" Center=\"Node\">\n        " +
         "<DataItem Dimensions=\"" + P + "\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" + h5 +
         ":/pores/clip</DataItem>\n      </Attribute>\n"
         "    </Grid>\n"
         "    <Grid Name=\"constrictions\" GridType=\"Uniform\">\n"
         "      <Topology TopologyType=\"Polyline\" NumberOfElements=\"" + C + "\" NodesPerElement=\"2\">\n        " +
         item("/constrictions/pair", C + " 2", true) + "\n      </Topology>\n" + geometry +
         "      <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Cell\">\n        " +
         item("/constrictions/radius", C, false) + "\n      </Attribute>\n"
         "    </Grid>\n  </Domain>\n</Xdmf>\n";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace lab;
  CLI::App app{
      "porenet: pore network of a packing (thesis sec. 3.3.1). Regular triangulation of the sphere\n"
      "centres with weights r^2 (CGAL); one pore per tetrahedron (largest sphere centred in it that\n"
      "overlaps no sphere: tangent to its 4 spheres when that centre is inside), one constriction\n"
      "per internal face (largest circle in the face plane, centred in the face, entering no sphere).\n"
      "Kept: pores with their centre in the centred core box (--core times the wall box edges).\n"
      "Writes nodes, edges, radius densities normalised by r_mean (mean radius of all particles),\n"
      "connected components above radius thresholds, and OUT.xmf for ParaView. SI units (m).",
      "porenet"};
  cli::Common c;
  std::string input, chains_file, thresholds_text = "0.3,0.5";
  double core = 0.8, pdf_max = 2.0;
  int bins = 50;
  bool exclude_free = false;
  app.add_option("input", input, "input state file")->required()->check(CLI::ExistingFile);
  app.add_option("--core", core, "core box edge fraction of the wall box (0.8: 0.8^3 sub-volume)")
      ->check(CLI::Range(0.01, 1.0))->capture_default_str();
  app.add_flag("--exclude-free", exclude_free,
               "triangulate non-free particles only (those with at least one particle contact, Fig. 5.23c)");
  app.add_option("--chains", chains_file, "chains file of the same state: adds /pdf/non_chained_grain, /pdf/chained_grain")
      ->check(CLI::ExistingFile);
  app.add_option("--bins", bins, "number of density bins on [0, --pdf-max]")->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--pdf-max", pdf_max, "upper edge of the density bins, in r_mean")->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--thresholds", thresholds_text,
                 "constriction radius thresholds for connected components, in r_mean (Fig. 3.13)")
      ->capture_default_str();
  cli::add_common(app, c, cli::Kind::Static, false);

  return cli::run_tool(app, c, argc, argv, [&]() {
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    const std::vector<double> thresholds = cli::parse_list(thresholds_text, "--thresholds");
    for (double t : thresholds)
      if (!(t >= 0)) throw InputError("--thresholds: values must be >= 0");
    std::vector<std::string> inputs{input};
    if (!chains_file.empty()) inputs.push_back(chains_file);

    const State s = read_state(input);
    const size_t n = s.particles.size();
    const std::vector<Vec3>& x = s.particles.position;
    const std::vector<double>& r = s.particles.radius;
    if (n < 4) throw InputError(input + ": /particles: a pore network needs at least 4 particles, got " + std::to_string(n));
    double r_mean = 0;
    for (double ri : r) r_mean += ri;
    r_mean /= static_cast<double>(n);

    std::vector<uint8_t> chained;
    if (!chains_file.empty()) {
      // A chains file (chains-v1: its root is the snapshot of its first
      // input) must describe this very state: same particles, same ids.
      H5Reader cr(chains_file);
      if (cr.has_attr("/", "schema")) validate_against_schema(cr, "chains-v1");
      const std::vector<int64_t> ch = cr.read_int64("/particles/chained", {static_cast<int64_t>(n)});
      if (cr.has("/particles/id") && cr.read_int64("/particles/id", {static_cast<int64_t>(n)}) != s.particles.id)
        cr.fail("/particles/id", "the particle ids differ from those of " + input);
      chained.assign(ch.begin(), ch.end());
    }

    // Particles to triangulate: all, or those with a particle contact.
    std::vector<int> subset;
    if (exclude_free) {
      std::vector<char> has(n, 0);
      for (const auto& p : s.contacts.pair) has[p[0]] = has[p[1]] = 1;
      for (size_t i = 0; i < n; ++i)
        if (has[i]) subset.push_back(static_cast<int>(i));
    } else {
      for (size_t i = 0; i < n; ++i) subset.push_back(static_cast<int>(i));
    }
    const auto t1 = clock::now();
    const geom::RegularTriangulation t = geom::build_regular_triangulation(x, r, subset);
    const auto t2 = clock::now();
    const geom::PoreGeometry g = geom::pore_geometry(t, x, r);
    const std::array<double, 6> walls = s.walls.position;
    const std::array<double, 6> box = geom::core_box(walls, core);
    const geom::PoreNetwork net = geom::select_network(t, g, box);
    const auto t3 = clock::now();

    // Densities of r / r_mean (Fig. 3.14).
    std::vector<double> edges(bins + 1);
    for (int k = 0; k <= bins; ++k) edges[k] = pdf_max * k / bins;
    auto normalised = [&](const std::vector<double>& v) {
      std::vector<double> out(v.size());
      for (size_t i = 0; i < v.size(); ++i) out[i] = v[i] / r_mean;
      return out;
    };
    std::vector<int32_t> in_core(n, 0);
    std::vector<double> grain, grain_chained, grain_free;
    for (size_t i = 0; i < n; ++i) {
      bool in = true;
      for (int a = 0; a < 3; ++a) in = in && x[i][a] >= box[2 * a] && x[i][a] <= box[2 * a + 1];
      in_core[i] = in ? 1 : 0;
      if (!in) continue;
      grain.push_back(r[i] / r_mean);
      if (!chained.empty()) (chained[i] ? grain_chained : grain_free).push_back(r[i] / r_mean);
    }
    const std::vector<double> pdf_pore = geom::probability_density(normalised(net.radius), edges);
    const std::vector<double> pdf_constr = geom::probability_density(normalised(net.c_radius), edges);
    const std::vector<double> pdf_grain = geom::probability_density(grain, edges);

    std::vector<int64_t> comp_count, comp_largest, comp_label;
    for (double th : thresholds) {
      const geom::Components cc = geom::components_above(net, th * r_mean);
      comp_count.push_back(cc.count);
      comp_largest.push_back(cc.largest);
      comp_label.insert(comp_label.end(), cc.label.begin(), cc.label.end());
    }
    const auto t4 = clock::now();

    // Output (units and descriptions from the compiled-in schema).
    const Schema& sc = schema("porenet-v1");
    const std::string xmf = xdmf_path(c.out);
    if (xmf == c.out) throw InputError(c.out + ": the output must not end in .xmf");
    H5Writer w(c.out);
    auto put = [&](const std::string& p, const auto& data, const std::vector<size_t>& dims) {
      const SchemaEntry& e = sc.at(p);
      w.write(p, data, dims, e.unit, e.description);
    };
    auto put_attr = [&](const std::string& p, const auto& value) {
      const SchemaEntry& e = sc.at(p);
      w.attr(e.object, e.attribute, value);
      if (e.unit != "-") w.attr(e.object, e.attribute + "_unit", e.unit);
    };
    const size_t P = net.pore_count(), C = net.constriction_count(), X = net.exit_pore.size();
    put_attr("/@schema", std::string("granular-lab/porenet"));
    put_attr("/@schema_version", int64_t{1});
    put_attr("/@r_mean", r_mean);
    put_attr("/@core_fraction", core);
    put_attr("/@core_box", std::vector<double>(box.begin(), box.end()));
    put_attr("/@walls", std::vector<double>(walls.begin(), walls.end()));
    put_attr("/@exclude_free", int64_t{exclude_free ? 1 : 0});
    put_attr("/@particle_count", static_cast<int64_t>(n));
    put_attr("/@triangulated_count", static_cast<int64_t>(subset.size()));
    put_attr("/@hidden_count", static_cast<int64_t>(t.hidden.size()));
    put_attr("/@cell_count", static_cast<int64_t>(t.cell_count()));
    put_attr("/@pore_count", static_cast<int64_t>(P));
    put_attr("/@constriction_count", static_cast<int64_t>(C));
    put_attr("/@exit_count", static_cast<int64_t>(X));

    put("/particles/triangulated", std::vector<int64_t>(subset.begin(), subset.end()), {subset.size()});
    put("/particles/radius", r, {n});
    put("/particles/in_core", in_core, {n});

    put("/pores/center", flat3(net.center), {P, 3});
    put("/pores/radius", net.radius, {P});
    put("/pores/vertices", flatk(net.vertices), {P, 4});
    put("/pores/power_center", flat3(net.power_center), {P, 3});
    put("/pores/volume", net.volume, {P});
    put("/pores/clip", net.clip, {P});
    put("/pores/exits", net.exits, {P});
    put("/pores/cell", net.cell, {P});

    put("/constrictions/pair", flatk(net.pair), {C, 2});
    put("/constrictions/radius", net.c_radius, {C});
    put("/constrictions/length", net.length, {C});
    put("/constrictions/power_length", net.power_length, {C});
    put("/constrictions/center", flat3(net.c_center), {C, 3});
    put("/constrictions/face", flatk(net.face), {C, 3});
    put("/constrictions/clip", net.c_clip, {C});

    put("/exits/pore", net.exit_pore, {X});
    put("/exits/radius", net.exit_radius, {X});
    put("/exits/position", flat3(net.exit_position), {X, 3});
    put("/exits/power_position", flat3(net.exit_power_position), {X, 3});
    put("/exits/hull", net.exit_hull, {X});

    const size_t B = static_cast<size_t>(bins);
    put("/pdf/bin_edges", edges, {B + 1});
    put("/pdf/pore", pdf_pore, {B});
    put("/pdf/constriction", pdf_constr, {B});
    put("/pdf/grain", pdf_grain, {B});
    if (!chained.empty()) {
      put("/pdf/non_chained_grain", geom::probability_density(grain_free, edges), {B});
      put("/pdf/chained_grain", geom::probability_density(grain_chained, edges), {B});
    }
    const size_t T = thresholds.size();
    put("/components/threshold", thresholds, {T});
    put("/components/count", comp_count, {T});
    put("/components/largest", comp_largest, {T});
    put("/components/label", comp_label, {T, P});

    write_provenance(w, Provenance{"porenet", cli::command_line(argc, argv), inputs, cli::thread_count(), std::nullopt});

    // XDMF beside the file: temporary first, renamed once the .h5 is in place.
    const std::string xmf_tmp = xmf + ".tmp." + std::to_string(static_cast<long>(getpid()));
    {
      std::ofstream f(xmf_tmp, std::ios::binary);
      f << xdmf_text(std::filesystem::path(c.out).filename().string(), P, C);
      if (!f.good()) {
        std::remove(xmf_tmp.c_str());
        throw InputError(xmf + ": cannot write file");
      }
    }
    try {
      w.commit();
    } catch (...) {
      std::remove(xmf_tmp.c_str());
      throw;
    }
    if (std::rename(xmf_tmp.c_str(), xmf.c_str()) != 0) {
      std::remove(xmf_tmp.c_str());
      throw InputError(xmf + ": cannot write file");
    }
    const auto t5 = clock::now();
    auto sec = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    double mean_pore = 0, mean_c = 0;
    for (double v : net.radius) mean_pore += v;
    for (double v : net.c_radius) mean_c += v;
    std::printf("%s: %zu particles (%zu triangulated, %zu hidden), %zu cells; core: %zu pores (mean radius %.3f r_mean), "
                "%zu constrictions (mean %.3f r_mean), %zu exits; time: read %.3f s, triangulation %.3f s, "
                "pores+constrictions %.3f s, pdfs+components %.3f s, write %.3f s, total %.3f s\n",
                c.out.c_str(), n, subset.size(), t.hidden.size(), t.cell_count(), P,
                P ? mean_pore / P / r_mean : 0.0, C, C ? mean_c / C / r_mean : 0.0, X, sec(t0, t1), sec(t1, t2),
                sec(t2, t3), sec(t3, t4), sec(t4, t5), sec(t0, t5));
    return 0;
  });
}
