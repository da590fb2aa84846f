// seep: DEM-PFV coupling (thesis sec. 2.4.2, 3.4, 5.1-5.2).
//
// Boundary value problem (Fig. 3.18, 5.2): fluid pressure p0 = I rho_f g l
// (eq. 3.17) on the upstream face, 0 on the downstream face, no flux through
// the four others; mechanically the downstream wall is fixed and the five
// others keep the effective normal stress of the input state (stress servo).
//
// One-way: the pressure field on the input geometry. Coupled: DEM steps with
// the fluid forces (eq. 2.35-2.38) as external forces. The steady pressure
// field (boundary conditions only) and its forces are computed once per
// mesh. Every M steps (--fluid-every, default 10) the transient source is
// evaluated: the cell volume rates dV_i/dt over the last M steps from the
// particle and wall displacements with the volume gradients frozen at the
// mesh (flow/pfv_flow.hpp); when sum_i |dV_i/dt| exceeds tol * Q (Q the
// steady through flux, tol = --solve-tolerance, default 1e-3) the pressure
// is re-solved with the kept Cholesky factor (back-substitution only) and
// the forces recomputed; otherwise the steady field is used (the transient
// would change the cell balances by less than a fraction tol of the through
// flow). M = 1 with tol = 0 solves every step, as YADE's FlowEngine.
//   - the mesh is rebuilt (triangulation, geometry, factorization) every
//     K steps, when the volumetric strain since the last mesh exceeds a
//     tolerance, and after particles are deleted.
// Extraction (sec. 5.2.3): every K1 steps, the rattlers whose straight-line
// motion over the next K1 steps crosses the downstream wall are candidates
// (prediction); at the next check a candidate whose velocity points back into
// the sample (v . n < 0, n the outward normal of the downstream wall) has
// bounced on the wall and is marked for extraction (correction); marked
// particles are deleted every K2 steps.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/runner.hpp"
#include "io/h5.hpp"
#include "flow/pfv_flow.hpp"
#include "state/state.hpp"

namespace lab {

struct SeepSpec {
  double gradient = 1.0;        // hydraulic gradient I (eq. 3.17)
  int axis = 0;                 // flow direction
  bool reverse = false;         // upstream on the max face
  bool coupled = false;
  double duration = 0.0;        // s, coupled run length
  double viscosity = 1e-3;      // Pa s
  double fluid_density = 1000;  // kg/m^3
  double gravity = 9.81;        // m/s^2
  pfv::WallSlip walls = pfv::WallSlip::None;  // fluid condition on the walls
  // Rebuild every K steps; while each rebuild finds the cells of the last
  // mesh (a packing at rest: the factor is adopted, see FlowNetwork::build)
  // the interval doubles, up to 8 K, and falls back to K otherwise.
  int64_t retriangulate_every = 1000;
  double retriangulate_strain = 1e-3;  // volumetric strain since the last mesh
  // The K-step rebuild is skipped while no particle has moved more than this
  // fraction of its radius (nor a wall more than this fraction of the mean
  // radius) since the last mesh: the new mesh would be the same to that
  // order. 0: rebuild every K steps regardless.
  double retriangulate_displacement = 1e-4;
  // Steps M between transient pressure updates; while an update finds the
  // flow steady (below solve_tolerance) the next waits twice as long, up to
  // 10 M, and M again once a transient is solved.
  int64_t fluid_every = 10;
  double solve_tolerance = 1e-3;       // sum|dV/dt| / Q above which the transient is solved
  bool extract = false;
  int64_t predict_every = 1000;  // K1
  int64_t delete_every = 5000;   // K2
  int history_rows = 200;        // about this many rows over the run
  int profile_bins = 20;
  int histogram_bins = 50;
  std::vector<double> save_times;  // s, states saved when the run time reaches them
};

// Pore pressure profile along the flow (Fig. 3.23): slab means and standard
// deviations of the cell pressures and the linear p_macro.
struct PressureProfile {
  std::vector<double> position, mean, stddev, linear, count;
};

// Fluid force statistics over the particles (Fig. 5.5).
struct ForceStatistics {
  std::array<double, 3> mean{}, stddev{};
  std::vector<double> edges;      // histogram bin edges (B + 1), N, common to the components
  std::vector<double> density;    // B x 3 probability densities, 1/N
};

struct SeepResult {
  // Flow field at the end (coupled: the last solve).
  std::vector<Vec3> pore_centre;
  std::vector<double> pore_pressure, pore_volume;
  std::vector<int32_t> pore_kind;  // 0 unknown, 1 upstream, 2 downstream
  std::vector<Vec3> particle_force;
  std::array<Vec3, 6> wall_force{};
  double upstream_pressure = 0, permeability = 0, flux_in = 0, flux_out = 0;
  PressureProfile profile;
  ForceStatistics force_stats;  // at the first solve (t = 0)
  // Tracking (eq. 3.18), one row per particle present at the start.
  std::vector<int64_t> track_id;
  std::vector<double> track_radius, d_true, d_short;
  std::vector<int32_t> extracted;  // 1 for particles removed by --extract
  double eroded_mass = 0;
  // Counters and timings (s) of the whole run: a resumed run starts from
  // those of its checkpoint (SeepCarry), and its rebuild of the checkpoint's
  // mesh is not counted (the uninterrupted run did not do it) except in
  // time_setup and time_total, the wall-clock spent. Timings leave out the
  // work lost after the last checkpoint of an interrupted part.
  int64_t triangulations = 0, factorizations = 0, solves = 0;
  int64_t steps = 0;             // DEM steps (run_values run_steps)
  int64_t skipped_rebuilds = 0;  // K-step rebuilds skipped (nothing moved, retriangulate_displacement)
  double time_setup = 0;          // s, coupled: before the first step of each part (first or restored mesh, METIS order)
  double time_triangulate = 0, time_geometry = 0, time_assemble = 0, time_factorize = 0, time_solve = 0,
         time_forces = 0, time_dem = 0, time_total = 0;
  bool target_reached = false;
};

using SaveState = std::function<void(const std::string& label, const State&)>;

// What a coupled run needs besides the State to continue exactly as if never
// stopped (checkpoint/resume): the positions the current mesh was built from
// and the elimination-order memory of the build before it (the same build
// then gives the same mesh and factor), the transient pressure field, the
// fluid-update reference positions, the tracking arrays (eq. 3.18), the
// extraction candidates and marks, the t = 0 force statistics, and the
// counters and timings of the run so far. Written into the checkpoint as
// the group /seep_resume.
// What a mesh build is a function of: the positions it is built from and
// the order memory of the network before it.
struct MeshOrigin {
  std::vector<Vec3> position;  // m, particle positions
  std::array<double, 6> walls{};
  pfv::FlowNetwork::OrderMemory order;
};
struct SeepCarry {
  bool valid = false;
  int64_t since_mesh = 0;  // steps since the last mesh
  // The adaptive intervals (0: a checkpoint without them, fixed intervals).
  int64_t mesh_interval = 0, fluid_interval = 0, since_fluid = 0;
  double ev_mesh = 0;      // volumetric strain at the last mesh
  bool transient = false;  // fext holds the transient solution of `pressure`
  double transient_ratio = 0, eroded_mass = 0;
  MeshOrigin mesh;    // of the current mesh
  // With a factor adopted from an earlier mesh (FlowNetwork::build): that
  // mesh (position empty otherwise) and the back-substitutions spent on it.
  MeshOrigin factor;
  int64_t stale_backsolves = 0;
  std::vector<double> pressure;         // Pa, per cell of the current mesh
  std::vector<Vec3> x_fluid;            // m, positions at the last fluid update
  std::array<double, 6> wall_fluid{};
  std::vector<int64_t> track_id, row;   // tracking rows; current particle -> row
  std::vector<double> track_radius, d_true, d_short;
  std::vector<Vec3> x_start, x_last;
  std::vector<int32_t> extracted;
  std::vector<int64_t> candidates, marked;  // particle ids
  ForceStatistics force_stats;
  // The SeepResult counters and timings so far (0 from a checkpoint of an
  // earlier version: the resumed run then counts from the checkpoint on).
  int64_t triangulations = 0, factorizations = 0, solves = 0, skipped_rebuilds = 0;
  double time_setup = 0, time_triangulate = 0, time_geometry = 0, time_assemble = 0, time_factorize = 0,
         time_solve = 0, time_forces = 0, time_dem = 0, time_total = 0;
};
void write_seep_carry(H5Writer& w, const SeepCarry& c);
// The carry of a checkpoint file (valid = false when the file has none).
SeepCarry read_seep_carry(const std::string& path);

// Runs seep on the state (coupled: advanced in place). Throws InputError for
// bad input (no particles, gradient < 0, ...). `carry` (coupled mode): on a
// resumed state (run_values has run_steps) the carry of its checkpoint,
// required; it is updated before every checkpoint options.checkpoint writes
// and at the end of the run (for the checkpoint of an unfinished run).
SeepResult run_seep(State& state, const SeepSpec& spec, const RunOptions& options, const SaveState& save,
                    SeepCarry* carry = nullptr);

// Pressure p0 of eq. 3.17 for the state's box.
double upstream_pressure(const State& s, const SeepSpec& spec);

}  // namespace lab
