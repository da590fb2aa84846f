// The DEM engine (thesis sec. 2.3.1): spheres between six planar frictionless
// walls, linear elastic-frictional contacts with ratcheting-free shear history,
// leapfrog integration with non-viscous damping, stress/velocity wall servos.
//
// One step, from a state holding positions x(t), velocities v(t - dt/2) and
// the force resultants F(t):
//   1. leapfrog: v(t + dt/2) = v(t - dt/2) + a(t) dt with damped a (eq. 2.13,
//      2.27), x(t + dt) = x(t) + v(t + dt/2) dt (eq. 2.14); same for rotations;
//   2. walls move by their servo (from the wall forces at t);
//   3. the candidate pair list (gap below the skin) is rebuilt if something
//      could have come into contact, else the evaluated list (candidates with
//      gap below the near skin) is refreshed from the candidates if a pair
//      outside it could touch; both skins follow the motion (engine.cpp);
//   4. contact forces at x(t + dt), shear increments from v(t + dt/2).
// The state is therefore consistent at every step boundary (forces match the
// positions), and saving it and reloading continues bit for bit.
//
// Parallelism: pairs and particles are split across OpenMP threads, but every
// sum that reaches the physics is evaluated in a fixed order (partners in
// increasing index order, fixed-block reductions), so results are identical
// for any thread count. That is what lets each step choose its thread count
// by measurement (dem/thread_governor.hpp): up to the caller's
// omp_get_max_threads(), as many as are fastest on the machine as it is.
#pragma once
#include <cstdint>
#include <vector>

#include "dem/neighbors.hpp"
#include "dem/reduce.hpp"
#include "dem/thread_governor.hpp"
#include "state/state.hpp"

namespace lab {

// Critical-step estimate of eq. 2.26 times the material's safety factor.
double stable_timestep(const Material& m, const std::vector<double>& radius);
// The time step an Engine on `state` takes: the state's own when set (a
// continued run keeps it), else stable_timestep.
double run_timestep(const State& state);

class Engine {
 public:
  // Takes the state by reference and works on it in place. Picks the time step
  // if state.timestep is 0, builds the pair list and imports the contact shear
  // history of state.contacts.
  explicit Engine(State& state);

  void step();
  void run(int64_t steps) { for (int64_t k = 0; k < steps; ++k) step(); }

  // Per-particle external forces added to the resultant (e.g. fluid forces);
  // nullptr for none. The array must outlive the steps that use it.
  void set_external_force(const std::vector<Vec3>* f) { external_force_ = f; }

  // Multiplies every radius by `factor` (radius expansion); masses follow.
  void scale_radii(double factor);
  // Changes the time step (stored in the state so a reload keeps it).
  void set_timestep(double dt) { s_.timestep = dt_ = dt; }
  double timestep() const { return dt_; }
  // Recomputes contact forces at the current positions without any shear
  // increment (after edits to the state or to the material).
  void refresh_forces();
  // Re-reads particle count, radii and material after the state was edited.
  void reset();

  // Writes the touching pairs with their shear history and forces into
  // state.contacts (call before saving).
  void export_contacts();

  // Measures (at the current step). F_unb (eq. 4.1): mean over particles of
  // the resultant-force norm over the mean contact-force norm, contacts
  // including wall contacts (as YADE's unbalancedForce); 0 without contacts.
  double unbalanced_force() const;
  double mean_contact_force() const;
  double kinetic_energy() const;     // J, translational + rotational
  // The same over the particles centred in the closed box [lo, hi] (chains'
  // --box rule); `count` receives their number.
  double kinetic_energy_in(const Vec3& lo, const Vec3& hi, int64_t& count) const;
  double elastic_energy() const;     // J, normal and shear springs, walls
  int64_t contact_count() const;     // particle-particle contacts
  int64_t wall_contact_count() const { return wall_contacts_; }
  // Per-particle number of contacts (particles and walls).
  std::vector<int32_t> contacts_per_particle() const;
  int64_t rattler_count() const;     // particles with no contact at all

  // Wall time per phase of step(), summed over the steps run since timing
  // was switched on (benchmarks; off by default: no clock reads per step).
  struct PhaseTimes {
    double integrate = 0, neighbors = 0, forces = 0;  // s; neighbors: rebuilds and refreshes
  };
  void time_phases(bool on) { time_phases_ = on; phase_ = PhaseTimes{}; }
  const PhaseTimes& phase_times() const { return phase_; }
  // Each step's thread count chosen by measurement (on by default); off,
  // every step uses omp_get_max_threads() (benchmarks of a given count).
  void adapt_threads(bool on) { adapt_threads_ = on; }
  const ThreadGovernor& thread_governor() const { return governor_; }

  double skin() const { return skin_; }
  int64_t rebuild_count() const { return rebuilds_; }
  int64_t filter_count() const { return filters_; }
  const PairList& pairs() const { return pairs_; }

 private:
  void update_lists();  // rebuild or refilter when needed, with adapted skins
  void rebuild();
  bool needs_rebuild() const;
  void refilter();
  bool needs_refilter() const;
  void integrate();
  void move_walls();
  // Adds the contact, external and wall forces at the current positions into
  // the particles' force and torque, which must be zero (integrate() leaves
  // them so).
  void compute_forces(double shear_dt);
  void wall_springs(int32_t lo, int32_t hi, Vec3* force);
  void wall_totals();

  State& s_;
  const std::vector<Vec3>* external_force_ = nullptr;
  std::vector<double> inv_mass_, inv_inertia_;  // per particle, 1/kg and 1/(kg m^2)
  void set_mass(size_t p, double mass, double r);
  double dt_ = 0.0;

  // Per-pair vectors as three component arrays (structure of arrays), so
  // that the SIMD pair kernel loads and stores them contiguously.
  struct Soa3 {
    std::vector<double> x, y, z;
    void resize(size_t n) { x.resize(n); y.resize(n); z.resize(n); }
    void clear() { x.clear(); y.clear(); z.clear(); }
    Vec3 get(size_t c) const { return {x[c], y[c], z[c]}; }
    void set(size_t c, const Vec3& v) { x[c] = v.x; y[c] = v.y; z[c] = v.z; }
    void swap(Soa3& o) { x.swap(o.x); y.swap(o.y); z.swap(o.z); }
  };

  // Two Verlet levels: candidates_ (gap below skin_, from the cell grid) and
  // pairs_ (candidates with gap below near_skin_, refreshed from the
  // candidates when particles have moved near_skin_ / 2). Only pairs_ is
  // evaluated; it holds every touching pair.
  PairList candidates_;
  PairList pairs_;
  Soa3 shear_;       // per pair: u_tau (eq. 2.21), capped by Coulomb
  // Several threads: per pair, from the last force evaluation, the total
  // force on i (the force on j is its opposite) and n x F (the torque per
  // unit radius, the same for both members); -0 for pairs that do not touch.
  Soa3 pair_force_, pair_arm_;
  struct PairBlock {
    Soa3 force, arm;
  };
  std::vector<PairBlock> blocks_;  // per thread: the results of one block of pairs (force, n x F)
  std::vector<uint8_t> shared_;    // per particle: it has partners in a lower thread's range
  struct PairOut {
    Vec3 force, arm;
  };
  PairOut pair_result(size_t c) const;
  // Sum of term(c) >= 0 over the listed pairs, which must be 0 for pairs that
  // do not touch: summed per first member, then over the particles, so that
  // the value does not depend on which other pairs the skins let in.
  template <class Term>
  double pair_sum(Term&& term) const {
    const int32_t* first = pairs_.first.data();
    return deterministic_sum(s_.particles.size(), [&](size_t i) {
      double s = 0.0;
      for (int32_t c = first[i]; c < first[i + 1]; ++c) s += term(c);
      return s;
    });
  }
  std::vector<int32_t> range_start_;  // particle range of each thread
  // Per thread, the particles of its range with pairs from lower ranges, ascending.
  std::vector<std::vector<int32_t>> incoming_;
  int range_threads_ = 0;
  int64_t ranges_built_at_ = -1;      // refilter count the ranges belong to
  std::vector<int32_t> touching_;  // pair had a contact force at the last evaluation

  std::vector<int32_t> touch_count_;  // per particle i, its touching pairs (i, j) at the last refresh
  // Walls: candidate particles within reach at the last rebuild, ascending.
  std::vector<int32_t> wall_candidates_[6];
  // Per candidate, from the last evaluation: spring force and stiffness (0: not touching).
  std::vector<double> wall_spring_force_[6], wall_spring_stiffness_[6];

  // Rebuild bookkeeping: positions, radii growth and walls since last build.
  std::vector<Vec3> x_at_build_;
  double radius_growth_ = 0.0;
  double wall_at_build_[6] = {};
  double build_drift_ = 0.0;  // max distance from the build positions at the last refresh
  double skin_ = 0.0, min_skin_ = 0.0;  // min_skin_: kSkinMin r_min at the last rebuild
  int64_t rebuilds_ = 0;
  int64_t rebuilt_at_ = 0;  // state step of the last rebuild
  // The same for the near level (pairs_).
  std::vector<Vec3> x_at_filter_;
  double radius_growth_filter_ = 0.0;
  double max_fdisp2_ = 0.0;
  double near_skin_ = 0.0;
  int64_t filters_ = 0;
  int64_t filtered_at_ = 0;
  int64_t wall_contacts_ = 0;
  void advance();  // one step at the current thread count
  bool time_phases_ = false;
  bool adapt_threads_ = true;
  ThreadGovernor governor_;
  PhaseTimes phase_;
  void timed_step();
  double wall_contact_force_sum_ = 0.0;
  // Scratch for pair-list rebuilds (kept to avoid reallocation).
  PairList old_pairs_;
  Soa3 old_shear_;
  std::vector<int32_t> old_touching_;
};

}  // namespace lab
