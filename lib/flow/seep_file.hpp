// The seep files (documented in data-schema/README.md): what seep adds to its
// output state file (data-schema/seep-v1.schema) and to the checkpoint of a
// coupled run (seep-resume-v1.schema). Units and descriptions come from the
// compiled-in schemas.
#pragma once
#include <string>

#include "flow/seep.hpp"
#include "io/h5.hpp"

namespace lab {

constexpr const char* kSeepSchemaName = "seep-v1";

// The root attributes, /flow and, for a coupled run, /tracking.
void write_seep_output(H5Writer& w, const SeepSpec& spec, const SeepResult& r);

// The group /seep_resume of a coupled checkpoint (seep-resume-v1.schema):
// SeepCarry::fields, nothing when the carry holds no run.
constexpr const char* kSeepResumeSchemaName = "seep-resume-v1";
void write_seep_carry(H5Writer& w, const SeepCarry& c);
// The carry of a checkpoint file (valid = false when the file has none),
// validated against seep-resume-v1.
SeepCarry read_seep_carry(const std::string& path);

}  // namespace lab
