// Sample preparation (thesis sec. 3.1.1, 4.1.1): random cloud of
// non-overlapping spheres in a cube, radius expansion to a target stress and
// F_unb, optional densification by friction reduction, rescaling.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "dem/runner.hpp"
#include "state/state.hpp"

namespace lab {

struct SampleSpec {
  int64_t count = 2000;
  double radius_ratio = 3.5;  // r_max / r_min of the uniform (by number) distribution
  // Optional mass-passing PSD: (radius m, passing mass fraction), increasing.
  // When given it replaces radius_ratio.
  std::vector<std::pair<double, double>> psd;
  double min_radius = 1e-3;    // m, r_min of the uniform distribution before rescaling
  double mean_radius = 0.0;    // m, final mean radius (0: keep)
  double stress = 20e3;        // Pa, target mean wall stress of the expansion
  double stress_tolerance = 0.01;  // relative
  double void_ratio = 0.0;     // target of the densification (0: none)
  double funb = 1e-5;          // F_unb tolerance of the final equilibrium
  double initial_solid_fraction = 0.15;
  uint64_t seed = 1;
  Material material;
};

// A lower bound of the memory one sphere takes in a run (its state alone is
// 17 doubles; the engine's arrays and pair lists add more): a count that
// cannot fit is refused before anything is allocated.
constexpr double kMinBytesPerSphere = 256;

// A radius the spec would give (drawn, or rescaled to mean_radius) whose
// mass or moment of inertia is not a finite normal double at the material's
// density (state/state.hpp): `parameter` names the SampleSpec member that
// gives it ("min_radius", "psd" or "mean_radius"; empty: none), `what` says
// why ("gives spheres of radius 1e+308 m, whose ...").
struct RadiusProblem {
  std::string parameter, what;
  explicit operator bool() const { return !parameter.empty(); }
};
RadiusProblem unrepresentable_radius(const SampleSpec& spec);

// Draws the radii (uniform or PSD) and places them without overlap in a cube
// sized for the initial solid fraction; particles are numbered in Morton
// order so that neighbours are close in memory.
State make_cloud(const SampleSpec& spec);

// The particle order along a Morton (Z-order) curve of the box [lo, lo +
// edge]^3, 21 bits per axis (ties keep their order): renumbering by it puts
// particles close in space close in memory.
std::vector<size_t> morton_order(const std::vector<Vec3>& position, const Vec3& lo, double edge);

// Runs (or resumes, from SampleProgress::phase) the expansion,
// densification and final equilibrium; then rescales to the mean radius.
// Returns true when the targets were met (false when the step budget ran out).
bool prepare_sample(State& state, const SampleSpec& spec, const RunOptions& options);

// Multiplies every length of the state by `factor` (positions, radii, walls,
// shear history) and the time scale with it, which leaves stresses unchanged
// since k_n scales with the radius (eq. 2.16).
void rescale_lengths(State& state, double factor);

// Reads a PSD table: lines "radius passing_fraction" ('#' comments).
std::vector<std::pair<double, double>> read_psd_table(const std::string& path);

}  // namespace lab
