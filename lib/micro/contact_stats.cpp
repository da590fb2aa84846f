#include "micro/contact_stats.hpp"

#include <algorithm>
#include <cmath>

#include "core/constants.hpp"

namespace lab::micro {

std::vector<int64_t> coordination(const State& s) {
  std::vector<int64_t> z(s.particles.size(), 0);
  for (const auto& pr : s.contacts.pair) {
    ++z[pr[0]];
    ++z[pr[1]];
  }
  for_each_wall_contact(s, [&](size_t p, int, const ContactArm&) { ++z[p]; });
  return z;
}

std::vector<double> kinetic_energy(const State& s) {
  const auto& P = s.particles;
  std::vector<double> e(P.size());
  for (size_t p = 0; p < P.size(); ++p) {
    const double r = P.radius[p];
    const double m = s.material.density * 4.0 / 3.0 * kPi * r * r * r;
    e[p] = 0.5 * m * norm2(P.velocity[p]) + 0.5 * 0.4 * m * r * r * norm2(P.angular_velocity[p]);
  }
  return e;
}

std::vector<double> contact_sliding_index(const State& s) {
  std::vector<double> ip(s.contacts.size());
  for (size_t c = 0; c < ip.size(); ++c)
    ip[c] = sliding_index(s.contacts.normal_force[c], s.contacts.shear_force[c], s.material.friction_deg);
  return ip;
}

std::vector<uint8_t> contact_classes(const State& s, const std::vector<uint8_t>& chained) {
  std::vector<uint8_t> cls(s.contacts.size());
  for (size_t c = 0; c < cls.size(); ++c)
    cls[c] = static_cast<uint8_t>(chained[s.contacts.pair[c][0]] + chained[s.contacts.pair[c][1]]);
  return cls;
}

ContactPopulations count_populations(const State& s, const std::vector<uint8_t>& classes, const ControlBox& box) {
  ContactPopulations n;
  const auto& P = s.particles;
  for (size_t c = 0; c < classes.size(); ++c) {
    const auto i = s.contacts.pair[c][0], j = s.contacts.pair[c][1];
    if (box.active && !box.contains(contact_point(P.position[i], P.radius[i], P.position[j], P.radius[j]))) continue;
    (classes[c] == kChainedChained ? n.cc : classes[c] == kNonChained ? n.nc : n.nn)++;
  }
  return n;
}

std::vector<double> density(const std::vector<double>& values, double lo, double hi, int bins) {
  std::vector<double> d(static_cast<size_t>(std::max(bins, 1)), 0.0);
  if (values.empty() || !(hi > lo)) return d;
  const double w = (hi - lo) / static_cast<double>(d.size());
  for (double v : values) {
    long b = static_cast<long>(std::floor((v - lo) / w));
    b = std::clamp<long>(b, 0, static_cast<long>(d.size()) - 1);
    d[b] += 1.0;
  }
  for (double& x : d) x /= static_cast<double>(values.size()) * w;
  return d;
}

StressReduction stress_reduction(const State& s, const ParticleStress& ps, double fine_radius) {
  StressReduction out;
  const double V = s.walls.volume();
  double sum_all = 0, sum_fine = 0, v_fine = 0, v_solid = 0;
  for (size_t p = 0; p < s.particles.size(); ++p) {
    const double term = ps.trace(p) / 3.0 * ps.volume[p];  // (1/3) Tr(sigma^p) V^p
    sum_all += term;
    v_solid += ps.volume[p];
    if (s.particles.radius[p] < fine_radius) {
      sum_fine += term;
      v_fine += ps.volume[p];
      ++out.fine_count;
    }
  }
  out.porosity = V > 0 ? 1.0 - v_solid / V : 0.0;
  out.p_all = V > 0 ? sum_all / V : 0.0;                                  // eq. 2.5, first line
  out.p_fine = v_fine > 0 ? (1.0 - out.porosity) / v_fine * sum_fine : 0.0;  // eq. 2.5, second line
  out.alpha = out.p_all != 0 && v_fine > 0 ? out.p_fine / out.p_all : 0.0;   // eq. 2.4
  return out;
}

}  // namespace lab::micro
