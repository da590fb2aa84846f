#include "directional/second_order_work.hpp"

#include <cmath>

namespace lab {

double double_dot(const Tensor3& a, const Tensor3& b) {
  double s = 0;
  for (int k = 0; k < 9; ++k) s += a[k] * b[k];
  return s;
}

double frobenius(const Tensor3& a) { return std::sqrt(double_dot(a, a)); }

double second_order_work(const Tensor3& dsigma, const Tensor3& dstrain) { return double_dot(dsigma, dstrain); }

double normalized_second_order_work(const Tensor3& dsigma, const Tensor3& dstrain) {
  const double n = frobenius(dsigma) * frobenius(dstrain);
  return n > 0 ? double_dot(dsigma, dstrain) / n : 0.0;
}

Tensor3 probe_increment(double theta, double magnitude) {
  Tensor3 d{};
  d[0] = d[4] = magnitude * std::cos(theta) / std::sqrt(2.0);
  d[8] = magnitude * std::sin(theta);
  return d;
}

Rendulic rendulic(const Tensor3& a) { return {std::sqrt(2.0) * 0.5 * (a[0] + a[4]), a[8]}; }

double wrap_degrees(double deg) {
  double w = std::fmod(deg, 360.0);
  if (w < 0) w += 360.0;
  return w >= 360.0 ? 0.0 : w;
}

}  // namespace lab
