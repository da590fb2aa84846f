#include "micro/chain_snapshot.hpp"

#include <algorithm>

namespace lab::micro {

RegionStats region_stats(const State& s, const Snapshot& snap, const ControlBox& box) {
  RegionStats r;
  const auto& P = s.particles;
  double z_sum = 0, zc_sum = 0, ke = 0;
  for (size_t p = 0; p < P.size(); ++p) {
    if (!box.contains(P.position[p])) continue;
    ++r.particles;
    z_sum += static_cast<double>(snap.coordination[p]);
    ke += snap.kinetic_energy[p];
    if (snap.coordination[p] == 0) ++r.rattlers;
    if (snap.chains.chained[p]) {
      ++r.chained;
      zc_sum += static_cast<double>(snap.coordination[p]);
    }
  }
  for (size_t c = 0; c < s.contacts.size(); ++c) {
    const auto i = s.contacts.pair[c][0], j = s.contacts.pair[c][1];
    if (box.active && !box.contains(contact_point(P.position[i], P.radius[i], P.position[j], P.radius[j]))) continue;
    ++r.contacts;
    if (snap.sliding_index[c] > 0.9) ++r.sliding_0_9;
  }
  r.populations = count_populations(s, snap.contact_class, box);
  const double np = static_cast<double>(r.particles);
  if (r.particles > 0) {
    r.chained_fraction = r.chained / np;
    r.rattler_fraction = r.rattlers / np;
    r.mean_coordination = z_sum / np;
    r.mean_kinetic_energy = ke / np;
  }
  if (r.chained > 0) r.mean_coordination_chained = zc_sum / static_cast<double>(r.chained);
  if (r.contacts > 0) r.sliding_fraction_0_9 = static_cast<double>(r.sliding_0_9) / static_cast<double>(r.contacts);
  return r;
}

Snapshot analyze_snapshot(const State& s, const SnapshotOptions& o) {
  Snapshot snap;
  const auto& P = s.particles;
  const size_t n = P.size();
  snap.time = s.time;
  const auto e = wall_strain(s.walls, s.reference_length);
  snap.strain = {e[0], e[4], e[8]};
  snap.stress = particle_stress(s, o.walls);
  const Adjacency adj = adjacency(s);
  snap.chains = find_chains(s, adj, snap.stress, o.chains);
  if (o.walls) {
    snap.coordination = coordination(s);
  } else {
    snap.coordination.assign(n, 0);
    for (size_t p = 0; p < n; ++p) snap.coordination[p] = static_cast<int64_t>(adj.degree(p));
  }
  snap.kinetic_energy = kinetic_energy(s);
  snap.sliding_index = contact_sliding_index(s);
  snap.particle_sliding_index.assign(n, 0.0);
  for (size_t c = 0; c < s.contacts.size(); ++c)
    for (int k = 0; k < 2; ++k) {
      double& v = snap.particle_sliding_index[s.contacts.pair[c][k]];
      v = std::max(v, snap.sliding_index[c]);
    }
  snap.contact_class = contact_classes(s, snap.chains.chained);
  snap.all = region_stats(s, snap, ControlBox{});
  if (o.box.active) snap.box = region_stats(s, snap, o.box);
  snap.chain_count = static_cast<int64_t>(snap.chains.length.size());
  if (snap.chain_count > 0) {
    double sum = 0;
    for (int64_t l : snap.chains.length) sum += static_cast<double>(l);
    snap.mean_chain_length = sum / static_cast<double>(snap.chain_count);
  }

  double rmean = 0;
  snap.radius_lo = n ? *std::min_element(P.radius.begin(), P.radius.end()) : 0;
  snap.radius_hi = n ? *std::max_element(P.radius.begin(), P.radius.end()) : 0;
  for (double r : P.radius) rmean += r;
  if (n) rmean /= static_cast<double>(n);
  snap.fine_radius = o.fine_radius > 0 ? o.fine_radius : rmean;
  snap.alpha = stress_reduction(s, snap.stress, snap.fine_radius);

  std::vector<double> rc;
  for (size_t p = 0; p < n; ++p)
    if (snap.chains.chained[p]) rc.push_back(P.radius[p]);
  const double hi = snap.radius_hi > snap.radius_lo ? snap.radius_hi : snap.radius_lo * 1.000001 + 1e-300;
  snap.radius_hi = hi;
  snap.radius_pdf_chained = density(rc, snap.radius_lo, hi, o.radius_bins);
  snap.radius_pdf_all = density(P.radius, snap.radius_lo, hi, o.radius_bins);
  snap.sliding_pdf = density(snap.sliding_index, 0.0, 1.0, o.sliding_bins);
  return snap;
}

}  // namespace lab::micro
