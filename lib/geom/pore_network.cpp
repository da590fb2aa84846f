// Pore network: geometry per cell and facet, core selection, statistics.
#include "geom/pore_network.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "geom/tangent_spheres.hpp"

namespace lab::geom {
namespace {

// Uniform grid of sphere centres for "which spheres reach into this ball".
class SphereGrid {
 public:
  SphereGrid(const std::vector<Vec3>& x, const std::vector<double>& r, const std::vector<int>& ids) {
    lo_ = {1e300, 1e300, 1e300};
    Vec3 hi{-1e300, -1e300, -1e300};
    for (int p : ids) {
      for (int a = 0; a < 3; ++a) {
        lo_[a] = std::min(lo_[a], x[p][a]);
        hi[a] = std::max(hi[a], x[p][a]);
      }
      rmax_ = std::max(rmax_, r[p]);
    }
    const double span = std::max({hi.x - lo_.x, hi.y - lo_.y, hi.z - lo_.z, 1e-300});
    // about one sphere per cell, at least 2 r_max wide, at most 128 per axis
    h_ = std::max({2 * rmax_, span / 128.0, std::cbrt(span * span * span / std::max<size_t>(ids.size(), 1))});
    for (int a = 0; a < 3; ++a) n_[a] = std::max(1, static_cast<int>((hi[a] - lo_[a]) / h_) + 1);
    start_.assign(static_cast<size_t>(n_[0]) * n_[1] * n_[2] + 1, 0);
    for (int p : ids) ++start_[index(x[p]) + 1];
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    items_.resize(ids.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (int p : ids) items_[fill[index(x[p])]++] = p;
  }

  double rmax() const { return rmax_; }

  // Calls f(p) for every sphere whose centre is within `reach` of y (and some more).
  template <class F>
  void near(const Vec3& y, double reach, F&& f) const {
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::clamp(static_cast<int>(std::floor((y[a] - reach - lo_[a]) / h_)), 0, n_[a] - 1);
      hi[a] = std::clamp(static_cast<int>(std::floor((y[a] + reach - lo_[a]) / h_)), 0, n_[a] - 1);
    }
    for (int i = lo[0]; i <= hi[0]; ++i)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int k = lo[2]; k <= hi[2]; ++k) {
          const size_t c = (static_cast<size_t>(i) * n_[1] + j) * n_[2] + k;
          for (int q = start_[c]; q < start_[c + 1]; ++q) f(items_[q]);
        }
  }

 private:
  size_t index(const Vec3& y) const {
    int c[3];
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>((y[a] - lo_[a]) / h_), 0, n_[a] - 1);
    return (static_cast<size_t>(c[0]) * n_[1] + c[1]) * n_[2] + c[2];
  }

  Vec3 lo_;
  double h_ = 1, rmax_ = 0;
  int n_[3] = {1, 1, 1};
  std::vector<int> start_, items_;
};

}  // namespace

PoreGeometry pore_geometry(const RegularTriangulation& t, const std::vector<Vec3>& x, const std::vector<double>& r) {
  PoreGeometry g;
  const size_t nc = t.cell_count(), nf = t.facet_count();
  g.pore_center.resize(nc);
  g.pore_radius.resize(nc);
  g.pore_clip.resize(nc);
  g.constriction_center.resize(nf);
  g.constriction_radius.resize(nf);
  g.constriction_clip.resize(nf);
  const SphereGrid grid(x, r, t.vertices);

  // Spheres other than the cell's (face's) own that reach into the result are
  // added to the set and the max-min problem is solved again, until none
  // does (at most kMaxExtra extra spheres; beyond, the radius is reduced with
  // the centre kept). The result is then the max over T of the min gap to
  // every triangulated sphere.
  constexpr int kMaxExtra = 6;
  // Constrictions of each face for its own three spheres: the maximum of f
  // on the face over those three bounds the pore candidates on that face.
  std::vector<TangentResult> raw(nf);
#pragma omp parallel for schedule(dynamic, 1024)
  for (size_t f = 0; f < nf; ++f) {
    const auto& v = t.facets[f].vertices;
    raw[f] = constriction_circle(std::array<Vec3, 3>{x[v[0]], x[v[1]], x[v[2]]},
                                 std::array<double, 3>{r[v[0]], r[v[1]], r[v[2]]});
  }

#pragma omp parallel for schedule(dynamic, 256)
  for (size_t c = 0; c < nc; ++c) {
    const auto& v = t.cell_vertices[c];
    std::vector<Vec3> sc{x[v[0]], x[v[1]], x[v[2]], x[v[3]]};
    std::vector<double> sr{r[v[0]], r[v[1]], r[v[2]], r[v[3]]};
    std::vector<int> ids(v.begin(), v.end());
    std::array<TangentResult, 4> bound;
    for (int m = 0; m < 4; ++m) bound[m] = raw[t.facet_of[c][m]];
    TangentResult res = pore_sphere(sc, sr, &bound);
    int32_t clip = static_cast<int32_t>(res.kind);
    for (int round = 0; res.radius > 0; ++round) {
      // the sphere reaching deepest into the current pore sphere
      int worst = -1;
      double lim = res.radius;
      grid.near(res.center, res.radius + grid.rmax(), [&](int p) {
        if (std::find(ids.begin(), ids.end(), p) != ids.end()) return;
        const double l = clip_sphere(res.center, x[p], r[p]);
        if (l < lim) {
          lim = l;
          worst = p;
        }
      });
      if (worst < 0) break;
      clip = static_cast<int32_t>(ClipCode::FifthSphere);
      if (round == kMaxExtra) {
        res.radius = lim;
        break;
      }
      ids.push_back(worst);
      sc.push_back(x[worst]);
      sr.push_back(r[worst]);
      res = pore_sphere(sc, sr, &bound);
    }
    g.pore_center[c] = res.center;
    g.pore_radius[c] = std::max(0.0, res.radius);
    g.pore_clip[c] = clip;
  }

#pragma omp parallel for schedule(dynamic, 256)
  for (size_t f = 0; f < nf; ++f) {
    const auto& v = t.facets[f].vertices;
    std::vector<Vec3> sc{x[v[0]], x[v[1]], x[v[2]]};
    std::vector<double> sr{r[v[0]], r[v[1]], r[v[2]]};
    std::vector<int> ids(v.begin(), v.end());
    Vec3 n = cross(sc[1] - sc[0], sc[2] - sc[0]);
    n = n * (1.0 / norm(n));
    TangentResult res = raw[f];
    int32_t clip = static_cast<int32_t>(res.kind);
    for (int round = 0; res.radius > 0; ++round) {
      int worst = -1;
      double lim = res.radius;
      grid.near(res.center, res.radius + grid.rmax(), [&](int p) {
        if (std::find(ids.begin(), ids.end(), p) != ids.end()) return;
        const double l = clip_circle(res.center, n, x[p], r[p]);
        if (l < lim) {
          lim = l;
          worst = p;
        }
      });
      if (worst < 0) break;
      clip = static_cast<int32_t>(ClipCode::FifthSphere);
      Vec3 pc;
      double pr = 0;
      if (round == kMaxExtra || !plane_section(sc[0], n, x[worst], r[worst], pc, pr)) {
        res.radius = lim;
        break;
      }
      ids.push_back(worst);
      sc.push_back(pc);
      sr.push_back(pr);
      res = constriction_circle(sc, sr);
    }
    g.constriction_center[f] = res.center;
    g.constriction_radius[f] = std::max(0.0, res.radius);
    g.constriction_clip[f] = clip;
  }
  return g;
}

std::array<double, 6> core_box(const std::array<double, 6>& walls, double fraction) {
  std::array<double, 6> b{};
  for (int a = 0; a < 3; ++a) {
    const double mid = 0.5 * (walls[2 * a] + walls[2 * a + 1]);
    const double half = 0.5 * fraction * (walls[2 * a + 1] - walls[2 * a]);
    b[2 * a] = mid - half;
    b[2 * a + 1] = mid + half;
  }
  return b;
}

PoreNetwork select_network(const RegularTriangulation& t, const PoreGeometry& g, const std::array<double, 6>& box) {
  PoreNetwork n;
  const size_t nc = t.cell_count();
  std::vector<int64_t> node(nc, -1);
  auto inside = [&](const Vec3& y) {
    for (int a = 0; a < 3; ++a)
      if (y[a] < box[2 * a] || y[a] > box[2 * a + 1]) return false;
    return true;
  };
  for (size_t c = 0; c < nc; ++c) {
    if (!inside(g.pore_center[c])) continue;
    node[c] = static_cast<int64_t>(n.cell.size());
    n.cell.push_back(static_cast<int64_t>(c));
    const auto& v = t.cell_vertices[c];
    n.vertices.push_back({v[0], v[1], v[2], v[3]});
    n.center.push_back(g.pore_center[c]);
    n.power_center.push_back(t.power_center[c]);
    n.radius.push_back(g.pore_radius[c]);
    n.volume.push_back(t.cell_volume[c]);
    n.clip.push_back(g.pore_clip[c]);
    n.exits.push_back(0);
  }
  for (size_t f = 0; f < t.facet_count(); ++f) {
    const Facet& F = t.facets[f];
    const int64_t a = node[F.cell_a], b = F.cell_b >= 0 ? node[F.cell_b] : -1;
    if (a < 0 && b < 0) continue;
    if (a >= 0 && b >= 0) {
      n.pair.push_back({std::min(a, b), std::max(a, b)});
      n.face.push_back({F.vertices[0], F.vertices[1], F.vertices[2]});
      n.c_radius.push_back(g.constriction_radius[f]);
      n.length.push_back(norm(n.center[a] - n.center[b]));
      n.power_length.push_back(norm(n.power_center[a] - n.power_center[b]));
      n.c_center.push_back(g.constriction_center[f]);
      n.c_clip.push_back(g.constriction_clip[f]);
      continue;
    }
    // one side in the network: an exit
    const int64_t in = a >= 0 ? a : b;
    const int out_cell = a >= 0 ? F.cell_b : F.cell_a;
    n.exit_pore.push_back(in);
    n.exit_radius.push_back(g.constriction_radius[f]);
    n.exit_hull.push_back(out_cell < 0 ? 1 : 0);
    n.exit_position.push_back(out_cell < 0 ? g.constriction_center[f] : g.pore_center[out_cell]);
    n.exit_power_position.push_back(out_cell < 0 ? g.constriction_center[f] : t.power_center[out_cell]);
    ++n.exits[in];
  }
  return n;
}

std::vector<double> probability_density(const std::vector<double>& values, const std::vector<double>& edges) {
  const size_t nb = edges.size() < 2 ? 0 : edges.size() - 1;
  std::vector<double> d(nb, 0.0);
  if (nb == 0 || values.empty()) return d;
  for (double v : values) {
    if (!(v >= edges.front() && v <= edges.back())) continue;
    size_t k = static_cast<size_t>(std::upper_bound(edges.begin(), edges.end(), v) - edges.begin());
    k = k == 0 ? 0 : std::min(k - 1, nb - 1);  // the last edge belongs to the last bin
    d[k] += 1.0;
  }
  for (size_t k = 0; k < nb; ++k) d[k] /= static_cast<double>(values.size()) * (edges[k + 1] - edges[k]);
  return d;
}

Components components_above(const PoreNetwork& n, double threshold) {
  const size_t np = n.pore_count();
  std::vector<int64_t> parent(np);
  std::iota(parent.begin(), parent.end(), int64_t{0});
  auto find = [&](int64_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  std::vector<char> touched(np, 0);
  for (size_t e = 0; e < n.constriction_count(); ++e) {
    if (!(n.c_radius[e] > threshold)) continue;
    const int64_t a = n.pair[e][0], b = n.pair[e][1];
    touched[a] = touched[b] = 1;
    const int64_t ra = find(a), rb = find(b);
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
  }
  Components c;
  c.label.assign(np, -1);
  std::vector<int64_t> id(np, -1), size;
  for (size_t p = 0; p < np; ++p) {
    if (!touched[p]) continue;
    const int64_t root = find(static_cast<int64_t>(p));
    if (id[root] < 0) {
      id[root] = c.count++;
      size.push_back(0);
    }
    c.label[p] = id[root];
    ++size[id[root]];
  }
  for (int64_t s : size) c.largest = std::max(c.largest, s);
  return c;
}

}  // namespace lab::geom
