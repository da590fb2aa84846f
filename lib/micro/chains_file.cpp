#include "micro/chains_file.hpp"

#include <cstdio>
#include <filesystem>

#include "core/error.hpp"
#include "core/flatten.hpp"
#include "core/version.hpp"
#include "io/h5.hpp"
#include "io/schema.hpp"
#include "io/schema_writer.hpp"
#include "io/sha256.hpp"
#include "io/xdmf.hpp"

namespace lab::micro {

namespace {

std::vector<double> edges(double lo, double hi, size_t bins) {
  std::vector<double> e(bins + 1);
  for (size_t b = 0; b <= bins; ++b) e[b] = lo + (hi - lo) * static_cast<double>(b) / static_cast<double>(bins);
  return e;
}

std::string snapshot_group(size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "/snapshots/%04zu", k);
  return buf;
}

using Out = SchemaWriter;  // through the schema: units and descriptions match the documentation

void write_snapshot(Out& o, const std::string& source, const State& s, const Snapshot& snap,
                    const SnapshotOptions& opt) {
  const size_t n = s.particles.size(), c = s.contacts.size();
  o.put_attr("/@source", source);
  o.put_attr("/@time", snap.time);
  o.put_attr("/@strain", std::vector<double>(snap.strain.begin(), snap.strain.end()));
  o.put_attr("/@particle_count", static_cast<int64_t>(n));
  o.put_attr("/@contact_count", static_cast<int64_t>(c));
  o.put_attr("/@stress_ratio", opt.chains.stress_ratio);
  o.put_attr("/@theta_max", opt.chains.theta_max_deg);
  o.put_attr("/@min_length", opt.chains.min_length);
  o.put_attr("/@walls_included", static_cast<int64_t>(opt.walls ? 1 : 0));
  o.put_attr("/@mean_sigma1", snap.chains.mean_sigma1);
  o.put_attr("/@sigma1_threshold", snap.chains.threshold);
  // The measures of a region, the whole sample (no prefix) or the control box ("box_").
  auto region = [&](const std::string& prefix, const RegionStats& r) {
    o.put_attr("/@" + prefix + "chained_fraction", r.chained_fraction);
    o.put_attr("/@" + prefix + "rattler_fraction", r.rattler_fraction);
    o.put_attr("/@" + prefix + "sliding_fraction_0_9", r.sliding_fraction_0_9);
    o.put_attr("/@" + prefix + "n_cc", r.populations.cc);
    o.put_attr("/@" + prefix + "n_nc", r.populations.nc);
    o.put_attr("/@" + prefix + "n_nn", r.populations.nn);
    o.put_attr("/@" + prefix + "mean_coordination_chained", r.mean_coordination_chained);
    o.put_attr("/@" + prefix + "mean_kinetic_energy", r.mean_kinetic_energy);
  };
  region("", snap.all);
  o.put_attr("/@mean_coordination", snap.all.mean_coordination);
  o.put_attr("/@chain_count", snap.chain_count);
  o.put_attr("/@mean_chain_length", snap.mean_chain_length);
  o.put_attr("/@fine_radius", snap.fine_radius);
  o.put_attr("/@fine_count", snap.alpha.fine_count);
  o.put_attr("/@porosity", snap.alpha.porosity);
  o.put_attr("/@p_prime", snap.alpha.p_all);
  o.put_attr("/@p_prime_fine", snap.alpha.p_fine);
  o.put_attr("/@alpha", snap.alpha.alpha);
  if (opt.box.active) {
    const auto& b = opt.box;
    o.put_attr("/@box", std::vector<double>{b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z, b.hi.z});
    o.put_attr("/@box_particles", snap.box.particles);
    region("box_", snap.box);
  }
  o.put("/walls/position", std::vector<double>(s.walls.position.begin(), s.walls.position.end()), {6});
  o.put("/particles/id", s.particles.id, {n});
  o.put("/particles/position", flatten(s.particles.position), {n, 3});
  o.put("/particles/radius", s.particles.radius, {n});
  o.put("/particles/stress", snap.stress.tensor, {n, 3, 3});
  o.put("/particles/principal_stress", snap.stress.principal, {n, 3});
  o.put("/particles/principal_direction", snap.stress.direction, {n, 3, 3});
  o.put("/particles/candidate", snap.chains.candidate, {n});
  o.put("/particles/chained", snap.chains.chained, {n});
  o.put("/particles/chain_id", snap.chains.chain_id, {n});
  o.put("/particles/coordination", snap.coordination, {n});
  o.put("/particles/kinetic_energy", snap.kinetic_energy, {n});
  o.put("/particles/sliding_index", snap.particle_sliding_index, {n});
  std::vector<int64_t> pair;
  pair.reserve(2 * c);
  for (const auto& pr : s.contacts.pair) {
    pair.push_back(pr[0]);
    pair.push_back(pr[1]);
  }
  o.put("/contacts/pair", pair, {c, 2});
  o.put("/contacts/sliding_index", snap.sliding_index, {c});
  o.put("/contacts/class", snap.contact_class, {c});
  o.put("/chains/length", snap.chains.length, {snap.chains.length.size()});
  o.put("/chains/offset", snap.chains.offset, {snap.chains.offset.size()});
  o.put("/chains/members", snap.chains.members, {snap.chains.members.size()});
  o.put("/statistics/radius_edges", edges(snap.radius_lo, snap.radius_hi, snap.radius_pdf_all.size()),
        {snap.radius_pdf_all.size() + 1});
  o.put("/statistics/radius_pdf_chained", snap.radius_pdf_chained, {snap.radius_pdf_chained.size()});
  o.put("/statistics/radius_pdf_all", snap.radius_pdf_all, {snap.radius_pdf_all.size()});
  o.put("/statistics/sliding_edges", edges(0.0, 1.0, snap.sliding_pdf.size()), {snap.sliding_pdf.size() + 1});
  o.put("/statistics/sliding_pdf", snap.sliding_pdf, {snap.sliding_pdf.size()});
}

void write_series(Out& o, const std::vector<Snapshot>& snaps, const Series& se, const SnapshotOptions& opt) {
  const size_t S = snaps.size();
  auto col = [&](auto f) {
    using T = decltype(f(snaps[0]));
    std::vector<T> v;
    for (const auto& s : snaps) v.push_back(f(s));
    return v;
  };
  o.put("/series/time", se.time, {S});
  std::vector<double> strain;
  for (const auto& e : se.strain) strain.insert(strain.end(), e.begin(), e.end());
  o.put("/series/strain", strain, {S, 3});
  o.put("/series/chained_fraction", col([](const Snapshot& s) { return s.all.chained_fraction; }), {S});
  o.put("/series/chain_count", col([](const Snapshot& s) { return s.chain_count; }), {S});
  o.put("/series/mean_chain_length", col([](const Snapshot& s) { return s.mean_chain_length; }), {S});
  o.put("/series/rattler_fraction", col([](const Snapshot& s) { return s.all.rattler_fraction; }), {S});
  o.put("/series/sliding_fraction_0_9", col([](const Snapshot& s) { return s.all.sliding_fraction_0_9; }), {S});
  o.put("/series/alpha", col([](const Snapshot& s) { return s.alpha.alpha; }), {S});
  o.put("/series/n_chained", se.n_chained, {S});
  o.put("/series/n_born", se.n_born, {S});
  o.put("/series/n_died", se.n_died, {S});
  o.put("/series/n_cc", col([](const Snapshot& s) { return s.all.populations.cc; }), {S});
  o.put("/series/n_nc", col([](const Snapshot& s) { return s.all.populations.nc; }), {S});
  o.put("/series/n_nn", col([](const Snapshot& s) { return s.all.populations.nn; }), {S});
  o.put("/series/mean_coordination_chained", col([](const Snapshot& s) { return s.all.mean_coordination_chained; }),
        {S});
  o.put("/series/mean_kinetic_energy", col([](const Snapshot& s) { return s.all.mean_kinetic_energy; }), {S});
  if (opt.box.active) {
    o.put("/series/box_n_cc", col([](const Snapshot& s) { return s.box.populations.cc; }), {S});
    o.put("/series/box_n_nc", col([](const Snapshot& s) { return s.box.populations.nc; }), {S});
    o.put("/series/box_n_nn", col([](const Snapshot& s) { return s.box.populations.nn; }), {S});
    o.put("/series/box_chained_fraction", col([](const Snapshot& s) { return s.box.chained_fraction; }), {S});
    o.put("/series/box_mean_kinetic_energy", col([](const Snapshot& s) { return s.box.mean_kinetic_energy; }), {S});
    o.put("/series/box_mean_bending_rate", se.box_mean_bending_rate, {S});
  }
  o.put("/series/group_count", se.group_count, {S});
  o.put("/series/mean_bending_angle", se.mean_bending_angle, {S});
  o.put("/series/mean_bending_rate", se.mean_bending_rate, {S});
  const size_t lb = S ? se.lifespan_pdf.size() / S : 0;
  o.put("/series/lifespan_pdf", se.lifespan_pdf, {S, lb});
  o.put("/series/life_expectancy_pdf", se.life_expectancy_pdf, {S, lb});
  o.put("/series/disappeared", se.disappeared, {S});
  o.put("/series/cause_counts", se.cause_counts, {S, 3});
  o.put("/series/future_cause_fraction", se.future_cause_fraction, {S, 3});
  std::vector<int64_t> ids;
  for (const auto& g : se.group_ids) ids.insert(ids.end(), g.begin(), g.end());
  o.put("/series/group_ids", ids, {se.group_ids.size(), 3});
  const size_t d = se.event_group.size();
  o.put("/series/event_group", se.event_group, {d});
  o.put("/series/event_state", se.event_state, {d});
  o.put("/series/event_time", se.event_time, {d});
  o.put("/series/event_cause", se.event_cause, {d});
  o.put("/series/event_primary", se.event_primary, {d});
  const size_t n0 = se.lifespan_time.size();
  o.put("/series/lifespan_time", se.lifespan_time, {n0});
  o.put("/series/lifespan_strain", se.lifespan_strain, {n0});
  o.put("/series/radius_edges", se.radius_edges, {se.radius_edges.size()});
  o.put("/series/mean_lifespan_strain", se.mean_lifespan_strain_by_radius, {se.mean_lifespan_strain_by_radius.size()});
  o.put("/series/chained_by_radius", se.chained_by_radius, {se.chained_by_radius.size()});
  o.put("/series/detachment_time", se.detachment_time, {n0});
  o.put("/series/detachment_state", se.detachment_state, {n0});
}

std::string xdmf_text(const std::string& h5_name, const std::vector<Snapshot>& snaps, const std::vector<State>& states) {
  XdmfWriter x(h5_name);
  x.begin_temporal_collection("chains");
  for (size_t k = 0; k < snaps.size(); ++k) {
    const std::string g = k == 0 ? "" : snapshot_group(k);
    const size_t n = states[k].particles.size();
    auto attr = [&](const std::string& name, const std::string& kind, const std::vector<size_t>& dims,
                    const std::string& type, int precision) {
      x.attribute(name, kind, "Node", {g + "/particles/" + name, dims, type, precision});
    };
    char time[32];
    std::snprintf(time, sizeof time, "%.17g", snaps[k].time);
    x.begin_grid("snapshot" + std::to_string(k));
    x.time(time);
    x.topology("Polyvertex", n, 1);
    x.geometry_xyz({g + "/particles/position", {n, 3}, "Float", 8});
    attr("radius", "Scalar", {n}, "Float", 8);
    attr("id", "Scalar", {n}, "Int", 8);
    attr("chain_id", "Scalar", {n}, "Int", 8);
    attr("chained", "Scalar", {n}, "UChar", 1);
    attr("candidate", "Scalar", {n}, "UChar", 1);
    attr("principal_stress", "Vector", {n, 3}, "Float", 8);
    attr("stress", "Tensor", {n, 3, 3}, "Float", 8);
    attr("sliding_index", "Scalar", {n}, "Float", 8);
    attr("coordination", "Scalar", {n}, "Int", 8);
    attr("kinetic_energy", "Scalar", {n}, "Float", 8);
    x.end_grid();
  }
  x.end_grid();
  return x.text();
}

}  // namespace

void write_chains(const std::string& path, const std::vector<std::string>& sources, const std::vector<State>& states,
                  const std::vector<Snapshot>& snaps, const Series& series, const SnapshotOptions& options,
                  const Provenance& prov) {
  const std::string xmf = xdmf_path(path);
  if (xmf == path) throw InputError(path + ": the output must not end in .xmf");
  std::vector<std::string> hashes;
  for (const auto& in : prov.inputs) hashes.push_back(sha256_file(in));
  const Schema& sc = schema(kChainsSchemaName);
  H5Writer w(path);
  Out o(w, sc);
  o.put_attr("/@schema", std::string(kChainsSchemaId));
  o.put_attr("/@schema_version", int64_t{1});
  o.put_attr("/@snapshot_count", static_cast<int64_t>(snaps.size()));
  for (size_t k = 0; k < snaps.size(); ++k) {
    o.prefix = k == 0 ? "" : snapshot_group(k);
    write_snapshot(o, sources[k], states[k], snaps[k], options);
  }
  o.prefix = "";
  write_series(o, snaps, series, options);
  o.put_attr("/provenance@tool", prov.tool);
  o.put_attr("/provenance@version", std::string(kVersion));
  o.put_attr("/provenance@command_line", prov.command_line);
  o.put_attr("/provenance@created_utc", utc_now());
  o.put_attr("/provenance@threads", static_cast<int64_t>(prov.threads));
  o.put_attr("/provenance@input_files", prov.inputs);
  o.put_attr("/provenance@input_sha256", hashes);

  commit_with_xdmf(w, xdmf_text(std::filesystem::path(path).filename().string(), snaps, states));
}

SphereSample read_spheres(const std::string& path, int snapshot) {
  SphereSample out;
  std::string schema_id;
  {
    H5Reader r(path);
    if (!r.has_attr("/", "schema")) r.fail("/@schema", "missing: not a granular-lab file");
    schema_id = r.attr_string("/", "schema");
  }
  if (schema_id == kStateSchemaId) {
    if (snapshot != 0) throw InputError(path + ": a state file has only snapshot 0");
    State s = read_state(path);
    out.position = s.particles.position;
    out.radius = s.particles.radius;
    for (int w = 0; w < 6; ++w) out.walls[w] = s.walls.position[w];
    out.kind = "state";
    return out;
  }
  H5Reader r(path);
  validate_against_schema(r, kChainsSchemaName);
  const int64_t count = r.attr_int64("/", "snapshot_count");
  if (snapshot < 0 || snapshot >= count)
    throw InputError(path + ": snapshot " + std::to_string(snapshot) + " out of range [0, " + std::to_string(count) +
                     ")");
  const std::string g = snapshot == 0 ? "" : snapshot_group(static_cast<size_t>(snapshot));
  std::vector<double> x = r.read_doubles(g + "/particles/position", {-1, 3});
  const int64_t n = static_cast<int64_t>(x.size() / 3);
  out.radius = r.read_doubles(g + "/particles/radius", {n});
  for (int64_t p = 0; p < n; ++p) out.position.push_back({x[3 * p], x[3 * p + 1], x[3 * p + 2]});
  for (int64_t v : r.read_int64(g + "/particles/chained", {n})) {
    if (v != 0 && v != 1) r.fail(g + "/particles/chained", "values must be 0 or 1");
    out.chained.push_back(static_cast<uint8_t>(v));
  }
  std::vector<double> w = r.read_doubles(g + "/walls/position", {6});
  for (int k = 0; k < 6; ++k) out.walls[k] = w[k];
  for (int ax = 0; ax < 3; ++ax)
    if (!(out.walls[2 * ax + 1] > out.walls[2 * ax])) r.fail(g + "/walls/position", "max plane not above min plane");
  for (double rad : out.radius)
    if (!(rad > 0)) r.fail(g + "/particles/radius", "radii must be positive");
  out.kind = "chains";
  return out;
}

}  // namespace lab::micro
