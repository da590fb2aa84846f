#include "micro/autocorr_file.hpp"

#include "io/h5.hpp"
#include "io/schema.hpp"
#include "io/schema_writer.hpp"

namespace lab::micro {

void write_autocorr(const std::string& path, const AutocorrResult& r, const AutocorrOptions& o,
                    const AutocorrMeta& meta, const Provenance& prov) {
  const Schema& sc = schema(kAutocorrSchemaName);
  H5Writer w(path);
  SchemaWriter out(w, sc);
  auto root = [&](const std::string& name, const auto& value) { out.put_attr("/@" + name, value); };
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
    // The schema documents /axis_x; /axis_y and /axis_z share its entries.
    out.put_at(g + "/h", "/axis_x/h", ax.h, {n});
    out.put_at(g + "/c", "/axis_x/c", ax.c, {n});
    out.put_at(g + "/half_width", "/axis_x/half_width", ax.half_width, {n});
    out.put_at(g + "/samples", "/axis_x/samples", ax.samples, {n});
    out.put_at(g + "/c_normalized", "/axis_x/c_normalized", ax.c_normalized, {n});
    out.put_at(g + "/c_fit", "/axis_x/c_fit", ax.c_fit, {n});
    out.put_attr_at(g, "/axis_x@initial_slope", ax.initial_slope);
    out.put_attr_at(g, "/axis_x@initial_slope_half_width", ax.initial_slope_half_width);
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
    out.put("/porosity_2d/" + s, r.profile_position[a], {r.profile_position[a].size()});
    out.put("/porosity_2d/phi_" + s, r.porosity_2d[a], {r.porosity_2d[a].size()});
  }
  Provenance with_seed = prov;
  with_seed.seed = static_cast<int64_t>(o.seed);
  write_provenance(w, with_seed);
  w.commit();
}

}  // namespace lab::micro
