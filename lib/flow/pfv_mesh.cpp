#include "flow/pfv_mesh.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "geom/regular_triangulation.hpp"

namespace lab::pfv {

Mesh build_mesh(const State& s) {
  const size_t n = s.particles.size();
  if (n < 1) throw InputError("seep: the state has no particles");
  std::vector<Vec3> x(s.particles.position);
  std::vector<double> r(s.particles.radius);
  double L = 0;
  for (int ax = 0; ax < 3; ++ax) L = std::max(L, s.walls.length(ax));
  if (!(L > 0)) throw InputError("seep: the box has no volume");
  const double R = 1000.0 * L;
  Vec3 mid{};
  for (int ax = 0; ax < 3; ++ax) mid[ax] = 0.5 * (s.walls.position[2 * ax] + s.walls.position[2 * ax + 1]);
  for (int w = 0; w < 6; ++w) {
    Vec3 c = mid;
    const int ax = Walls::axis(w);
    c[ax] = Walls::is_max(w) ? s.walls.position[w] + R : s.walls.position[w] - R;
    x.push_back(c);
    r.push_back(R);
  }
  const geom::RegularTriangulation t = geom::build_regular_triangulation(x, r);
  Mesh m;
  m.sphere_count = static_cast<int32_t>(n);
  m.hidden_particles = static_cast<int64_t>(t.hidden.size());
  const size_t nc = t.cell_count();
  std::vector<int32_t> index(nc, -1);
  for (size_t c = 0; c < nc; ++c) {
    const auto& v = t.cell_vertices[c];
    int spheres = 0;
    bool axis_used[3] = {false, false, false}, opposite = false;
    for (int k = 0; k < 4; ++k) {
      if (v[k] < static_cast<int>(n)) {
        ++spheres;
      } else {
        const int ax = (v[k] - static_cast<int>(n)) / 2;
        opposite = opposite || axis_used[ax];
        axis_used[ax] = true;
      }
    }
    if (spheres == 0 || opposite) {
      ++m.excluded_cells;
      continue;
    }
    index[c] = static_cast<int32_t>(m.cell.size());
    m.cell.push_back({v[0], v[1], v[2], v[3]});
  }
  // Cells made of walls only are not counted as excluded: they are outside the box.
  m.excluded_cells = 0;
  for (size_t c = 0; c < nc; ++c) {
    if (index[c] >= 0) continue;
    bool any_sphere = false;
    for (int v : t.cell_vertices[c]) any_sphere = any_sphere || v < static_cast<int>(n);
    if (any_sphere) ++m.excluded_cells;
  }
  m.neighbor.resize(m.cell.size());
  for (size_t c = 0; c < nc; ++c) {
    if (index[c] < 0) continue;
    for (int k = 0; k < 4; ++k) {
      const int nb = t.neighbor[c][k];
      m.neighbor[index[c]][k] = nb >= 0 ? index[nb] : -1;
    }
  }
  for (size_t f = 0; f < t.internal_facet_count; ++f) {
    const geom::Facet& g = t.facets[f];
    int32_t a = index[g.cell_a], b = index[g.cell_b];
    if (a < 0 || b < 0) continue;
    MeshFacet mf;
    int opp = g.index_in_a;
    if (a > b) {
      std::swap(a, b);
      opp = g.index_in_b;
    }
    mf.a = a;
    mf.b = b;
    mf.opposite_in_a = static_cast<int8_t>(opp);
    for (int k = 0, q = 0; k < 4; ++k)
      if (k != opp) mf.vertex[q++] = m.cell[a][k];
    m.facets.push_back(mf);
  }
  return m;
}

}  // namespace lab::pfv
