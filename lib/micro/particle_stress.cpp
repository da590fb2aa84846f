#include "micro/particle_stress.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-variable"
#include <Eigen/Dense>
#pragma GCC diagnostic pop

#include <cmath>

#include "core/constants.hpp"

namespace lab::micro {

Vec3 contact_point(const Vec3& xi, double ri, const Vec3& xj, double rj) {
  const Vec3 d = xj - xi;
  const double dist = norm(d);
  if (!(dist > 0)) return xi;
  const double delta = ri + rj - dist;
  return xi + (ri - 0.5 * delta) / dist * d;
}

void principal_stresses(const double* sym, double* values, double* directions) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = sym[3 * i + j];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(m);
  // Eigen sorts ascending; we want sigma_1 (most compressive) first.
  for (int k = 0; k < 3; ++k) {
    values[k] = es.eigenvalues()(2 - k);
    Eigen::Vector3d v = es.eigenvectors().col(2 - k);
    // Fixed orientation so that the output does not depend on the solver's
    // sign choice: largest component positive.
    int big = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(v(i)) > std::abs(v(big))) big = i;
    if (v(big) < 0) v = -v;
    for (int i = 0; i < 3; ++i) directions[3 * k + i] = v(i);
  }
}

ParticleStress particle_stress(const State& s, bool with_walls) {
  const auto& P = s.particles;
  const auto& C = s.contacts;
  const size_t n = P.size();
  ParticleStress out;
  out.tensor.assign(9 * n, 0.0);
  out.principal.assign(3 * n, 0.0);
  out.direction.assign(9 * n, 0.0);
  out.volume.resize(n);
  for (size_t p = 0; p < n; ++p) out.volume[p] = 4.0 / 3.0 * kPi * P.radius[p] * P.radius[p] * P.radius[p];

  auto add = [&](size_t p, const Vec3& f, const Vec3& l) {
    double* t = &out.tensor[9 * p];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) t[3 * i + j] -= f[i] * l[j];
  };
  for (size_t c = 0; c < C.size(); ++c) {
    const size_t i = static_cast<size_t>(C.pair[c][0]), j = static_cast<size_t>(C.pair[c][1]);
    const Vec3 xc = contact_point(P.position[i], P.radius[i], P.position[j], P.radius[j]);
    const Vec3 f = C.normal_force[c] + C.shear_force[c];  // on i, exerted by j
    add(i, f, xc - P.position[i]);
    add(j, -f, xc - P.position[j]);
  }
  if (with_walls) for_each_wall_contact(s, [&](size_t p, int, const ContactArm& a) { add(p, a.force, a.branch); });

  for (size_t p = 0; p < n; ++p) {
    double* t = &out.tensor[9 * p];
    const double inv = 1.0 / out.volume[p];
    for (int k = 0; k < 9; ++k) t[k] *= inv;
    double sym[9];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) sym[3 * i + j] = 0.5 * (t[3 * i + j] + t[3 * j + i]);
    principal_stresses(sym, &out.principal[3 * p], &out.direction[9 * p]);
  }
  return out;
}

}  // namespace lab::micro
