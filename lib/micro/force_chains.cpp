#include "micro/force_chains.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/constants.hpp"

namespace lab::micro {

Adjacency adjacency(const State& s) {
  const size_t n = s.particles.size(), nc = s.contacts.size();
  Adjacency a;
  a.start.assign(n + 1, 0);
  for (const auto& pr : s.contacts.pair) {
    ++a.start[pr[0] + 1];
    ++a.start[pr[1] + 1];
  }
  for (size_t p = 0; p < n; ++p) a.start[p + 1] += a.start[p];
  a.neighbour.resize(2 * nc);
  a.contact.resize(2 * nc);
  std::vector<int64_t> fill(a.start.begin(), a.start.end() - 1);
  for (size_t c = 0; c < nc; ++c) {
    const int64_t i = s.contacts.pair[c][0], j = s.contacts.pair[c][1];
    a.neighbour[fill[i]] = j;
    a.contact[fill[i]++] = static_cast<int64_t>(c);
    a.neighbour[fill[j]] = i;
    a.contact[fill[j]++] = static_cast<int64_t>(c);
  }
  // Neighbours in increasing index: results independent of the contact order.
  std::vector<std::pair<int64_t, int64_t>> tmp;
  for (size_t p = 0; p < n; ++p) {
    tmp.clear();
    for (int64_t k = a.start[p]; k < a.start[p + 1]; ++k) tmp.push_back({a.neighbour[k], a.contact[k]});
    std::sort(tmp.begin(), tmp.end());
    for (int64_t k = a.start[p]; k < a.start[p + 1]; ++k) {
      a.neighbour[k] = tmp[k - a.start[p]].first;
      a.contact[k] = tmp[k - a.start[p]].second;
    }
  }
  return a;
}

double alignment(const Vec3& xp, const Vec3& xq, const Vec3& major_p) {
  const Vec3 b = xq - xp;
  const double l = norm(b);
  return l > 0 ? std::abs(dot(b, major_p)) / l : 0.0;
}

size_t ChainResult::chained_count() const { return static_cast<size_t>(std::count(chained.begin(), chained.end(), 1)); }

ChainSegments chain_segments(const ChainResult& c) {
  ChainSegments out;
  for (size_t k = 0; k < c.length.size(); ++k)
    for (int64_t m = c.offset[k]; m + 1 < c.offset[k + 1]; ++m) {
      out.pair.push_back(c.members[m]);
      out.pair.push_back(c.members[m + 1]);
      out.chain.push_back(static_cast<int64_t>(k));
    }
  return out;
}

ChainLinks chain_links(const State& s, const Adjacency& adj, const ParticleStress& ps,
                       const std::vector<uint8_t>& cand, double theta_max_deg) {
  // A hair of slack so that theta_max = 45 deg accepts an exact 45 deg contact.
  const double cos_max = std::cos(deg_to_rad(theta_max_deg)) - 1e-12;
  const auto& X = s.particles.position;
  ChainLinks L;
  L.side_here.assign(adj.neighbour.size(), -1);
  L.side_there.assign(adj.neighbour.size(), -1);
  for (size_t p = 0; p < s.particles.size(); ++p) {
    if (!cand[p]) continue;
    const Vec3 dp = ps.major(p);
    for (int64_t k = adj.start[p]; k < adj.start[p + 1]; ++k) {
      const size_t q = static_cast<size_t>(adj.neighbour[k]);
      if (!cand[q]) continue;
      const Vec3 b = X[q] - X[p];
      const double l = norm(b);
      if (!(l > 0)) continue;
      const Vec3 dq = ps.major(q);
      const double cp = dot(b, dp) / l, cq = dot(b, dq) / l;
      if (std::abs(cp) < cos_max || std::abs(cq) < cos_max) continue;
      L.side_here[k] = cp >= 0 ? 0 : 1;
      L.side_there[k] = -cq >= 0 ? 0 : 1;  // p seen from q: direction -b
    }
  }
  return L;
}

ChainResult find_chains(const State& s, const Adjacency& adj, const ParticleStress& ps, const ChainParams& prm) {
  const size_t n = s.particles.size();
  ChainResult r;
  r.candidate.assign(n, 0);
  r.chained.assign(n, 0);
  r.chain_id.assign(n, -1);
  r.offset.push_back(0);
  if (n == 0) return r;
  double sum = 0;
  for (size_t p = 0; p < n; ++p) sum += ps.sigma1(p);
  r.mean_sigma1 = sum / static_cast<double>(n);
  r.threshold = prm.stress_ratio * r.mean_sigma1;
  for (size_t p = 0; p < n; ++p) r.candidate[p] = ps.sigma1(p) > 0 && ps.sigma1(p) >= r.threshold;
  const ChainLinks L = chain_links(s, adj, ps, r.candidate, prm.theta_max_deg);
  const int64_t lmin = std::max<int64_t>(1, prm.min_length);

  // Chained set: capped longest straight walks per (particle, side).
  // After k rounds walk = min(cap, longest walk of at most k links). A walk
  // longer than the 2n (particle, side) states repeats one and goes on for
  // ever: after 2n + 1 rounds the values are final (those still growing
  // reach the cap), so the loop never runs to a huge L_min.
  const int64_t cap = lmin - 1;
  const int64_t rounds = std::min<int64_t>(cap, 2 * static_cast<int64_t>(n) + 1);
  std::vector<int64_t> walk(2 * n, 0), next(2 * n, 0);
  for (int64_t round = 0; round < rounds; ++round) {
    std::fill(next.begin(), next.end(), 0);
    for (size_t p = 0; p < n; ++p)
      for (int64_t k = adj.start[p]; k < adj.start[p + 1]; ++k) {
        if (L.side_here[k] < 0) continue;
        const size_t q = static_cast<size_t>(adj.neighbour[k]);
        const int64_t cont = walk[2 * q + (1 - L.side_there[k])];
        int64_t& w = next[2 * p + L.side_here[k]];
        w = std::max(w, std::min(cap, 1 + cont));
      }
    const bool settled = next == walk;
    walk.swap(next);
    if (settled) break;
  }
  if (rounds < cap)
    for (int64_t& w : walk)
      if (w >= rounds) w = cap;
  // 1 + w_a + w_b >= L_min, without the overflow of the sum at a huge L_min.
  for (size_t p = 0; p < n; ++p) r.chained[p] = r.candidate[p] && walk[2 * p] >= lmin - 1 - walk[2 * p + 1];

  // One pass of chain growth.
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return ps.sigma1(a) > ps.sigma1(b); });
  std::vector<uint8_t> in_path(n, 0);
  std::vector<int64_t> fwd, bwd;
  const auto& X = s.particles.position;
  for (size_t seed : order) {
    if (!r.candidate[seed] || r.chain_id[seed] >= 0) continue;
    fwd.clear();
    bwd.clear();
    in_path[seed] = 1;
    for (int side = 0; side < 2; ++side) {
      auto& out = side == 0 ? fwd : bwd;
      size_t cur = seed;
      int cur_side = side;
      while (true) {
        int64_t best = -1;
        double best_align = -1;
        const Vec3 d = ps.major(cur);
        for (int64_t k = adj.start[cur]; k < adj.start[cur + 1]; ++k) {
          if (L.side_here[k] != cur_side) continue;
          const size_t q = static_cast<size_t>(adj.neighbour[k]);
          if (r.chain_id[q] >= 0 || in_path[q]) continue;
          const double a = alignment(X[cur], X[q], d);
          if (a > best_align) {
            best_align = a;
            best = k;
          }
        }
        if (best < 0) break;
        const size_t q = static_cast<size_t>(adj.neighbour[best]);
        out.push_back(static_cast<int64_t>(q));
        in_path[q] = 1;
        cur_side = 1 - L.side_there[best];
        cur = q;
      }
    }
    in_path[seed] = 0;
    for (int64_t q : fwd) in_path[q] = 0;
    for (int64_t q : bwd) in_path[q] = 0;
    const int64_t len = 1 + static_cast<int64_t>(fwd.size() + bwd.size());
    if (len < lmin) continue;
    const int64_t id = static_cast<int64_t>(r.length.size());
    for (auto it = bwd.rbegin(); it != bwd.rend(); ++it) r.members.push_back(*it);
    r.members.push_back(static_cast<int64_t>(seed));
    for (int64_t q : fwd) r.members.push_back(q);
    for (int64_t k = r.offset.back(); k < static_cast<int64_t>(r.members.size()); ++k) r.chain_id[r.members[k]] = id;
    r.length.push_back(len);
    r.offset.push_back(static_cast<int64_t>(r.members.size()));
  }
  return r;
}

}  // namespace lab::micro
