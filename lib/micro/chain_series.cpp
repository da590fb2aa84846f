#include "micro/chain_series.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>

#include "core/constants.hpp"

namespace lab::micro {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Key = std::array<int64_t, 3>;

// Angle between the successive contact directions x_b - x_a and x_c - x_b:
// 0 for a straight group (Fig. 4.16).
double bending_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = b - a, v = c - b;
  const double nu = norm(u), nv = norm(v);
  if (!(nu > 0 && nv > 0)) return 0.0;
  return std::acos(std::clamp(dot(u, v) / (nu * nv), -1.0, 1.0));
}

// One state of the series with what its groups are read from: its
// adjacency, chain links and the row of each particle id.
struct AnalyzedState {
  const State* s;
  const Snapshot* snap;
  Adjacency adj;
  ChainLinks links;
  std::unordered_map<int64_t, int64_t> index;  // id -> row

  int64_t row(int64_t id) const {
    auto it = index.find(id);
    return it == index.end() ? -1 : it->second;
  }
  // Adjacency entry of contact p-q, -1 if they do not touch.
  int64_t entry(int64_t p, int64_t q) const {
    const int64_t* lo = adj.neighbour.data() + adj.start[p];
    const int64_t* hi = adj.neighbour.data() + adj.start[p + 1];
    const int64_t* it = std::lower_bound(lo, hi, q);
    return it != hi && *it == q ? it - adj.neighbour.data() : -1;
  }
};

// Why group (a, b, c) is not identified in state f (0 if it is).
int32_t group_causes(const AnalyzedState& f, const Key& ids, double theta_max_deg) {
  const int64_t a = f.row(ids[0]), b = f.row(ids[1]), c = f.row(ids[2]);
  if (a < 0 || b < 0 || c < 0) return kContactLoss;
  int32_t mask = 0;
  const int64_t kab = f.entry(b, a), kcb = f.entry(b, c);
  if (kab < 0 || kcb < 0) mask |= kContactLoss;
  const auto& cand = f.snap->chains.candidate;
  if (!cand[a] || !cand[b] || !cand[c]) mask |= kUnloading;
  const double cos_max = std::cos(deg_to_rad(theta_max_deg)) - 1e-12;
  const auto& X = f.s->particles.position;
  const auto& ps = f.snap->stress;
  int side_a = -1, side_c = -1;
  for (int k = 0; k < 2; ++k) {
    const int64_t o = k == 0 ? a : c;
    if ((k == 0 ? kab : kcb) < 0) continue;
    const Vec3 br = X[o] - X[b];
    const double l = norm(br);
    const double cb = l > 0 ? dot(br, ps.major(b)) / l : 0.0;
    const double co = l > 0 ? dot(br, ps.major(o)) / l : 0.0;
    if (std::abs(cb) < cos_max || std::abs(co) < cos_max) mask |= kMisalignment;
    (k == 0 ? side_a : side_c) = cb >= 0 ? 0 : 1;
  }
  if (side_a >= 0 && side_c >= 0 && side_a == side_c) mask |= kMisalignment;
  return mask;
}

int32_t primary(int32_t mask) {
  if (mask & kContactLoss) return kContactLoss;
  if (mask & kUnloading) return kUnloading;
  return mask & kMisalignment ? kMisalignment : 0;
}

int cause_slot(int32_t cause) { return cause == kContactLoss ? 0 : cause == kUnloading ? 1 : 2; }


// Every state of the series with the analysis its groups are read from
// (section 1 of analyze_series); the times and strains of the series.
std::vector<AnalyzedState> analyze_states(const std::vector<State>& states, const std::vector<Snapshot>& snaps,
                                          const SnapshotOptions& o, Series& out) {
  const size_t S = states.size();
  std::vector<AnalyzedState> F(S);
  for (size_t k = 0; k < S; ++k) {
    AnalyzedState& f = F[k];
    f.s = &states[k];
    f.snap = &snaps[k];
    f.adj = adjacency(states[k]);
    f.links = chain_links(states[k], f.adj, snaps[k].stress, snaps[k].chains.candidate, o.chains.theta_max_deg);
    f.index.reserve(states[k].particles.size());
    for (size_t p = 0; p < states[k].particles.size(); ++p) f.index[states[k].particles.id[p]] = static_cast<int64_t>(p);
    out.time.push_back(snaps[k].time);
    out.strain.push_back(snaps[k].strain);
  }
  return F;
}

// Renewal of the chained set against state 0.
void chained_renewal(const std::vector<State>& states, const std::vector<Snapshot>& snaps,
                     const std::vector<AnalyzedState>& F, Series& out) {
  const size_t S = states.size();
  const State& s0 = states[0];
  const size_t n0 = s0.particles.size();
  for (size_t k = 0; k < S; ++k) {
    const auto& ch = snaps[k].chains.chained;
    int64_t tot = 0, born = 0, died = 0;
    for (size_t p = 0; p < ch.size(); ++p) {
      if (!ch[p]) continue;
      ++tot;
      const int64_t r0 = F[0].row(states[k].particles.id[p]);
      if (r0 < 0 || !snaps[0].chains.chained[r0]) ++born;
    }
    for (size_t p = 0; p < n0; ++p) {
      if (!snaps[0].chains.chained[p]) continue;
      const int64_t r = F[k].row(s0.particles.id[p]);
      if (r < 0 || !ch[r]) ++died;
    }
    out.n_chained.push_back(tot);
    out.n_born.push_back(born);
    out.n_died.push_back(died);
  }
}

// Lifespans of the initially chained particles and detachment events.
void particle_lifespans(const std::vector<State>& states, const std::vector<Snapshot>& snaps,
                        const std::vector<AnalyzedState>& F, const SeriesOptions& so, Series& out) {
  const size_t S = states.size();
  const State& s0 = states[0];
  const size_t n0 = s0.particles.size();
  out.lifespan_time.assign(n0, kNaN);
  out.lifespan_strain.assign(n0, kNaN);
  out.detachment_time.assign(n0, kNaN);
  out.detachment_state.assign(n0, -1);
  for (size_t p = 0; p < n0; ++p) {
    const int64_t id = s0.particles.id[p];
    if (snaps[0].chains.chained[p]) {
      size_t last = 0;
      for (size_t k = 1; k < S; ++k) {
        const int64_t r = F[k].row(id);
        if (r < 0 || !snaps[k].chains.chained[r]) break;
        last = k;
      }
      out.lifespan_time[p] = out.time[last] - out.time[0];
      out.lifespan_strain[p] = std::abs(out.strain[last][2] - out.strain[0][2]);
    }
    for (size_t k = 0; k < S; ++k) {
      const int64_t r = F[k].row(id);
      if (r >= 0 && snaps[k].coordination[r] == 0) {
        out.detachment_time[p] = out.time[k];
        out.detachment_state[p] = static_cast<int64_t>(k);
        break;
      }
    }
  }
  const int rb = std::max(1, so.radius_bins);
  const double rlo = snaps[0].radius_lo, rhi = snaps[0].radius_hi;
  out.radius_edges.resize(rb + 1);
  for (int b = 0; b <= rb; ++b) out.radius_edges[b] = rlo + (rhi - rlo) * b / rb;
  out.mean_lifespan_strain_by_radius.assign(rb, 0.0);
  out.chained_by_radius.assign(rb, 0);
  for (size_t p = 0; p < n0; ++p) {
    if (std::isnan(out.lifespan_strain[p])) continue;
    int b = rhi > rlo ? static_cast<int>((s0.particles.radius[p] - rlo) / (rhi - rlo) * rb) : 0;
    b = std::clamp(b, 0, rb - 1);
    out.mean_lifespan_strain_by_radius[b] += out.lifespan_strain[p];
    ++out.chained_by_radius[b];
  }
  for (int b = 0; b < rb; ++b)
    out.mean_lifespan_strain_by_radius[b] =
        out.chained_by_radius[b] ? out.mean_lifespan_strain_by_radius[b] / out.chained_by_radius[b] : kNaN;
}

// 3-particle groups present in each state: their indices in out.group_ids,
// sorted, per state.
std::vector<std::vector<int64_t>> present_groups(const std::vector<AnalyzedState>& F, Series& out) {
  const size_t S = F.size();
  std::map<Key, int64_t> group_of;
  std::vector<std::vector<int64_t>> present(S);  // group indices, per state
  for (size_t k = 0; k < S; ++k) {
    const AnalyzedState& f = F[k];
    const auto& ids = f.s->particles.id;
    for (size_t b = 0; b < f.s->particles.size(); ++b)
      for (int64_t k1 = f.adj.start[b]; k1 < f.adj.start[b + 1]; ++k1) {
        if (f.links.side_here[k1] != 0) continue;
        for (int64_t k2 = f.adj.start[b]; k2 < f.adj.start[b + 1]; ++k2) {
          if (f.links.side_here[k2] != 1) continue;
          int64_t ia = ids[f.adj.neighbour[k1]], ic = ids[f.adj.neighbour[k2]];
          if (ia > ic) std::swap(ia, ic);
          const Key key{ia, ids[b], ic};
          auto it = group_of.emplace(key, static_cast<int64_t>(out.group_ids.size())).first;
          if (it->second == static_cast<int64_t>(out.group_ids.size())) out.group_ids.push_back(key);
          present[k].push_back(it->second);
        }
      }
    std::sort(present[k].begin(), present[k].end());
    out.group_count.push_back(static_cast<int64_t>(present[k].size()));
  }
  return present;
}

// Bending angle and rate.
void bending(const std::vector<State>& states, const std::vector<AnalyzedState>& F,
             const std::vector<std::vector<int64_t>>& present, const SnapshotOptions& o, Series& out) {
  const size_t S = states.size();
  auto beta = [&](size_t k, const Key& key, int64_t* middle_row) {
    const AnalyzedState& f = F[k];
    const int64_t a = f.row(key[0]), b = f.row(key[1]), c = f.row(key[2]);
    if (middle_row) *middle_row = b;
    if (a < 0 || b < 0 || c < 0) return kNaN;
    const auto& X = f.s->particles.position;
    return bending_angle(X[a], X[b], X[c]);
  };
  out.mean_bending_angle.assign(S, 0.0);
  out.mean_bending_rate.assign(S, 0.0);
  out.box_mean_bending_rate.assign(S, 0.0);
  for (size_t k = 0; k < S; ++k) {
    double sum = 0;
    for (int64_t g : present[k]) sum += beta(k, out.group_ids[g], nullptr);
    out.mean_bending_angle[k] = present[k].empty() ? 0.0 : sum / static_cast<double>(present[k].size());
    if (k == 0 || !(out.time[k] > out.time[k - 1])) continue;
    double rate = 0, box_rate = 0;
    int64_t n = 0, nb = 0;
    for (int64_t g : present[k - 1]) {
      int64_t mid = -1;
      const double b0 = beta(k - 1, out.group_ids[g], &mid);
      const double b1 = beta(k, out.group_ids[g], nullptr);
      if (std::isnan(b0) || std::isnan(b1)) continue;
      const double r = (b1 - b0) / (out.time[k] - out.time[k - 1]);
      rate += r;
      ++n;
      if (o.box.active && o.box.contains(states[k - 1].particles.position[mid])) {
        box_rate += r;
        ++nb;
      }
    }
    out.mean_bending_rate[k] = n ? rate / static_cast<double>(n) : 0.0;
    out.box_mean_bending_rate[k] = nb ? box_rate / static_cast<double>(nb) : 0.0;
  }
}

// Lifespan and life expectancy (eq. 4.7-4.8), disappearance events.
// here[g * S + k]: group g is present in state k.
void group_lifespans(const std::vector<AnalyzedState>& F, const std::vector<uint8_t>& here, const SnapshotOptions& o,
                     const SeriesOptions& so, Series& out) {
  const size_t S = F.size();
  const size_t G = out.group_ids.size();
  const int lb = std::max(1, so.lifespan_bins);
  out.lifespan_pdf.assign(S * lb, 0.0);
  out.life_expectancy_pdf.assign(S * lb, 0.0);
  out.disappeared.assign(S, 0);
  out.cause_counts.assign(S * 3, 0);
  out.future_cause_fraction.assign(S * 3, 0.0);
  const double t0 = out.time.front(), tf = out.time.back();
  std::vector<std::vector<double>> lsv(S), lev(S);
  std::vector<std::array<int64_t, 3>> future(S, {0, 0, 0});
  std::vector<int64_t> future_total(S, 0);
  for (size_t g = 0; g < G; ++g) {
    const uint8_t* h = &here[g * S];
    size_t k = 0;
    while (k < S) {
      if (!h[k]) {
        ++k;
        continue;
      }
      size_t end = k;
      while (end + 1 < S && h[end + 1]) ++end;  // run [k, end]
      int32_t cause = 0;
      if (end + 1 < S) {
        cause = group_causes(F[end + 1], out.group_ids[g], o.chains.theta_max_deg);
        out.event_group.push_back(static_cast<int64_t>(g));
        out.event_state.push_back(static_cast<int64_t>(end + 1));
        out.event_time.push_back(out.time[end + 1]);
        out.event_cause.push_back(cause);
        out.event_primary.push_back(primary(cause));
        ++out.disappeared[end + 1];
        for (int c = 0; c < 3; ++c)
          if (cause & (1 << c)) ++out.cause_counts[3 * (end + 1) + c];
      }
      for (size_t j = k; j <= end; ++j) {
        const double tj = out.time[j];
        // eq. 4.7; at t = t_i the group has existed "since the start": 1.
        lsv[j].push_back(tj > t0 ? (tj - out.time[k]) / (tj - t0) : 1.0);
        // eq. 4.8; at t = t_f it lives to the end: 1.
        lev[j].push_back(tf > tj ? (out.time[end] - tj) / (tf - tj) : 1.0);
        if (end + 1 < S && primary(cause)) {
          ++future[j][cause_slot(primary(cause))];
          ++future_total[j];
        }
      }
      k = end + 1;
    }
  }
  for (size_t k = 0; k < S; ++k) {
    const auto ps = density(lsv[k], 0.0, 1.0, lb), pe = density(lev[k], 0.0, 1.0, lb);
    std::copy(ps.begin(), ps.end(), out.lifespan_pdf.begin() + k * lb);
    std::copy(pe.begin(), pe.end(), out.life_expectancy_pdf.begin() + k * lb);
    for (int c = 0; c < 3; ++c)
      out.future_cause_fraction[3 * k + c] =
          future_total[k] ? static_cast<double>(future[k][c]) / static_cast<double>(future_total[k]) : 0.0;
  }
}

}  // namespace

Series analyze_series(const std::vector<State>& states, const std::vector<Snapshot>& snaps,
                      const SnapshotOptions& o, const SeriesOptions& so) {
  Series out;
  const size_t S = states.size();
  out.count = S;
  if (S == 0) return out;
  const std::vector<AnalyzedState> F = analyze_states(states, snaps, o, out);
  chained_renewal(states, snaps, F, out);
  particle_lifespans(states, snaps, F, so, out);
  const std::vector<std::vector<int64_t>> present = present_groups(F, out);
  const size_t G = out.group_ids.size();
  std::vector<uint8_t> here(G * S, 0);
  for (size_t k = 0; k < S; ++k)
    for (int64_t g : present[k]) here[static_cast<size_t>(g) * S + k] = 1;
  bending(states, F, present, o, out);
  group_lifespans(F, here, o, so, out);
  return out;
}

}  // namespace lab::micro
