#include "micro/autocorr_io.hpp"

#include "core/version.hpp"
#include "io/h5.hpp"
#include "io/schema.hpp"
#include "io/sha256.hpp"

namespace lab::micro {

void write_autocorr(const std::string& path, const AutocorrResult& r, const AutocorrOptions& o,
                    const AutocorrMeta& meta, const Provenance& prov) {
  std::vector<std::string> hashes;
  for (const auto& in : prov.inputs) hashes.push_back(sha256_file(in));
  const Schema& sc = schema(kAutocorrSchemaName);
  H5Writer w(path);
  // Schema entries are written for /axis_x; /axis_y and /axis_z reuse them.
  auto put = [&](const std::string& entry, const std::string& where, const auto& data, size_t n) {
    const SchemaEntry& e = sc.at(entry);
    w.write(where, data, {n}, e.unit, e.description);
  };
  auto put_attr = [&](const std::string& entry, const std::string& object, const auto& value) {
    const SchemaEntry& e = sc.at(entry);
    w.attr(object, e.attribute, value);
    if (e.unit != "-") w.attr(object, e.attribute + "_unit", e.unit);
  };
  auto root = [&](const std::string& name, const auto& value) { put_attr("/@" + name, "/", value); };
  root("schema", std::string(kAutocorrSchemaId));
  root("schema_version", int64_t{1});
  root("source", meta.source);
  root("snapshot", meta.snapshot);
  root("phase", meta.phase);
  root("phase_particles", meta.phase_particles);
  root("core", o.core);
  root("core_box", std::vector<double>{r.core.lo.x, r.core.hi.x, r.core.lo.y, r.core.hi.y, r.core.lo.z, r.core.hi.z});
  root("width", o.width);
  root("seed", static_cast<int64_t>(o.seed));
  root("volume_fraction", r.c0.value);
  root("volume_fraction_half_width", r.c0.half_width);
  root("mean_radius", r.mean_radius);
  root("specific_surface", r.specific_surface);
  root("sphere_surface_density", r.sphere_surface_density);
  root("slope_h", r.slope_h);
  const char* names = "xyz";
  for (int a = 0; a < 3; ++a) {
    if (!o.axes[a]) continue;
    const AxisCorrelation& ax = r.axis[a];
    const std::string g = std::string("/axis_") + names[a];
    const size_t n = ax.h.size();
    put("/axis_x/h", g + "/h", ax.h, n);
    put("/axis_x/c", g + "/c", ax.c, n);
    put("/axis_x/half_width", g + "/half_width", ax.half_width, n);
    put("/axis_x/samples", g + "/samples", ax.samples, n);
    put("/axis_x/c_normalized", g + "/c_normalized", ax.c_normalized, n);
    put("/axis_x/c_fit", g + "/c_fit", ax.c_fit, n);
    put_attr("/axis_x@initial_slope", g, ax.initial_slope);
    put_attr("/axis_x@initial_slope_half_width", g, ax.initial_slope_half_width);
    root(std::string("L_") + names[a], ax.L);
    root(std::string("Lp_") + names[a], ax.L_prime);
  }
  if (o.axes[0] && o.axes[1] && o.axes[2]) {
    root("integral_range", r.integral_range);
    root("rev_variance", o.variance);
    root("rev_volume", r.rev_volume);
    root("rev_size", std::vector<double>(r.rev_size.begin(), r.rev_size.end()));
  }
  for (int a = 0; a < 3; ++a) {
    const std::string s(1, names[a]);
    put("/porosity_2d/" + s, "/porosity_2d/" + s, r.profile_position[a], r.profile_position[a].size());
    put("/porosity_2d/phi_" + s, "/porosity_2d/phi_" + s, r.porosity_2d[a], r.porosity_2d[a].size());
  }
  put_attr("/provenance@tool", "/provenance", prov.tool);
  put_attr("/provenance@version", "/provenance", std::string(kVersion));
  put_attr("/provenance@command_line", "/provenance", prov.command_line);
  put_attr("/provenance@created_utc", "/provenance", utc_now());
  put_attr("/provenance@threads", "/provenance", static_cast<int64_t>(prov.threads));
  put_attr("/provenance@seed", "/provenance", static_cast<int64_t>(o.seed));
  put_attr("/provenance@input_files", "/provenance", prov.inputs);
  put_attr("/provenance@input_sha256", "/provenance", hashes);
  w.commit();
}

}  // namespace lab::micro
