// Two-point autocorrelation of a phase made of spheres (thesis sec. 3.2.2):
// C(h) = P{x in Omega, x + h in Omega} along the axes, estimated by random
// sampling in the core of the sample with the central-limit stopping rule of
// eq. 3.9-3.10; normalized C~ (eq. 3.4), fit of L_i (eq. 3.5), L'_i
// (eq. 3.12), integral range A3 (eq. 3.11), REV size (eq. 3.7), initial slope
// against -s/4 (eq. 3.6) and the 2D porosity profile phi_2D (Fig. 3.9).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace lab::micro {

struct Box3 {
  Vec3 lo, hi;
  double length(int ax) const { return hi[ax] - lo[ax]; }
  double volume() const { return length(0) * length(1) * length(2); }
};

// Point-in-union-of-spheres queries for points in `region`: a uniform cell
// grid, each sphere listed in the cells its bounding box overlaps.
class SphereIndex {
 public:
  SphereIndex(const std::vector<Vec3>& x, const std::vector<double>& r, const Box3& region);
  bool inside(const Vec3& p) const;

 private:
  std::vector<Vec3> x_;
  std::vector<double> r2_;
  Box3 region_;
  std::array<int64_t, 3> dims_{};
  Vec3 inv_cell_;
  std::vector<int64_t> start_;
  std::vector<int32_t> items_;
};

// Estimate of a probability by Bernoulli sampling.
struct Estimate {
  double value = 0;        // mean of the indicator
  double half_width = 0;   // 1.96 sqrt(value (1 - value) / N), eq. 3.9
  int64_t samples = 0;
};

// Reproducible uniform numbers: splitmix64 (Steele et al. 2014).
class SplitMix {
 public:
  explicit SplitMix(uint64_t seed) : s_(seed) {}
  uint64_t next();
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)

 private:
  uint64_t s_;
};
uint64_t mix_seed(uint64_t seed, uint64_t a, uint64_t b);

// P{x in Omega, x + h e_axis in Omega} for x uniform in the part of `core`
// where x + h e_axis is in `core` too. Samples until the 95 % interval of
// eq. 3.9 is narrower than `width` (eq. 3.10, with the sample mean), after at
// least `min_samples`, at most `max_samples`.
Estimate two_point(const SphereIndex& phase, const Box3& core, int axis, double h, double width, uint64_t seed,
                   int64_t min_samples, int64_t max_samples);

struct AutocorrOptions {
  double core = 0.8;          // central fraction of each edge
  double width = 0.01;        // delta: width of the 95 % interval of each C(h)
  std::array<bool, 3> axes{true, true, true};
  double h_max = 0;           // m; 0: min(8 r_mean, half the shortest core edge)
  int h_count = 32;           // h = h_max j / h_count, j = 0 .. h_count
  uint64_t seed = 1;
  int64_t min_samples = 1000;
  int64_t max_samples = 200000000;
  double variance = 1e-4;     // target variance D_Z^2 of the REV (eq. 3.7)
  double slope_h = 0;         // m; step of the initial slope; 0: r_min / 20
  int64_t slope_samples = 2000000;
  int profile_bins = 200;     // phi_2D bins across each box edge
};

struct AxisCorrelation {
  std::vector<double> h;            // m
  std::vector<double> c;            // C(h)
  std::vector<double> half_width;   // of C(h)
  std::vector<int64_t> samples;
  std::vector<double> c_normalized; // eq. 3.4
  std::vector<double> c_fit;        // eq. 3.5 along the axis, exp(-h / L)
  double L = 0;                     // m, eq. 3.5
  double L_prime = 0;               // m, 2 pi^(1/3) L (eq. 3.12)
  double initial_slope = 0;         // 1/m, dC/dh at 0+
  double initial_slope_half_width = 0;
};

struct AutocorrResult {
  Box3 box, core;
  Estimate c0;                          // volume fraction of the phase in the core
  std::array<AxisCorrelation, 3> axis;  // empty for axes not requested
  double integral_range = 0;            // m^3, A3 = 8 pi L_x L_y L_z (eq. 3.11); needs all three axes
  double rev_volume = 0;                // m^3, phi (1 - phi) A3 / D^2 (eq. 3.7, Delta Z = 1)
  std::array<double, 3> rev_size{};     // m, L'_i (V_rev / A3)^(1/3)
  double specific_surface = 0;          // 1/m, -4 x mean initial slope (eq. 3.6)
  double sphere_surface_density = 0;    // 1/m, sum 4 pi r^2 of phase spheres centred in the core / V_core
  double mean_radius = 0, min_radius = 0;  // m, of the phase
  double h_max = 0, slope_h = 0;        // m, as used
  std::array<std::vector<double>, 3> profile_position, porosity_2d;  // Fig. 3.9, all particles
};

// `phase_x/r`: the spheres of the phase; `all_x/r`: every particle (for
// phi_2D); `box`: the sample (walls). Deterministic for a seed, whatever the
// thread count (each h has its own random stream).
AutocorrResult autocorrelation(const std::vector<Vec3>& phase_x, const std::vector<double>& phase_r,
                               const std::vector<Vec3>& all_x, const std::vector<double>& all_r, const Box3& box,
                               const AutocorrOptions& options);

// Least-squares L of exp(-h/L) to (h, C~) (eq. 3.5 along one axis).
double fit_length(const std::vector<double>& h, const std::vector<double>& c_normalized);

// phi_2D(t) = 1 - (area of the sphere sections by the plane x_axis = t) /
// (plane area), at bin centres across [lo, hi] of `box` (overlaps counted twice).
void porosity_profile(const std::vector<Vec3>& x, const std::vector<double>& r, const Box3& box, int axis, int bins,
                      std::vector<double>& position, std::vector<double>& porosity);

}  // namespace lab::micro
