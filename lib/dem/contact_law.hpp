// The contact law of the DEM (thesis sec. 2.3.1), written once for every
// place that evaluates it: the pair kernel, a pair's force recomputed from its
// saved shear history, the wall springs and the measures. Sphere pairs have a
// linear normal spring and a tangential spring on the ratcheting-free shear
// displacement, capped by Coulomb; the walls are frictionless planes with a
// normal spring only.
//
// Every function is forced inline and branch-free (a select replaces each
// test), so that inside the kernel's `omp simd` loop it runs in SIMD lanes.
// With -ffp-contract=off a function gives the same bits wherever it is
// inlined: a force recomputed outside the kernel equals the kernel's.
#pragma once
#include <cmath>

#include "core/vec3.hpp"

#define LAB_FORCE_INLINE inline __attribute__((always_inline))

namespace lab {

// k_n = E 2 R R' / (R + R') (eq. 2.16) as the saved contact shear forces and
// the elastic energy compute it. The kernel's pair_normal() multiplies by the
// 1/(R + R') it shares with the normal instead, which can differ in the last bit.
LAB_FORCE_INLINE double pair_stiffness(double young, double ri, double rj) {
  return young * 2.0 * ri * rj / (ri + rj);
}

// Sphere-wall stiffness: YADE's FrictPhys with equal moduli gives
// k = 2 E R E R / (E R + E R) = E R for a sphere against a plane.
LAB_FORCE_INLINE double wall_stiffness(double young, double r) { return young * r; }

// k_t = alpha k_n (eq. 2.22), alpha the stiffness ratio.
LAB_FORCE_INLINE double tangential_stiffness(double kt_ratio, double kn) { return kt_ratio * kn; }

// F_n = k_n delta (eq. 2.15), for pairs and walls.
LAB_FORCE_INLINE double normal_force(double kn, double delta) { return kn * delta; }

// Energy of a linear spring of stiffness k stretched by delta.
LAB_FORCE_INLINE double spring_energy(double k, double delta) { return 0.5 * k * delta * delta; }

// A pair touches when its centre distance is below R + R' (squared, no root).
LAB_FORCE_INLINE bool pair_touches(double dist2, double ri, double rj) {
  const double rsum = ri + rj;
  return dist2 < rsum * rsum;
}

// Normal geometry of a pair from its branch vector d = x_j - x_i (eq. 2.15-2.17).
struct PairNormal {
  Vec3 n;  // unit normal from i to j
  double rsum, dist, inv_dist, kn, fn;
};
LAB_FORCE_INLINE PairNormal pair_normal(const Vec3& d, double dist2, double ri, double rj, double young) {
  PairNormal g;
  g.rsum = ri + rj;
  g.dist = std::sqrt(dist2);
  const double inv = 1.0 / (g.dist * g.rsum);  // one division for 1/dist and 1/rsum
  g.inv_dist = g.rsum * inv;
  g.n = d * g.inv_dist;                           // eq. 2.17
  g.kn = young * 2.0 * ri * rj * (g.dist * inv);  // eq. 2.16
  g.fn = normal_force(g.kn, g.rsum - g.dist);     // eq. 2.15
  return g;
}

// sqrt(q) for q = 1 + e: the norm restoration of a rotated shear
// displacement, where e ~ 1e-14 per step in quasi-static runs. For |e| < 1e-5
// the series 1 + e/2 - e^2/8 is off by at most e^3/16 < 1e-16, below the
// rounding of the result, and costs no square root.
LAB_FORCE_INLINE double sqrt_near_one(double q) {
  const double e = q - 1.0;
  return std::abs(e) < 1e-5 ? 1.0 + e * (0.5 - 0.125 * e) : std::sqrt(q);
}

// Delta u^r: the shear displacement u follows the contact plane of normal n,
// turned by the mean spin (w_i + w_j)/2 over dt, at constant |u|.
LAB_FORCE_INLINE void rotate_shear(Vec3& u, const Vec3& n, const Vec3& w_sum, double dt) {
  const double before = norm2(u);
  u -= n * dot(u, n);
  const double twist = 0.5 * dt * dot(w_sum, n);
  u += cross(n, u) * twist;
  const double after = norm2(u);
  u *= after > 0.0 ? sqrt_near_one(before / after) : 1.0;
}

// The tangential part of the ratcheting-free relative velocity of j at the
// contact (eq. 2.24-2.25; eq. 2.20 integrates it over dt into Delta u^s).
LAB_FORCE_INLINE Vec3 shear_velocity(const PairNormal& g, const Vec3& vi, const Vec3& vj, const Vec3& wi,
                                     const Vec3& wj, double ri, double rj) {
  const double alpha = g.rsum * g.inv_dist;  // eq. 2.25: (R + R') / (R + R' - delta)
  const Vec3 spin = wi * ri + wj * rj;
  Vec3 vel = (vj - vi) * alpha - cross(spin, g.n);
  vel -= g.n * dot(vel, g.n);
  return vel;
}

// Coulomb (eq. 2.23), with u rescaled so that k_t u stays the capped force.
LAB_FORCE_INLINE void coulomb_cap(Vec3& u, double kt, double fn, double tan_phi) {
  const double ft2 = kt * kt * norm2(u), ft_max = tan_phi * fn;
  u *= ft2 > ft_max * ft_max ? ft_max / std::sqrt(ft2) : 1.0;
}

// The force on i, k_t u - F_n n (u accumulates the motion of j relative to
// i), and n x F (the torque per unit radius, the same on both members).
struct PairForce {
  Vec3 force, arm;
};
LAB_FORCE_INLINE PairForce pair_force(const PairNormal& g, const Vec3& u, double kt) {
  const Vec3 ft = u * kt;
  return {ft - g.n * g.fn, cross(g.n, ft)};
}

// Overlap of a sphere of radius r with a wall plane at `wall` along the
// wall's axis, x the centre's coordinate on that axis and inward +1 for a min
// wall, -1 for a max wall: the sphere touches when it is positive.
LAB_FORCE_INLINE double wall_overlap(double r, double x, double wall, double inward) {
  return r - inward * (x - wall);
}

}  // namespace lab
