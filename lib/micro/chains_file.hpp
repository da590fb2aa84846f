// The chains output file (data-schema/chains-v1.schema, documented in
// data-schema/README.md) with its XDMF companion, and the readers autocorr
// uses to get the spheres of a phase.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "io/state_file.hpp"
#include "micro/chain_series.hpp"
#include "micro/chain_snapshot.hpp"

namespace lab::micro {

constexpr const char* kChainsSchemaName = "chains-v1";
constexpr const char* kChainsSchemaId = "granular-lab/chains";

// Writes OUT.h5 atomically and OUT.xmf beside it (a temporal collection of
// the snapshots: particles coloured by chain id, chained flag, principal
// stresses, stress tensor, I_p, Z_c, kinetic energy). `states[k]` was read
// from `sources[k]`.
void write_chains(const std::string& path, const std::vector<std::string>& sources, const std::vector<State>& states,
                  const std::vector<Snapshot>& snaps, const Series& series, const SnapshotOptions& options,
                  const Provenance& provenance);

// Spheres of one snapshot as autocorr needs them.
struct SphereSample {
  std::vector<Vec3> position;
  std::vector<double> radius;
  std::vector<uint8_t> chained;     // empty for a plain state file
  std::array<double, 6> walls{};    // xmin, xmax, ymin, ymax, zmin, zmax
  std::string kind;                 // "chains" or "state"
};

// Reads a chains file (snapshot K: 0 the root, K >= 1 /snapshots/K) or a
// state file (snapshot must be 0; no chained flags). Validates against the
// schema. Throws lab::InputError.
SphereSample read_spheres(const std::string& path, int snapshot = 0);

}  // namespace lab::micro
