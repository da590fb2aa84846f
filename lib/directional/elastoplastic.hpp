// The incremental non-associated elasto-plastic model of the Rendulic plane
// (thesis sec. 4.4): transverse isotropic elasticity (eq. 4.10-4.17), a
// truncated-cosine plastic flow (eq. 4.18), the second-order work it predicts
// (eq. 4.23-4.24), the necessary condition for a cone (eq. 4.25), elastic
// admissibility (eq. 4.26), the Mohr-Coulomb plastic half-plane (eq. 4.19-4.22)
// and least-squares fits of the six parameters to probe results.
//
// Misprints of the thesis, checked by dimensions and by re-deriving:
//  - eq. 4.11 writes |d eps| in front of the compliance terms; it is |d sigma|
//    (compliance times stress is a strain);
//  - eq. 4.24 writes gamma = -|ds| sqrt(2 nu) / E_h; expanding ds : C ds with
//    the off-diagonal term -sqrt(2) nu / E_h of eq. 4.10 gives -|ds| sqrt(2) nu / E_h;
//  - eq. 4.26 is printed as "this condition corresponds to the positive
//    definition"; the inequalities printed are those of eq. 4.25 at eps_p = 0,
//    i.e. of a NON positive definite tensor. Admissible (positive definite) is
//    nu strictly between the two roots;
//  - eq. 4.21 inherits the axial stress of eq. 4.20 (see dem/measures.hpp) and
//    its amplitude lacks a factor 1/sqrt(2); the plastic half-plane used here
//    is computed from the measured principal stresses instead.
#pragma once
#include <vector>

#include "directional/second_order_work.hpp"

namespace lab {

struct ElasticParams {
  double E_h = 0, E_v = 0, nu = 0;  // Pa, Pa, 1 (nu_h = nu_hv = nu, sec. 4.4.1)
};

struct PlasticParams {
  double phi = 0, dphi = 0, eps_p = 0;  // rad, rad, 1: flow direction, offset of the loading normal, intensity
};

// eq. 4.10: Rendulic strain of the Rendulic stress increment `ds`.
Rendulic elastic_strain(const ElasticParams& e, const Rendulic& ds);
// eq. 4.18: plastic strain for a probe of direction theta (rad).
Rendulic plastic_strain(const PlasticParams& p, double theta);

// Total strain and W2 of the model for a probe (theta, |ds|).
Rendulic model_strain(const ElasticParams& e, const PlasticParams& p, double theta, double magnitude);
double model_w2(const ElasticParams& e, const PlasticParams& p, double theta, double magnitude);
double model_w2_normalized(const ElasticParams& e, const PlasticParams& p, double theta, double magnitude);

// eq. 4.24 (gamma corrected, see above); W2 = |ds| (alpha + beta cos 2 theta
// + gamma sin 2 theta) inside the plastic half-plane (eq. 4.23).
struct W2Coefficients {
  double alpha = 0, beta = 0, gamma = 0, phi0 = 0;  // strains (1); phi0 in rad
};
W2Coefficients w2_coefficients(const ElasticParams& e, const PlasticParams& p, double magnitude);
// eq. 4.25: a direction with W2 < 0 requires alpha^2 <= beta^2 + gamma^2.
bool cone_possible(const W2Coefficients& c);

// eq. 4.26: the compliance of eq. 4.10 is positive definite iff
// lo < nu < hi, lo/hi = (-1 -/+ sqrt(1 + 8 E_v/E_h)) / (4 E_v/E_h).
struct PoissonBounds {
  double lo = 0, hi = 0;
};
PoissonBounds admissible_poisson(double ev_over_eh);
bool elastically_admissible(const ElasticParams& e);

// eq. 4.14-4.16: the probe direction theta (rad) of the largest elastic strain
// response (the major axis of the strain ellipse), -theta~/2 - pi/4, and the
// geometric direction of that axis in the (sqrt(2) d eps_xx, d eps_zz) plane.
struct Tilt {
  double theta_major = 0, axis_angle = 0;  // rad
};
Tilt ellipse_tilt(const ElasticParams& e);

// eq. 4.19-4.22 with the measured stresses: the Mohr-Coulomb friction angle
// through the current state, sin(phi_m) = (s_zz - s_xx) / (s_zz + s_xx), and
// the probe directions that load it plastically, [pi/2 - theta0, 3 pi/2 - theta0].
struct MohrCoulombRange {
  double phi_m = 0, start = 0, end = 0;  // rad
};
MohrCoulombRange mohr_coulomb_range(double sigma_xx, double sigma_zz);
// The same through the axial stress of eq. 4.20 as printed,
// s_zz = s_0 (2 eta + 1) / (1 - eta), i.e. sin(phi_m) = 3 eta / (2 + eta): what
// the thesis computes (33.4 deg and [68, 248] deg at eta = 0.45), kept to show
// the misprint's effect. With eta = q/p (eq. 4.2) the state has
// s_zz = s_0 (3 + 2 eta) / (3 - eta) and mohr_coulomb_range gives
// sin(phi_m) = 3 eta / (6 + eta). Requires 0 <= eta < 1 (beyond, the printed
// s_zz is not a compression).
MohrCoulombRange mohr_coulomb_range_as_printed(double eta);

// The plastic half-plane of the truncated cosine of eq. 4.18: the probe
// directions with a plastic strain, (phi + dphi - pi/2, phi + dphi + pi/2).
struct HalfPlane {
  double start = 0, end = 0;  // rad
};
HalfPlane plastic_half_plane(const PlasticParams& p);

// Least squares fits. Elastic: the three compliances of eq. 4.10 from probe
// stress and strain increments. Plastic: phi, dphi, eps_p of eq. 4.18 from the
// plastic strains of probes of directions theta (rad), by a scan over the
// loading normal phi + dphi refined by golden sections; for a fixed normal the
// flow vector follows by linear least squares.
struct FitResult {
  double rms = 0;  // root mean square residual (strain)
};
ElasticParams fit_elastic(const std::vector<Rendulic>& dsigma, const std::vector<Rendulic>& dstrain, FitResult* fit = nullptr);
PlasticParams fit_plastic(const std::vector<double>& theta, const std::vector<Rendulic>& plastic, FitResult* fit = nullptr);

// Refits of sec. 4.6.3 (Fig. 4.35, Table 4.2) against a reference model:
// with the loading normal phi + dphi = psi (rad) kept, phi and eps_p by
// linear least squares (the plastic half-plane is that of the primary
// fabric); with phi and dphi kept, eps_p alone (Table 4.1 with an updated
// eps_p, the dashed lines of Fig. 4.35).
PlasticParams fit_plastic_with_normal(const std::vector<double>& theta, const std::vector<Rendulic>& plastic, double psi,
                                      FitResult* fit = nullptr);
PlasticParams fit_plastic_intensity(const std::vector<double>& theta, const std::vector<Rendulic>& plastic,
                                    const PlasticParams& reference, FitResult* fit = nullptr);

}  // namespace lab
