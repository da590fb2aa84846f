// Tangent-sphere and tangent-circle solvers of the pore network (thesis
// §3.3.1, Fig. 3.12): the pore of a tetrahedron of four spheres and the
// constriction of a face of three spheres.
//
// Definitions (the clipping rule). With g_i(x) = |x - c_i| - r_i the gap
// between a point x and sphere i, and f(x) = min_i g_i(x):
// - pore radius of a tetrahedron T:       max over x in T            of f(x)
// - constriction radius of a triangle F:  max over x in F (its plane) of f(x)
// i.e. the largest sphere (circle in the face plane) centred inside the
// tetrahedron (triangle) that overlaps none of its four (three) spheres.
// When the sphere tangent to the four spheres (Apollonius problem) has its
// centre inside T, it is normally the answer: the "inscribed" pore of Reboul
// et al. (2008), level 0. When that centre would leave T (flat tetrahedra,
// very unequal spheres) the maximum lies on the boundary of T. A local
// maximum of f on a k-dimensional piece (interior, face, edge) needs k + 1
// equal smallest gaps (with fewer, f increases along the set of equal gaps,
// a hyperboloid sheet on which the distance to a focus has no interior
// maximum), so the candidates are: points of T with equal gaps to the 4
// spheres; points of a face with equal gaps to any 3 of the 4 spheres (the
// face's own three, or two of them and the opposite one); points of an edge
// with equal gaps to any 2 spheres. The solvers evaluate f at every
// candidate and keep the largest, so the result is the exact maximum and is
// continuous as a tangent centre crosses the boundary of T. The same holds in
// a triangle (3 equal gaps inside, any 2 on an edge). A negative value means
// the spheres overlap so much that no void point is left: callers clamp to 0.
// A sphere other than the 4 (3) can still reach into the result: the pore
// network then adds it to the set and solves again (the vector overloads).
#pragma once
#include <array>
#include <vector>

#include "core/vec3.hpp"

namespace lab::geom {

// How the maximum of f was reached.
enum class TangentKind : int { Tangent = 0, Face = 1, Edge = 2 };

struct TangentResult {
  Vec3 center;
  double radius = 0;  // f(center); may be < 0 for strongly overlapping spheres
  TangentKind kind = TangentKind::Tangent;
};

// Spheres externally tangent to the four spheres (|x - c_i| = r_i + rho),
// i.e. the real roots of the Apollonius problem: returns how many (0..2) were
// written to center/radius, rho in increasing order. Centres may lie anywhere.
int apollonius_spheres(const std::array<Vec3, 4>& c, const std::array<double, 4>& r, Vec3 center[2],
                       double radius[2]);

// Circles in the plane of the three centres externally tangent to the three
// circles (c_i, r_i) that spheres cut in that plane (|x - c_i| = r_i + rho).
int apollonius_circles(const std::array<Vec3, 3>& c, const std::array<double, 3>& r, Vec3 center[2],
                       double radius[2]);

// Pore of the tetrahedron: max over x in T of f(x) (see above).
TangentResult pore_sphere(const std::array<Vec3, 4>& c, const std::array<double, 4>& r);
// Same with f over more spheres: the tetrahedron is c[0..3], c[4..] are
// other spheres reaching into it (candidates use every subset). face
// (optional): for each face (opposite vertex m, vertices in increasing
// order) its constriction_circle for its own three spheres: its centre is a
// candidate, and since f on the face is at most its radius, faces that
// cannot beat the best candidate so far are skipped (same result, faster).
TangentResult pore_sphere(const std::vector<Vec3>& c, const std::vector<double>& r,
                          const std::array<TangentResult, 4>* face = nullptr);

// Constriction of the triangle: max over x in the triangle of f(x).
TangentResult constriction_circle(const std::array<Vec3, 3>& c, const std::array<double, 3>& r);
// Same with more circles in the triangle's plane (c[3..]: sections of other
// spheres, see plane_section).
TangentResult constriction_circle(const std::vector<Vec3>& c, const std::vector<double>& r);

// The radius a sphere centred at x may have without overlapping sphere
// (cj, rj): |x - cj| - rj.
inline double clip_sphere(const Vec3& x, const Vec3& cj, double rj) { return norm(x - cj) - rj; }

// The circle in which sphere (cj, rj) cuts the plane through p of unit normal
// n: centre the projection of cj, radius sqrt(rj^2 - h^2) with h the distance
// of cj to the plane. False when the sphere does not reach the plane.
bool plane_section(const Vec3& p, const Vec3& n, const Vec3& cj, double rj, Vec3& center, double& radius);

// The radius a disk centred at x in that plane may have without entering the
// sphere: distance to the section circle (+infinity if none).
double clip_circle(const Vec3& x, const Vec3& n, const Vec3& cj, double rj);

// Descartes' theorem (three mutually tangent circles of curvatures k1..k3):
// the curvature of the inner circle tangent to all three,
// k4 = k1 + k2 + k3 + 2 sqrt(k1 k2 + k2 k3 + k3 k1).
double descartes_inner_curvature(double k1, double k2, double k3);

// Soddy-Gosset relation in 3-D, (sum k)^2 = 3 sum k^2 over five mutually
// tangent spheres: the inner sphere of four, k5 = (S + sqrt(3 S^2 - 6 Q)) / 2
// with S = sum k_i and Q = sum k_i^2 over the four.
double soddy_gosset_inner_curvature(double k1, double k2, double k3, double k4);

}  // namespace lab::geom
