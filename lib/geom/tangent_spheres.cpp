// Apollonius solvers and the max-min pore / constriction rule (header).
#include "geom/tangent_spheres.hpp"

#include "geom/regular_triangulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lab::geom {
namespace {

// Real roots of a rho^2 + 2 b rho + c = 0 in increasing order (cancellation-
// free form); a = 0 degrades to the linear root.
int quadratic(double a, double b, double c, double root[2]) {
  const double scale = std::max({std::abs(a), std::abs(b), std::abs(c)});
  if (!(scale > 0) || !std::isfinite(scale)) return 0;
  if (std::abs(a) <= 1e-14 * scale) {
    if (b == 0) return 0;
    root[0] = -c / (2 * b);
    return 1;
  }
  double disc = b * b - a * c;
  if (disc < 0) {
    // Tangent configurations (FCC lattice) sit at disc = 0 up to rounding.
    if (disc > -1e-12 * b * b) disc = 0;
    else return 0;
  }
  const double q = -(b + std::copysign(std::sqrt(disc), b));
  if (q == 0) {  // b = 0 and disc = 0: c = 0, double root 0
    root[0] = 0;
    return 1;
  }
  double x0 = q / a, x1 = c / q;
  if (x0 > x1) std::swap(x0, x1);
  root[0] = x0;
  root[1] = x1;
  return 2;
}

// f(x) = min_i |x - c_i| - r_i over n spheres.
double gap(const Vec3& x, const Vec3* c, const double* r, int n) {
  double f = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) f = std::min(f, norm(x - c[i]) - r[i]);
  return f;
}

// Barycentric coordinates of x in the tetrahedron (all >= -tol: inside).
bool in_tetrahedron(const Vec3& x, const std::array<Vec3, 4>& c, double tol) {
  const double v = signed_volume(c[0], c[1], c[2], c[3]);
  if (v == 0) return false;
  const double l[4] = {signed_volume(x, c[1], c[2], c[3]) / v, signed_volume(c[0], x, c[2], c[3]) / v,
                       signed_volume(c[0], c[1], x, c[3]) / v, signed_volume(c[0], c[1], c[2], x) / v};
  for (double li : l)
    if (li < -tol) return false;
  return true;
}

// The point of segment [a, b] where the gaps to the two spheres are equal:
// at distance t = (L + r_a - r_b) / 2 from a, clamped to the segment.
Vec3 edge_point(const Vec3& a, double ra, const Vec3& b, double rb) {
  const double L = norm(b - a);
  if (!(L > 0)) return a;
  const double t = std::clamp(0.5 * (L + ra - rb), 0.0, L);
  return a + (b - a) * (t / L);
}

void consider(const Vec3& x, const Vec3* c, const double* r, int n, TangentKind kind, TangentResult& best,
              bool& any) {
  const double f = gap(x, c, r, n);
  if (!any || f > best.radius) {
    best = {x, f, kind};
    any = true;
  }
}

}  // namespace

namespace {

// Points x = o + sum_k y_k e_k of an affine subspace (orthonormal e_0..e_{k-1},
// k = 1..3) with equal gaps rho to the k+1 spheres idx[0..k]:
// |x - c_i| = r_i + rho. With q_i = coordinates of the projection of c_i and
// h_i its distance to the subspace, |y - q_i|^2 + h_i^2 = (r_i + rho)^2;
// differences with sphere 0 are k linear equations, so y = u + v rho, and
// the equation of sphere 0 is a quadratic in rho. Roots with r_i + rho < 0
// solve only the squared equations and are dropped.
int equal_gap_points(const Vec3& o, const Vec3* e, int k, const Vec3* c, const double* r, const int* idx,
                     Vec3 out[2], double rho_out[2]) {
  double q[4][3] = {}, h2[4] = {};
  double scale = 0;
  for (int i = 0; i <= k; ++i) {
    const Vec3 d = c[idx[i]] - o;
    double p2 = 0;
    for (int a = 0; a < k; ++a) {
      q[i][a] = dot(d, e[a]);
      p2 += q[i][a] * q[i][a];
    }
    h2[i] = std::max(0.0, norm2(d) - p2);
    scale = std::max(scale, norm(d));
  }
  if (!(scale > 0)) return 0;
  // M y = a + b rho, M row i-1 = 2 (q_i - q_0)
  double M[3][3], A[3], B[3];
  const double r0 = r[idx[0]];
  for (int i = 1; i <= k; ++i) {
    const double ri = r[idx[i]];
    double qi2 = 0, q02 = 0;
    for (int a = 0; a < k; ++a) {
      M[i - 1][a] = 2.0 * (q[i][a] - q[0][a]);
      qi2 += q[i][a] * q[i][a];
      q02 += q[0][a] * q[0][a];
    }
    A[i - 1] = qi2 - q02 + h2[i] - h2[0] - ri * ri + r0 * r0;
    B[i - 1] = -2.0 * (ri - r0);
  }
  // Gaussian elimination with partial pivoting (k <= 3).
  int perm[3] = {0, 1, 2};
  for (int col = 0; col < k; ++col) {
    int piv = col;
    for (int row = col + 1; row < k; ++row)
      if (std::abs(M[perm[row]][col]) > std::abs(M[perm[piv]][col])) piv = row;
    std::swap(perm[col], perm[piv]);
    const int pr = perm[col];
    if (!(std::abs(M[pr][col]) > 1e-12 * scale)) return 0;  // degenerate (collinear / coplanar centres)
    for (int row = col + 1; row < k; ++row) {
      const int rr = perm[row];
      const double m = M[rr][col] / M[pr][col];
      for (int a = col; a < k; ++a) M[rr][a] -= m * M[pr][a];
      A[rr] -= m * A[pr];
      B[rr] -= m * B[pr];
    }
  }
  double u[3] = {}, v[3] = {};
  for (int col = k - 1; col >= 0; --col) {
    const int pr = perm[col];
    double su = A[pr], sv = B[pr];
    for (int a = col + 1; a < k; ++a) {
      su -= M[pr][a] * u[a];
      sv -= M[pr][a] * v[a];
    }
    u[col] = su / M[pr][col];
    v[col] = sv / M[pr][col];
  }
  // |u + v rho - q_0|^2 + h_0^2 = (r_0 + rho)^2
  double vv = 0, wv = 0, ww = 0;
  for (int a = 0; a < k; ++a) {
    const double w = u[a] - q[0][a];
    vv += v[a] * v[a];
    wv += w * v[a];
    ww += w * w;
  }
  double root[2];
  const int n = quadratic(vv - 1.0, wv - r0, ww + h2[0] - r0 * r0, root);
  double rmin = r0;
  for (int i = 1; i <= k; ++i) rmin = std::min(rmin, r[idx[i]]);
  int m = 0;
  for (int j = 0; j < n; ++j) {
    if (root[j] < -rmin) continue;
    Vec3 x = o;
    for (int a = 0; a < k; ++a) x += e[a] * (u[a] + v[a] * root[j]);
    out[m] = x;
    rho_out[m++] = root[j];
  }
  return m;
}

// Orthonormal basis of the plane through a, b, c (false if degenerate).
bool plane_basis(const Vec3& a, const Vec3& b, const Vec3& c, Vec3 e[2]) {
  const Vec3 d1 = b - a, d2 = c - a;
  const double l1 = norm(d1);
  if (!(l1 > 0)) return false;
  e[0] = d1 * (1.0 / l1);
  const Vec3 w = d2 - e[0] * dot(d2, e[0]);
  const double lw = norm(w);
  if (!(lw > 1e-14 * std::max(l1, norm(d2)))) return false;
  e[1] = w * (1.0 / lw);
  return true;
}

// Calls f(idx) for every subset of m indices of [0, n) (idx increasing).
template <class F>
void subsets(int n, int m, F&& f) {
  int idx[4];
  for (int i = 0; i < m; ++i) idx[i] = i;
  while (true) {
    f(static_cast<const int*>(idx));
    int i = m - 1;
    while (i >= 0 && idx[i] == n - m + i) --i;
    if (i < 0) return;
    ++idx[i];
    for (int j = i + 1; j < m; ++j) idx[j] = idx[j - 1] + 1;
  }
}

// On the segment [a, b]: every point where two of the n spheres have equal
// gaps (ia, ib: the spheres at the ends, solved in closed form).
void edge_candidates(const Vec3& a, const Vec3& b, int ia, int ib, const Vec3* c, const double* r, int n,
                     TangentResult& best, bool& any) {
  const double L = norm(b - a);
  // On the edge f <= min(g_a, g_b) <= (L - r_a - r_b) / 2: nothing to gain
  // when that does not beat the best so far (touching pairs).
  if (any && 0.5 * (L - r[ia] - r[ib]) <= best.radius) return;
  consider(edge_point(a, r[ia], b, r[ib]), c, r, n, TangentKind::Edge, best, any);
  if (!(L > 0)) return;
  const Vec3 e = (b - a) * (1.0 / L);
  // equal_gap_points specialised to a line x = a + t e: projections s_k and
  // squared distances h2_k of every centre, once per edge.
  constexpr int kMax = 16;
  double s[kMax], h2[kMax];
  const int m = std::min(n, kMax);
  for (int k = 0; k < m; ++k) {
    const Vec3 d = c[k] - a;
    s[k] = dot(d, e);
    h2[k] = std::max(0.0, norm2(d) - s[k] * s[k]);
  }
  for (int i = 0; i < m; ++i)
    for (int j = i + 1; j < m; ++j) {
      if ((i == ia && j == ib) || (i == ib && j == ia)) continue;  // done above
      // |x - c_i| - r_i = |x - c_j| - r_j = rho: 2 (s_j - s_i) t = A + B rho
      const double M = 2.0 * (s[j] - s[i]);
      if (!(std::abs(M) > 1e-12 * L)) continue;
      const double A = s[j] * s[j] - s[i] * s[i] + h2[j] - h2[i] - r[j] * r[j] + r[i] * r[i];
      const double B = -2.0 * (r[j] - r[i]);
      const double u = A / M, v = B / M, w = u - s[i];
      double root[2];
      const int nr = quadratic(v * v - 1.0, w * v - r[i], w * w + h2[i] - r[i] * r[i], root);
      for (int q = 0; q < nr; ++q) {
        if (root[q] < -std::min(r[i], r[j])) continue;  // solves only the squared equations
        const double t = u + v * root[q];
        if (t < -1e-9 * L || t > L * (1 + 1e-9)) continue;
        double f = std::numeric_limits<double>::infinity();
        for (int k = 0; k < m; ++k) f = std::min(f, std::sqrt((t - s[k]) * (t - s[k]) + h2[k]) - r[k]);
        if (!any || f > best.radius) {
          best = {a + e * t, f, TangentKind::Edge};
          any = true;
        }
      }
    }
}

// Points of the triangle (p0, p1, p2) with equal gaps to any 3 of the n
// spheres: equal_gap_points specialised to the plane, with the in-plane
// coordinates q_k and squared plane distances h2_k of all centres computed
// once, and the triangle test in the same coordinates.
void plane_candidates(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3* c, const double* r, int n,
                      TangentKind kind, TangentResult& best, bool& any) {
  Vec3 e[2];
  if (!plane_basis(p0, p1, p2, e)) return;
  constexpr int kMax = 16;
  const int m = std::min(n, kMax);
  double qx[kMax], qy[kMax], h2[kMax];
  double scale = 0;
  for (int k = 0; k < m; ++k) {
    const Vec3 d = c[k] - p0;
    qx[k] = dot(d, e[0]);
    qy[k] = dot(d, e[1]);
    h2[k] = std::max(0.0, norm2(d) - qx[k] * qx[k] - qy[k] * qy[k]);
    scale = std::max(scale, norm(d));
  }
  // triangle in plane coordinates: (0, 0), (t1x, 0), (t2x, t2y)
  const double t1x = dot(p1 - p0, e[0]), t2x = dot(p2 - p0, e[0]), t2y = dot(p2 - p0, e[1]);
  const double tol = 1e-9;
  int idx[3];
  for (idx[0] = 0; idx[0] < m; ++idx[0])
    for (idx[1] = idx[0] + 1; idx[1] < m; ++idx[1])
      for (idx[2] = idx[1] + 1; idx[2] < m; ++idx[2]) {
        const int i = idx[0], j = idx[1], k = idx[2];
        // 2 (q_j - q_i).y = a_j + b_j rho, same for k (differences with sphere i)
        const double m00 = 2 * (qx[j] - qx[i]), m01 = 2 * (qy[j] - qy[i]);
        const double m10 = 2 * (qx[k] - qx[i]), m11 = 2 * (qy[k] - qy[i]);
        const double det = m00 * m11 - m01 * m10;
        if (!(std::abs(det) > 1e-12 * scale * scale)) continue;  // collinear projections
        const double qi2 = qx[i] * qx[i] + qy[i] * qy[i];
        const double a0 = qx[j] * qx[j] + qy[j] * qy[j] - qi2 + h2[j] - h2[i] - r[j] * r[j] + r[i] * r[i];
        const double a1 = qx[k] * qx[k] + qy[k] * qy[k] - qi2 + h2[k] - h2[i] - r[k] * r[k] + r[i] * r[i];
        const double b0 = -2 * (r[j] - r[i]), b1 = -2 * (r[k] - r[i]);
        const double ux = (a0 * m11 - a1 * m01) / det, uy = (m00 * a1 - m10 * a0) / det;
        const double vx = (b0 * m11 - b1 * m01) / det, vy = (m00 * b1 - m10 * b0) / det;
        const double wx = ux - qx[i], wy = uy - qy[i];
        double root[2];
        const int nr = quadratic(vx * vx + vy * vy - 1.0, wx * vx + wy * vy - r[i],
                                 wx * wx + wy * wy + h2[i] - r[i] * r[i], root);
        const double rmin = std::min({r[i], r[j], r[k]});
        for (int q = 0; q < nr; ++q) {
          if (root[q] < -rmin) continue;  // solves only the squared equations
          const double yx = ux + vx * root[q], yy = uy + vy * root[q];
          const double l2 = yy / t2y, l1 = (yx - l2 * t2x) / t1x, l0 = 1 - l1 - l2;
          if (l0 < -tol || l1 < -tol || l2 < -tol) continue;
          double f = std::numeric_limits<double>::infinity();
          for (int z = 0; z < m; ++z)
            f = std::min(f, std::sqrt((yx - qx[z]) * (yx - qx[z]) + (yy - qy[z]) * (yy - qy[z]) + h2[z]) - r[z]);
          if (!any || f > best.radius) {
            best = {p0 + e[0] * yx + e[1] * yy, f, kind};
            any = true;
          }
        }
      }
}

// max over the tetrahedron c[0..3] of min over the n >= 4 spheres.
// face[m] (optional): the constriction of the face opposite vertex m for its
// own three spheres: its centre is a candidate and its radius bounds f there.
TangentResult pore_max_min(const Vec3* c, const double* r, int n, const TangentResult* face) {
  TangentResult best;
  bool any = false;
  Vec3 x[2];
  double rho[2];
  const std::array<Vec3, 4> tet{c[0], c[1], c[2], c[3]};
  // Interior: equal gaps to 4 spheres, centre inside T (tolerance: a centre
  // on a face or edge, as in the octahedral holes of an FCC lattice, counts
  // as tangent).
  const Vec3 e3[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  subsets(n, 4, [&](const int* idx) {
    const int k = equal_gap_points(c[idx[0]], e3, 3, c, r, idx, x, rho);
    for (int i = 0; i < k; ++i)
      if (in_tetrahedron(x[i], tet, 1e-9)) consider(x[i], c, r, n, TangentKind::Tangent, best, any);
  });
  // Faces: equal gaps to any 3 spheres at a point of the face.
  if (face)
    for (int m = 0; m < 4; ++m) consider(face[m].center, c, r, n, TangentKind::Face, best, any);
  for (int m = 0; m < 4; ++m) {
    if (face && face[m].radius <= best.radius) continue;
    std::array<Vec3, 3> fc;
    for (int j = 0, q = 0; j < 4; ++j)
      if (j != m) fc[q++] = c[j];
    plane_candidates(fc[0], fc[1], fc[2], c, r, n, TangentKind::Face, best, any);
  }
  // Edges: equal gaps to any 2 spheres at a point of the edge.
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) edge_candidates(c[a], c[b], a, b, c, r, n, best, any);
  return best;
}

// max over the triangle c[0..2] of min over the n >= 3 circles (centres in its plane).
TangentResult circle_max_min(const Vec3* c, const double* r, int n) {
  TangentResult best;
  bool any = false;
  plane_candidates(c[0], c[1], c[2], c, r, n, TangentKind::Tangent, best, any);
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b) edge_candidates(c[a], c[b], a, b, c, r, n, best, any);
  return best;
}

}  // namespace

int apollonius_spheres(const std::array<Vec3, 4>& c, const std::array<double, 4>& r, Vec3 center[2],
                       double radius[2]) {
  const Vec3 e[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int idx[4] = {0, 1, 2, 3};
  return equal_gap_points(c[0], e, 3, c.data(), r.data(), idx, center, radius);
}

int apollonius_circles(const std::array<Vec3, 3>& c, const std::array<double, 3>& r, Vec3 center[2],
                       double radius[2]) {
  Vec3 e[2];
  if (!plane_basis(c[0], c[1], c[2], e)) return 0;
  const int idx[3] = {0, 1, 2};
  return equal_gap_points(c[0], e, 2, c.data(), r.data(), idx, center, radius);
}

TangentResult pore_sphere(const std::array<Vec3, 4>& c, const std::array<double, 4>& r) {
  return pore_max_min(c.data(), r.data(), 4, nullptr);
}

TangentResult pore_sphere(const std::vector<Vec3>& c, const std::vector<double>& r,
                          const std::array<TangentResult, 4>* face) {
  return pore_max_min(c.data(), r.data(), static_cast<int>(std::min(c.size(), r.size())),
                      face ? face->data() : nullptr);
}

TangentResult constriction_circle(const std::array<Vec3, 3>& c, const std::array<double, 3>& r) {
  return circle_max_min(c.data(), r.data(), 3);
}

TangentResult constriction_circle(const std::vector<Vec3>& c, const std::vector<double>& r) {
  return circle_max_min(c.data(), r.data(), static_cast<int>(std::min(c.size(), r.size())));
}

bool plane_section(const Vec3& p, const Vec3& n, const Vec3& cj, double rj, Vec3& center, double& radius) {
  const double h = dot(cj - p, n);
  if (std::abs(h) >= rj) return false;
  center = cj - n * h;
  radius = std::sqrt(rj * rj - h * h);
  return true;
}

double clip_circle(const Vec3& x, const Vec3& n, const Vec3& cj, double rj) {
  const Vec3 d = cj - x;
  const double h = std::abs(dot(d, n));
  if (h >= rj) return std::numeric_limits<double>::infinity();
  const double in_plane = std::sqrt(std::max(0.0, norm2(d) - h * h));
  return in_plane - std::sqrt(rj * rj - h * h);
}

double descartes_inner_curvature(double k1, double k2, double k3) {
  return k1 + k2 + k3 + 2.0 * std::sqrt(k1 * k2 + k2 * k3 + k3 * k1);
}

double soddy_gosset_inner_curvature(double k1, double k2, double k3, double k4) {
  const double s = k1 + k2 + k3 + k4, q = k1 * k1 + k2 * k2 + k3 * k3 + k4 * k4;
  return 0.5 * (s + std::sqrt(3.0 * s * s - 6.0 * q));
}

}  // namespace lab::geom
