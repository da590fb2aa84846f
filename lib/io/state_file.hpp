// Reading and writing the state file (schema "granular-lab/state" version 1,
// data-schema/state-v1.schema, documented in data-schema/README.md).
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "state/state.hpp"

namespace lab {

constexpr const char* kStateSchemaName = "state-v1";          // compiled-in schema file stem
constexpr const char* kStateSchemaId = "granular-lab/state";  // root attribute `schema`
constexpr int64_t kStateSchemaVersion = 1;                    // root attribute `schema_version`

// What wrote a file; stored under /provenance.
struct Provenance {
  std::string tool, command_line;
  std::vector<std::string> inputs;  // paths of input files; their SHA-256 is recorded
  int threads = 1;
  std::optional<int64_t> seed;
};

class H5Reader;
class H5Writer;
struct Schema;

// The state schema for a file written by `tool`: state-v1 plus, for a tool
// with a progress record (state/progress.hpp), its /run attributes, each
// optional, with its declared type and constraints.
const Schema& state_schema(const std::string& tool);
// Validates an open state file against state_schema(its /provenance@tool).
void validate_state(const H5Reader& file);

// Writes /provenance (the group documented in data-schema/state-v1.schema,
// the same in every output file): tool, version, command line, creation time,
// threads, seed and the SHA-256 of every input. Every tool's output uses it.
void write_provenance(H5Writer& w, const Provenance& provenance);

// Validates `path` (validate_state) and loads it. Throws
// lab::InputError "<file>: <object>: <what is wrong>", also for a state the
// mechanics cannot start from: walls out of order, a stress-controlled wall
// with a negative (tensile) target, a particle whose centre lies outside the
// walls or whose diameter exceeds the smallest box edge. The derived root
// attributes (stress, strain, void_ratio) are not read back.
State read_state(const std::string& path);

// Writes the state atomically (temporary file + rename), plus `<stem>.xmf`
// beside it for ParaView. Doubles round-trip bit-exactly. Throws
// lab::InputError if the output cannot be created or an input cannot be
// hashed, std::invalid_argument for an inconsistent State; on failure
// neither file is left behind (an existing file is kept unchanged).
// `extra`, when given, adds a tool's own results (root attributes, groups)
// to the same file before it is committed.
void write_state(const std::string& path, const State& state, const Provenance& provenance,
                 const std::function<void(H5Writer&)>& extra = {});

// The XDMF path written beside a state file: "out/final.h5" -> "out/final.xmf".
std::string xdmf_path(const std::string& h5_path);

// Current time as ISO 8601 UTC, "2024-05-01T12:34:56Z".
std::string utc_now();

}  // namespace lab
