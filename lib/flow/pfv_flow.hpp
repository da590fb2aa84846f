// The PFV flow problem on a mesh (thesis sec. 2.4.2): conductances, the
// pressure system with the boundary conditions of Fig. 3.18 / 5.2, its
// CHOLMOD factorization, fluxes and the fluid forces on particles and walls
// (eq. 2.35, 2.37, 2.38). Knows nothing of the DEM: it takes positions, radii
// and wall planes, and returns forces.
//
// Pressure system. Mass conservation of cell i (eq. 2.30) with the fluxes of
// eq. 2.31, q_ij = K_ij (p_i - p_j), K_ij = g_ij / l_ij:
//   sum_j K_ij (p_i - p_j) = -dV_i^f/dt.
// Cells holding the upstream wall vertex have p = p0, cells holding the
// downstream wall vertex p = 0 (Dirichlet); the other cells are unknowns.
// The other four walls bound the domain with no cell beyond them: no flux.
// The matrix (unknown cells) is SPD; it depends only on the geometry frozen
// at build time, so it is factorized once per triangulation and every solve
// only refreshes the right-hand side (boundary terms and volume rates).
//
// Conductance bounds. A facet whose fluid area or hydraulic radius vanishes
// (overlapping spheres) would disconnect cells and make the matrix singular:
// as YADE's FlowEngine (clampKValues, minKdivKmean = 1e-4), conductances are
// kept >= 1e-4 times their mean. l_ij is kept >= 0.05 times the mean radius
// of the facet's spheres (coincident power centres of cospherical cells).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "flow/cholmod_solver.hpp"
#include "flow/pfv_geometry.hpp"
#include "flow/pfv_mesh.hpp"
#include "state/state.hpp"

namespace lab::pfv {

struct FlowSettings {
  int axis = 0;             // flow direction x, y, z
  bool reverse = false;     // false: upstream is the min face, flow towards +axis
  double upstream_pressure = 0;    // Pa, p0
  double downstream_pressure = 0;  // Pa
  double viscosity = 1e-3;  // Pa s
  double min_conductance_ratio = 1e-4;
  WallSlip walls = WallSlip::None;  // fluid condition on the walls (pfv_geometry.hpp)
  double min_distance_ratio = 0.05;  // l_ij >= this times the mean facet radius
  int upstream_wall() const { return 2 * axis + (reverse ? 1 : 0); }
  int downstream_wall() const { return 2 * axis + (reverse ? 0 : 1); }
};

// Cell status.
enum class CellKind : int8_t { Unknown = 0, Upstream = 1, Downstream = 2 };

struct FlowTimings {
  double geometry = 0, assemble = 0, factorize = 0;  // s, last build
  double analyze = 0, numeric = 0;                    // s, parts of factorize
  bool inherited_order = false;
  bool reused_factor = false;   // no factorization: an earlier mesh's factor adopted
};

class FlowNetwork {
 public:
  // Geometry, conductances and factorization of the pressure matrix for the
  // given spheres and walls.
  //
  // Re-triangulation: when the network was built before, the elimination
  // order is inherited from the previous mesh instead of running METIS
  // again: cells present in both meshes (same four vertices) keep their
  // rank, new cells go just before the lowest common ancestor of their kept
  // neighbours in the last factor's elimination tree (or after their
  // last-eliminated ranked neighbour, or last). The symbolic analysis drops from ~0.5 s to a few ms on 10,000
  // spheres. `inherit_order` = false forces a fresh METIS ordering; so does
  // an inherited order whose factor would hold more than kMaxInheritedFill
  // times the entries per unknown of the last METIS order (a packing that
  // moves: the new cells break the nested dissection's separators).
  //
  // Factor reuse: with `reuse_factor`, when the mesh has exactly the cells
  // (vertex sets) of the mesh the current factor was computed on, the
  // factorization is skipped. Solves then run conjugate gradients
  // preconditioned by that factor, converged to kStaleTolerance (a few
  // back-substitutions when the packing has barely moved), until they have
  // cost kStaleBacksolves back-substitutions (about one factorization): the
  // solve that reaches that budget, or does not converge, factorizes the
  // current matrix. For a packing at rest under steady flow, re-triangulating
  // then costs no factorization.
  void build(const Mesh& mesh, const std::vector<Vec3>& position, const std::vector<double>& radius,
             const Walls& walls, const FlowSettings& settings, bool inherit_order = true, bool reuse_factor = false);
  // Relative residual (2-norm) of solves with an adopted factor, their
  // iteration cap, and the back-substitutions after which it is replaced.
  static constexpr double kStaleTolerance = 1e-12;
  static constexpr int kStaleIterations = 30;
  static constexpr int64_t kStaleBacksolves = 24;
  // An inherited elimination order is used while its factor has at most this
  // times the entries per unknown of the last METIS order's (else METIS).
  static constexpr double kMaxInheritedFill = 1.2;
  // True when the factor in use is that of an earlier mesh.
  bool factor_adopted() const { return !factor_index_.empty(); }
  int64_t stale_backsolves() const { return stale_backsolves_; }
  void set_stale_backsolves(int64_t k) { stale_backsolves_ = k; }

  // Solves for the pressures with a volume-rate source (m^3/s per cell,
  // dV_i^f/dt; empty for steady flow). Fills pressure() for every cell.
  void solve(const std::vector<double>& volume_rate = {});
  // Sets the cell pressures (a saved solution of this mesh, cell_count()
  // values), as a solve would have left them.
  void set_pressure(const std::vector<double>& pressure);

  // What build() carries from one mesh to the next (the inherited
  // elimination order): saved before a build and restored on a fresh network,
  // the same build gives the same factor, bit for bit (resumed runs).
  struct OrderMemory {
    std::vector<std::array<int32_t, 4>> key;
    std::vector<int32_t> rank;
    std::vector<int32_t> parent;  // by rank: elimination tree (empty: new cells follow a neighbour)
    double metis_fill = 0;
  };
  OrderMemory order_memory() const { return {old_key_, old_rank_, old_parent_, metis_fill_}; }
  void restore_order_memory(const OrderMemory& m) {
    old_key_ = m.key;
    old_rank_ = m.rank;
    old_parent_ = m.parent;
    old_unknown_.clear();  // no factor of those cells to adopt
    metis_fill_ = m.metis_fill;
  }

  // Fluid volumes of the cells at the given positions and walls (same mesh).
  void fluid_volumes(const std::vector<Vec3>& position, const std::vector<double>& radius, const Walls& walls,
                     std::vector<double>& out) const;

  // dV_i/dt of every cell (m^3/s) from the particle velocities and the wall
  // plane velocities (m/s along their axis), with the volume gradients frozen
  // at build time (the solids being incompressible, the fluid volume rate is
  // the cell volume rate, as in YADE's FlowEngine). Zero for Dirichlet cells.
  void volume_rate(const std::vector<Vec3>& velocity, const std::array<double, 6>& wall_velocity,
                   std::vector<double>& out) const;
  // Cheap upper bound of sum_i |dV_i/dt| over the unknown cells:
  // sum_k beta_k |v_k| + sum_w beta_w |w_dot|, beta = sum_i |dV_i/dx_k|.
  double volume_rate_bound(const std::vector<Vec3>& velocity, const std::array<double, 6>& wall_velocity) const;

  // Fluid forces from the current pressures: per particle (resized, zeroed
  // first) and per wall (vector, N). Pressure part eq. 2.35, viscous part
  // eq. 2.37 shared by wetted surface eq. 2.38; walls get their share of the
  // viscous force and the pressure of their cells on their faces.
  void forces(std::vector<Vec3>& particle, std::array<Vec3, 6>& wall) const;

  // Flux from the upstream cells and into the downstream cells (m^3/s).
  double flux_in() const;
  double flux_out() const;
  // Sum over every cell of the fluxes leaving it plus dV/dt: the mass balance
  // residual of the Dirichlet-free cells (m^3/s).
  double max_balance_residual(const std::vector<double>& volume_rate = {}) const;

  size_t cell_count() const { return kind_.size(); }
  size_t unknown_count() const { return static_cast<size_t>(unknowns_); }
  const std::vector<double>& pressure() const { return pressure_; }
  const std::vector<Vec3>& centre() const { return centre_; }
  const std::vector<double>& fluid_volume() const { return fluid_volume_; }
  const std::vector<CellKind>& kind() const { return kind_; }
  const std::vector<double>& conductance() const { return k_; }  // per mesh facet, g/l
  const Mesh& mesh() const { return *mesh_; }
  const FlowSettings& settings() const { return settings_; }
  const FlowTimings& timings() const { return timings_; }
  double factor_nonzeros() const { return chol_.factor_nonzeros(); }
  const SparseCholesky& cholesky() const { return chol_; }

 private:
  const Mesh* mesh_ = nullptr;
  FlowSettings settings_;
  FlowTimings timings_;
  std::vector<CellKind> kind_;
  std::vector<int32_t> unknown_;   // cell -> unknown index or -1
  int32_t unknowns_ = 0;
  std::vector<Vec3> centre_;
  std::vector<double> fluid_volume_;
  std::vector<std::array<Vec3, 4>> wall_area_;  // per cell and slot
  std::vector<double> k_;                        // per facet
  std::vector<Vec3> normal_;                     // per facet, a -> b
  // Per facet and vertex slot: force coefficient (m^2) times normal gives
  // the force per unit pressure difference p_a - p_b.
  std::vector<std::array<double, 3>> coef_;
  std::vector<VolumeGradient> grad_;   // per cell (zero for Dirichlet cells)
  std::vector<double> beta_;           // per particle
  std::array<double, 6> beta_wall_{};
  std::vector<double> rhs_bc_, rhs_, x_;
  std::vector<double> pressure_;
  // Elimination rank of each cell of the last mesh, by sorted vertex key.
  std::vector<std::array<int32_t, 4>> old_key_;
  std::vector<int32_t> old_rank_;
  std::vector<int32_t> old_parent_;  // by rank: the last factor's elimination tree
  double metis_fill_ = 0;        // entries of L per unknown with the last METIS order
  SparseCholesky chol_;
  // The assembled matrix (lower triangle, triplets) and, with an adopted
  // factor, the same in compressed rows (both triangles).
  std::vector<int32_t> tri_row_, tri_col_;
  std::vector<double> tri_val_;
  std::vector<int32_t> csr_start_, csr_col_;
  std::vector<double> csr_val_;
  // Unknown index, in the factor's matrix, of each old_key_ cell; and, with
  // an adopted factor, the factor's index of each current unknown.
  std::vector<int32_t> old_unknown_, factor_index_;
  int64_t stale_backsolves_ = 0;
  std::vector<double> pcg_[5], solved_;
  void factorize_current(bool inherit_order);
  bool adopt_factor();
  bool solve_with_adopted_factor();
};

}  // namespace lab::pfv
