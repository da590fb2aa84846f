// The regular triangulation module (lib/geom/regular_triangulation): the cells
// tile the convex hull, the adjacency is consistent (every internal facet has
// exactly two cells, seen the same from both), the cells are regular (no
// sphere has a smaller power distance to a power centre than the cell's own
// four), and degenerate inputs (FCC lattice: 8 cospherical points per
// octahedron, equal radii) still give a valid triangulation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "core/error.hpp"
#include "geom/regular_triangulation.hpp"
#include "geom_helpers.hpp"

using namespace lab;
using lab::geom::RegularTriangulation;

namespace {

using labtest::Cloud;
using labtest::fcc;


// Random spheres in [0, L]^3 plus the 8 cube corners (so the hull is the cube).
Cloud random_cloud(int n, double L, unsigned seed) {
  Cloud c;
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.0, L), ur(0.02 * L, 0.06 * L);
  for (int i = 0; i < 8; ++i) {
    c.x.push_back({(i & 1) * L, ((i >> 1) & 1) * L, ((i >> 2) & 1) * L});
    c.r.push_back(ur(g));
  }
  for (int i = 0; i < n; ++i) {
    c.x.push_back({u(g), u(g), u(g)});
    c.r.push_back(ur(g));
  }
  return c;
}

double power(const Vec3& p, const Vec3& c, double r) { return norm2(p - c) - r * r; }

// Adjacency: neighbours are mutual, facets are listed once, each internal
// facet has the same three vertices seen from both cells, counts add up.
void check_adjacency(const RegularTriangulation& t) {
  const std::size_t nc = t.cell_count();
  std::size_t hull_sides = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    for (int k = 0; k < 4; ++k) {
      const int n = t.neighbor[c][k];
      const int f = t.facet_of[c][k];
      ASSERT_GE(f, 0);
      ASSERT_LT(static_cast<std::size_t>(f), t.facet_count());
      const auto& F = t.facets[f];
      if (n < 0) {
        ++hull_sides;
        EXPECT_GE(static_cast<std::size_t>(f), t.internal_facet_count);
        EXPECT_EQ(F.cell_b, -1);
        EXPECT_EQ(F.cell_a, static_cast<int>(c));
        continue;
      }
      EXPECT_LT(static_cast<std::size_t>(f), t.internal_facet_count);
      // the neighbour sees c across the same facet
      int back = -1;
      for (int m = 0; m < 4; ++m)
        if (t.neighbor[n][m] == static_cast<int>(c)) back = m;
      ASSERT_GE(back, 0) << "cell " << c << " neighbour " << n << " does not point back";
      EXPECT_EQ(t.facet_of[n][back], f);
      // both cells contain the 3 facet vertices; the opposite vertices differ
      std::set<int> fv(F.vertices.begin(), F.vertices.end());
      ASSERT_EQ(fv.size(), 3u);
      for (int v : fv) {
        EXPECT_NE(std::find(t.cell_vertices[c].begin(), t.cell_vertices[c].end(), v), t.cell_vertices[c].end());
        EXPECT_NE(std::find(t.cell_vertices[n].begin(), t.cell_vertices[n].end(), v), t.cell_vertices[n].end());
      }
      EXPECT_EQ(fv.count(t.cell_vertices[c][k]), 0u);
      EXPECT_EQ(fv.count(t.cell_vertices[n][back]), 0u);
      EXPECT_NE(t.cell_vertices[c][k], t.cell_vertices[n][back]);
    }
  }
  // each facet record matches its two cells
  for (std::size_t f = 0; f < t.facet_count(); ++f) {
    const auto& F = t.facets[f];
    EXPECT_EQ(t.facet_of[F.cell_a][F.index_in_a], static_cast<int>(f));
    if (F.cell_b >= 0) {
      EXPECT_EQ(t.facet_of[F.cell_b][F.index_in_b], static_cast<int>(f));
      EXPECT_EQ(t.neighbor[F.cell_a][F.index_in_a], F.cell_b);
      EXPECT_EQ(t.neighbor[F.cell_b][F.index_in_b], F.cell_a);
    }
  }
  // 4 C = 2 F_internal + F_hull
  EXPECT_EQ(4 * nc, 2 * t.internal_facet_count + t.hull_facet_count());
  EXPECT_EQ(hull_sides, t.hull_facet_count());
  // no two cells share the same vertex set
  std::set<std::array<int, 4>> keys;
  for (auto v : t.cell_vertices) {
    std::sort(v.begin(), v.end());
    EXPECT_TRUE(keys.insert(v).second);
  }
}

// Positive orientation, volumes > 0, equal power of the power centre to the
// four vertices, and no other sphere with a smaller power (regularity).
void check_regular(const RegularTriangulation& t, const Cloud& c, double tol) {
  for (std::size_t i = 0; i < t.cell_count(); ++i) {
    const auto& v = t.cell_vertices[i];
    EXPECT_GT(geom::signed_volume(c.x[v[0]], c.x[v[1]], c.x[v[2]], c.x[v[3]]), 0.0);
    EXPECT_GT(t.cell_volume[i], 0.0);
    const Vec3& pc = t.power_center[i];
    const double p0 = power(pc, c.x[v[0]], c.r[v[0]]);
    const double len2 = norm2(c.x[v[1]] - c.x[v[0]]);
    // Rounding in the power grows with the distance of the power centre
    // (slivers on the hull have far centres): tolerance relative to both.
    const double scale = len2 + std::abs(p0) + norm2(pc - c.x[v[0]]);
    for (int k = 1; k < 4; ++k) EXPECT_NEAR(power(pc, c.x[v[k]], c.r[v[k]]), p0, tol * scale);
    // The closed-form power centre agrees away from slivers (where both are
    // ill-conditioned).
    if (t.cell_volume[i] > 1e-6 * std::pow(len2, 1.5)) {
      const Vec3 mine = geom::power_center({c.x[v[0]], c.x[v[1]], c.x[v[2]], c.x[v[3]]},
                                           {c.r[v[0]], c.r[v[1]], c.r[v[2]], c.r[v[3]]});
      EXPECT_NEAR(norm(mine - pc), 0.0, 1e-9 * std::sqrt(scale));
    }
    for (std::size_t p = 0; p < c.x.size(); ++p)
      EXPECT_GE(power(pc, c.x[p], c.r[p]), p0 - tol * scale) << "cell " << i << " particle " << p;
  }
}

double sum_volumes(const RegularTriangulation& t) {
  double s = 0;
  for (double v : t.cell_volume) s += v;
  return s;
}

}  // namespace

TEST(Triangulation, RandomSpheresTileTheHull) {
  const double L = 2e-3;
  const Cloud c = random_cloud(300, L, 7);
  const RegularTriangulation t = geom::build_regular_triangulation(c.x, c.r);
  EXPECT_TRUE(t.hidden.empty());
  EXPECT_EQ(t.vertices.size(), c.x.size());
  // the hull is the cube: volumes add to L^3 (rounding of ~2000 determinants)
  EXPECT_NEAR(sum_volumes(t), L * L * L, 1e-12 * L * L * L);
  check_adjacency(t);
  check_regular(t, c, 1e-10);
  // hull facets tile the six faces: total area 6 L^2
  double area = 0;
  for (std::size_t f = t.internal_facet_count; f < t.facet_count(); ++f) {
    const auto& v = t.facets[f].vertices;
    area += 0.5 * norm(cross(c.x[v[1]] - c.x[v[0]], c.x[v[2]] - c.x[v[0]]));
  }
  EXPECT_NEAR(area, 6 * L * L, 1e-12 * L * L);
}

TEST(Triangulation, WeightsChangeTheTriangulation) {
  // Same centres, different radii: a regular triangulation, not a Delaunay
  // one. Each cell must be regular for its own weights (checked brute force).
  Cloud c = random_cloud(120, 1.0, 11);
  for (std::size_t i = 0; i < c.r.size(); ++i) c.r[i] = (i % 3 == 0) ? 0.12 : 0.02;
  const RegularTriangulation t = geom::build_regular_triangulation(c.x, c.r);
  check_adjacency(t);
  check_regular(t, c, 1e-10);
  EXPECT_NEAR(sum_volumes(t) + 0.0, 1.0, 1e-12);
}

TEST(Triangulation, FccLattice) {
  // Degenerate input: in an FCC lattice each octahedral hole has 6
  // cospherical vertices and the block faces hold coplanar squares; all radii
  // are equal. Three versions: a = 1 (coordinates multiples of 1/2, exactly
  // representable: truly degenerate, resolved by the symbolic perturbation of
  // CGAL's exact predicates), a = 1e-3 (degenerate up to the rounding of the
  // coordinates, which may leave sliver cells on the hull), and a = 1e-3 with
  // a 1e-9 R jitter. Away from slivers every cell is either a regular
  // tetrahedron of edge e = a/sqrt2 (V = e^3/(6 sqrt2) = a^3/24) or a quarter
  // of a regular octahedron of edge e (V = (sqrt2/3) e^3 / 4 = a^3/24), so the
  // block of n^3 cubes holds exactly 24 n^3 such cells, plus slivers of
  // negligible volume.
  const int n = 3;
  struct Case { double a, jitter; };
  for (const Case k : {Case{1.0, 0.0}, Case{1e-3, 0.0}, Case{1e-3, 1e-9}}) {
    const Cloud c = fcc(n, k.a, k.jitter, 3);
    const RegularTriangulation t = geom::build_regular_triangulation(c.x, c.r);
    EXPECT_TRUE(t.hidden.empty());
    const double V = std::pow(n * k.a, 3), v0 = std::pow(k.a, 3) / 24;
    // the jitter moves the hull faces by up to jitter R: volume change <= 6 L^2 jitter R
    const double L = n * k.a, R = c.r[0];
    EXPECT_NEAR(sum_volumes(t), V, 1e-12 * V + 6 * L * L * k.jitter * R) << "a " << k.a << " jitter " << k.jitter;
    check_adjacency(t);
    check_regular(t, c, 1e-8);
    std::size_t full = 0, sliver = 0;
    for (double v : t.cell_volume) {
      if (std::abs(v - v0) < 1e-6 * v0) ++full;
      else if (v < 1e-6 * v0) ++sliver;
      else ADD_FAILURE() << "cell volume " << v / v0 << " a^3/24";
    }
    EXPECT_EQ(full, static_cast<std::size_t>(24 * n * n * n));
    if (k.a == 1.0) {
      EXPECT_EQ(sliver, 0u);
    }
  }
}

TEST(Triangulation, SubsetKeepsParticleNumbering) {
  const Cloud c = random_cloud(100, 1.0, 5);
  std::vector<int> subset;
  for (int i = 0; i < static_cast<int>(c.x.size()); ++i)
    if (i < 8 || i % 2 == 0) subset.push_back(i);
  const RegularTriangulation t = geom::build_regular_triangulation(c.x, c.r, subset);
  EXPECT_EQ(t.vertices, subset);
  for (const auto& v : t.cell_vertices)
    for (int p : v) EXPECT_TRUE(p < 8 || p % 2 == 0);
  EXPECT_NEAR(sum_volumes(t), 1.0, 1e-12);
  check_adjacency(t);
  // regular with respect to the subset only
  Cloud s;
  for (int p : subset) { s.x.push_back(c.x[p]); s.r.push_back(c.r[p]); }
  for (std::size_t i = 0; i < t.cell_count(); ++i) {
    const auto& v = t.cell_vertices[i];
    const double p0 = power(t.power_center[i], c.x[v[0]], c.r[v[0]]);
    for (std::size_t p = 0; p < s.x.size(); ++p) EXPECT_GE(power(t.power_center[i], s.x[p], s.r[p]), p0 - 1e-10);
  }
}

TEST(Triangulation, HiddenSphereAndBadInput) {
  // A sphere at the centre of a bigger one: its power |x - c|^2 - r^2 exceeds
  // the bigger one's everywhere, so it has no power cell and is hidden.
  Cloud c = random_cloud(30, 1.0, 9);
  c.x.push_back(c.x[12]);
  c.r.push_back(0.5 * c.r[12]);
  const RegularTriangulation t = geom::build_regular_triangulation(c.x, c.r);
  ASSERT_EQ(t.hidden.size(), 1u);
  EXPECT_EQ(t.hidden[0], static_cast<int>(c.x.size()) - 1);
  check_adjacency(t);

  EXPECT_THROW(geom::build_regular_triangulation({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {1, 1, 1}), InputError);
  EXPECT_THROW(geom::build_regular_triangulation({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, {.1, .1, .1, .1}),
               InputError);  // coplanar
  EXPECT_THROW(geom::build_regular_triangulation({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {.1, .1, .1}),
               InputError);  // sizes
  EXPECT_THROW(geom::build_regular_triangulation({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, NAN}}, {.1, .1, .1, .1}),
               InputError);
  EXPECT_THROW(geom::build_regular_triangulation(c.x, c.r, {0, 1, 2, 2, 3}), InputError);
  EXPECT_THROW(geom::build_regular_triangulation(c.x, c.r, {0, 1, 2, 3, 1000}), InputError);
}

TEST(Triangulation, Deterministic) {
  const Cloud c = random_cloud(200, 1.0, 13);
  const RegularTriangulation a = geom::build_regular_triangulation(c.x, c.r);
  const RegularTriangulation b = geom::build_regular_triangulation(c.x, c.r);
  EXPECT_EQ(a.cell_vertices, b.cell_vertices);
  EXPECT_EQ(a.neighbor, b.neighbor);
  EXPECT_EQ(a.facet_of, b.facet_of);
}
