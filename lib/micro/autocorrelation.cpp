#include "micro/autocorrelation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/constants.hpp"

namespace lab::micro {

uint64_t SplitMix::next() {
  uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

uint64_t mix_seed(uint64_t seed, uint64_t a, uint64_t b) {
  SplitMix m(seed ^ (0x632be59bd9b4e019ULL * (a + 1)) ^ (0x85157af5ULL * (b + 1)));
  m.next();
  return m.next();
}

SphereIndex::SphereIndex(const std::vector<Vec3>& x, const std::vector<double>& r, const Box3& region)
    : region_(region) {
  // Keep only spheres that reach the region.
  double rsum = 0;
  for (size_t k = 0; k < x.size(); ++k) {
    bool reach = true;
    for (int a = 0; a < 3; ++a) reach &= x[k][a] + r[k] >= region.lo[a] && x[k][a] - r[k] <= region.hi[a];
    if (!reach) continue;
    x_.push_back(x[k]);
    r2_.push_back(r[k] * r[k]);
    rsum += r[k];
  }
  const size_t n = x_.size();
  const double rmean = n ? rsum / static_cast<double>(n) : 1.0;
  // Cells of about two mean radii, at most ~8 cells per sphere on average.
  for (int a = 0; a < 3; ++a) {
    const double len = std::max(region.length(a), 1e-300);
    dims_[a] = std::clamp<int64_t>(static_cast<int64_t>(len / (2 * rmean)), 1, 1024);
    inv_cell_[a] = static_cast<double>(dims_[a]) / len;
  }
  auto cell_range = [&](size_t k, int a, int64_t& c0, int64_t& c1) {
    const double rr = std::sqrt(r2_[k]);
    c0 = std::clamp<int64_t>(static_cast<int64_t>(std::floor((x_[k][a] - rr - region_.lo[a]) * inv_cell_[a])), 0,
                             dims_[a] - 1);
    c1 = std::clamp<int64_t>(static_cast<int64_t>(std::floor((x_[k][a] + rr - region_.lo[a]) * inv_cell_[a])), 0,
                             dims_[a] - 1);
  };
  const int64_t cells = dims_[0] * dims_[1] * dims_[2];
  start_.assign(cells + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<int64_t> fill;
    if (pass == 1) {
      for (int64_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
      items_.resize(start_[cells]);
      fill.assign(start_.begin(), start_.end() - 1);
    }
    for (size_t k = 0; k < n; ++k) {
      int64_t lo[3], hi[3];
      for (int a = 0; a < 3; ++a) cell_range(k, a, lo[a], hi[a]);
      for (int64_t i = lo[0]; i <= hi[0]; ++i)
        for (int64_t j = lo[1]; j <= hi[1]; ++j)
          for (int64_t l = lo[2]; l <= hi[2]; ++l) {
            const int64_t c = (i * dims_[1] + j) * dims_[2] + l;
            if (pass == 0) ++start_[c + 1];
            else items_[fill[c]++] = static_cast<int32_t>(k);
          }
    }
  }
}

bool SphereIndex::inside(const Vec3& p) const {
  int64_t c[3];
  for (int a = 0; a < 3; ++a) {
    const double t = (p[a] - region_.lo[a]) * inv_cell_[a];
    if (t < 0 || t > static_cast<double>(dims_[a])) return false;
    c[a] = std::min<int64_t>(static_cast<int64_t>(t), dims_[a] - 1);
  }
  const int64_t cell = (c[0] * dims_[1] + c[1]) * dims_[2] + c[2];
  for (int64_t k = start_[cell]; k < start_[cell + 1]; ++k) {
    const int32_t s = items_[k];
    if (norm2(p - x_[s]) < r2_[s]) return true;
  }
  return false;
}

Estimate two_point(const SphereIndex& phase, const Box3& core, int axis, double h, double width, uint64_t seed,
                   int64_t min_samples, int64_t max_samples) {
  Estimate e;
  SplitMix rng(seed);
  Vec3 lo = core.lo, span;
  for (int a = 0; a < 3; ++a) span[a] = core.length(a) - (a == axis ? h : 0.0);
  if (!(span[axis] > 0)) throw std::invalid_argument("two_point: h is not shorter than the core edge");
  Vec3 shift;
  shift[axis] = h;
  int64_t hits = 0, n = 0;
  const double limit = 0.5 * width / 1.96;  // eq. 3.10: 1.96 sqrt(p(1-p)/N) < delta/2
  while (n < max_samples) {
    // Blocks of 64 between checks keep the rule cheap; the stop is checked
    // at every sample count of the block so the result is the first N that
    // satisfies it (the same as checking after each sample).
    Vec3 x;
    for (int k = 0; k < 64 && n < max_samples; ++k) {
      for (int a = 0; a < 3; ++a) x[a] = lo[a] + span[a] * rng.uniform();
      const bool z = phase.inside(x) && phase.inside(x + shift);
      hits += z;
      ++n;
      if (n >= min_samples) {
        const double p = static_cast<double>(hits) / static_cast<double>(n);
        if (p * (1 - p) < limit * limit * static_cast<double>(n)) {
          e.value = p;
          e.samples = n;
          e.half_width = 1.96 * std::sqrt(p * (1 - p) / static_cast<double>(n));
          return e;
        }
      }
    }
  }
  e.samples = n;
  e.value = n ? static_cast<double>(hits) / static_cast<double>(n) : 0.0;
  e.half_width = n ? 1.96 * std::sqrt(e.value * (1 - e.value) / static_cast<double>(n)) : 1.0;
  return e;
}

double fit_length(const std::vector<double>& h, const std::vector<double>& y) {
  double hmin = 0, hmax = 0;
  for (double v : h)
    if (v > 0) {
      hmin = hmin > 0 ? std::min(hmin, v) : v;
      hmax = std::max(hmax, v);
    }
  if (!(hmax > 0)) return 0;
  auto cost = [&](double L) {
    double s = 0;
    for (size_t k = 0; k < h.size(); ++k) {
      const double d = std::exp(-h[k] / L) - y[k];
      s += d * d;
    }
    return s;
  };
  // Scan in log L, then golden-section refinement around the best point.
  const double a = std::log(hmin / 50), b = std::log(hmax * 50);
  const int m = 400;
  int best = 0;
  double best_cost = cost(std::exp(a));
  for (int k = 1; k <= m; ++k) {
    const double c = cost(std::exp(a + (b - a) * k / m));
    if (c < best_cost) {
      best_cost = c;
      best = k;
    }
  }
  double lo = a + (b - a) * std::max(0, best - 1) / m, hi = a + (b - a) * std::min(m, best + 1) / m;
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = cost(std::exp(x1)), f2 = cost(std::exp(x2));
  for (int it = 0; it < 100; ++it) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = cost(std::exp(x1));
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = cost(std::exp(x2));
    }
  }
  return std::exp(0.5 * (lo + hi));
}

void porosity_profile(const std::vector<Vec3>& x, const std::vector<double>& r, const Box3& box, int axis, int bins,
                      std::vector<double>& position, std::vector<double>& porosity) {
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  const double area = box.length(a1) * box.length(a2);
  const double w = box.length(axis) / bins;
  position.resize(bins);
  std::vector<double> solid(bins, 0.0);
  for (int b = 0; b < bins; ++b) position[b] = box.lo[axis] + (b + 0.5) * w;
  for (size_t k = 0; k < x.size(); ++k) {
    const double c = x[k][axis], rr = r[k];
    const int b0 = std::max(0, static_cast<int>(std::floor((c - rr - box.lo[axis]) / w - 0.5)));
    const int b1 = std::min(bins - 1, static_cast<int>(std::ceil((c + rr - box.lo[axis]) / w - 0.5)));
    for (int b = b0; b <= b1; ++b) {
      const double d = position[b] - c;
      if (d * d < rr * rr) solid[b] += kPi * (rr * rr - d * d);
    }
  }
  porosity.resize(bins);
  for (int b = 0; b < bins; ++b) porosity[b] = area > 0 ? 1.0 - solid[b] / area : 1.0;
}

AutocorrResult autocorrelation(const std::vector<Vec3>& px, const std::vector<double>& pr,
                               const std::vector<Vec3>& all_x, const std::vector<double>& all_r, const Box3& box,
                               const AutocorrOptions& o) {
  AutocorrResult res;
  res.box = box;
  for (int a = 0; a < 3; ++a) {
    const double c = 0.5 * (box.lo[a] + box.hi[a]), half = 0.5 * o.core * box.length(a);
    res.core.lo[a] = c - half;
    res.core.hi[a] = c + half;
  }
  double rsum = 0;
  res.min_radius = pr.empty() ? 0 : *std::min_element(pr.begin(), pr.end());
  for (double r : pr) rsum += r;
  res.mean_radius = pr.empty() ? 0 : rsum / static_cast<double>(pr.size());
  double shortest = 1e300;
  for (int a = 0; a < 3; ++a)
    if (o.axes[a]) shortest = std::min(shortest, res.core.length(a));
  res.h_max = o.h_max > 0 ? o.h_max : std::min(8 * res.mean_radius, 0.5 * shortest);
  if (!(res.h_max < shortest)) throw std::invalid_argument("h_max must be shorter than the core edge");
  res.slope_h = o.slope_h > 0 ? o.slope_h : res.min_radius / 20;
  const SphereIndex index(px, pr, res.core);

  // C(0), the volume fraction, with a 4x narrower interval: it enters every C~.
  res.c0 = two_point(index, res.core, 0, 0.0, o.width / 4, mix_seed(o.seed, 3, 0), o.min_samples, o.max_samples);

  // Tasks: (axis, j) for j = 1 .. h_count, plus one initial-slope task per axis.
  struct Task { int axis; int j; };
  std::vector<Task> tasks;
  for (int a = 0; a < 3; ++a) {
    if (!o.axes[a]) continue;
    AxisCorrelation& ax = res.axis[a];
    const int m = std::max(1, o.h_count);
    ax.h.resize(m + 1);
    ax.c.resize(m + 1);
    ax.half_width.resize(m + 1);
    ax.samples.resize(m + 1);
    for (int j = 0; j <= m; ++j) ax.h[j] = res.h_max * j / m;
    ax.c[0] = res.c0.value;
    ax.half_width[0] = res.c0.half_width;
    ax.samples[0] = res.c0.samples;
    for (int j = 1; j <= m; ++j) tasks.push_back({a, j});
    tasks.push_back({a, -1});
  }
  std::vector<std::array<double, 2>> slope(3, {0.0, 0.0});
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t t = 0; t < tasks.size(); ++t) {
    const Task k = tasks[t];
    AxisCorrelation& ax = res.axis[k.axis];
    if (k.j > 0) {
      const Estimate e = two_point(index, res.core, k.axis, ax.h[k.j], o.width,
                                   mix_seed(o.seed, static_cast<uint64_t>(k.axis), static_cast<uint64_t>(k.j)),
                                   o.min_samples, o.max_samples);
      ax.c[k.j] = e.value;
      ax.half_width[k.j] = e.half_width;
      ax.samples[k.j] = e.samples;
      continue;
    }
    // Initial slope (eq. 3.6): C(0) - C(h) = P{x in Omega, x+h not in Omega},
    // estimated directly (symmetrized over the two orders) with a fixed count.
    SplitMix rng(mix_seed(o.seed, static_cast<uint64_t>(k.axis), 1u << 20));
    Vec3 span;
    for (int a = 0; a < 3; ++a) span[a] = res.core.length(a) - (a == k.axis ? res.slope_h : 0.0);
    Vec3 shift;
    shift[k.axis] = res.slope_h;
    int64_t leave = 0;
    for (int64_t s = 0; s < o.slope_samples; ++s) {
      Vec3 x;
      for (int a = 0; a < 3; ++a) x[a] = res.core.lo[a] + span[a] * rng.uniform();
      leave += index.inside(x) != index.inside(x + shift);
    }
    const double n = static_cast<double>(std::max<int64_t>(o.slope_samples, 1));
    const double p = static_cast<double>(leave) / n;  // = 2 (C(0) - C(h)) in expectation
    slope[k.axis] = {-0.5 * p / res.slope_h, 0.5 * 1.96 * std::sqrt(p * (1 - p) / n) / res.slope_h};
  }

  const double c0 = res.c0.value, var0 = c0 - c0 * c0;
  int n_axes = 0;
  double slope_sum = 0, prod = 1;
  for (int a = 0; a < 3; ++a) {
    if (!o.axes[a]) continue;
    AxisCorrelation& ax = res.axis[a];
    ax.c_normalized.resize(ax.c.size());
    for (size_t j = 0; j < ax.c.size(); ++j) ax.c_normalized[j] = var0 > 0 ? (ax.c[j] - c0 * c0) / var0 : 0.0;  // eq. 3.4
    ax.L = fit_length(ax.h, ax.c_normalized);                      // eq. 3.5
    ax.L_prime = 2 * std::cbrt(kPi) * ax.L;                        // eq. 3.12
    ax.c_fit.resize(ax.h.size());
    for (size_t j = 0; j < ax.h.size(); ++j) ax.c_fit[j] = ax.L > 0 ? std::exp(-ax.h[j] / ax.L) : 0.0;
    ax.initial_slope = slope[a][0];
    ax.initial_slope_half_width = slope[a][1];
    slope_sum += slope[a][0];
    prod *= ax.L;
    ++n_axes;
  }
  if (n_axes) res.specific_surface = -4 * slope_sum / n_axes;  // eq. 3.6
  if (n_axes == 3) {
    res.integral_range = 8 * kPi * prod;  // eq. 3.11
    if (res.integral_range > 0 && o.variance > 0) {
      res.rev_volume = c0 * (1 - c0) * res.integral_range / o.variance;  // eq. 3.7 with Delta Z = 1
      const double scale = std::cbrt(res.rev_volume / res.integral_range);
      for (int a = 0; a < 3; ++a) res.rev_size[a] = res.axis[a].L_prime * scale;
    }
  }
  double surf = 0;
  for (size_t k = 0; k < px.size(); ++k) {
    bool in = true;
    for (int a = 0; a < 3; ++a) in &= px[k][a] >= res.core.lo[a] && px[k][a] <= res.core.hi[a];
    if (in) surf += 4 * kPi * pr[k] * pr[k];
  }
  res.sphere_surface_density = surf / res.core.volume();
  for (int a = 0; a < 3; ++a)
    porosity_profile(all_x, all_r, box, a, std::max(1, o.profile_bins), res.profile_position[a], res.porosity_2d[a]);
  return res;
}

}  // namespace lab::micro
