#include "directional/elastoplastic.hpp"

// GCC 12 warns falsely inside its own AVX-512 headers where Eigen's
// matrix-vector products inline them (GCC bug 105593: Debian 12 has 12.2).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Dense>
#pragma GCC diagnostic pop
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/constants.hpp"

namespace lab {

namespace {

const double kSqrt2 = std::sqrt(2.0);

// Compliances of eq. 4.10: a = (1 - nu)/E_h, b = sqrt(2) nu / E_h, c = 1/E_v (eq. 4.12).
struct Compliance {
  double a, b, c;
};
Compliance compliance(const ElasticParams& e) { return {(1 - e.nu) / e.E_h, kSqrt2 * e.nu / e.E_h, 1 / e.E_v}; }

// For a loading normal psi the model of eq. 4.18 is g_k(psi) u with
// g = max(0, cos(theta - psi)) and u = eps_p (cos phi, sin phi): the least
// squares u = sum g p / sum g^2. Returns the squared residual.
double solve_flow(const std::vector<double>& theta, const std::vector<Rendulic>& pl, double psi, Rendulic& u) {
  double gg = 0, gh = 0, gv = 0;
  for (size_t k = 0; k < theta.size(); ++k) {
    const double g = std::max(0.0, std::cos(theta[k] - psi));
    gg += g * g;
    gh += g * pl[k].h;
    gv += g * pl[k].v;
  }
  u = {gg > 0 ? gh / gg : 0, gg > 0 ? gv / gg : 0};
  double r = 0;
  for (size_t k = 0; k < theta.size(); ++k) {
    const double g = std::max(0.0, std::cos(theta[k] - psi));
    r += std::pow(pl[k].h - g * u.h, 2) + std::pow(pl[k].v - g * u.v, 2);
  }
  return r;
}

PlasticParams from_flow(const Rendulic& u, double psi) {
  PlasticParams p;
  p.eps_p = std::hypot(u.h, u.v);
  p.phi = std::atan2(u.v, u.h);
  if (p.phi < 0) p.phi += 2 * kPi;
  p.dphi = std::remainder(psi - p.phi, 2 * kPi);
  return p;
}

void check_sizes(const std::vector<double>& theta, const std::vector<Rendulic>& pl, size_t min, const char* who) {
  if (theta.size() < min || pl.size() != theta.size())
    throw std::invalid_argument(std::string(who) + ": need at least " + std::to_string(min) + " probes");
}

}  // namespace

Rendulic elastic_strain(const ElasticParams& e, const Rendulic& ds) {
  const Compliance k = compliance(e);
  return {k.a * ds.h - k.b * ds.v, -k.b * ds.h + k.c * ds.v};
}

Rendulic plastic_strain(const PlasticParams& p, double theta) {
  const double g = p.eps_p * std::max(0.0, std::cos(theta - p.phi - p.dphi));
  return {g * std::cos(p.phi), g * std::sin(p.phi)};
}

Rendulic model_strain(const ElasticParams& e, const PlasticParams& p, double theta, double magnitude) {
  const Rendulic el = elastic_strain(e, {magnitude * std::cos(theta), magnitude * std::sin(theta)});
  const Rendulic pl = plastic_strain(p, theta);
  return {el.h + pl.h, el.v + pl.v};
}

double model_w2(const ElasticParams& e, const PlasticParams& p, double theta, double magnitude) {
  const Rendulic d = model_strain(e, p, theta, magnitude);
  return magnitude * (std::cos(theta) * d.h + std::sin(theta) * d.v);
}

double model_w2_normalized(const ElasticParams& e, const PlasticParams& p, double theta, double magnitude) {
  const Rendulic d = model_strain(e, p, theta, magnitude);
  const double n = std::hypot(d.h, d.v);
  return n > 0 ? (std::cos(theta) * d.h + std::sin(theta) * d.v) / n : 0.0;
}

W2Coefficients w2_coefficients(const ElasticParams& e, const PlasticParams& p, double s) {
  const Compliance k = compliance(e);
  W2Coefficients c;
  // ds : C ds = s^2 [(a + c)/2 + (a - c)/2 cos 2t - b sin 2t]; the plastic term
  // s eps_p cos(t - phi - dphi) cos(t - phi) expands with 2t - 2 phi - dphi.
  c.alpha = 0.5 * s * (k.a + k.c) + 0.5 * p.eps_p * std::cos(p.dphi);
  c.beta = 0.5 * s * (k.a - k.c) + 0.5 * p.eps_p * std::cos(2 * p.phi + p.dphi);
  c.gamma = -s * k.b + 0.5 * p.eps_p * std::sin(2 * p.phi + p.dphi);
  c.phi0 = std::atan2(c.gamma, c.beta);
  return c;
}

bool cone_possible(const W2Coefficients& c) { return c.alpha * c.alpha <= c.beta * c.beta + c.gamma * c.gamma; }

PoissonBounds admissible_poisson(double r) {
  // a c - b^2 > 0  <=>  (1 - nu) E_h > 2 nu^2 E_v  <=>  2 r nu^2 + nu - 1 < 0.
  const double root = std::sqrt(1 + 8 * r);
  return {(-1 - root) / (4 * r), (-1 + root) / (4 * r)};
}

bool elastically_admissible(const ElasticParams& e) {
  if (!(e.E_h > 0 && e.E_v > 0)) return false;
  const PoissonBounds b = admissible_poisson(e.E_v / e.E_h);
  return e.nu > b.lo && e.nu < b.hi;
}

Tilt ellipse_tilt(const ElasticParams& e) {
  const Compliance k = compliance(e);
  // eq. 4.14: r^2/|ds|^2 has derivative -K cos(2 theta + theta~) (eq. 4.15); the
  // maximum is where 2 theta + theta~ = -pi/2 (eq. 4.16, the - sign).
  const double tilde = std::atan2(k.c * k.c - k.a * k.a, 2 * k.b * (k.a + k.c));
  Tilt t;
  t.theta_major = -0.5 * tilde - 0.25 * kPi;
  const Rendulic d = elastic_strain(e, {std::cos(t.theta_major), std::sin(t.theta_major)});
  t.axis_angle = std::atan2(d.v, d.h);
  return t;
}

MohrCoulombRange mohr_coulomb_range(double sxx, double szz) {
  const double s1 = std::max(sxx, szz), s3 = std::min(sxx, szz);
  if (!(s3 > 0)) throw std::invalid_argument("mohr_coulomb_range: stresses must be compressive");
  MohrCoulombRange m;
  const double sn = (s1 - s3) / (s1 + s3);  // eq. 4.19 with d = 0
  m.phi_m = std::asin(sn);
  // eq. 4.21: d(theta) - d(0) = |ds|/2 [(1 + sn)/sqrt(2) cos(theta) - (1 - sn) sin(theta)]
  // = |ds| A cos(theta + theta0), A = sqrt(3 - 2 sn + 3 sn^2) / (2 sqrt(2)): theta0 of eq. 4.22.
  const double theta0 = std::atan2(kSqrt2 * (1 - sn), 1 + sn);
  m.start = 0.5 * kPi - theta0;
  m.end = 1.5 * kPi - theta0;
  return m;
}

MohrCoulombRange mohr_coulomb_range_as_printed(double eta) {
  if (!(eta >= 0 && eta < 1)) throw std::invalid_argument("mohr_coulomb_range_as_printed: needs 0 <= eta < 1");
  return mohr_coulomb_range(1.0, (2 * eta + 1) / (1 - eta));
}

HalfPlane plastic_half_plane(const PlasticParams& p) {
  return {p.phi + p.dphi - 0.5 * kPi, p.phi + p.dphi + 0.5 * kPi};
}

ElasticParams fit_elastic(const std::vector<Rendulic>& ds, const std::vector<Rendulic>& de, FitResult* fit) {
  const size_t n = ds.size();
  if (n < 2 || de.size() != n) throw std::invalid_argument("fit_elastic: need at least 2 probes");
  // Unknowns (a, b, c): e_h = a s_h - b s_v, e_v = -b s_h + c s_v.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 3);
  Eigen::VectorXd y(2 * n);
  for (size_t k = 0; k < n; ++k) {
    A(2 * k, 0) = ds[k].h;
    A(2 * k, 1) = -ds[k].v;
    A(2 * k + 1, 1) = -ds[k].h;
    A(2 * k + 1, 2) = ds[k].v;
    y(2 * k) = de[k].h;
    y(2 * k + 1) = de[k].v;
  }
  const Eigen::Vector3d x = A.colPivHouseholderQr().solve(y);
  ElasticParams e;
  e.E_h = 1 / (x(0) + x(1) / kSqrt2);  // a + b/sqrt(2) = 1/E_h
  e.nu = x(1) * e.E_h / kSqrt2;
  e.E_v = 1 / x(2);
  if (fit) fit->rms = std::sqrt((A * x - y).squaredNorm() / static_cast<double>(2 * n));
  return e;
}

PlasticParams fit_plastic(const std::vector<double>& theta, const std::vector<Rendulic>& pl, FitResult* fit) {
  check_sizes(theta, pl, 3, "fit_plastic");
  // The residual at the best flow vector is a function of the normal psi alone.
  Rendulic u;
  double best = 0, best_r = INFINITY;
  const int scan = 1440;  // 0.25 degree
  for (int k = 0; k < scan; ++k) {
    const double psi = 2 * kPi * k / scan;
    const double r = solve_flow(theta, pl, psi, u);
    if (r < best_r) best_r = r, best = psi;
  }
  // Golden-section refinement within one scan interval either side.
  double lo = best - 2 * kPi / scan, hi = best + 2 * kPi / scan;
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = solve_flow(theta, pl, x1, u), f2 = solve_flow(theta, pl, x2, u);
  for (int it = 0; it < 80; ++it) {
    if (f1 < f2) hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = solve_flow(theta, pl, x1, u);
    else lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = solve_flow(theta, pl, x2, u);
  }
  return fit_plastic_with_normal(theta, pl, 0.5 * (lo + hi), fit);
}

PlasticParams fit_plastic_with_normal(const std::vector<double>& theta, const std::vector<Rendulic>& pl, double psi,
                                      FitResult* fit) {
  check_sizes(theta, pl, 2, "fit_plastic_with_normal");
  Rendulic u;
  const double r = solve_flow(theta, pl, psi, u);
  if (fit) fit->rms = std::sqrt(r / static_cast<double>(2 * theta.size()));
  return from_flow(u, psi);
}

PlasticParams fit_plastic_intensity(const std::vector<double>& theta, const std::vector<Rendulic>& pl,
                                    const PlasticParams& ref, FitResult* fit) {
  check_sizes(theta, pl, 1, "fit_plastic_intensity");
  // p_k = eps_p g_k n with n = (cos phi, sin phi) fixed: eps_p = sum g (p . n) / sum g^2.
  const double nh = std::cos(ref.phi), nv = std::sin(ref.phi), psi = ref.phi + ref.dphi;
  double gg = 0, gp = 0;
  for (size_t k = 0; k < theta.size(); ++k) {
    const double g = std::max(0.0, std::cos(theta[k] - psi));
    gg += g * g;
    gp += g * (pl[k].h * nh + pl[k].v * nv);
  }
  PlasticParams p = ref;
  p.eps_p = gg > 0 ? gp / gg : 0;
  if (fit) {
    double r = 0;
    for (size_t k = 0; k < theta.size(); ++k) {
      const double g = p.eps_p * std::max(0.0, std::cos(theta[k] - psi));
      r += std::pow(pl[k].h - g * nh, 2) + std::pow(pl[k].v - g * nv, 2);
    }
    fit->rms = std::sqrt(r / static_cast<double>(2 * theta.size()));
  }
  return p;
}

}  // namespace lab
