#include "directional/envelope.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace lab {

std::vector<Cone> negative_ranges(const std::vector<double>& th, const std::vector<double>& v) {
  const size_t n = th.size();
  std::vector<Cone> cones;
  if (n == 0) return cones;
  const bool all_negative = std::all_of(v.begin(), v.end(), [](double x) { return x < 0; });
  if (all_negative) return {Cone{0.0, 360.0}};
  // Zero crossing between sample k and k+1 (circularly), linear in theta.
  auto crossing = [&](size_t k) {
    const size_t j = (k + 1) % n;
    const double t0 = th[k], t1 = j == 0 ? th[j] + 360.0 : th[j];
    const double f = v[k] / (v[k] - v[j]);
    return wrap_degrees(t0 + f * (t1 - t0));
  };
  // Start from a non-negative sample so that every run of negatives is whole.
  size_t first = 0;
  while (v[first] < 0) ++first;
  for (size_t step = 0; step < n; ++step) {
    const size_t k = (first + step) % n, j = (k + 1) % n;
    if (v[k] >= 0 && v[j] < 0) cones.push_back({crossing(k), 0.0});
    if (v[k] < 0 && v[j] >= 0) cones.back().end_deg = crossing(k);
  }
  return cones;
}

Envelope build_envelope(std::vector<ProbeResult> probes) {
  for (auto& p : probes) p.theta_deg = wrap_degrees(p.theta_deg);
  std::sort(probes.begin(), probes.end(),
            [](const ProbeResult& a, const ProbeResult& b) { return a.theta_deg < b.theta_deg; });
  for (size_t k = 1; k < probes.size(); ++k)
    if (std::abs(probes[k].theta_deg - probes[k - 1].theta_deg) < 1e-9)
      throw InputError(probes[k].source + ": same direction theta = " + std::to_string(probes[k].theta_deg) +
                       " as " + probes[k - 1].source);
  Envelope e;
  e.w2n_min = INFINITY;
  for (const auto& p : probes) {
    e.theta_deg.push_back(p.theta_deg);
    e.w2.push_back(second_order_work(p.dsigma, p.dstrain));
    e.w2_normalized.push_back(normalized_second_order_work(p.dsigma, p.dstrain));
    if (e.w2_normalized.back() < e.w2n_min) e.w2n_min = e.w2_normalized.back(), e.theta_min_deg = p.theta_deg;
  }
  e.cones = negative_ranges(e.theta_deg, e.w2);
  e.probes = std::move(probes);
  return e;
}

}  // namespace lab
