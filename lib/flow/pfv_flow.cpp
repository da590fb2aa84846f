#include "flow/pfv_flow.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace lab::pfv {

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

Frame frame_of(const Mesh& m, const std::vector<Vec3>& x, const std::vector<double>& r, const Walls& w) {
  Frame f;
  f.centre = x.data();
  f.radius = r.data();
  f.sphere_count = m.sphere_count;
  f.wall = w.position;
  return f;
}

}  // namespace

void FlowNetwork::build(const Mesh& mesh, const std::vector<Vec3>& position, const std::vector<double>& radius,
                        const Walls& walls, const FlowSettings& settings, bool inherit_order) {
  mesh_ = &mesh;
  settings_ = settings;
  const double t0 = now();
  const Frame f = frame_of(mesh, position, radius, walls);
  const size_t nc = mesh.cell.size(), nf = mesh.facets.size();
  centre_.resize(nc);
  fluid_volume_.resize(nc);
  wall_area_.resize(nc);
  kind_.assign(nc, CellKind::Unknown);
  const int up = settings.upstream_wall(), down = settings.downstream_wall();
#pragma omp parallel for schedule(static)
  for (size_t c = 0; c < nc; ++c) {
    const CellGeometry g = cell_geometry(f, mesh.cell[c]);
    centre_[c] = g.centre;
    fluid_volume_[c] = g.fluid();
    wall_area_[c] = g.wall_area;
    if (mesh.has_wall(c, up)) kind_[c] = CellKind::Upstream;
    else if (mesh.has_wall(c, down)) kind_[c] = CellKind::Downstream;
  }
  grad_.assign(nc, VolumeGradient{});
#pragma omp parallel for schedule(static)
  for (size_t c = 0; c < nc; ++c)
    if (kind_[c] == CellKind::Unknown) grad_[c] = cell_volume_gradient(f, mesh.cell[c]);
  beta_.assign(static_cast<size_t>(mesh.sphere_count), 0.0);
  beta_wall_.fill(0.0);
  for (size_t c = 0; c < nc; ++c)
    for (int k = 0; k < 4; ++k) {
      const int32_t v = mesh.cell[c][k];
      if (v < mesh.sphere_count) beta_[v] += norm(grad_[c].dx[k]);
      else beta_wall_[v - mesh.sphere_count] += std::abs(grad_[c].dwall[k]);
    }
  k_.resize(nf);
  normal_.resize(nf);
  coef_.resize(nf);
#pragma omp parallel for schedule(static)
  for (size_t e = 0; e < nf; ++e) {
    const MeshFacet& mf = mesh.facets[e];
    const int32_t opp = mesh.cell[mf.a][mf.opposite_in_a];
    const bool dir = f.is_wall(opp);
    const Vec3 opp_x = dir ? Frame::outward(f.wall_of(opp)) : position[opp];
    const FacetGeometry g = facet_geometry(f, mf.vertex, centre_[mf.a], centre_[mf.b], opp_x, dir, settings.slip_walls);
    double rsum = 0;
    int rcount = 0;
    for (int32_t v : mf.vertex)
      if (!f.is_wall(v)) { rsum += radius[v]; ++rcount; }
    const double lmin = rcount ? settings.min_distance_ratio * rsum / rcount : 0.0;
    const double l = std::max(g.distance, lmin);
    k_[e] = (g.area > 0 && l > 0) ? pfv::conductance(g.fluid_area, g.hydraulic_radius, l, settings.viscosity) : 0.0;
    normal_[e] = g.normal;
    // Force coefficients: sphere cross-section (eq. 2.35) plus the share of
    // the fluid area by wetted surface (eq. 2.37-2.38).
    double wet = g.wetted[0] + g.wetted[1] + g.wetted[2];
    std::array<double, 3> c{};
    int spheres = 0;
    for (int k = 0; k < 3; ++k) spheres += f.is_wall(mf.vertex[k]) ? 0 : 1;
    for (int k = 0; k < 3; ++k) {
      c[k] = g.section[k];
      if (wet > 0) c[k] += g.fluid_area * g.wetted[k] / wet;
      else if (spheres && !f.is_wall(mf.vertex[k])) c[k] += g.fluid_area / spheres;
    }
    coef_[e] = c;
  }
  // Conductance floor.
  double ksum = 0;
  size_t kcount = 0;
  for (size_t e = 0; e < nf; ++e)
    if (k_[e] > 0) { ksum += k_[e]; ++kcount; }
  const double kmin = kcount ? settings.min_conductance_ratio * ksum / static_cast<double>(kcount) : 0.0;
  for (double& k : k_) k = std::max(k, kmin);
  const double t1 = now();

  // Assembly: unknown cells only.
  unknown_.assign(nc, -1);
  unknowns_ = 0;
  for (size_t c = 0; c < nc; ++c)
    if (kind_[c] == CellKind::Unknown) unknown_[c] = unknowns_++;
  std::vector<int32_t> row, col;
  std::vector<double> val;
  row.reserve(nc + nf);
  col.reserve(nc + nf);
  val.reserve(nc + nf);
  std::vector<double> diag(static_cast<size_t>(unknowns_), 0.0);
  rhs_bc_.assign(static_cast<size_t>(unknowns_), 0.0);
  auto bc = [&](size_t c) {
    return kind_[c] == CellKind::Upstream ? settings.upstream_pressure : settings.downstream_pressure;
  };
  for (size_t e = 0; e < nf; ++e) {
    const MeshFacet& mf = mesh.facets[e];
    const int32_t ua = unknown_[mf.a], ub = unknown_[mf.b];
    const double k = k_[e];
    if (ua >= 0) diag[ua] += k;
    if (ub >= 0) diag[ub] += k;
    if (ua >= 0 && ub >= 0) {
      row.push_back(std::max(ua, ub));
      col.push_back(std::min(ua, ub));
      val.push_back(-k);
    } else if (ua >= 0) {
      rhs_bc_[ua] += k * bc(mf.b);
    } else if (ub >= 0) {
      rhs_bc_[ub] += k * bc(mf.a);
    }
  }
  for (int32_t u = 0; u < unknowns_; ++u) {
    row.push_back(u);
    col.push_back(u);
    val.push_back(diag[u]);
  }
  // Inherited elimination order (see the header).
  auto key_of = [](std::array<int32_t, 4> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  std::vector<int32_t> order;
  bool inherited = false;
  if (inherit_order && !old_key_.empty() && !refresh_order_) {
    std::vector<double> rank(nc, -1.0);
    // old_key_ is sorted: binary search.
    for (size_t c = 0; c < nc; ++c) {
      const auto k = key_of(mesh.cell[c]);
      auto it = std::lower_bound(old_key_.begin(), old_key_.end(), k);
      if (it != old_key_.end() && *it == k) rank[c] = old_rank_[it - old_key_.begin()];
    }
    size_t matched = 0;
    for (double r : rank) matched += r >= 0 ? 1 : 0;
    if (matched > nc / 2) {
      // Unmatched cells: just after a matched neighbour (two sweeps), else last.
      for (int sweep = 0; sweep < 2; ++sweep)
        for (size_t c = 0; c < nc; ++c) {
          if (rank[c] >= 0) continue;
          for (int32_t nb : mesh.neighbor[c])
            if (nb >= 0 && rank[nb] >= 0) { rank[c] = rank[nb] + 0.5; break; }
        }
      std::vector<int32_t> cells;
      for (size_t c = 0; c < nc; ++c)
        if (unknown_[c] >= 0) cells.push_back(static_cast<int32_t>(c));
      std::stable_sort(cells.begin(), cells.end(), [&](int32_t a, int32_t b) {
        const double ra = rank[a] < 0 ? 1e30 : rank[a], rb = rank[b] < 0 ? 1e30 : rank[b];
        return ra < rb;
      });
      order.reserve(cells.size());
      for (int32_t c : cells) order.push_back(unknown_[c]);
      inherited = true;
    }
  }
  const double t2 = now();
  chol_.factorize(unknowns_, row, col, val, inherited ? &order : nullptr);
  const double t3 = now();
  timings_.analyze = chol_.analyze_seconds();
  timings_.numeric = chol_.numeric_seconds();
  timings_.inherited_order = inherited;
  // Inherited orders drift from a nested dissection of the current graph:
  // back to METIS once the fill exceeds the last METIS fill by 25 %.
  const double nnz = chol_.factor_nonzeros() / std::max<double>(1.0, unknowns_);
  if (!inherited) metis_fill_ = nnz;
  refresh_order_ = inherited && nnz > 1.25 * metis_fill_;
  // Ranks of this mesh for the next one: cell -> position in the elimination.
  {
    const std::vector<int32_t> elim = chol_.elimination_order();
    std::vector<int32_t> pos(static_cast<size_t>(unknowns_), 0);
    for (size_t k = 0; k < elim.size(); ++k) pos[elim[k]] = static_cast<int32_t>(k);
    std::vector<std::pair<std::array<int32_t, 4>, int32_t>> kr;
    kr.reserve(nc);
    for (size_t c = 0; c < nc; ++c)
      if (unknown_[c] >= 0) kr.push_back({key_of(mesh.cell[c]), pos[unknown_[c]]});
    std::sort(kr.begin(), kr.end());
    old_key_.resize(kr.size());
    old_rank_.resize(kr.size());
    for (size_t k = 0; k < kr.size(); ++k) {
      old_key_[k] = kr[k].first;
      old_rank_[k] = kr[k].second;
    }
  }
  timings_.geometry = t1 - t0;
  timings_.assemble = t2 - t1;
  timings_.factorize = t3 - t2;
  pressure_.assign(nc, 0.0);
  for (size_t c = 0; c < nc; ++c)
    if (kind_[c] != CellKind::Unknown) pressure_[c] = bc(c);
  rhs_.resize(static_cast<size_t>(unknowns_));
}

void FlowNetwork::solve(const std::vector<double>& volume_rate) {
  if (unknowns_ == 0) return;
  rhs_ = rhs_bc_;
  if (!volume_rate.empty()) {
    for (size_t c = 0; c < kind_.size(); ++c)
      if (unknown_[c] >= 0) rhs_[unknown_[c]] -= volume_rate[c];
  }
  chol_.solve(rhs_, x_);
  for (size_t c = 0; c < kind_.size(); ++c)
    if (unknown_[c] >= 0) pressure_[c] = x_[unknown_[c]];
}

void FlowNetwork::set_pressure(const std::vector<double>& pressure) {
  if (pressure.size() != kind_.size()) throw std::invalid_argument("FlowNetwork::set_pressure: wrong size");
  pressure_ = pressure;
}

void FlowNetwork::fluid_volumes(const std::vector<Vec3>& position, const std::vector<double>& radius,
                                const Walls& walls, std::vector<double>& out) const {
  const Mesh& m = *mesh_;
  const Frame f = frame_of(m, position, radius, walls);
  out.resize(m.cell.size());
#pragma omp parallel for schedule(static)
  for (size_t c = 0; c < m.cell.size(); ++c) out[c] = cell_fluid_volume(f, m.cell[c]);
}

void FlowNetwork::volume_rate(const std::vector<Vec3>& velocity, const std::array<double, 6>& wall_velocity,
                              std::vector<double>& out) const {
  const Mesh& m = *mesh_;
  const size_t nc = m.cell.size();
  out.resize(nc);
#pragma omp parallel for schedule(static)
  for (size_t c = 0; c < nc; ++c) {
    double r = 0;
    for (int k = 0; k < 4; ++k) {
      const int32_t v = m.cell[c][k];
      if (v < m.sphere_count) r += dot(grad_[c].dx[k], velocity[v]);
      else r += grad_[c].dwall[k] * wall_velocity[v - m.sphere_count];
    }
    out[c] = r;
  }
}

double FlowNetwork::volume_rate_bound(const std::vector<Vec3>& velocity,
                                      const std::array<double, 6>& wall_velocity) const {
  double u = 0;
  const size_t n = beta_.size();
  for (size_t p = 0; p < n; ++p) u += beta_[p] * norm(velocity[p]);
  for (int w = 0; w < 6; ++w) u += beta_wall_[w] * std::abs(wall_velocity[w]);
  return u;
}

void FlowNetwork::forces(std::vector<Vec3>& particle, std::array<Vec3, 6>& wall) const {
  const Mesh& m = *mesh_;
  particle.assign(static_cast<size_t>(m.sphere_count), Vec3{});
  wall.fill(Vec3{});
  for (size_t e = 0; e < m.facets.size(); ++e) {
    const MeshFacet& mf = m.facets[e];
    const double dp = pressure_[mf.a] - pressure_[mf.b];
    if (dp == 0) continue;
    const Vec3 n = dp * normal_[e];
    for (int k = 0; k < 3; ++k) {
      const int32_t v = mf.vertex[k];
      if (v < m.sphere_count) particle[v] += coef_[e][k] * n;
      else wall[v - m.sphere_count] += coef_[e][k] * n;
    }
  }
  for (size_t c = 0; c < m.cell.size(); ++c)
    for (int k = 0; k < 4; ++k) {
      const int32_t v = m.cell[c][k];
      if (v >= m.sphere_count) wall[v - m.sphere_count] += pressure_[c] * wall_area_[c][k];
    }
}

double FlowNetwork::flux_in() const {
  const Mesh& m = *mesh_;
  double q = 0;
  for (size_t e = 0; e < m.facets.size(); ++e) {
    const MeshFacet& mf = m.facets[e];
    const bool ua = kind_[mf.a] == CellKind::Upstream, ub = kind_[mf.b] == CellKind::Upstream;
    if (ua && !ub) q += k_[e] * (pressure_[mf.a] - pressure_[mf.b]);
    else if (ub && !ua) q += k_[e] * (pressure_[mf.b] - pressure_[mf.a]);
  }
  return q;
}

double FlowNetwork::flux_out() const {
  const Mesh& m = *mesh_;
  double q = 0;
  for (size_t e = 0; e < m.facets.size(); ++e) {
    const MeshFacet& mf = m.facets[e];
    const bool da = kind_[mf.a] == CellKind::Downstream, db = kind_[mf.b] == CellKind::Downstream;
    if (db && !da) q += k_[e] * (pressure_[mf.a] - pressure_[mf.b]);
    else if (da && !db) q += k_[e] * (pressure_[mf.b] - pressure_[mf.a]);
  }
  return q;
}

double FlowNetwork::max_balance_residual(const std::vector<double>& volume_rate) const {
  const Mesh& m = *mesh_;
  std::vector<double> out(kind_.size(), 0.0);
  for (size_t e = 0; e < m.facets.size(); ++e) {
    const MeshFacet& mf = m.facets[e];
    const double q = k_[e] * (pressure_[mf.a] - pressure_[mf.b]);
    out[mf.a] += q;
    out[mf.b] -= q;
  }
  double worst = 0;
  for (size_t c = 0; c < kind_.size(); ++c) {
    if (kind_[c] != CellKind::Unknown) continue;
    const double r = out[c] + (volume_rate.empty() ? 0.0 : volume_rate[c]);
    worst = std::max(worst, std::abs(r));
  }
  return worst;
}

}  // namespace lab::pfv
