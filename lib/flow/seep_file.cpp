#include "flow/seep_file.hpp"

#include <string>
#include <vector>

#include "core/flatten.hpp"
#include "io/schema.hpp"
#include "io/schema_writer.hpp"

namespace lab {

void write_seep_output(H5Writer& w, const SeepSpec& spec, const SeepResult& r) {
  SchemaWriter o(w, schema(kSeepSchemaName));
  o.put_attr("/@seep_schema", std::string("granular-lab/seep"));
  o.put_attr("/@seep_schema_version", int64_t{1});
  o.put_attr("/@permeability", r.permeability);
  o.put_attr("/@flux_in", r.flux_in);
  o.put_attr("/@flux_out", r.flux_out);
  o.put_attr("/@upstream_pressure", r.upstream_pressure);
  o.put_attr("/@gradient", spec.gradient);
  o.put_attr("/@viscosity", spec.viscosity);
  o.put_attr("/@flow_direction", std::string(spec.reverse ? "-" : "") + "xyz"[spec.axis]);
  o.put_attr("/@flow_mode", std::string(spec.coupled ? "coupled" : "one-way"));
  o.put_attr("/@slip_walls", int64_t{spec.slip_walls ? 1 : 0});

  const size_t nc = r.pore_pressure.size(), np = r.particle_force.size();
  o.put("/flow/pore_center", flatten(r.pore_centre), {nc, 3});
  o.put("/flow/pore_pressure", r.pore_pressure, {nc});
  o.put("/flow/pore_volume", r.pore_volume, {nc});
  o.put("/flow/pore_kind", r.pore_kind, {nc});
  o.put("/flow/particle_force", flatten(r.particle_force), {np, 3});
  o.put("/flow/wall_force", flatten(std::vector<Vec3>(r.wall_force.begin(), r.wall_force.end())), {6, 3});
  const PressureProfile& pr = r.profile;
  const size_t nb = pr.position.size();
  o.put("/flow/profile/position", pr.position, {nb});
  o.put("/flow/profile/mean", pr.mean, {nb});
  o.put("/flow/profile/stddev", pr.stddev, {nb});
  o.put("/flow/profile/linear", pr.linear, {nb});
  o.put("/flow/profile/count", pr.count, {nb});
  const ForceStatistics& fs = r.force_stats;
  o.put("/flow/force_statistics/mean", std::vector<double>(fs.mean.begin(), fs.mean.end()), {3});
  o.put("/flow/force_statistics/stddev", std::vector<double>(fs.stddev.begin(), fs.stddev.end()), {3});
  o.put("/flow/force_statistics/edges", fs.edges, {fs.edges.size()});
  o.put("/flow/force_statistics/density", fs.density, {fs.density.size() / 3, 3});
  o.put_attr("/flow@triangulations", r.triangulations);
  o.put_attr("/flow@solves", r.solves);
  o.put_attr("/flow@time_triangulate", r.time_triangulate);
  o.put_attr("/flow@time_geometry", r.time_geometry);
  o.put_attr("/flow@time_factorize", r.time_factorize);
  o.put_attr("/flow@time_solve", r.time_solve);
  if (spec.coupled) {
    const size_t nt = r.track_id.size();
    o.put("/tracking/id", r.track_id, {nt});
    o.put("/tracking/radius", r.track_radius, {nt});
    o.put("/tracking/d_true", r.d_true, {nt});
    o.put("/tracking/d_short", r.d_short, {nt});
    o.put("/tracking/extracted", r.extracted, {nt});
  }
}

}  // namespace lab
