// The simulation state shared by every tool: particles (structure of arrays),
// the six walls with their servo settings, the contact shear history, the
// material, clocks and the recorded history. Depends on nothing else of ours
// except the Vec3 value type; lib/io reads and writes it.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "core/vec3.hpp"

namespace lab {

// Contact-law and integration parameters (thesis Table 2.1 defaults).
struct Material {
  double density = 3000.0;          // kg/m^3
  double young = 356e6;             // Pa, k_n = E * 2 R R' / (R + R')  (eq. 2.16)
  double stiffness_ratio = 0.42;    // k_t / k_n
  double friction_deg = 35.0;       // interparticle friction angle (eq. 2.23)
  double wall_friction_deg = 0.0;   // walls are frictionless; only 0 is supported
  double damping = 0.02;            // non-viscous damping lambda_d (eq. 2.27)
  // Time step = safety * r_min * sqrt(rho / E) (eq. 2.26). Gershgorin's bound on
  // the stiffness matrix of a sphere with Z contacts of k_n <= 2 E r gives
  // stability for dt < 2 sqrt(2 pi / (3 Z)) r sqrt(rho/E), i.e. 0.84 at Z = 12:
  // 0.6 keeps a 30 % margin for the rotational coupling through k_t.
  double timestep_safety = 0.6;
};

// Wall w: axis = w / 2 (x, y, z), side = w % 2 (0: min plane, 1: max plane).
enum class WallMode : int32_t { Fixed = 0, Stress = 1, Velocity = 2 };

struct Walls {
  static constexpr int count = 6;
  std::array<double, 6> position{};   // m, plane coordinate along its axis
  std::array<double, 6> force{};      // N, normal force pushing the wall outward (>= 0)
  std::array<double, 6> stiffness{};  // N/m, sum of k_n of the wall's contacts
  std::array<WallMode, 6> mode{};     // how each wall is driven
  // Stress mode: target compressive normal stress (Pa). Velocity mode: inward
  // speed (m/s, positive compresses the sample). Fixed: unused.
  std::array<double, 6> target{};
  // Stress servo: each step the wall moves inward by
  //   gain * (F - sigma_target * A) / K_w   (K_w = sum of contact stiffnesses),
  // clamped to max_speed * dt. With gain < 1 and the packing softer than its
  // wall contacts the correction never overshoots the target. A wall that
  // must move steadily at v lags by a stress excess v dt K_w / (gain A):
  // 0.9 keeps that a third of what 0.3 gave (lib/README.md, "Wall servo").
  double servo_gain = 0.9;
  double servo_max_speed = 0.0;  // m/s; set by the tool that servos (servo_speed_cap, dem/loading.hpp)

  static constexpr int axis(int w) { return w / 2; }
  static constexpr bool is_max(int w) { return (w % 2) == 1; }
  double length(int ax) const { return position[2 * ax + 1] - position[2 * ax]; }
  double area(int ax) const { return length((ax + 1) % 3) * length((ax + 2) % 3); }
  double volume() const { return length(0) * length(1) * length(2); }
};

// Particles in structure-of-arrays form: one array per quantity, index i is a
// particle. `force`/`torque` hold the resultant at the current positions so a
// saved state continues exactly (leapfrog uses them for the next step).
struct Particles {
  std::vector<int64_t> id;          // stable across edits
  std::vector<double> radius;       // m
  std::vector<Vec3> position;       // m, at time t
  std::vector<Vec3> velocity;       // m/s, at t - dt/2
  std::vector<Vec3> angular_velocity;  // rad/s, at t - dt/2
  std::vector<Vec3> force;          // N, resultant at t (contacts + walls + external)
  std::vector<Vec3> torque;         // N m, resultant at t

  size_t size() const { return radius.size(); }
  void resize(size_t n) {
    id.resize(n); radius.resize(n); position.resize(n); velocity.resize(n);
    angular_velocity.resize(n); force.resize(n); torque.resize(n);
  }
};

// Interparticle contacts (pairs with overlap > 0), i < j. Forces act on
// particle i (`pair[c][0]`) and are exerted by j; n = (x_j - x_i)/|x_j - x_i|.
struct Contacts {
  std::vector<std::array<int64_t, 2>> pair;  // indices into Particles
  std::vector<Vec3> shear_displacement;      // m, accumulated u_tau (eq. 2.21), capped
  std::vector<Vec3> normal_force;            // N, -k_n delta n
  std::vector<Vec3> shear_force;             // N, k_t u_tau (Coulomb-capped)
  size_t size() const { return pair.size(); }
  void clear() { pair.clear(); shear_displacement.clear(); normal_force.clear(); shear_force.clear(); }
};

// Time series recorded by dynamic tools: named columns of equal length.
struct History {
  struct Column { std::string name, unit, description; std::vector<double> values; };
  std::vector<Column> columns;

  // Adds a column (no-op if present) and returns its index.
  size_t define(const std::string& name, const std::string& unit, const std::string& description);
  std::vector<double>* find(const std::string& name);
  const std::vector<double>* find(const std::string& name) const;
  size_t rows() const { return columns.empty() ? 0 : columns.front().values.size(); }
};

struct State {
  Material material;
  Particles particles;
  Walls walls;
  Contacts contacts;
  double time = 0.0;      // s
  int64_t step = 0;
  double timestep = 0.0;  // s, fixed for a run once chosen
  // Box edge lengths of the strain reference state: eps_ii = (L0_i - L_i) / L0_i
  // (compression positive).
  Vec3 reference_length{};
  // Tool results and resumable phase information, written as attributes of
  // /run; the tools read and write them through their progress records
  // (state/progress.hpp), where each field is declared.
  std::map<std::string, double> run_values;
  std::map<std::string, std::string> run_text;
  History history;
};

}  // namespace lab

namespace lab {

// Cauchy stress from the wall forces (sec. 3.1.2): sigma_ii = mean force of the
// two walls normal to i divided by the current face area. Compression positive;
// frictionless walls give no shear components. Row-major 3x3, Pa.
inline std::array<double, 9> wall_stress(const Walls& w) {
  std::array<double, 9> s{};
  for (int ax = 0; ax < 3; ++ax) s[4 * ax] = 0.5 * (w.force[2 * ax] + w.force[2 * ax + 1]) / w.area(ax);
  return s;
}

// Small strain from wall displacements relative to the reference box,
// eps_ii = (L0_i - L_i) / L0_i (contraction positive). Row-major 3x3.
inline std::array<double, 9> wall_strain(const Walls& w, const Vec3& reference_length) {
  std::array<double, 9> e{};
  for (int ax = 0; ax < 3; ++ax)
    e[4 * ax] = reference_length[ax] > 0 ? (reference_length[ax] - w.length(ax)) / reference_length[ax] : 0.0;
  return e;
}

}  // namespace lab

namespace lab {

// Sliding index of a contact, I_p = (|F_t| / |F_n|) / tan(phi) (eq. 4.6):
// 1 on the Coulomb cap. 0 when tan(phi) or F_n is 0 (no friction can be
// mobilized).
inline double sliding_index(const Vec3& normal_force, const Vec3& shear_force, double friction_deg) {
  const double cap = norm(normal_force) * std::tan(deg_to_rad(friction_deg));
  return cap > 0 ? norm(shear_force) / cap : 0.0;
}

// Sum of sphere volumes (overlaps and wall cuts ignored), m^3.
inline double solid_volume(const State& s) {
  double v = 0.0;
  for (double r : s.particles.radius) v += r * r * r;
  return 4.0 / 3.0 * kPi * v;
}

// Void ratio e = (V_box - V_solid) / V_solid.
inline double void_ratio(const State& s) {
  const double vs = solid_volume(s);
  return vs > 0 ? (s.walls.volume() - vs) / vs : 0.0;
}

}  // namespace lab

namespace lab {

// What keeps the mechanics from starting from a state, as the dataset
// concerned and one line of what is wrong (empty `dataset`: nothing). The
// schema's per-value checks cannot see these: walls out of order or whose box
// volume overflows, a stress-controlled wall with a negative target, material
// parameters outside what the engine integrates (damping < 1, timestep
// safety <= 1, frictionless walls), a particle outside the walls or wider
// than the box, a radius whose mass rho 4/3 pi r^3 or moment of inertia
// 2/5 m r^2 is not a finite normal double (they overflow above about 1e60 m
// and vanish below about 1e-61 m), and two particles with the same centre
// (their contact normal is 0/0): O(N), with a hash of the centres. Every
// reader of a state (read_state) and the engine (for states built in memory)
// refuse them; the engine, which also takes states in the middle of a run,
// passes inside_walls = false: a centre beyond a wall is then the
// divergence check's business (dem/runner.hpp).
struct StateProblem {
  std::string dataset, what;
  explicit operator bool() const { return !dataset.empty(); }
};
StateProblem mechanical_problem(const State& s, bool inside_walls = true);

// True when a sphere of radius r and density rho has a finite, normal mass
// and moment of inertia (the engine divides by both).
bool radius_representable(double r, double density);

}  // namespace lab
