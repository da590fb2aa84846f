// Transport rule and paths (header).
#include "transport/propagation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/constants.hpp"
#include "core/error.hpp"

namespace lab::transport {
namespace {

// Nearest point of a set (uniform grid, rings searched outwards).
class Nearest {
 public:
  explicit Nearest(const std::vector<Vec3>& pts) : pts_(pts) {
    lo_ = {1e300, 1e300, 1e300};
    Vec3 hi{-1e300, -1e300, -1e300};
    for (const Vec3& p : pts)
      for (int a = 0; a < 3; ++a) {
        lo_[a] = std::min(lo_[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
      }
    span_ = std::max({hi.x - lo_.x, hi.y - lo_.y, hi.z - lo_.z, 1e-300});
    const double per_axis = std::max(1.0, std::cbrt(static_cast<double>(pts.size()) / 2.0));
    h_ = span_ / per_axis;
    for (int a = 0; a < 3; ++a) n_[a] = std::max(1, static_cast<int>((hi[a] - lo_[a]) / h_) + 1);
    start_.assign(static_cast<size_t>(n_[0]) * n_[1] * n_[2] + 1, 0);
    for (const Vec3& p : pts) ++start_[cell(p) + 1];
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    items_.resize(pts.size());
    std::vector<int64_t> fill(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < pts.size(); ++i) items_[fill[cell(pts[i])]++] = static_cast<int64_t>(i);
  }
  double span() const { return span_; }

  // Index of the nearest point (lowest index on ties); distance in *d.
  int64_t find(const Vec3& y, double* d) const {
    int c[3];
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>(std::floor((y[a] - lo_[a]) / h_)), 0, n_[a] - 1);
    int64_t best = -1;
    double best2 = std::numeric_limits<double>::infinity();
    const int max_ring = std::max({n_[0], n_[1], n_[2]});
    for (int ring = 0; ring <= max_ring; ++ring) {
      for (int i = c[0] - ring; i <= c[0] + ring; ++i)
        for (int j = c[1] - ring; j <= c[1] + ring; ++j)
          for (int k = c[2] - ring; k <= c[2] + ring; ++k) {
            if (std::max({std::abs(i - c[0]), std::abs(j - c[1]), std::abs(k - c[2])}) != ring) continue;
            if (i < 0 || j < 0 || k < 0 || i >= n_[0] || j >= n_[1] || k >= n_[2]) continue;
            const size_t cc = (static_cast<size_t>(i) * n_[1] + j) * n_[2] + k;
            for (int64_t q = start_[cc]; q < start_[cc + 1]; ++q) {
              const int64_t p = items_[q];
              const double d2 = norm2(pts_[p] - y);
              if (d2 < best2 || (d2 == best2 && p < best)) {
                best2 = d2;
                best = p;
              }
            }
          }
      // every point outside the searched rings is at least ring * h away
      // from y's cell, so once that exceeds the best distance we are done
      if (best >= 0 && ring * h_ >= std::sqrt(best2)) break;
    }
    if (d) *d = std::sqrt(best2);
    return best;
  }

 private:
  size_t cell(const Vec3& y) const {
    int c[3];
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>((y[a] - lo_[a]) / h_), 0, n_[a] - 1);
    return (static_cast<size_t>(c[0]) * n_[1] + c[1]) * n_[2] + c[2];
  }
  const std::vector<Vec3>& pts_;
  Vec3 lo_;
  double span_ = 1, h_ = 1;
  int n_[3] = {1, 1, 1};
  std::vector<int64_t> start_, items_;
};

}  // namespace

PressureMap linear_pressure(const Network& n, double theta_deg, double gradient) {
  // Exact axes for multiples of 90 degrees (cos(pi/2) would leave a 6e-17
  // component along x, enough to order pores of equal pressure).
  double deg = std::fmod(theta_deg, 360.0);
  if (deg < 0) deg += 360.0;
  Vec3 e;
  if (deg == 0) e = {1, 0, 0};
  else if (deg == 90) e = {0, 0, 1};
  else if (deg == 180) e = {-1, 0, 0};
  else if (deg == 270) e = {0, 0, -1};
  else e = {std::cos(deg_to_rad(deg)), 0.0, std::sin(deg_to_rad(deg))};
  PressureMap p;
  p.pore.resize(n.pore_count());
  p.exit.resize(n.exit_count());
  for (size_t i = 0; i < n.pore_count(); ++i) p.pore[i] = -gradient * dot(n.position[i], e);
  for (size_t i = 0; i < n.exit_count(); ++i) p.exit[i] = -gradient * dot(n.exit_position[i], e);
  return p;
}

PressureMap seep_pressure(const Network& n, const std::vector<Vec3>& seep_center,
                          const std::vector<double>& seep_p, size_t* exact) {
  if (seep_center.empty() || seep_center.size() != seep_p.size())
    throw InputError("seep pressure: " + std::to_string(seep_center.size()) + " pore centres but " +
                     std::to_string(seep_p.size()) + " pressures");
  const Nearest nn(seep_center);
  PressureMap p;
  p.pore.resize(n.pore_count());
  p.exit.resize(n.exit_count());
  size_t ex = 0;
  const double tol = 1e-9 * nn.span();
  for (size_t i = 0; i < n.pore_count(); ++i) {
    double d = 0;
    p.pore[i] = seep_p[nn.find(n.power_center[i], &d)];
    if (d <= tol) ++ex;
  }
  for (size_t i = 0; i < n.exit_count(); ++i) p.exit[i] = seep_p[nn.find(n.exit_power_position[i], nullptr)];
  if (exact) *exact = ex;
  return p;
}

Moves build_moves(const Network& n, const PressureMap& p, Rule rule) {
  const size_t np = n.pore_count();
  struct Cand {
    int64_t target;
    double radius, length, weight;
    bool down;
  };
  std::vector<std::vector<Cand>> c(np);
  auto add = [&](int64_t i, int64_t target, double R, double l, double pk) {
    const double dp = p.pore[i] - pk;
    const bool down = dp > 0;
    if (rule == Rule::Accessible && !down) return;
    // eq. 3.14: drag ~ r ‖∇p‖ R², ‖∇p‖ = |Δp| / l (exits: l = distance to the pore beyond)
    if (!(l > 0)) return;
    c[i].push_back({target, R, l, std::abs(dp) / l * R * R, down});
  };
  for (size_t e = 0; e < n.pair.size(); ++e) {
    const int64_t a = n.pair[e][0], b = n.pair[e][1];
    const double l = norm(n.position[a] - n.position[b]);
    add(a, b, n.radius[e], l, p.pore[b]);
    add(b, a, n.radius[e], l, p.pore[a]);
  }
  for (size_t e = 0; e < n.exit_count(); ++e) {
    const int64_t a = n.exit_pore[e];
    add(a, -static_cast<int64_t>(e) - 1, n.exit_radius[e], norm(n.position[a] - n.exit_position[e]), p.exit[e]);
  }
  Moves m;
  m.rule = rule;
  m.offset.assign(np + 1, 0);
  for (size_t i = 0; i < np; ++i) {
    // best first; ties: pores by index, then exits by index
    std::sort(c[i].begin(), c[i].end(), [](const Cand& x, const Cand& y) {
      if (x.weight != y.weight) return x.weight > y.weight;
      const bool xp = x.target >= 0, yp = y.target >= 0;
      if (xp != yp) return xp;
      return xp ? x.target < y.target : x.target > y.target;
    });
    m.offset[i + 1] = m.offset[i] + static_cast<int64_t>(c[i].size());
    for (const Cand& k : c[i]) {
      m.target.push_back(k.target);
      m.radius.push_back(k.radius);
      m.length.push_back(k.target >= 0 ? k.length : 0.0);
      m.downstream.push_back(k.down ? 1 : 0);
    }
  }
  return m;
}

int64_t next_move(const Moves& m, int64_t i, double r) {
  const int64_t b = m.offset[i], e = m.offset[i + 1];
  if (m.rule == Rule::Literal) {
    if (b < e && m.downstream[b] && m.radius[b] > r) return m.target[b];
    return kNoMove;
  }
  for (int64_t k = b; k < e; ++k)
    if (m.radius[k] > r) return m.target[k];  // eq. 3.15: R_ik > r, largest drag first
  return kNoMove;
}

Paths all_paths(const Network& n, const Moves& m, double r) {
  const size_t np = n.pore_count();
  Paths p;
  p.end.resize(np);
  p.steps.assign(np, 0);
  p.percolated.assign(np, 0);
  p.d_true.assign(np, 0.0);
  p.d_short.assign(np, 0.0);
  p.tortuosity.assign(np, 1.0);
  std::vector<int64_t> next(np);
  std::vector<double> step(np, 0.0);
  for (size_t i = 0; i < np; ++i) {
    const int64_t t = next_move(m, static_cast<int64_t>(i), r);
    next[i] = t;
    if (t >= 0)
      for (int64_t k = m.offset[i]; k < m.offset[i + 1]; ++k)
        if (m.target[k] == t) {
          step[i] = m.length[k];
          break;
        }
  }
  // Each path follows strictly decreasing pressure, so the successor graph
  // is a forest; resolve each pore once, iteratively (no recursion depth).
  std::vector<uint8_t> done(np, 0);
  std::vector<int64_t> stack;
  for (size_t s = 0; s < np; ++s) {
    int64_t i = static_cast<int64_t>(s);
    while (!done[i]) {
      stack.push_back(i);
      if (next[i] >= 0 && !done[next[i]]) {
        i = next[i];
        continue;
      }
      break;
    }
    while (!stack.empty()) {
      const int64_t j = stack.back();
      stack.pop_back();
      const int64_t t = next[j];
      if (t >= 0) {
        p.end[j] = p.end[t];
        p.steps[j] = p.steps[t] + 1;
        p.percolated[j] = p.percolated[t];
        p.d_true[j] = step[j] + p.d_true[t];
      } else {
        p.end[j] = j;
        p.percolated[j] = (t != kNoMove) ? 1 : 0;  // left through an exit
      }
      done[j] = 1;
    }
  }
  for (size_t i = 0; i < np; ++i) {
    p.d_short[i] = norm(n.position[p.end[i]] - n.position[i]);
    p.tortuosity[i] = p.steps[i] > 0 && p.d_short[i] > 0 ? p.d_true[i] / p.d_short[i] : 1.0;
  }
  return p;
}

std::vector<int64_t> path_from(const Moves& m, int64_t start, double r, bool* percolated) {
  std::vector<int64_t> nodes{start};
  bool perc = false;
  int64_t i = start;
  const size_t limit = m.offset.size();  // a path visits each pore at most once
  while (nodes.size() <= limit) {
    const int64_t t = next_move(m, i, r);
    if (t == kNoMove) break;
    if (t < 0) {
      perc = true;
      break;
    }
    nodes.push_back(t);
    i = t;
  }
  if (percolated) *percolated = perc;
  return nodes;
}

std::vector<int64_t> spread_starts(const Network& n, size_t count) {
  const size_t np = n.pore_count();
  std::vector<int64_t> out;
  if (np == 0 || count == 0) return out;
  if (count >= np) {
    out.resize(np);
    std::iota(out.begin(), out.end(), int64_t{0});
    return out;
  }
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& x : n.position)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], x[a]);
      hi[a] = std::max(hi[a], x[a]);
    }
  // d[i]: distance of pore i to the nearest start chosen so far or face of
  // the nodes' bounding box (the faces count as chosen, so that starts stay
  // inside, where paths have room to move)
  std::vector<double> d(np);
  for (size_t i = 0; i < np; ++i) {
    const Vec3& x = n.position[i];
    d[i] = std::min({x.x - lo.x, hi.x - x.x, x.y - lo.y, hi.y - x.y, x.z - lo.z, hi.z - x.z});
  }
  for (size_t k = 0; k < count; ++k) {
    size_t best = 0;
    for (size_t i = 1; i < np; ++i)
      if (d[i] > d[best]) best = i;
    out.push_back(static_cast<int64_t>(best));
    for (size_t i = 0; i < np; ++i) d[i] = std::min(d[i], norm(n.position[i] - n.position[best]));
    d[best] = -1;  // chosen: never again, even among coincident positions
  }
  return out;
}

PathMeans means(const Paths& p) {
  PathMeans s;
  const size_t n = p.end.size();
  if (n == 0) return s;
  for (size_t i = 0; i < n; ++i) {
    s.d_true += p.d_true[i];
    s.d_short += p.d_short[i];
    s.tortuosity += p.tortuosity[i];
    s.percolation += p.percolated[i];
    s.steps += p.steps[i];
    s.moving += p.steps[i] > 0 ? 1 : 0;
  }
  const double inv = 1.0 / static_cast<double>(n);
  s.d_true *= inv;
  s.d_short *= inv;
  s.tortuosity *= inv;
  s.percolation *= inv;
  s.steps *= inv;
  s.moving *= inv;
  return s;
}

}  // namespace lab::transport
