// Second-order work and the Rendulic plane (thesis sec. 2.2.3, 4.2.2).
//
// Tensors are 3x3 row-major, compression and contraction positive (data-schema/README.md),
// so that W2 = d sigma : d eps (eq. 4.3). The Rendulic plane holds the
// axisymmetric increments (sqrt(2) d_xx, d_zz) with d_xx = d_yy; with the
// sqrt(2) its scalar product is the full tensor product (sec. 4.4.1).
#pragma once
#include <array>

namespace lab {

using Tensor3 = std::array<double, 9>;

struct Rendulic {
  double h = 0, v = 0;  // sqrt(2) d_xx (with d_xx = mean of xx and yy), d_zz
};

double double_dot(const Tensor3& a, const Tensor3& b);  // a : b
double frobenius(const Tensor3& a);                     // sqrt(a : a)

// W2 = d sigma : d eps (Pa) and its normalized form (eq. 4.5); 0 when either
// increment vanishes.
double second_order_work(const Tensor3& dsigma, const Tensor3& dstrain);
double normalized_second_order_work(const Tensor3& dsigma, const Tensor3& dstrain);

// The stress increment of direction theta (radians) and norm `magnitude` in
// the Rendulic plane (eq. 4.4): sqrt(2) d_xx = |ds| cos(theta), d_zz = |ds| sin(theta).
Tensor3 probe_increment(double theta, double magnitude);

// (sqrt(2) (a_xx + a_yy) / 2, a_zz).
Rendulic rendulic(const Tensor3& a);

// Angle in [0, 360) degrees.
double wrap_degrees(double deg);

}  // namespace lab
