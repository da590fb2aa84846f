// Evolution of the chained particles over time-ordered states of one run
// (thesis sec. 3.2.1 Fig. 3.8, sec. 4.3, sec. 5.1.7): lifespans of the
// initially chained particles, N_born / N_died against the first state,
// 3-particle groups (lifespan and life expectancy, eq. 4.7-4.8; bending
// angle and rate, Fig. 4.16-4.17; causes of disappearance, Fig. 5.14),
// kinetic energy per particle (Fig. 4.13) and grain detachment events
// (first Z_c = 0, Fig. 5.16). Particles are matched across states by id.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "micro/chain_snapshot.hpp"
#include "state/state.hpp"

namespace lab::micro {

// Causes of a 3-particle group disappearing (bit mask, Fig. 5.13-5.14).
enum GroupCause : int32_t {
  kContactLoss = 1,   // a contact of the group is gone (or a particle removed)
  kUnloading = 2,     // a member has sigma_1 below the threshold ratio <sigma_1>
  kMisalignment = 4,  // a contact direction is beyond theta_max from a member's major direction,
                      // or the two contacts no longer lie on opposite sides of the middle one
};

struct SeriesOptions {
  int lifespan_bins = 10;  // bins of the p_s, p_e densities on [0, 1] (Fig. 4.15)
  int radius_bins = 10;    // bins of the mean lifespan by radius (Fig. 3.8)
};

struct Series {
  size_t count = 0;  // S states
  std::vector<double> time;                        // s
  std::vector<std::array<double, 3>> strain;       // wall strain
  // Chained-particle renewal against state 0 (Fig. 4.14c, 5.12).
  std::vector<int64_t> n_chained, n_born, n_died;
  // Per particle of state 0: how long it stays chained from state 0 (time
  // and |eps_zz| width up to the last state of the unbroken run; NaN when not
  // chained in state 0), and first Z_c = 0 (NaN / -1 when never).
  std::vector<double> lifespan_time, lifespan_strain, detachment_time;
  std::vector<int64_t> detachment_state;
  // Mean strain lifespan of the initially chained particles by radius (Fig. 3.8).
  std::vector<double> radius_edges, mean_lifespan_strain_by_radius;
  std::vector<int64_t> chained_by_radius;

  // 3-particle groups: ids (a, b, c) with b in the middle and id a < id c.
  std::vector<std::array<int64_t, 3>> group_ids;
  std::vector<int64_t> group_count;                   // per state
  std::vector<double> mean_bending_angle;             // rad, per state, groups present
  std::vector<double> mean_bending_rate, box_mean_bending_rate;  // rad/s, state k-1 -> k (0 at k = 0)
  std::vector<double> lifespan_pdf, life_expectancy_pdf;  // S x bins, eq. 4.7, 4.8
  // Disappearances: group, first state where it is absent, its time, cause mask
  // and primary cause (contact loss, else unloading, else misalignment).
  std::vector<int64_t> event_group, event_state;
  std::vector<double> event_time;
  std::vector<int32_t> event_cause, event_primary;
  // Per state k: disappearances between k-1 and k by cause (S x 3, a group
  // counts under every cause that holds) and, for the groups present at k
  // that disappear later, the fractions by primary cause (S x 3, Fig. 5.14).
  std::vector<int64_t> disappeared, cause_counts;
  std::vector<double> future_cause_fraction;
};

Series analyze_series(const std::vector<State>& states, const std::vector<Snapshot>& snaps,
                      const SnapshotOptions& options, const SeriesOptions& series_options = {});

}  // namespace lab::micro
