#include "dem/sample_prep.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/memory.hpp"
#include "dem/engine.hpp"
#include "dem/measures.hpp"
#include "state/progress.hpp"

namespace lab {

namespace {


// Radii uniform by number on [r_min, ratio r_min].
std::vector<double> uniform_radii(const SampleSpec& spec, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(spec.min_radius, spec.min_radius * spec.radius_ratio);
  std::vector<double> r(spec.count);
  for (double& x : r) x = u(rng);
  return r;
}

// Radii from a mass-passing table: draw from the mass distribution by inverse
// transform (linear between table rows), then keep a draw with probability
// (r_min / r)^3 so that the sample follows the same distribution by mass.
std::vector<double> psd_radii(const SampleSpec& spec, std::mt19937_64& rng) {
  const auto& t = spec.psd;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double f0 = t.front().second, f1 = t.back().second, rmin = t.front().first;
  std::vector<double> r;
  r.reserve(spec.count);
  while (static_cast<int64_t>(r.size()) < spec.count) {
    const double f = f0 + (f1 - f0) * u(rng);
    size_t k = 1;
    while (k + 1 < t.size() && t[k].second < f) ++k;
    const double w = t[k].second > t[k - 1].second ? (f - t[k - 1].second) / (t[k].second - t[k - 1].second) : 0.0;
    const double radius = t[k - 1].first + w * (t[k].first - t[k - 1].first);
    if (u(rng) <= std::pow(rmin / radius, 3)) r.push_back(radius);
  }
  return r;
}

uint64_t spread_bits(uint64_t v) {  // 21 bits -> every third bit
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

double mean_wall_stress(const State& s) {
  const auto sigma = wall_stress(s.walls);
  return (sigma[0] + sigma[4] + sigma[8]) / 3.0;
}

// Radius-expansion controller: grow fast while the packing is a gas
// (coordination below 1), then by steps proportional to the stress error,
// small enough that the packing follows quasi-statically (a jammed packing at
// 20 kPa has overlaps of about 1e-4 r, which the slow rate crosses in a few
// hundred steps). Inside half the stress tolerance the radii are left alone so
// that the packing can settle to a small F_unb.
double growth_factor(double stress, double target, double tolerance, double coordination) {
  const double error = std::clamp(1.0 - stress / target, -1.0, 1.0);
  if (std::abs(error) < 0.5 * tolerance) return 1.0;
  return 1.0 + (coordination < 1.0 ? 1e-4 : 2e-6) * error;
}

}  // namespace

std::vector<std::pair<double, double>> read_psd_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open PSD table");
  std::vector<std::pair<double, double>> t;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    double r, f;
    if (!(ls >> r)) continue;
    if (!(ls >> f) || !std::isfinite(r) || !std::isfinite(f) || r <= 0 || f < 0 || f > 1)
      throw InputError(path + ":" + std::to_string(lineno) + ": expected 'radius passing_fraction' with radius > 0, 0 <= fraction <= 1");
    if (!t.empty() && (r <= t.back().first || f < t.back().second))
      throw InputError(path + ":" + std::to_string(lineno) + ": radii must increase and fractions must not decrease");
    t.emplace_back(r, f);
  }
  if (t.size() < 2 || t.back().second <= t.front().second)
    throw InputError(path + ": PSD table needs at least two rows with increasing passing fraction");
  return t;
}

// The radii drawn (and, with a mean radius, rescaled) must have a finite
// normal mass and moment of inertia: refused before anything runs instead of
// a cell grid of inf / inf cells.
RadiusProblem unrepresentable_radius(const SampleSpec& spec) {
  const double lo = spec.psd.empty() ? spec.min_radius : spec.psd.front().first;
  const double hi = spec.psd.empty() ? spec.min_radius * spec.radius_ratio : spec.psd.back().first;
  auto problem = [&](const char* parameter, double r) {
    char msg[300];
    std::snprintf(msg, sizeof msg, "gives spheres of radius %g m, whose mass or moment of inertia (density %g kg/m^3) "
                  "is not a finite normal double (radii must lie within about [1e-61, 1e60] m)",
                  r, spec.material.density);
    return RadiusProblem{parameter, msg};
  };
  for (double r : {lo, hi})
    if (!radius_representable(r, spec.material.density)) return problem(spec.psd.empty() ? "min_radius" : "psd", r);
  if (spec.mean_radius > 0) {
    // The mean lies in [lo, hi]: the rescaled radii lie within these bounds.
    for (double r : {spec.mean_radius * lo / hi, spec.mean_radius * hi / lo})
      if (!radius_representable(r, spec.material.density)) return problem("mean_radius", r);
  }
  return {};
}

std::vector<size_t> morton_order(const std::vector<Vec3>& pos, const Vec3& lo, double edge) {
  std::vector<uint64_t> key(pos.size());
  for (size_t p = 0; p < pos.size(); ++p) {
    auto q = [&](double v) { return static_cast<uint64_t>(std::clamp(v / edge, 0.0, 1.0) * ((1 << 21) - 1)); };
    const Vec3 u = pos[p] - lo;
    key[p] = spread_bits(q(u.x)) | spread_bits(q(u.y)) << 1 | spread_bits(q(u.z)) << 2;
  }
  std::vector<size_t> order(pos.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key[a] < key[b]; });
  return order;
}

State make_cloud(const SampleSpec& spec) {
  // The spec's own bounds, in its terms: the tool checks its flags before.
  if (spec.count < 2) throw InputError("sample: needs at least 2 spheres");
  const std::string memory =
      memory_shortfall("sample of " + std::to_string(spec.count) + " spheres", double(spec.count), kMinBytesPerSphere, "sphere");
  if (!memory.empty()) throw InputError(memory);
  if (spec.psd.empty() && !(spec.radius_ratio >= 1.0)) throw InputError("sample: the radius ratio must be >= 1");
  if (const RadiusProblem p = unrepresentable_radius(spec)) throw InputError("SampleSpec." + p.parameter + " " + p.what);
  std::mt19937_64 rng(spec.seed);
  std::vector<double> radius = spec.psd.empty() ? uniform_radii(spec, rng) : psd_radii(spec, rng);
  std::sort(radius.begin(), radius.end(), std::greater<>());  // big ones first: easier packing

  double vsolid = 0.0;
  for (double r : radius) vsolid += 4.0 / 3.0 * kPi * r * r * r;
  const double rmax = radius.front();
  const double edge = std::max(std::cbrt(vsolid / spec.initial_solid_fraction), 4.0 * rmax);

  // Random sequential insertion with a cell grid for the overlap tests.
  const double h = 2.0 * rmax;
  const int nc = std::max(1, static_cast<int>(edge / h));
  std::vector<std::vector<int32_t>> cells(size_t(nc) * nc * nc);
  auto cell_of = [&](double v) { return std::clamp(static_cast<int>(v / edge * nc), 0, nc - 1); };
  std::vector<Vec3> pos(radius.size());
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (size_t p = 0; p < radius.size(); ++p) {
    const double r = radius[p];
    bool placed = false;
    for (int attempt = 0; attempt < 10000 && !placed; ++attempt) {
      const Vec3 x{r + (edge - 2 * r) * u01(rng), r + (edge - 2 * r) * u01(rng), r + (edge - 2 * r) * u01(rng)};
      const int cx = cell_of(x.x), cy = cell_of(x.y), cz = cell_of(x.z);
      bool free = true;
      for (int dz = -1; dz <= 1 && free; ++dz)
        for (int dy = -1; dy <= 1 && free; ++dy)
          for (int dx = -1; dx <= 1 && free; ++dx) {
            const int X = cx + dx, Y = cy + dy, Z = cz + dz;
            if (X < 0 || Y < 0 || Z < 0 || X >= nc || Y >= nc || Z >= nc) continue;
            for (int32_t q : cells[(size_t(Z) * nc + Y) * nc + X]) {
              const double reach = r + radius[q];
              if (norm2(pos[q] - x) < reach * reach) { free = false; break; }
            }
          }
      if (free) {
        pos[p] = x;
        cells[(size_t(cz) * nc + cy) * nc + cx].push_back(static_cast<int32_t>(p));
        placed = true;
      }
    }
    if (!placed) throw InputError("could not place the particles without overlap; lower the initial solid fraction");
  }

  const std::vector<size_t> order = morton_order(pos, Vec3{0.0, 0.0, 0.0}, edge);

  State s;
  s.material = spec.material;
  s.particles.resize(pos.size());
  for (size_t k = 0; k < order.size(); ++k) {
    s.particles.id[k] = static_cast<int64_t>(k);
    s.particles.radius[k] = radius[order[k]];
    s.particles.position[k] = pos[order[k]];
  }
  for (int w = 0; w < 6; ++w) {
    s.walls.position[w] = Walls::is_max(w) ? edge : 0.0;
    s.walls.mode[w] = WallMode::Fixed;
  }
  s.reference_length = {edge, edge, edge};
  SampleProgress(s).phase = SampleProgress::kExpansion;
  return s;
}

void rescale_lengths(State& s, double f) {
  Particles& P = s.particles;
  for (size_t p = 0; p < P.size(); ++p) {
    P.radius[p] *= f;
    P.position[p] *= f;
    P.angular_velocity[p] *= 1.0 / f;  // time scales with length (dt ~ r), speeds are unchanged
    P.force[p] *= f * f;
    P.torque[p] *= f * f * f;
  }
  for (int w = 0; w < 6; ++w) {
    s.walls.position[w] *= f;
    s.walls.force[w] *= f * f;
    s.walls.stiffness[w] *= f;
  }
  for (size_t c = 0; c < s.contacts.size(); ++c) {
    s.contacts.shear_displacement[c] *= f;
    s.contacts.normal_force[c] *= f * f;
    s.contacts.shear_force[c] *= f * f;
  }
  s.reference_length *= f;
  if (auto* t = s.history.find("time")) for (double& v : *t) v *= f;
  s.time *= f;
  s.timestep *= f;
}

bool prepare_sample(State& s, const SampleSpec& spec, const RunOptions& options) {
  Engine engine(s);
  Runner runner(s, engine, options);
  using P = SampleProgress;
  P progress(s);
  int phase = progress.phase.get_or(P::kExpansion);
  const double friction0 = progress.friction_initial.get_or(s.material.friction_deg);
  progress.friction_initial = friction0;
  double dt_radius =
      progress.timestep_radius.get_or(*std::min_element(s.particles.radius.begin(), s.particles.radius.end()));
  progress.timestep_radius = dt_radius;
  double coordination = progress.coordination.get_or(0.0);  // updated at each check, for the growth rate

  auto equilibrated = [&](double funb) {
    return std::abs(mean_wall_stress(s) / spec.stress - 1.0) < spec.stress_tolerance && funb < spec.funb;
  };

  while (phase != P::kDone) {
    if (runner.budget_exhausted()) break;
    // Radii follow the stress target in every phase (friction reduction
    // densifies the packing at constant stress, sec. 3.1.1).
    // Radii left alone (inside the stress tolerance: the packing at rest)
    // cost nothing: scaling by 1 and the search for r_min would change no
    // bit, and cost 17 % of a step at rest (lib/README.md, "Equilibrium is slow").
    const double growth = growth_factor(mean_wall_stress(s), spec.stress, spec.stress_tolerance, coordination);
    if (growth != 1.0) {
      engine.scale_radii(growth);
      const double rmin = *std::min_element(s.particles.radius.begin(), s.particles.radius.end());
      if (rmin > 1.1 * dt_radius) {  // keep dt at its critical fraction as the spheres grow
        dt_radius = rmin;
        progress.timestep_radius = rmin;
        engine.set_timestep(stable_timestep(s.material, s.particles.radius));
      }
    }
    runner.step();
    if (!runner.check_due()) {
      runner.end_of_step();
      continue;
    }

    coordination = 2.0 * engine.contact_count() / double(s.particles.size());
    progress.coordination = coordination;
    const double funb = engine.unbalanced_force();
    record_history(s, engine);
    runner.report(funb, -1.0);
    if (phase == P::kExpansion && equilibrated(funb)) {
      phase = spec.void_ratio > 0 && void_ratio(s) > spec.void_ratio ? P::kDensification : P::kDone;
      progress.level_start = runner.run_steps();
    } else if (phase == P::kDensification) {
      // One friction level lasts until the packing has settled (F_unb < 1e-3)
      // for at least 1,000 steps, or 20,000 steps.
      const int64_t level_steps = runner.run_steps() - progress.level_start.get_or(0);
      if ((level_steps >= 1000 && funb < 1e-3) || level_steps >= 20000) {
        const bool reached = void_ratio(s) <= spec.void_ratio;
        if (reached || s.material.friction_deg < 0.5) {
          progress.void_ratio_reached = reached;
          progress.void_ratio_at_target = void_ratio(s);
          progress.friction_at_target = s.material.friction_deg;
          s.material.friction_deg = friction0;
          phase = P::kFinalEquilibrium;
        } else {
          s.material.friction_deg *= 0.9;
        }
        progress.level_start = runner.run_steps();
      }
    } else if (phase == P::kFinalEquilibrium && equilibrated(funb)) {
      phase = P::kDone;
    }
    progress.phase = phase;
    runner.end_of_step();
  }

  progress.phase = phase;
  runner.sync();
  engine.export_contacts();
  const bool done = phase == P::kDone;
  progress.target_reached = done;
  progress.funb = engine.unbalanced_force();
  if (done && spec.mean_radius > 0) {
    const double mean = std::accumulate(s.particles.radius.begin(), s.particles.radius.end(), 0.0) / s.particles.size();
    rescale_lengths(s, spec.mean_radius / mean);
  }
  if (done) {
    s.timestep = stable_timestep(s.material, s.particles.radius);
    s.reference_length = {s.walls.length(0), s.walls.length(1), s.walls.length(2)};
  }
  return done;
}

}  // namespace lab
